//! `improvements.cover_from_arc`: INTERCEPT with no shot on target covers the
//! goal from the arc (FOLLOW_ARC's target) while the ball is no threat, and
//! keeps the line law's point on the defending line for a ball coming on and
//! for one with no velocity estimate yet.

mod common;

use behaviour::GoalkeeperConfig;
use behaviour::predicates::BallView;
use field::{Goal, Point2, Pose2, Vector2};
use kinematics::Twist;
use messages::Task;

/// The target of `task` for a keeper on its defending line, 0.6 m to the
/// left of the goal's axis and facing up-field, with the ball at (1.5, 2) m,
/// goal frame, moving at `velocity` (none: no estimate), no predicate set.
fn target(cover_from_arc: bool, task: Task, velocity: Option<Vector2<Goal>>) -> Point2<Goal> {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.cover_from_arc = cover_from_arc;
    let ball = BallView {
        position: Point2::new(1.5, 2.0),
        velocity: velocity.map(|v| (v, 0.0)),
        position_std_m: 0.0,
    };
    let keeper = Pose2::from_xy_heading(-0.6, config.line.line_y_m, std::f64::consts::FRAC_PI_2);
    common::run_task(&config, task, keeper, Twist::new(0.0, 0.0), ball)
        .target
        .expect("a target")
}

#[test]
fn intercept_covers_from_the_arc_only_a_ball_that_is_no_threat() {
    let line_y_m = GoalkeeperConfig::ours().line.line_y_m;
    let at_rest = Some(Vector2::new(0.0, 0.0));
    // Coming on at 0.7 m/s (faster than `predicates.towards_release_mps`),
    // aimed wide of the goal: not a shot, but a threat.
    let coming_on = Some(Vector2::new(0.0, -0.7));
    let arc = target(true, Task::FollowArc, at_rest);
    let close = |a: Point2<Goal>, b: Point2<Goal>| a.distance(b) < 1e-9;
    for velocity in [at_rest, coming_on, None] {
        let line = target(false, Task::Intercept, velocity);
        // Without the improvement: the line law's point on the defending
        // line, whatever the ball does, away from the arc's.
        assert!((line.y - line_y_m).abs() < 1e-9, "{velocity:?}: {line:?}");
        assert!(line.distance(arc) > 0.1, "{velocity:?}: {line:?} {arc:?}");
        let with = target(true, Task::Intercept, velocity);
        if velocity == at_rest {
            assert!(close(with, arc), "a ball at rest: {with:?}, arc {arc:?}");
        } else {
            // A ball coming on, and one with no velocity estimate yet
            // (nothing says it is no threat), keep the line law.
            assert!(close(with, line), "{velocity:?}: {with:?}, line {line:?}");
        }
    }
}
