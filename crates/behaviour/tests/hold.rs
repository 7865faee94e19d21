//! `improvements.hold_for_tentative`: a keeper waiting for a ball stands still
//! while one is being confirmed, before its first confirmed ball and after
//! losing one — but not for longer than `hold_max_s`, so ghosts that never
//! confirm cannot freeze it.

use behaviour::{Goalkeeper, GoalkeeperConfig};
use field::{Point2, Pose2};
use messages::{BallDetection, CycleInput, PoseEstimate, TrackStatus};

/// Cycle times at which the keeper, away from its safe spot, moves while it
/// sees, at 5 Hz for 2 s, detections that jump 6 m between frames (no ball
/// pairs them, so the tracker always holds an unconfirmed candidate).
fn moving_cycles(hold: bool, hold_max_s: f64) -> Vec<f64> {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.hold_for_tentative = hold;
    config.improvements.hold_max_s = hold_max_s;
    let mut gk = Goalkeeper::new(config).unwrap();
    let keeper = PoseEstimate::truth(Pose2::from_xy_heading(-3.9, 0.6, 0.0));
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

/// The commands of a keeper standing at `pose` that first sees a still ball
/// at (1.25, 6) m, goal frame, for `seen_s` (confirmed), then only
/// detections that jump 6 m between frames for 2 s, at 5 Hz: for each cycle
/// of the second part, the time, the task, the track's status and whether it
/// moved.
fn after_a_confirmed_ball(
    hold: bool,
    seen_s: f64,
) -> Vec<(f64, messages::Task, TrackStatus, bool)> {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.hold_for_tentative = hold;
    let mut gk = Goalkeeper::new(config).unwrap();
    let to_world = field::Field::default().goal_to_world();
    let keeper = PoseEstimate::truth(to_world.pose(Pose2::from_xy_heading(0.0, 1.2, 0.0)));
    let mut cycles = Vec::new();
    let frames = ((seen_s + 2.0) / 0.2).round() as u32;
    for k in 0..frames {
        let now = f64::from(k) * 0.2;
        let at = if now < seen_s - 1e-9 {
            Point2::new(1.25, 6.0)
        } else if k % 2 == 0 {
            Point2::new(-2.0, 3.0)
        } else {
            Point2::new(2.0, 8.0)
        };
        let out = gk.step(&CycleInput {
            time_s: now,
            ball: Some(BallDetection::at(to_world.point(at), now)),
            keeper,
            ..CycleInput::default()
        });
        if now >= seen_s - 1e-9 {
            let moved = out.twist.linear_mps.abs() + out.twist.angular_radps.abs() > 1e-6;
            cycles.push((now, out.trace.task, out.trace.ball.status, moved));
        }
    }
    cycles
}

#[test]
fn after_a_confirmed_ball_the_hold_still_stands_for_the_next_one() {
    // In a game the keeper has had a ball before every shot but the first:
    // the last one lost (saved, or kicked off where the track could not
    // follow), it waits for the next (WAIT4BALL) and, while the tracker holds
    // an unconfirmed candidate, does not turn away to walk to its safe spot
    // — the candidate may be the next shot — but for no longer than the limit.
    let first_wait = |c: &[(f64, messages::Task, TrackStatus, bool)]| {
        c.iter()
            .find(|(_, task, ..)| *task == messages::Task::Wait4Ball)
            .map(|&(t, _, status, _)| (t, status))
    };
    let first_move = |c: &[(f64, messages::Task, TrackStatus, bool)]| {
        c.iter()
            .find(|(_, task, _, moved)| *task == messages::Task::Wait4Ball && *moved)
            .map(|&(t, ..)| t)
    };
    let with = after_a_confirmed_ball(true, 1.0);
    let without = after_a_confirmed_ball(false, 1.0);
    let (waits_at, status) = first_wait(&with).expect("it waits for the ball");
    assert_eq!(status, TrackStatus::Tentative, "{with:?}");
    // Without the hold it heads for its safe spot at once.
    assert_eq!(first_move(&without), Some(waits_at), "{without:?}");
    // With it, it stands for 0.8 s, then goes.
    let moves_at = first_move(&with).expect("the limit frees it");
    assert!((moves_at - waits_at - 0.8).abs() < 1e-6, "{with:?}");
}
