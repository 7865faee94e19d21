//! `improvements.hold_for_tentative`: a keeper that has never had a confirmed
//! ball stands still while one is being confirmed — but not for longer than
//! `hold_max_s`, so ghosts that never confirm cannot freeze it.

use behaviour::{Goalkeeper, GoalkeeperConfig};
use field::{Point2, Pose2};
use messages::{BallDetection, CycleInput, PoseEstimate, PoseSource, TrackStatus};

/// Cycle times at which the keeper, away from its safe spot, moves while it
/// sees, at 5 Hz for 2 s, detections that jump 6 m between frames (no ball
/// pairs them, so the tracker always holds an unconfirmed candidate).
fn moving_cycles(hold: bool, hold_max_s: f64) -> Vec<f64> {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.hold_for_tentative = hold;
    config.improvements.hold_max_s = hold_max_s;
    let mut gk = Goalkeeper::new(config).unwrap();
    let keeper = PoseEstimate {
        pose: Pose2::from_xy_heading(-3.9, 0.6, 0.0),
        source: PoseSource::Truth,
        age_s: 0.0,
        suspect: false,
    };
    let mut moving = Vec::new();
    for k in 0..10 {
        let now = f64::from(k) * 0.2;
        let y = if k % 2 == 0 { 3.0 } else { -3.0 };
        let out = gk.step(&CycleInput {
            time_s: now,
            ball: Some(BallDetection::at(Point2::new(0.0, y), now)),
            keeper,
            ..CycleInput::default()
        });
        assert_eq!(out.trace.ball.status, TrackStatus::Tentative, "at {now} s");
        if out.twist.linear_mps.abs() + out.twist.angular_radps.abs() > 1e-6 {
            moving.push(now);
        }
    }
    moving
}

#[test]
fn the_hold_stands_still_for_an_unconfirmed_ball_but_not_longer_than_its_limit() {
    // Without the hold the keeper heads for its safe spot from the first cycle.
    assert_eq!(moving_cycles(false, 0.8).first(), Some(&0.0));
    // With it, it stands for 0.8 s (cycles at 0 … 0.8 s), then goes.
    let limited = moving_cycles(true, 0.8);
    assert!(
        limited.first().is_some_and(|&t| (t - 1.0).abs() < 1e-9),
        "{limited:?}"
    );
    // An unlimited hold never moves: the limit is what frees it.
    assert!(moving_cycles(true, 10.0).is_empty());
}
