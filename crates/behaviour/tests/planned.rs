//! `improvements.planned_intercept` and `improvements.tentative_shots`: a keeper
//! that has never had a confirmed ball meets a shot from the second frame of
//! it; one that only held would stand until the third. Ghost pairs that look
//! like a shot move it only while they last.

use behaviour::{Goalkeeper, GoalkeeperConfig};
use field::{Field, Goal, Point2, Pose2};
use messages::{BallDetection, CycleInput, PoseEstimate};

/// Frames at 5 Hz, 0.1 s old, of `ball(t)` (goal frame; `None`: no detection);
/// returns the times at which the keeper (at its safe spot, goal frame (0, 0.6),
/// axis along the goal line, never having seen a ball) drives anywhere but
/// back to that spot.
fn moving_cycles(tentative_shots: bool, ball: impl Fn(f64) -> Option<Point2<Goal>>) -> Vec<f64> {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.tentative_shots = tentative_shots;
    let field = Field::default();
    let to_world = field.goal_to_world();
    let mut gk = Goalkeeper::new(config).unwrap();
    let keeper = PoseEstimate::truth(to_world.pose(Pose2::from_xy_heading(0.0, 0.6, 0.0)));
    let mut moving = Vec::new();
    for k in 1..=5 {
        let now = f64::from(k) * 0.2;
        let captured = now - 0.1;
        let out = gk.step(&CycleInput {
            time_s: now,
            ball: ball(captured).map(|p| BallDetection::at(to_world.point(p), captured)),
            keeper,
            ..CycleInput::default()
        });
        let to_spot = out
            .trace
            .target
            .is_some_and(|t| t.distance(to_world.point(Point2::new(0.0, 0.6))) < 0.05);
        let moves = out.twist.linear_mps.abs() + out.twist.angular_radps.abs() > 1e-6;
        if moves && !to_spot {
            moving.push((now * 10.0).round() / 10.0);
        }
    }
    moving
}

/// A 4 m/s shot from (0, 5) to the corner x = 0.8, kicked at t = 0.
fn shot(t: f64) -> Option<Point2<Goal>> {
    let dir = (0.8f64, -5.0f64);
    let n = dir.0.hypot(dir.1);
    (t >= 0.0).then(|| Point2::new(4.0 * t * dir.0 / n, 5.0 + 4.0 * t * dir.1 / n))
}

#[test]
fn a_tentative_shot_is_met_from_its_second_frame() {
    // Frames captured at 0.1, 0.3, 0.5 s: the pair exists at 0.4 s, it confirms at 0.6 s.
    let met = moving_cycles(true, shot);
    assert_eq!(met.first().copied(), Some(0.4), "{met:?}");
    let held = moving_cycles(false, shot);
    assert_eq!(held.first().copied(), Some(0.6), "{held:?}");
}

#[test]
fn a_ghost_pair_that_looks_like_a_shot_moves_the_keeper_only_while_it_lasts() {
    // Two ghosts in a row on a shot's line, then nothing: the pair never
    // confirms and expires after the pairing gap (0.25 s); the keeper goes for
    // it in the two cycles it lasts, then walks back to its spot.
    let ghosts = |t: f64| (t < 0.4).then(|| shot(t)).flatten();
    let moved = moving_cycles(true, ghosts);
    assert_eq!(moved, [0.4, 0.6]);
}
