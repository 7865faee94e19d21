//! INTERCEPT and BLOCK: meet a shot where the keeper can reach its path, or
//! cover the goal on the defending line.

use std::f64::consts::{FRAC_PI_2, PI};

use control::ControlError;
use field::{Goal, Point2, angle_difference};
use messages::Predicate;

use super::{TaskContext, TaskOutput};
use crate::improvements::{
    Meeting, PlanInputs, axis_intercept, coverage_point, drive_model, feasible_intercept,
    nearest_path_point, planned_meeting,
};
use crate::predicates::BallView;

/// BLOCK (the ball close in front): stand still as the report did, or keep intercepting.
pub fn block(c: &TaskContext<'_>, ball: BallView) -> Result<TaskOutput, ControlError> {
    if c.config.tasks.block_stands_still {
        return Ok(TaskOutput::STILL);
    }
    intercept(c, ball)
}

/// INTERCEPT: on a shot, drive to the chosen point of the ball's path (feasible
/// or nearest), else to where it crosses the defending line; without a shot,
/// cover from the arc when the ball is no threat (`cover_from_arc`), or hold
/// the coverage point or the line position facing the ball.
pub fn intercept(c: &TaskContext<'_>, ball: BallView) -> Result<TaskOutput, ControlError> {
    let imp = c.config.improvements;
    let line_y = if imp.defending_line_at_entry {
        c.entry_line_y_m
    } else {
        c.laws.line.config().line_y_m
    };
    let shot = c.predicates.has(Predicate::BallMovingTowardsGoal);
    if let Some(out) = planned(c, ball) {
        return Ok(out);
    }
    if let (true, Some((v, _))) = (shot, ball.velocity) {
        let meeting = meeting(c, ball, v);
        let on_axis = if imp.axis_intercept {
            axis_intercept(&meeting, 0.5 * c.config.body.length_m)
        } else {
            None
        };
        if let Some(p) = on_axis {
            return Ok(along_axis(c, p.position));
        }
        let point = if imp.feasible_intercept {
            feasible_intercept(
                &meeting,
                c.config.tasks.block_reach_m,
                imp.feasible_margin_s,
            )
        } else if imp.shortest_path_interception {
            nearest_path_point(ball.position, v, c.keeper.position)
        } else {
            None
        };
        if let Some(p) = point {
            return drive_to(c, p.position);
        }
        let x = match c.laws.interception.crossing(ball.position, v, line_y)? {
            Some(crossing) => crossing.x_m,
            None => c.laws.line.target_for_ball(ball.position, line_y)?,
        };
        return line_to(c, x, line_y);
    }
    // No threat: not even the mean velocity brings the ball at the goal as
    // fast as a shot is released at (a rebound rolling across or away, a
    // ball lying). A ball coming on but not (yet) a shot, on an uncertain
    // velocity or aimed wide, keeps the line law's cover.
    let no_threat = ball
        .velocity
        .is_none_or(|(v, _)| -v.y <= c.config.predicates.towards_release_mps);
    if imp.cover_from_arc && no_threat {
        return super::follow_arc::follow_arc(c, ball.position);
    }
    if imp.coverage_positioning {
        let p = coverage_point(
            ball.position,
            c.keeper.heading(),
            &c.config.body,
            c.mouth_width_m(),
            &c.coverage_limits(),
        );
        return line_to(c, p.x, p.y);
    }
    let x = c.laws.line.target_for_ball(ball.position, line_y)?;
    line_to(c, x, line_y)
}

/// With `planned_intercept`, on a shot on target that reaches the goal line
/// within the planning horizon: the time-optimal meeting and the bang-bang
/// command that carries it out. INTERCEPT and FOLLOW_ARC both run it, so a shot
/// is met wherever it comes from; the danger zone still decides the behaviour.
pub fn planned(c: &TaskContext<'_>, ball: BallView) -> Option<TaskOutput> {
    let imp = c.config.improvements;
    if !(imp.planned_intercept && c.predicates.has(Predicate::BallMovingTowardsGoal)) {
        return None;
    }
    planned_meeting_output(c, ball)
}

/// The planned meeting of `ball` (which must have a velocity) and its command,
/// whatever the predicates say (the caller has decided it is a shot).
pub fn planned_meeting_output(c: &TaskContext<'_>, ball: BallView) -> Option<TaskOutput> {
    let imp = c.config.improvements;
    let (v, v_std) = ball.velocity?;
    let meeting = meeting(c, ball, v);
    let inputs = PlanInputs {
        keeper_turn_radps: c.keeper_twist.angular_radps,
        position_std_m: ball.position_std_m,
        velocity_std_mps: v_std,
        ball_radius_m: c.config.field.config().ball_radius_m,
        margin_s: imp.plan_margin_s,
        sigmas: imp.plan_sigmas,
        period_s: c.cycle_s,
    };
    let plan = planned_meeting(&meeting, &inputs)?;
    let drive = drive_model(&c.config.body, c.cycle_s);
    let twist = control::steer(&plan, c.keeper, c.keeper_twist, &drive, c.cycle_s);
    Some(TaskOutput::motion(twist, Some(plan.target)))
}

/// The shot `ball` (moving at `v`) and this keeper, as the intercept choices see them.
fn meeting<'a>(c: &TaskContext<'a>, ball: BallView, v: field::Vector2<Goal>) -> Meeting<'a> {
    Meeting {
        ball: ball.position,
        velocity: v,
        friction_mps2: c.friction_mps2,
        keeper: c.keeper,
        keeper_speed_mps: c.keeper_twist.linear_mps,
        body: &c.config.body,
    }
}

/// Drives straight along the keeper's axis to `target` (on that axis), as fast
/// as it can still stop there; no turn.
fn along_axis(c: &TaskContext<'_>, target: Point2<Goal>) -> TaskOutput {
    let keeper = c.keeper;
    let ahead = (target - keeper.position).dot(field::Vector2::new(
        keeper.heading().cos(),
        keeper.heading().sin(),
    ));
    let body = &c.config.body;
    let stop_speed = (2.0 * body.acceleration.linear_mps2 * ahead.abs()).sqrt();
    let u = stop_speed.min(body.max_speed_mps).copysign(ahead);
    TaskOutput::motion(kinematics::Twist::new(u, 0.0), Some(target))
}

fn line_to(c: &TaskContext<'_>, x: f64, y: f64) -> Result<TaskOutput, ControlError> {
    let twist = c.laws.line_to(c.keeper, x, y)?;
    Ok(TaskOutput::motion(twist, Some(Point2::new(x, y))))
}

/// Drives straight at `target`, forwards or backwards, arriving in line with the run.
fn drive_to(c: &TaskContext<'_>, target: Point2<Goal>) -> Result<TaskOutput, ControlError> {
    let keeper = c.keeper;
    let d = target - keeper.position;
    let heading = if d.norm() < 0.1 {
        keeper.heading()
    } else if angle_difference(d.angle(), keeper.heading()).abs() > FRAC_PI_2 {
        d.angle() + PI
    } else {
        d.angle()
    };
    let twist = c.laws.posture_to(
        keeper,
        field::Pose2::new(target, heading),
        c.config.tasks.intercept_speed_mps,
    )?;
    Ok(TaskOutput::motion(twist, Some(target)))
}
