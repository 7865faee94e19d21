//! Kinematics of the Scout: a differential-drive robot modelled as a unicycle.
//!
//! - [`unicycle`]: ẋ = u cos φ, ẏ = u sin φ, φ̇ = ω and its exact integration over a
//!   step with constant (u, ω), so a 5–10 Hz loop is not distorted by Euler error.
//! - [`polar`]: the same model in polar coordinates about the goal centre, the form
//!   the arc law is designed in.
//! - [`diff_drive`]: (u, ω) ↔ wheel speeds (the report's Appendix A, re-derived).
//! - [`limits`]: wheel-speed saturation that keeps the curvature, and acceleration limits.
//! - [`rolling`]: a ball rolling under rolling friction (the one model of it).

pub mod diff_drive;
pub mod limits;
pub mod polar;
pub mod rolling;
pub mod unicycle;

pub use diff_drive::{DiffDrive, DiffDriveConfig, MAX_TRACK_WIDTH_M, WheelSpeeds};
pub use limits::{AccelerationLimits, saturate_wheel_speeds};
pub use polar::{PolarRates, PolarState};
pub use rolling::Rolling;
pub use unicycle::{Twist, integrate_exact, unicycle_rates};

/// A kinematic quantity that is not a finite number, or a parameter out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// An input or a parameter is NaN, infinite or out of its bound.
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// The polar form is undefined at the origin.
    #[error("polar coordinates are undefined at the goal centre (r = {r_m} m)")]
    AtOrigin {
        /// Distance from the origin.
        r_m: f64,
    },
}
