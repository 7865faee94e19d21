//! Kinematics of the Scout: a differential-drive robot modelled as a unicycle.
//!
//! - [`unicycle`]: ẋ = u cos φ, ẏ = u sin φ, φ̇ = ω and its exact integration over a
//!   step with constant (u, ω), so a 5–10 Hz loop is not distorted by Euler error.
//! - [`polar`]: the same model in polar coordinates about the goal centre, the form
//!   the arc law is designed in.
//! - [`diff_drive`]: (u, ω) ↔ wheel speeds (the report's Appendix A, re-derived).
//! - [`limits`]: wheel-speed saturation that keeps the curvature, and acceleration limits.

pub mod diff_drive;
pub mod limits;
pub mod polar;
pub mod unicycle;

pub use diff_drive::{DiffDrive, DiffDriveConfig, MAX_TRACK_WIDTH_M, WheelSpeeds};
pub use limits::{AccelerationLimits, saturate_wheel_speeds};
pub use polar::{PolarRates, PolarState};
pub use unicycle::{Twist, integrate_exact, unicycle_rates};

/// A kinematic quantity that is not a finite number, or a parameter out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// An input is NaN or infinite.
    #[error("{name} is not finite ({value})")]
    NonFinite {
        /// Which input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter must be strictly positive.
    #[error("{name} = {value} must be positive")]
    NotPositive {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter is larger than any real robot's.
    #[error("{name} = {value} is larger than {max}")]
    TooLarge {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The largest accepted value.
        max: f64,
    },
    /// The polar form is undefined at the origin.
    #[error("polar coordinates are undefined at the goal centre (r = {r_m} m)")]
    AtOrigin {
        /// Distance from the origin.
        r_m: f64,
    },
}

/// Rejects NaN and infinities with the input's name.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, KinematicsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(KinematicsError::NonFinite { name, value })
    }
}

/// Rejects non-positive or non-finite parameters with their name.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, KinematicsError> {
    let value = finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(KinematicsError::NotPositive { name, value })
    }
}
