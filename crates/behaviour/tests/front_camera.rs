//! The front camera's vision mode: BLOCK and KICK_BALL ask for it while the ball
//! is in its view (where the kicker hides the ball from the omni camera), a
//! keeper that knows no ball every other frame, and both go back to the omni
//! camera for a frame when a front frame found no ball.

use behaviour::{Goalkeeper, GoalkeeperConfig};
use field::{Point2, Pose2};
use messages::{BallDetection, CycleInput, PoseEstimate, Task, VisionMode};

/// The keeper 0.5 m in front of its goal, kicker (on its left) facing the field;
/// the ball rolling at it at 1.5 m/s from 1.3 m out. Per cycle at 30 Hz: whether
/// the frame had the ball; the modes and tasks the keeper chose.
fn modes(front_camera: bool, seen: &[bool]) -> Vec<(VisionMode, Task)> {
    let mut config = GoalkeeperConfig::ours();
    config.tasks.front_camera = front_camera;
    let mut gk = Goalkeeper::new(config).unwrap();
    let keeper = PoseEstimate::truth(Pose2::from_xy_heading(
        -4.5,
        0.0,
        -std::f64::consts::FRAC_PI_2,
    ));
    seen.iter()
        .enumerate()
        .map(|(k, &seen)| {
            let now = k as f64 / 30.0;
            let out = gk.step(&CycleInput {
                time_s: now,
                ball: seen.then(|| BallDetection::at(Point2::new(-3.2 - 1.5 * now, 0.0), now)),
                keeper,
                ..CycleInput::default()
            });
            (out.vision, out.trace.task)
        })
        .collect()
}

#[test]
fn block_and_kick_ball_look_with_the_front_camera_at_a_ball_in_its_view() {
    let seen = [true; 20];
    let with = modes(true, &seen);
    // Close in front (BLOCK, then KICK_BALL once the kicker faces it): the front
    // camera; everywhere else, and in BLOCK while the keeper turns its kicker
    // away from the ball (the view is predicted over the latency), the omni camera.
    assert!(
        with.iter().filter(|(m, _)| *m == VisionMode::Front).count() >= 4,
        "{with:?}"
    );
    assert!(
        with.iter()
            .all(|(m, t)| *m == VisionMode::Up || matches!(t, Task::Block | Task::KickBall)),
        "{with:?}"
    );
    // Without a front camera the keeper keeps the omni camera.
    assert!(
        modes(false, &seen)
            .iter()
            .all(|(m, _)| *m == VisionMode::Up)
    );
    // A front frame without the ball: the next frame is the omni camera's,
    // then the front camera's again once the ball is measured.
    let mut gaps = [true; 20];
    let first_front = with
        .iter()
        .position(|(m, _)| *m == VisionMode::Front)
        .unwrap();
    gaps[first_front + 1] = false;
    let m = modes(true, &gaps);
    assert_eq!(m[first_front].0, VisionMode::Front);
    assert_eq!(m[first_front + 1].0, VisionMode::Up, "{m:?}");
    assert_eq!(m[first_front + 3].0, VisionMode::Front, "{m:?}");
}

#[test]
fn a_keeper_that_knows_no_ball_looks_in_front_of_its_kicker_every_other_frame() {
    // Nothing seen: the omni camera and the front camera take turns (the ball
    // may lie where the kicker hides it), the first look the front camera's.
    let blind = modes(true, &[false; 8]);
    let want: Vec<VisionMode> = (0..8)
        .map(|k| {
            if k % 2 == 0 {
                VisionMode::Front
            } else {
                VisionMode::Up
            }
        })
        .collect();
    assert_eq!(
        blind.iter().map(|(m, _)| *m).collect::<Vec<_>>(),
        want,
        "{blind:?}"
    );
    // The first front frame finds a ball: the keeper keeps looking there.
    let mut found = [false; 8];
    found[1] = true;
    assert_eq!(modes(true, &found)[1].0, VisionMode::Front);
    // Without a front camera, the omni camera only.
    assert!(
        modes(false, &[false; 8])
            .iter()
            .all(|(m, _)| *m == VisionMode::Up)
    );
}
