//! Telemetry frames of a recorded simulated game: geometry where the keeper's
//! configuration puts it, the ball's path and intercept consistent with its
//! estimate, every cycle present and small enough for one datagram.

mod common;

use goalkeeper::record::{Recorder, Recording};
use goalkeeper::telemetry::recording_frames;
use simrobot::Script;
use telemetry::{Frame, MAX_FRAME_BYTES};

fn frames() -> (Recording, Vec<Frame>) {
    let c = common::config(&["shots.limit=12"]);
    let (_robot, mut dev, mut core) =
        common::sim(&c, Script::Shots(c.robot.shots.shots().unwrap()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("game.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    let r = Recording::read(&path).unwrap();
    let f = recording_frames(&r).unwrap();
    (r, f)
}

#[test]
fn frames_follow_the_recording_and_the_configuration() {
    let (rec, frames) = frames();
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
        assert!(
            f.defending_line
                .iter()
                .all(|p| (p[0] - (line_y - half_l)).abs() < 1e-9)
        );
        assert_eq!(
            f.arc.radius_m, keeper.arc.radius_m,
            "no radius adaptation by default"
        );
        // The recorded output, as recorded.
        let t = c.output.trace;
        assert_eq!(f.behaviour, t.behaviour.name());
        assert_eq!(f.task, t.task.name());
        assert_eq!(f.command.linear_mps, c.output.twist.linear_mps);
        let named: Vec<&str> = messages::Predicate::ALL
            .iter()
            .filter(|p| t.predicates.has(**p))
            .map(|p| p.name())
            .collect();
        assert_eq!(f.predicates, named);
        // The path starts at the ball; the intercept is on the line and on the path's line.
        if let (Some(b), Some(first)) = (&f.ball, f.predicted_path.first()) {
            assert_eq!(b.position, *first);
        }
        if let (Some(i), Some(b)) = (f.intercept, &f.ball) {
            intercepts += 1;
            assert!(
                (i[0] - (line_y - half_l)).abs() < 1e-9,
                "on the defending line: {i:?}"
            );
            let v = b.velocity_mps.unwrap();
            let cross = (i[0] - b.position[0]) * v[1] - (i[1] - b.position[1]) * v[0];
            assert!(
                cross.abs() < 1e-6 * (1.0 + v[0].hypot(v[1])),
                "on the ball's line"
            );
            assert!(
                v[0] < 0.0,
                "only a ball coming towards the own goal is a shot"
            );
        }
        f.to_bytes(&mut buf).unwrap();
        largest = largest.max(buf.len());
    }
    assert!(
        intercepts > 10,
        "shots were predicted ({intercepts} cycles)"
    );
    assert!(largest < MAX_FRAME_BYTES);
    println!("largest encoded frame: {largest} bytes");
}
