//! The simulated robot's devices, each through its trait.

use std::time::Duration;

use field::{Field, Point2, Pose2};
use hardware::{Clock, DriveBase, Kicker, RangeSensors, SonarRange};
use kinematics::Twist;
use messages::{LocalizationReport, VisionMode};
use perception::{Referee, Vision};
use simrobot::{SimRobot, SimRobotConfig};

mod common;

use common::placed as robot;

fn drive(r: &SimRobot, seconds: f64) {
    let mut v = r.vision();
    let clock = r.clock();
    let end = clock.now().since_epoch() + Duration::from_secs_f64(seconds);
    while clock.now().since_epoch() < end {
        let _ = v.next_frame(VisionMode::Up, Duration::from_millis(50));
    }
}

#[test]
fn frames_come_at_the_camera_rate_in_simulated_time_with_the_ball_in_the_robot_frame() {
    let r = robot(
        SimRobotConfig::default(),
        Pose2::from_xy_heading(0.0, 0.0, 0.0),
    );
    assert_eq!(r.referee().poll(), None);
    let mut v = r.vision();
    let mut last = None;
    let mut times = Vec::new();
    for _ in 0..31 {
        let f = v
            .next_frame(VisionMode::Up, Duration::from_millis(250))
            .unwrap();
        if let Some(l) = last {
            assert_eq!(f.sequence, l + 1);
        }
        last = Some(f.sequence);
        times.push(r.clock().now().as_secs_f64());
        // The ball lies at world (−half length + 4 m, 0); the robot at the origin faces +x.
        let b = f.ball.unwrap().position;
        let half = Field::default().half_length_m();
        assert!((b.x - (4.0 - half)).abs() < 0.3 && b.y.abs() < 0.3, "{b:?}");
    }
    let rate = 30.0 / (times[30] - times[0]);
    assert!((rate - 30.0).abs() < 1.5, "{rate} Hz");
}

#[test]
fn odometry_is_exact_without_slip_drifts_with_it_and_ignores_a_kidnap() {
    let start = Pose2::from_xy_heading(-3.0, 0.0, 0.0);
    let exact = SimRobotConfig {
        odometry_slip_sd: 0.0,
        ..SimRobotConfig::default()
    };
    for (config, exact_expected) in [
        (exact, true),
        (
            SimRobotConfig {
                odometry_slip_sd: 0.1,
                ..exact
            },
            false,
        ),
    ] {
        let r = robot(config, start);
        let mut base = r.base();
        base.set_velocity(Twist::new(0.5, 0.8)).unwrap();
        drive(&r, 2.0);
        let odo = base.odometry().unwrap().pose;
        // Placed on the world frame: without slip it reads the true pose.
        let truth = field::Odometry::aligned(r.true_pose().unwrap());
        let err = odo.position.distance(truth.position);
        if exact_expected {
            assert!(err < 1e-9, "{err}");
        } else {
            assert!(err > 1e-3, "slip should show: {err}");
        }
        r.kidnap(Pose2::from_xy_heading(0.0, 2.0, 0.0));
        assert_eq!(base.odometry().unwrap().pose, odo);
    }
}

#[test]
fn sonars_see_the_field_boundary_and_the_kicker_recharges() {
    let r = robot(
        SimRobotConfig::default(),
        Pose2::from_xy_heading(0.0, 0.0, 0.0),
    );
    let mut base = r.base();
    let s = base.ranges().unwrap();
    let half_w = Field::default().half_width_m();
    // Sonar 4 looks along +y (left): the side line is half the width away, less the ring.
    match s.sonars[4] {
        SonarRange::Echo(d) => assert!((d - (half_w - 0.2)).abs() < 1e-9, "{d}"),
        SonarRange::NoEcho => panic!("no echo from the side line"),
    }
    assert!(!s.bumpers.any());
    let mut k = r.kicker();
    assert!(k.ready());
    k.fire(Duration::from_millis(250)).unwrap();
    assert!(!k.ready() && k.fire(Duration::from_millis(100)).is_err());
    assert!(k.fire(Duration::from_secs(5)).is_err());
    drive(&r, 1.1);
    assert!(k.ready());
    assert_eq!(r.kicks(), 1);
}

#[test]
fn the_stand_in_localization_answers_self_mode_frames_near_the_true_pose() {
    let r = robot(
        SimRobotConfig::default(),
        Pose2::from_xy_heading(-3.0, 0.5, 0.3),
    );
    let mut v = r.vision();
    let f = v
        .next_frame(VisionMode::SelfLocalization, Duration::from_millis(250))
        .unwrap();
    let truth = r.true_pose().unwrap();
    match f.localization {
        Some(LocalizationReport::Pose(p)) => assert!(p.position.distance(truth.position) < 0.3),
        other => panic!("{other:?}"),
    }
    let f = v
        .next_frame(VisionMode::Up, Duration::from_millis(250))
        .unwrap();
    assert_eq!(f.localization, None);
}

#[test]
fn the_occluder_is_reported_as_an_opponent_with_the_cameras_noise() {
    let config = SimRobotConfig {
        occluder: Some(simrobot::Occluder::default()),
        ..SimRobotConfig::default()
    };
    let keeper = Pose2::from_xy_heading(-3.0, 0.6, 0.4);
    let r = robot(config, keeper);
    // The ball is placed at goal frame (0, 4); the occluder 30 % of the way to
    // the goal centre.
    let field = Field::default();
    let occluder = field.goal_to_world().point(Point2::new(0.0, 2.8));
    let mut v = r.vision();
    let mut errors = Vec::new();
    for _ in 0..20 {
        let f = v
            .next_frame(VisionMode::Up, Duration::from_millis(250))
            .unwrap();
        assert_eq!(f.opponents.len(), 1, "{f:?}");
        let truth = r.true_pose().unwrap();
        let seen = truth.robot_to_frame().point(f.opponents.as_slice()[0]);
        errors.push(seen.distance(occluder));
    }
    // Noise 0.02 m + 0.01 m per metre at ~1.3 m: a few centimetres, never exact.
    assert!(errors.iter().all(|&e| e < 0.15), "{errors:?}");
    assert!(errors.iter().any(|&e| e > 1e-4), "{errors:?}");
    // Without an occluder there is nobody to see.
    let r = robot(SimRobotConfig::default(), keeper);
    let f = r
        .vision()
        .next_frame(VisionMode::Up, Duration::from_millis(250))
        .unwrap();
    assert!(f.opponents.is_empty());
}
