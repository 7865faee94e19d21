//! The floor's motion under the robot, from an optical mouse (the report's Halt
//! micro-agent read one on `psaux` "to detect whether the robot was in motion
//! or not"): what the wheels cannot tell, they slip or are pushed.

use serde::{Deserialize, Serialize};

use crate::{HardwareError, Timestamp};

/// What the sensor reported since the previous read, summed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FloorMotion {
    /// How far the floor moved under the sensor, robot frame x (the robot moved
    /// the same way over it), m.
    pub dx_m: f64,
    /// The same along robot y, m.
    pub dy_m: f64,
    /// How many reports were summed (0: the sensor said nothing: no motion, or
    /// no surface under it — a carried robot).
    pub reports: u32,
    /// When the newest report was made, on the backend's clock (the time of
    /// the read when there was none).
    pub last_at: Timestamp,
}

/// An optical motion sensor looking at the floor.
pub trait MotionSensor: Send {
    /// Everything reported since the last call (never blocks).
    ///
    /// # Errors
    /// Any device failure (the backend keeps reopening the device).
    fn motion(&mut self) -> Result<FloorMotion, HardwareError>;
}
