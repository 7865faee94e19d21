//! `improvements.brake_for_leaving_ball`: FOLLOW_ARC (and INTERCEPT's cover
//! from the arc) follows a ball leaving the goal no faster than the keeper can
//! stop in one cycle, and a ball at rest or coming on as before.

mod common;

use behaviour::GoalkeeperConfig;
use behaviour::predicates::BallView;
use common::CYCLE_S;
use field::{Goal, Point2, Pose2, Vector2};
use kinematics::Twist;
use messages::Task;

/// The speed `task` asks of a keeper on the goal's axis 1.2 m out, facing
/// along the goal line towards the ball's side and moving that way at
/// 0.8 m/s, with the ball at (−2, 1.5) m, goal frame (its arc point 0.96 m
/// to the keeper's left), moving at `velocity`; no predicate set.
fn speed_mps(brake: bool, task: Task, velocity: Vector2<Goal>) -> f64 {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.brake_for_leaving_ball = brake;
    let ball = BallView {
        position: Point2::new(-2.0, 1.5),
        velocity: Some((velocity, 0.0)),
        position_std_m: 0.0,
    };
    let keeper = Pose2::from_xy_heading(0.0, 1.2, std::f64::consts::PI);
    common::run_task(&config, task, keeper, Twist::new(0.8, 0.0), ball)
        .twist
        .linear_mps
        .abs()
}

#[test]
fn a_keeper_follows_a_leaving_ball_no_faster_than_it_can_stop_in_a_cycle() {
    let stop_in_a_cycle_mps = GoalkeeperConfig::ours().body.acceleration.linear_mps2 * CYCLE_S;
    // A rebound rolling across and away from the goal at 1.8 m/s (1.4 m/s
    // away from the goal's centre), one lying still, one coming on at 0.7 m/s
    // (faster than `predicates.towards_release_mps`, aimed wide: no shot).
    let leaving = Vector2::new(-1.8, 0.0);
    let at_rest = Vector2::new(0.0, 0.0);
    let coming_on = Vector2::new(0.3, -0.7);
    for task in [Task::FollowArc, Task::Intercept] {
        // Without the option the return dashes for the arc point.
        let chasing = speed_mps(false, task, leaving);
        assert!(chasing > 0.5, "{task:?}: {chasing} m/s");
        let braked = speed_mps(true, task, leaving);
        assert!(
            braked <= stop_in_a_cycle_mps + 1e-9,
            "{task:?}: {braked} m/s"
        );
    }
    // A ball at rest is followed as before: FOLLOW_ARC's return, and
    // INTERCEPT's cover from the arc for a ball that is no threat.
    for task in [Task::FollowArc, Task::Intercept] {
        let with = speed_mps(true, task, at_rest);
        assert!(with > 0.5, "{task:?}: {with} m/s");
        assert!((with - speed_mps(false, task, at_rest)).abs() < 1e-12);
    }
    // A ball coming on is followed as before (FOLLOW_ARC's return; INTERCEPT
    // keeps the line law for it).
    for task in [Task::FollowArc, Task::Intercept] {
        let with = speed_mps(true, task, coming_on);
        assert!((with - speed_mps(false, task, coming_on)).abs() < 1e-12);
    }
    assert!(speed_mps(true, Task::FollowArc, coming_on) > 0.5);
}
