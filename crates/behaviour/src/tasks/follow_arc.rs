//! GO_CENTER and FOLLOW_ARC: cover the goal from the arc, facing a ball (a
//! virtual one at the field centre before any ball is seen).

use control::ControlError;
use control::arc_law::front_bearing;
use field::{Goal, Point2};

use super::{TaskContext, TaskOutput};
use crate::improvements::coverage_point;

/// GO_CENTER: follow the arc as if the ball lay at the field centre.
pub fn go_center(c: &TaskContext<'_>) -> Result<TaskOutput, ControlError> {
    follow_arc(c, c.to_goal.point(Point2::origin()))
}

/// FOLLOW_ARC: stop on the arc at the ball's bearing (the report's radius, or
/// `newRadius` when adapted), or at the coverage point when that improvement is
/// on; a shot on target with `planned_intercept` is met as INTERCEPT meets it.
pub fn follow_arc(c: &TaskContext<'_>, ball: Point2<Goal>) -> Result<TaskOutput, ControlError> {
    if let Some(view) = c.ball
        && let Some(out) = super::intercept::planned(c, view)
    {
        return Ok(out);
    }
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
    let (twist, target) = c.laws.arc_to(c.keeper, psi, radius)?;
    Ok(TaskOutput::motion(twist, Some(point.unwrap_or(target))))
}
