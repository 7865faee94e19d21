//! The kicker: its own trait because on the Scout the kicker valve is not driven
//! through the Nomadic serial protocol (which has no kicker command) but through a
//! separate output, so it is a separate device that can fail on its own.

use std::time::Duration;

use crate::HardwareError;

/// A pneumatic or solenoid kicker.
pub trait Kicker: Send {
    /// Opens the valve for `duration` (the kick strength), then closes it. Returns
    /// once the kick is started; it does not block for the duration.
    ///
    /// # Errors
    /// [`HardwareError::OutOfRange`] for a duration the device cannot do, or any
    /// device failure.
    fn fire(&mut self, duration: Duration) -> Result<(), HardwareError>;

    /// True when a new kick can be fired now (the valve is closed and any
    /// recharge time has passed).
    fn ready(&self) -> bool;

    /// Closes the valve now, a pulse under way or not: the loop calls it on
    /// STOP, on the watchdog and before it exits. Returns without waiting.
    ///
    /// # Errors
    /// Any device failure (the backend keeps trying to close).
    fn close(&mut self) -> Result<(), HardwareError>;
}
