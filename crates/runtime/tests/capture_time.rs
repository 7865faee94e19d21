//! Capture-time poses: a keeper spinning at 3 rad/s sees a still ball 3 m away
//! through frames 100 ms old. Converted with the pose at capture (the odometry
//! history) the ball stays put; with the pose at delivery it swings by
//! ~3 rad/s × 0.1 s × 3 m ≈ 0.9 m. Both are asserted for the direct
//! measurements; real vision on rendered frames tracks the pose at each
//! frame's capture, so its ball is right either way.

mod common;

use std::time::Duration;

use field::{Point2, Pose2};
use kinematics::Twist;
use messages::{GameEvent, VisionMode};
use runtime::cycle::Sensed;
use simrobot::Script;

/// World-frame ball errors the cycle makes over the last 1.5 s of a 3 s spin,
/// and the turn rate reached.
fn spin(history: bool, vision: &str) -> (Vec<f64>, f64) {
    let c = common::config(&[
        &format!("pose_history={history}"),
        &format!("sim_vision={vision}"),
        "sim.odometry_slip_sd=0.0",
        "sim.camera.noise_sd_m=0.0",
        "sim.camera.noise_sd_per_m=0.0",
        "sim.camera.latency_s=0.1",
        "sim.camera.rate_hz=30.0",
        "sim.localization.enabled=false",
    ]);
    let keeper = Pose2::from_xy_heading(-3.5, 0.0, 0.0);
    let ball = Point2::new(-3.5, 3.0);
    let (robot, mut dev, mut core) = common::sim(&c, Script::PlacedBall { ball, keeper });
    let mut restart = false;
    while let Some(ev) = dev.referee.as_mut().and_then(|r| r.poll()) {
        restart |= matches!(ev, GameEvent::Restart { .. });
    }
    assert!(restart);
    let mut errors = Vec::new();
    let mut turned = 0.0;
    let mut last_heading = keeper.heading();
    for k in 0..90 {
        dev.base.set_velocity(Twist::new(0.0, 3.0)).unwrap();
        let frame = dev
            .vision
            .next_frame(VisionMode::Up, Duration::from_millis(500))
            .unwrap();
        let sensed = Sensed {
            floor: None,
            now: dev.clock.now(),
            restart: std::mem::take(&mut restart),
            frame,
            odometry: dev.base.odometry().ok(),
            ranges: dev.base.ranges().ok(),
            teammates: Vec::new(),
            team_balls: Vec::new(),
        };
        core.step(&sensed);
        let h = robot.true_pose().unwrap().heading();
        if k >= 45 {
            turned += field::angle_difference(h, last_heading);
            if let Some(b) = core.last_ball() {
                errors.push(b.distance(ball));
            }
        }
        last_heading = h;
    }
    (errors, turned / 1.5)
}

fn worst(e: &[f64]) -> f64 {
    e.iter().copied().fold(0.0, f64::max)
}

fn mean(e: &[f64]) -> f64 {
    e.iter().sum::<f64>() / e.len() as f64
}

#[test]
fn a_spinning_keeper_sees_a_still_ball_still_with_capture_time_poses() {
    let (with, rate) = spin(true, "measured");
    assert!((rate - 3.0).abs() < 0.1, "turned at {rate} rad/s");
    assert!(with.len() >= 40, "{} detections", with.len());
    assert!(
        worst(&with) < 0.05,
        "with history: up to {} m",
        worst(&with)
    );
    let (without, _) = spin(false, "measured");
    assert!(
        mean(&without) > 0.5,
        "without history: {} m",
        mean(&without)
    );
}

#[test]
fn the_rendered_frames_show_the_scene_at_the_capture_time() {
    // Real vision on rendered frames: its own error is a few centimetres.
    let (with, _) = spin(true, "rendered");
    assert!(with.len() >= 40, "{} detections", with.len());
    assert!(
        mean(&with) < 0.1,
        "with history: {} m on average",
        mean(&with)
    );
    // Without the odometry history the ball is still right: the tracker's pose
    // for the frame is the pose at its capture, and the cycle re-anchors there
    // (the contrast without a tracker is the direct measurements' test above).
    let (without, _) = spin(false, "rendered");
    assert!(
        mean(&without) < 0.1,
        "without history: {} m",
        mean(&without)
    );
}
