//! Telemetry frames of a recorded simulated game: geometry where the keeper's
//! configuration puts it, the ball's path and intercept consistent with its
//! estimate, every cycle present and small enough for one datagram.

mod common;

use runtime::recording::recording_views;
use runtime::recording::{Recorder, Recording};
use simrobot::Script;
use telemetry::{CycleView, MAX_VIEW_BYTES};

fn frames(preset: &str) -> (Recording, Vec<CycleView>) {
    let preset = format!("keeper.preset=\"{preset}\"");
    let c = common::config(&["shots.limit=12", &preset]);
    let (_robot, mut dev, mut core) =
        common::sim(&c, Script::Shots(c.robot.shots.shots().unwrap()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("game.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    let r = Recording::read(&path).unwrap();
    let f = recording_views(&r).unwrap();
    (r, f)
}

#[test]
fn frames_follow_the_recording_and_our_configuration() {
    check("ours");
}

#[test]
fn frames_follow_the_recording_and_the_reports_configuration() {
    check("report");
}

fn check(preset: &str) {
    let (rec, frames) = frames(preset);
    assert_eq!(frames.len(), rec.cycles.len());
    let keeper = rec.core().unwrap().keeper_config().validate().unwrap();
    let half_l = keeper.field.config().length_m / 2.0;
    let zone = keeper.predicates.danger_zone;
    let line_y = keeper.line.line_y_m;
    let mut intercepts = 0;
    let mut buf = Vec::new();
    let mut largest = 0;
    for (f, c) in frames.iter().zip(&rec.cycles) {
        // Own goal centre at (−L/2, 0); the zone reaches `depth` into the field.
        let g = f.field.own_goal_centre;
        assert!((g[0] + half_l).abs() < 1e-9 && g[1].abs() < 1e-9, "{g:?}");
        let xs: Vec<f64> = f.danger_zone.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = f.danger_zone.iter().map(|p| p[1]).collect();
        let (min_x, max_x) = (
            xs.iter().copied().fold(f64::MAX, f64::min),
            xs.iter().copied().fold(f64::MIN, f64::max),
        );
        let max_y = ys.iter().copied().fold(f64::MIN, f64::max);
        assert!((min_x + half_l).abs() < 1e-9 && (max_x - (zone.depth_m - half_l)).abs() < 1e-9);
        assert!((max_y - zone.width_m / 2.0).abs() < 1e-9);
        // The line is drawn only where it is fixed.
        let moving = keeper.improvements.defending_line_at_entry;
        assert_eq!(f.defending_line.is_none(), moving);
        if let Some(l) = f.defending_line {
            assert!(l.iter().all(|p| (p[0] - (line_y - half_l)).abs() < 1e-9));
        }
        let t = c.output.trace;
        let target = t.target.map(|p| [p.x, p.y]);
        // Coverage positioning: the FollowArc target is on the drawn arc.
        match (t.task, target) {
            (messages::Task::FollowArc, Some(p)) if keeper.improvements.coverage_positioning => {
                let r = (p[0] - g[0]).hypot(p[1] - g[1]);
                assert!(
                    (f.arc.radius_m - r).abs() < 1e-9,
                    "{} vs {r}",
                    f.arc.radius_m
                );
            }
            _ if !keeper.tasks.radius_adaptation && !keeper.improvements.coverage_positioning => {
                assert_eq!(f.arc.radius_m, keeper.arc.radius_m);
            }
            _ => {}
        }
        // The recorded output, as recorded.
        assert_eq!(f.behaviour, t.behaviour.name());
        assert_eq!(f.task, t.task.name());
        assert_eq!(f.command.linear_mps, c.output.twist.linear_mps);
        let named: Vec<&str> = messages::Predicate::ALL
            .iter()
            .filter(|p| t.predicates.has(**p))
            .map(|p| p.name())
            .collect();
        assert_eq!(f.predicates, named);
        // The path starts at the ball.
        if let (Some(b), Some(first)) = (&f.ball, f.predicted_path.first()) {
            assert_eq!(b.position, *first);
        }
        // The intercept is the keeper's own target against a shot.
        if let Some(i) = f.intercept {
            intercepts += 1;
            assert_eq!(Some(i), target);
            assert_eq!(t.task, messages::Task::Intercept);
            assert!(f.predicates.iter().any(|p| p == "ball_moving_towards_goal"));
            if !moving {
                assert!(
                    (i[0] - (line_y - half_l)).abs() < 1e-6,
                    "on the line: {i:?}"
                );
            }
        }
        f.to_bytes(&mut buf).unwrap();
        largest = largest.max(buf.len());
    }
    assert!(
        intercepts > 10,
        "shots were predicted ({intercepts} cycles)"
    );
    assert!(largest < MAX_VIEW_BYTES);
    println!("{preset}: largest encoded frame {largest} bytes");
}
