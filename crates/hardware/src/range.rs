//! Sonars and bumpers: the short-range contact and proximity sensors.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::{HardwareError, Timestamp};

/// Number of sonars on the ring.
pub const SONAR_COUNT: usize = 16;

/// Bearing of sonar `index` in the robot frame, radians: the ring is equally
/// spaced, sonar 0 looks along +x and the index grows counter-clockwise.
/// Indices wrap modulo [`SONAR_COUNT`].
#[must_use]
pub fn sonar_bearing_rad(index: usize) -> f64 {
    let i = index % SONAR_COUNT;
    field::normalize_angle(TAU * (i as f64) / (SONAR_COUNT as f64))
}

/// One sonar's reading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SonarRange {
    /// An echo at this range from the sensor face, metres.
    Echo(f64),
    /// No echo within the sensor's maximum range.
    NoEcho,
}

/// The bumper ring: one bit per switch, bit `i` set when switch `i` is pressed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bumpers {
    /// Pressed switches as a bit set (up to 32 switches).
    pub pressed: u32,
}

impl Bumpers {
    /// True when any switch is pressed.
    #[must_use]
    pub const fn any(self) -> bool {
        self.pressed != 0
    }

    /// True when switch `index` is pressed (false for an index ≥ 32).
    #[must_use]
    pub const fn is_pressed(self, index: u32) -> bool {
        index < 32 && (self.pressed >> index) & 1 == 1
    }
}

/// One reading of all range sensors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RangeSample {
    /// Sonar `i` at bearing [`sonar_bearing_rad`]`(i)`.
    pub sonars: [SonarRange; SONAR_COUNT],
    /// Bumper switches.
    pub bumpers: Bumpers,
    /// When the device reported them, on the backend's clock.
    pub measured_at: Timestamp,
}

/// The sonar ring and the bumpers. Separate from [`DriveBase`](crate::DriveBase)
/// because a consumer (obstacle checks, self-localization) reads them without
/// being allowed to move the robot, and a simulated backend may provide them
/// from another model than the physics of the base.
pub trait RangeSensors: Send {
    /// The latest sonar ranges and bumper states.
    ///
    /// # Errors
    /// Any device failure.
    fn ranges(&mut self) -> Result<RangeSample, HardwareError>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn sonar_ring_is_counter_clockwise_from_the_front() {
        assert_abs_diff_eq!(sonar_bearing_rad(0), 0.0);
        assert_abs_diff_eq!(sonar_bearing_rad(4), FRAC_PI_2, epsilon = 1e-12);
        assert_abs_diff_eq!(sonar_bearing_rad(8), PI, epsilon = 1e-12);
        assert_abs_diff_eq!(sonar_bearing_rad(12), -FRAC_PI_2, epsilon = 1e-12);
        assert_abs_diff_eq!(sonar_bearing_rad(16), 0.0);
    }

    #[test]
    fn bumper_bits() {
        let b = Bumpers { pressed: 0b1010 };
        assert!(b.any());
        assert!(b.is_pressed(1) && b.is_pressed(3));
        assert!(!b.is_pressed(0) && !b.is_pressed(40));
        assert!(!Bumpers::default().any());
    }
}
