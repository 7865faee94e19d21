//! The one error type every capability trait returns.

use std::time::Duration;

use thiserror::Error;

/// What went wrong talking to a device. Backends map their own errors into these
/// kinds so a caller can react (retry, degrade, stop) without knowing the backend.
#[derive(Debug, Error)]
pub enum HardwareError {
    /// A command argument was NaN or infinite; nothing was sent.
    #[error("{quantity} must be finite, got {value}")]
    NonFinite {
        /// Name of the argument, with its unit.
        quantity: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A command argument is outside what the device accepts; nothing was sent.
    #[error("{quantity} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Name of the argument, with its unit.
        quantity: &'static str,
        /// The offending value.
        value: f64,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
    },
    /// The device did not answer in time (after the backend's own retries).
    #[error("{operation}: no answer within {after:?}")]
    Timeout {
        /// What was attempted.
        operation: &'static str,
        /// How long the backend waited in total.
        after: Duration,
    },
    /// The device is not reachable (cable pulled, port gone); the backend will try to
    /// reconnect on a later call.
    #[error("device disconnected: {reason}")]
    Disconnected {
        /// Human-readable cause, e.g. the OS error.
        reason: String,
    },
    /// The device answered, but refused the command (e.g. a NAK).
    #[error("device rejected {operation}: {reason}")]
    Rejected {
        /// What was attempted.
        operation: &'static str,
        /// Why, as far as the device told.
        reason: String,
    },
    /// The backend does not provide this operation.
    #[error("{0} is not supported by this backend")]
    Unsupported(&'static str),
    /// Any other backend failure, with its source kept for the log.
    #[error("backend failure: {0}")]
    Backend(#[source] Box<dyn std::error::Error + Send + Sync>),
}

impl HardwareError {
    /// Rejects NaN and infinities at the boundary.
    ///
    /// # Errors
    /// [`HardwareError::NonFinite`] when `value` is not finite.
    pub fn check_finite(quantity: &'static str, value: f64) -> Result<f64, Self> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(Self::NonFinite { quantity, value })
        }
    }

    /// True for failures that a later call may not see again (timeouts, a lost
    /// link): the caller should keep running safely and try again.
    #[must_use]
    pub const fn is_transient(&self) -> bool {
        matches!(self, Self::Timeout { .. } | Self::Disconnected { .. })
    }
}

/// Kinematic checks at a device boundary (a non-finite command, a bad
/// geometry) are hardware errors of the same kind.
impl From<kinematics::KinematicsError> for HardwareError {
    fn from(e: kinematics::KinematicsError) -> Self {
        use kinematics::KinematicsError as K;
        match e {
            K::Bound(b) => match b.bound {
                bounds::Bound::Finite => Self::NonFinite {
                    quantity: b.name,
                    value: b.value,
                },
                bounds::Bound::Within(i) => Self::OutOfRange {
                    quantity: b.name,
                    value: b.value,
                    min: i.lo,
                    max: i.hi,
                },
                bounds::Bound::Positive => Self::OutOfRange {
                    quantity: b.name,
                    value: b.value,
                    min: f64::MIN_POSITIVE,
                    max: f64::INFINITY,
                },
                bounds::Bound::NonNegative => Self::OutOfRange {
                    quantity: b.name,
                    value: b.value,
                    min: 0.0,
                    max: f64::INFINITY,
                },
                bounds::Bound::AtLeast(min) => Self::OutOfRange {
                    quantity: b.name,
                    value: b.value,
                    min,
                    max: f64::INFINITY,
                },
                bounds::Bound::Rule(_) | bounds::Bound::BelowLow(_) => Self::Backend(Box::new(b)),
            },
            K::AtOrigin { .. } => Self::Backend(Box::new(e)),
        }
    }
}
