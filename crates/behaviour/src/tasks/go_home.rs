//! WAIT4BALL and GO2AREA: to a point on the centre line in front of the goal,
//! facing along the defending line — with the posture law, or with
//! `return_to_arc` the bang-bang return FOLLOW_ARC uses off its arc (the
//! posture law at 5 Hz on the Scout's acceleration limits spins the keeper).

use control::ControlError;
use field::{Point2, Pose2};

use super::{TaskContext, TaskOutput};

/// WAIT4BALL: to the safe spot while vision searches.
pub fn wait4ball(c: &TaskContext<'_>) -> Result<TaskOutput, ControlError> {
    home(c, c.config.tasks.safe_spot_y_m)
}

/// GO2AREA: straight back inside r_min.
pub fn go2area(c: &TaskContext<'_>) -> Result<TaskOutput, ControlError> {
    home(c, c.config.tasks.go2area_y_m)
}

fn home(c: &TaskContext<'_>, y_m: f64) -> Result<TaskOutput, ControlError> {
    let target = Pose2::new(Point2::new(0.0, y_m), c.laws.line.phi_star());
    let twist = if c.config.improvements.return_to_arc {
        super::return_to(c, target)
    } else {
        c.laws
            .posture_to(c.keeper, target, c.config.tasks.return_speed_mps)?
    };
    Ok(TaskOutput::motion(twist, Some(target.position)))
}
