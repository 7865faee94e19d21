//! WAIT4BALL and GO2AREA: to a point on the centre line in front of the goal,
//! facing along the defending line — with the posture law, or with
//! `return_to_arc` the bang-bang return FOLLOW_ARC uses off its arc (the
//! posture law at 5 Hz on the Scout's acceleration limits spins the keeper).

use control::ControlError;
use field::{Point2, Pose2};

use super::{TaskContext, TaskOutput};

/// The widest heading off its spot the walk dashes from, rad: the return's
/// dash width before `improvements.return_dash_heading_rad` could widen it.
/// A keeper that cannot see the ball has no ball to hurry for, and one that
/// lost sight of the ball it was placed for on its arc (an occluded kick)
/// left that place sooner with a wider dash (docs/simulation.md In-game
/// item 9, the team-ball game).
const WALK_DASH_HEADING_RAD: f64 = 0.3;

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
        super::return_to(
            c,
            target,
            c.config
                .improvements
                .return_dash_heading_rad
                .min(WALK_DASH_HEADING_RAD),
            0.5 * c.config.improvements.return_off_arc_m,
        )
    } else {
        c.laws
            .posture_to(c.keeper, target, c.config.tasks.return_speed_mps)?
    };
    Ok(TaskOutput::motion(twist, Some(target.position)))
}
