//! GO_CENTER and FOLLOW_ARC: cover the goal from the arc, facing a ball (a
//! virtual one at the field centre before any ball is seen).

use std::f64::consts::FRAC_PI_2;

use control::ControlError;
use control::arc_law::front_bearing;
use field::{Goal, Point2};
use kinematics::Twist;

use super::{TaskContext, TaskOutput};
use crate::improvements::coverage_point;

/// GO_CENTER: follow the arc as if the ball lay at the field centre.
pub fn go_center(c: &TaskContext<'_>) -> Result<TaskOutput, ControlError> {
    follow_arc(c, c.to_goal.point(Point2::origin()))
}

/// FOLLOW_ARC: stop on the arc at the ball's bearing (the report's radius, or
/// `newRadius` when adapted), or at the coverage point when that improvement is
/// on; a shot on target with `planned_intercept` is met as INTERCEPT meets it.
/// With `brake_for_leaving_ball`, a ball leaving the goal is followed no faster
/// than the keeper can stop in one cycle.
pub fn follow_arc(c: &TaskContext<'_>, ball: Point2<Goal>) -> Result<TaskOutput, ControlError> {
    if let Some(view) = c.ball
        && let Some(out) = super::intercept::planned(c, view)
    {
        return Ok(out);
    }
    let mut out = arc_cover(c, ball)?;
    if let Some(max_mps) = leaving_ball_speed_mps(c) {
        let u = out.twist.linear_mps.clamp(-max_mps, max_mps);
        out.twist = Twist::new(u, out.twist.angular_radps);
    }
    Ok(out)
}

/// With `brake_for_leaving_ball` and the ball moving away from the goal's
/// centre faster than a shot is released at: the speed the keeper can shed
/// in one cycle, m/s. A leaving ball is no shot until someone turns it;
/// chasing its bearing at full speed (a rebound rolling across) leaves the
/// keeper with a speed it needs most of a second to undo when that happens.
fn leaving_ball_speed_mps(c: &TaskContext<'_>) -> Option<f64> {
    if !c.config.improvements.brake_for_leaving_ball {
        return None;
    }
    let view = c.ball?;
    let (velocity, _) = view.velocity?;
    let from_goal = view.position.coords();
    let distance_m = from_goal.norm();
    let away_mps = from_goal.dot(velocity) / distance_m;
    // A ball on the goal's centre has no "away": NaN compares false.
    (away_mps > c.config.predicates.towards_release_mps)
        .then_some(c.config.body.acceleration.linear_mps2 * c.cycle_s)
}

/// The cover from the arc at `ball`'s bearing (or the coverage point).
fn arc_cover(c: &TaskContext<'_>, ball: Point2<Goal>) -> Result<TaskOutput, ControlError> {
    let (psi, radius, point) = if c.config.improvements.coverage_positioning {
        let p = coverage_point(
            ball,
            c.keeper.heading(),
            &c.config.body,
            c.mouth_width_m(),
            &c.coverage_limits(),
        );
        (front_bearing(p), p.coords().norm(), Some(p))
    } else {
        let radius = if c.config.tasks.radius_adaptation {
            c.config
                .radius
                .radius_for(ball, &c.config.predicates.danger_zone)
        } else {
            c.laws.arc.config().radius_m
        };
        (c.laws.arc.psi_for_ball(ball)?, radius, None)
    };
    let imp = c.config.improvements;
    if imp.return_to_arc && point.is_none() {
        return return_to_arc(c, psi, radius);
    }
    let (twist, target) = c.laws.arc_to(c.keeper, psi, radius)?;
    Ok(TaskOutput::motion(twist, Some(point.unwrap_or(target))))
}

/// With `return_to_arc`: off the arc or turned, the bang-bang manoeuvre back
/// to the arc law's target posture; on it, the arc law alone. With
/// `return_either_way`, a keeper turned by more than a right angle from the
/// arc's heading takes the arc the other way round (the law for the kicker on
/// the other side): the body covers and dashes along the arc either way.
fn return_to_arc(c: &TaskContext<'_>, psi: f64, radius: f64) -> Result<TaskOutput, ControlError> {
    let imp = c.config.improvements;
    let mut out = c.laws.arc.command(c.keeper, psi, radius)?;
    if imp.return_either_way && out.e2_rad.abs() > FRAC_PI_2 {
        out = c.laws.arc_turned.command(c.keeper, psi, radius)?;
    }
    let target = out.target;
    if out.e1_m.abs() <= imp.return_off_arc_m && out.e2_rad.abs() <= imp.return_heading_rad {
        return Ok(TaskOutput::motion(out.twist, Some(target.position)));
    }
    Ok(TaskOutput::motion(
        super::return_to(
            c,
            target,
            imp.return_dash_heading_rad,
            imp.return_arc_arrive_m,
        ),
        Some(target.position),
    ))
}
