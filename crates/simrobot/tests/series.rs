//! A series of consecutive shots in the simulated world (`Script::Series`):
//! one placement, the gap before each later kick, the keeper carried over,
//! ghosts in the omni frames.

mod common;

use std::time::Duration;

use common::arena;
use field::Point2;
use kinematics::Twist;
use messages::{GameEvent, VisionFrame, VisionMode};
use sim::Shot;
use simrobot::{Script, Series, SimRobotConfig, SimRobotError, SimWorld};

fn shots() -> Vec<Shot> {
    [(-2.0, 5.0, 0.5), (1.5, 6.0, -0.6), (3.0, 4.0, 0.2)]
        .map(|(x, y, aim)| Shot {
            start: Point2::new(x, y),
            aim_x_m: aim,
            speed_mps: 3.0,
        })
        .to_vec()
}

fn series(gap_s: f64, ghost_rate: f64) -> Script {
    series_carrying(gap_s, ghost_rate, false)
}

fn series_carrying(gap_s: f64, ghost_rate: f64, carry_motion: bool) -> Script {
    Script::Series(Series {
        shots: shots(),
        first_index: 0,
        gap_s,
        ghost_rate,
        ball_return_mps: None,
        carry_motion,
    })
}

/// What a play of the world saw: its events, every frame delivered, the end time.
struct Played {
    events: Vec<GameEvent>,
    frames: Vec<VisionFrame>,
    end_s: f64,
    world: SimWorld,
}

/// Plays `script` as the robot loop reads the world, the keeper creeping
/// forward on a slow turn (so it is somewhere else after every shot).
fn play(script: Script) -> Played {
    let mut world = SimWorld::new(SimRobotConfig::default(), arena(), script).unwrap();
    let mut events = Vec::new();
    let mut frames = Vec::new();
    loop {
        while let Some(e) = world.poll_event() {
            events.push(e);
            if e == GameEvent::End {
                let end_s = world.now().since_epoch().as_secs_f64();
                return Played {
                    events,
                    frames,
                    end_s,
                    world,
                };
            }
        }
        if let Ok(f) = world.next_frame(VisionMode::Up, Duration::from_secs(60)) {
            frames.push(f);
            world.command(Twist::new(0.3, 0.4)).unwrap();
        }
    }
}

/// The world's clock `end_s` at the end against the shots' and gaps' time
/// `played_s`: each of the three shots ends within its last physics step.
fn assert_within_the_last_steps(end_s: f64, played_s: f64) {
    let dt_s = SimRobotConfig::default().dt_s;
    assert!(
        end_s >= played_s - 1e-9 && end_s < played_s + 3.0 * dt_s,
        "{end_s} vs {played_s}"
    );
}

#[test]
fn only_the_first_shot_places_the_keeper_and_a_gap_precedes_each_later_kick() {
    let gap_s = 1.5;
    let p = play(series(gap_s, 0.0));
    let restarts = p
        .events
        .iter()
        .filter(|e| matches!(e, GameEvent::Restart { .. }))
        .count();
    assert_eq!(restarts, 1, "{:?}", p.events);
    let results = p.world.results();
    assert_eq!(results.len(), 3);
    let start = arena().start;
    assert_eq!(results[0].kicked_from, start.for_shot(&shots()[0]));
    for r in &results[1..] {
        let placed = start.for_shot(&r.shot);
        assert!(
            r.kicked_from.position.distance(placed.position) > 0.1,
            "shot {}: kicked with the keeper at its placement {:?}",
            r.index,
            r.kicked_from
        );
    }
    // The clock: the shots and two gaps (each shot ends inside its last step).
    let played_s: f64 = results.iter().map(|r| r.result.time_s).sum::<f64>() + 2.0 * gap_s;
    assert_within_the_last_steps(p.end_s, played_s);
    // Frames in the gaps are not the shots': the camera's rate over two gaps,
    // less what each new run's camera has not delivered yet (its latency).
    let in_shots: u32 = results.iter().map(|r| r.frames).sum();
    let in_gaps = f64::from(p.frames.len() as u32 - in_shots);
    let camera = SimRobotConfig::default().camera;
    let most = 2.0 * gap_s * camera.rate_hz;
    let least = 2.0 * (gap_s - camera.latency_s) * camera.rate_hz - 2.0;
    assert!(
        (least..=most).contains(&in_gaps),
        "{in_gaps} frames in the gaps, not in [{least}, {most}]"
    );
}

#[test]
fn a_series_that_carries_the_motion_kicks_with_the_keeper_moving_on() {
    // The keeper creeps on at (0.3 m/s, 0.4 rad/s) from its first frame on:
    // stopped at each later kick unless the series carries its motion, then
    // moving as it was (its command held through the kick, so at speed).
    for carry in [false, true] {
        let p = play(series_carrying(1.5, 0.0, carry));
        let results = p.world.results();
        assert_eq!(results.len(), 3);
        assert_eq!(results[0].kicked_with, Twist::ZERO, "placed at rest");
        for r in &results[1..] {
            let (u, w) = (r.kicked_with.linear_mps, r.kicked_with.angular_radps);
            if carry {
                assert!(
                    (u - 0.3).abs() < 0.01 && (w - 0.4).abs() < 0.01,
                    "shot {}: {:?}",
                    r.index,
                    r.kicked_with
                );
            } else {
                assert_eq!(r.kicked_with, Twist::ZERO, "shot {}", r.index);
            }
        }
    }
}

#[test]
fn a_series_without_gaps_kicks_each_ball_as_the_last_one_ends() {
    let p = play(series(0.0, 0.0));
    let results = p.world.results();
    assert_eq!(results.len(), 3);
    let played_s: f64 = results.iter().map(|r| r.result.time_s).sum();
    assert_within_the_last_steps(p.end_s, played_s);
    let in_shots: u32 = results.iter().map(|r| r.frames).sum();
    assert_eq!(in_shots as usize, p.frames.len());
}

#[test]
fn every_omni_frame_shows_a_ghost_at_rate_one_and_none_at_rate_zero() {
    // Mean jump of the ball from frame to frame (robot frame), m.
    let jump = |frames: &[VisionFrame]| {
        let seen: Vec<Point2<field::Robot>> = frames
            .iter()
            .filter_map(|f| f.ball.map(|b| b.position))
            .collect();
        let jumps: Vec<f64> = seen.windows(2).map(|w| w[0].distance(w[1])).collect();
        jumps.iter().sum::<f64>() / jumps.len() as f64
    };
    let ghosts = play(series(1.0, 1.0));
    let real = play(series(1.0, 0.0));
    assert!(
        ghosts
            .frames
            .iter()
            .all(|f| f.ball.is_some_and(|b| b.velocity_mps.is_none())),
        "every frame shows a ghost"
    );
    // Ghosts are anywhere in the own half, frame after frame; a rolling ball
    // and a creeping keeper move well under a metre per 0.2 s frame.
    let (j_ghost, j_real) = (jump(&ghosts.frames), jump(&real.frames));
    assert!(j_ghost > 2.0 && j_real < 0.8, "{j_ghost} vs {j_real} m");
}

#[test]
fn bad_series_settings_are_named() {
    for (gap_s, ghost_rate, name) in [
        (f64::NAN, 0.0, "series.gap_s"),
        (61.0, 0.0, "series.gap_s"),
        (0.5, -0.1, "series.ghost_rate"),
        (0.5, f64::INFINITY, "series.ghost_rate"),
    ] {
        let e: SimRobotError = SimWorld::new(
            SimRobotConfig::default(),
            arena(),
            series(gap_s, ghost_rate),
        )
        .unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
}
