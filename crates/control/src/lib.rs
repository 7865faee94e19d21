//! The goalkeeper's control laws, in the own-goal frame.
//!
//! - [`arc_law`]: FollowBall — track an arc of radius d about the goal centre and
//!   stop on the ball's bearing (report §4.2, re-derived in `docs/control.md`).
//! - [`line_law`]: InterceptBall — track the line y = d and stop at a target on it
//!   (report §4.3, re-derived).
//! - [`posture_law`]: drive to a posture (position and heading) — Go2Area, and the
//!   last centimetres onto the arc or line, which a path law cannot do at rest.
//! - [`final_approach`]: a path law with the posture law for the final approach.
//! - [`interception`]: where a shot crosses the defending line and the goal line.
//! - [`meeting`]: time-optimal meeting of a rolling ball by the differential
//!   drive: turn then dash, or dash along the axis, bang-bang, body-shaped.
//! - [`closed_loop`]: the report's kinematic control simulation (law at a fixed rate,
//!   exact integration), shared by tests and the `shootout trajectory` command.
//! - [`radius`]: the danger zone and the arc-radius adaptation (`newRadius`).
//!
//! Both laws are Lyapunov designs with V(e) = ½(h e₁² + e₂²) and V̇ = −γ e₂² for any
//! linear speed u; the property tests in each module check this identity against the
//! kinematics crate, which is independent code.
//!
//! Conventions: the kicker is mounted on one side of the Scout, perpendicular to
//! its driving direction ([`KickerSide`]). Both laws hold the keeper with the
//! kicker facing the field: on the arc the kicker points radially outward, on the
//! line it points to +y.

pub mod arc_law;
pub mod closed_loop;
pub mod final_approach;
pub mod interception;
pub mod kicker_law;
pub mod line_law;
pub mod meeting;
pub mod posture_law;
pub mod radius;
mod sinc;

pub use arc_law::{ArcLaw, ArcLawConfig, ArcOutput};
pub use final_approach::{FinalApproach, FinalApproachConfig, Tracking};
pub use interception::{Interception, InterceptionConfig, ShotCrossing};
pub use kicker_law::{KickerLaw, LawConfig};
pub use line_law::{LineLaw, LineLawConfig, LineOutput};
pub use meeting::{
    Arrival, BodyReach, DriveModel, Manoeuvre, MeetingPlanner, MeetingSetup, PathSample, Plan,
    return_to, steer,
};
pub use posture_law::{PostureLaw, PostureLawConfig};
pub use radius::{DangerZone, RadiusAdaptation};
pub use sinc::sinc;

use serde::{Deserialize, Serialize};

/// Which side of the driving direction the kicker (and front camera) faces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KickerSide {
    /// Kicker on the robot's +y (left): mounting direction +π/2 in the robot frame.
    #[default]
    Left,
    /// Kicker on the robot's −y (right): mounting direction −π/2.
    Right,
}

impl KickerSide {
    /// Mounting direction of the kicker in the robot frame, rad.
    #[must_use]
    pub const fn mount_rad(self) -> f64 {
        match self {
            Self::Left => std::f64::consts::FRAC_PI_2,
            Self::Right => -std::f64::consts::FRAC_PI_2,
        }
    }

    /// The other side: the side the kicker faces when the robot is turned round.
    #[must_use]
    pub const fn other(self) -> Self {
        match self {
            Self::Left => Self::Right,
            Self::Right => Self::Left,
        }
    }
}

/// A control input or parameter that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// An input or a parameter is NaN, infinite or out of its bound.
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// A configuration file does not parse.
    #[error("control configuration does not parse: {0}")]
    Toml(#[from] toml::de::Error),
}

/// The Lyapunov function both laws use: V(e) = ½(h e₁² + e₂²).
#[must_use]
pub fn lyapunov(h: f64, e1: f64, e2: f64) -> f64 {
    0.5 * (h * e1 * e1 + e2 * e2)
}

/// Validates every coordinate of a goal-frame pose.
pub(crate) fn check_pose(pose: field::Pose2<field::Goal>) -> Result<(), ControlError> {
    bounds::finite("keeper x_m", pose.position.x)?;
    bounds::finite("keeper y_m", pose.position.y)?;
    bounds::finite("keeper heading_rad", pose.heading())?;
    Ok(())
}
