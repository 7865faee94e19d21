//! The simulated floor mouse and the disturbances that move the body without
//! its wheels, through the traits and through Halt's comparison.

use std::time::Duration;

use evdevmouse::MouseConfig;
use field::{Point2, Pose2, Vector2, World};
use halt::{Halt, HaltConfig, HaltReport};
use hardware::{Clock, DriveBase, MotionSensor, Timestamp};
use kinematics::Twist;
use messages::VisionMode;
use perception::Vision;
use simrobot::{Disturbance, MouseModel, SimRobot, SimRobotConfig};

mod common;

fn robot(model: MouseModel) -> SimRobot {
    let config = SimRobotConfig {
        mouse: model,
        ..SimRobotConfig::default()
    };
    common::placed(config, Pose2::from_xy_heading(-2.0, 0.0, 0.0))
}

fn at(s: f64) -> Timestamp {
    Timestamp::from_duration(Duration::from_secs_f64(s))
}

/// Every frame (30 Hz) for `seconds` at the command `twist`: Halt fed with the
/// mouse and the odometry's step; the reports, with the truth at each.
fn run(
    r: &SimRobot,
    twist: Twist,
    seconds: f64,
) -> Vec<(Timestamp, Option<Disturbance>, HaltReport, u32)> {
    let mut base = r.base();
    let mut vision = r.vision();
    let mut mouse = r.mouse(MouseConfig::default()).unwrap();
    let mut halt = Halt::new(HaltConfig::default(), Point2::new(0.0, 0.0)).unwrap();
    let clock = r.clock();
    let mut last = base.odometry().unwrap().pose;
    let mut out = Vec::new();
    base.set_velocity(twist).unwrap();
    while clock.now() < at(seconds) {
        if vision
            .next_frame(VisionMode::Up, Duration::from_millis(100))
            .is_err()
        {
            continue;
        }
        let now = clock.now();
        let odometry = base.odometry().unwrap().pose;
        let step = last.robot_to_frame().inverse().pose(odometry);
        last = odometry;
        let floor = mouse.motion().unwrap();
        let report = halt.update(now, floor, Some(step));
        out.push((now, r.disturbance_at(now), report, floor.reports));
    }
    out
}

#[test]
fn the_mouse_counts_the_floor_at_its_real_cpi() {
    for cpi_error in [0.0, 0.05] {
        let r = robot(MouseModel {
            cpi_error,
            ..MouseModel::default()
        });
        let start = r.true_pose().unwrap().position;
        let mut base = r.base();
        let mut vision = r.vision();
        let mut mouse = r.mouse(MouseConfig::default()).unwrap();
        base.set_velocity(Twist::new(0.5, 0.0)).unwrap();
        let (mut dx, mut dy) = (0.0, 0.0);
        while r.clock().now() < at(2.0) {
            let _ = vision.next_frame(VisionMode::Up, Duration::from_millis(100));
            let m = mouse.motion().unwrap();
            dx += m.dx_m;
            dy += m.dy_m;
        }
        let driven = r.true_pose().unwrap().position.distance(start);
        assert!(driven > 0.8, "{driven}");
        let ratio = dx / driven;
        assert!(
            (ratio - (1.0 + cpi_error)).abs() < 0.01,
            "{cpi_error}: {ratio}"
        );
        assert!(dy.abs() < 0.01, "{dy}");
    }
}

/// Halt's verdicts during a disturbance over [1, 2) s and in the second before it.
fn verdicts(
    reports: &[(Timestamp, Option<Disturbance>, HaltReport, u32)],
    flag: fn(&HaltReport) -> bool,
) -> (usize, usize, usize) {
    // Halt's window (0.25 s) and lift delay (0.3 s) after the start.
    let during = reports
        .iter()
        .filter(|(t, d, ..)| d.is_some() && *t >= at(1.35))
        .collect::<Vec<_>>();
    let before = reports
        .iter()
        .filter(|(t, ..)| *t >= at(0.5) && *t < at(1.0));
    (
        during.iter().filter(|(_, _, r, _)| flag(r)).count(),
        during.len(),
        before.filter(|(_, _, r, _)| flag(r)).count(),
    )
}

#[test]
fn slip_push_and_carry_are_what_halt_sees() {
    let model = MouseModel::default();
    // Wheels at 0.6 m/s, the body at a fifth of it.
    let r = robot(model);
    r.disturb(at(1.0), at(2.0), Disturbance::Slip { fraction: 0.8 })
        .unwrap();
    let before = r.true_pose().unwrap().position;
    let reports = run(&r, Twist::new(0.6, 0.0), 2.0);
    let (hit, of, early) = verdicts(&reports, |h| h.slip);
    assert!(
        hit == of && of > 15 && early == 0,
        "slip {hit}/{of}, {early}"
    );
    let moved = r.true_pose().unwrap().position.distance(before);
    assert!(
        moved < 0.6 * 1.0 + 0.6 * 0.2 * 1.0,
        "slipped body moved {moved}"
    );

    // Standing, shoved sideways at 0.4 m/s: the body moves, the odometry does not.
    let r = robot(model);
    let push = Vector2::<World>::new(0.0, 0.4);
    r.disturb(at(1.0), at(2.0), Disturbance::Push { velocity_mps: push })
        .unwrap();
    let before = r.true_pose().unwrap();
    let reports = run(&r, Twist::ZERO, 2.0);
    let (hit, of, early) = verdicts(&reports, |h| h.push);
    assert!(
        hit == of && of > 15 && early == 0,
        "push {hit}/{of}, {early}"
    );
    let after = r.true_pose().unwrap();
    assert!((after.position.y - before.position.y - 0.4).abs() < 0.02);
    let mut standing = reports.iter().filter(|x| x.0 > at(0.2) && x.0 < at(1.0));
    assert!(standing.clone().count() > 20 && standing.all(|x| x.2.still));

    // Carried 1 m while the wheels turn: no report from the mouse, lift; put
    // down where the carrier meant.
    let r = robot(model);
    let to = Pose2::<World>::from_xy_heading(-1.0, 1.0, 0.5);
    r.disturb(at(1.0), at(2.0), Disturbance::Carry { to })
        .unwrap();
    let reports = run(&r, Twist::new(0.6, 0.0), 2.05);
    let (hit, of, early) = verdicts(&reports, |h| h.lift);
    assert!(
        hit == of && of > 15 && early == 0,
        "lift {hit}/{of}, {early}"
    );
    let silent = reports
        .iter()
        .filter(|x| x.0 > at(1.05) && x.0 < at(2.0))
        .all(|x| x.3 == 0);
    assert!(silent);
    let down = r.true_pose().unwrap();
    assert!(down.position.distance(to.position) < 0.05, "{down:?}");
}

#[test]
fn a_bad_disturbance_is_refused() {
    let r = robot(MouseModel::default());
    assert!(
        r.disturb(at(2.0), at(1.0), Disturbance::Slip { fraction: 0.5 })
            .is_err()
    );
    assert!(
        r.disturb(at(1.0), at(2.0), Disturbance::Slip { fraction: 1.5 })
            .is_err()
    );
    let fast = Vector2::<World>::new(f64::NAN, 0.0);
    assert!(
        r.disturb(at(1.0), at(2.0), Disturbance::Push { velocity_mps: fast })
            .is_err()
    );
    let bad = MouseModel {
        cpi_error: 0.7,
        ..MouseModel::default()
    };
    assert!(bad.validate().is_err());
}
