//! Differential drive: body twist ↔ wheel speeds.
//!
//! With wheel radius r_w and track width b (distance between the wheel contact
//! points), the wheel rim speeds are v_R = u + ω b/2 and v_L = u − ω b/2, so
//! u = r_w (ω_R + ω_L)/2 and ω = r_w (ω_R − ω_L)/b, and inversely
//! ω_R = (2u + ω b)/(2 r_w), ω_L = (2u − ω b)/(2 r_w).
//! The report's eq. A.8 gives ω_R = (2u + ω d)/r_w: its last step drops the 2 in the
//! denominator (A.3 substituted into A.7 yields (2u + ωd)/(2r)).

use serde::{Deserialize, Serialize};

use crate::{KinematicsError, Twist, finite, positive};

/// Wheel geometry as written in a configuration file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffDriveConfig {
    /// Wheel radius, m. Scout default 0.0508 m (4 in diameter) is an ASSUMPTION:
    /// calibrate it per robot. Default: 0.0508.
    pub wheel_radius_m: f64,
    /// Distance between the wheel contact points, m. Scout: about 0.34 m. Default: 0.34.
    pub track_width_m: f64,
}

impl Default for DiffDriveConfig {
    fn default() -> Self {
        Self {
            wheel_radius_m: 0.0508,
            track_width_m: 0.34,
        }
    }
}

/// Speeds of the two drive wheels' contact points (rim speeds), m/s, positive
/// forwards: what a differential-drive base is commanded with and reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelSpeeds {
    /// Left wheel rim speed, m/s.
    pub left_mps: f64,
    /// Right wheel rim speed, m/s.
    pub right_mps: f64,
}

impl WheelSpeeds {
    /// Both wheels at rest.
    pub const ZERO: Self = Self {
        left_mps: 0.0,
        right_mps: 0.0,
    };

    /// Rejects NaN and infinities, naming the wheel.
    pub fn validate(self) -> Result<Self, KinematicsError> {
        finite("left wheel speed (m/s)", self.left_mps)?;
        finite("right wheel speed (m/s)", self.right_mps)?;
        Ok(self)
    }
}

/// Validated differential-drive geometry: two wheels on one axle through the
/// robot's origin, `track_width_m` apart. Rim speeds and the body twist convert
/// with the track width alone; the wheel radius matters only for wheel angular
/// speeds and is passed where they are asked for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiffDrive {
    track_width_m: f64,
}

/// Largest track width taken for a real robot, m (a guard against unit mix-ups).
pub const MAX_TRACK_WIDTH_M: f64 = 10.0;

impl TryFrom<DiffDriveConfig> for DiffDrive {
    type Error = KinematicsError;
    fn try_from(c: DiffDriveConfig) -> Result<Self, KinematicsError> {
        positive("wheel_radius_m", c.wheel_radius_m)?;
        Self::new(c.track_width_m)
    }
}

impl Default for DiffDrive {
    fn default() -> Self {
        Self {
            track_width_m: DiffDriveConfig::default().track_width_m,
        }
    }
}

impl DiffDrive {
    /// A geometry with the given distance between the wheels' contact points.
    ///
    /// # Errors
    /// Unless `track_width_m` is finite and in (0, [`MAX_TRACK_WIDTH_M`]].
    pub fn new(track_width_m: f64) -> Result<Self, KinematicsError> {
        let track_width_m = positive("track_width_m", track_width_m)?;
        if track_width_m > MAX_TRACK_WIDTH_M {
            return Err(KinematicsError::TooLarge {
                name: "track_width_m",
                value: track_width_m,
                max: MAX_TRACK_WIDTH_M,
            });
        }
        Ok(Self { track_width_m })
    }

    /// Track width, m.
    #[must_use]
    pub const fn track_width_m(&self) -> f64 {
        self.track_width_m
    }

    /// Rim speeds for a body twist.
    pub fn wheel_speeds(&self, twist: Twist) -> Result<WheelSpeeds, KinematicsError> {
        let t = twist.validate()?;
        let half_turn = 0.5 * t.angular_radps * self.track_width_m;
        Ok(WheelSpeeds {
            left_mps: t.linear_mps - half_turn,
            right_mps: t.linear_mps + half_turn,
        })
    }

    /// Body twist for rim speeds.
    pub fn twist(&self, wheels: WheelSpeeds) -> Result<Twist, KinematicsError> {
        let l = finite("left_mps", wheels.left_mps)?;
        let r = finite("right_mps", wheels.right_mps)?;
        Ok(Twist::new(0.5 * (r + l), (r - l) / self.track_width_m))
    }

    /// Wheel angular speeds (left, right) for wheels of radius `wheel_radius_m`,
    /// rad/s: ω_R = (2u + ωb)/(2 r_w), ω_L = (2u − ωb)/(2 r_w).
    pub fn wheel_angular_speeds(
        &self,
        twist: Twist,
        wheel_radius_m: f64,
    ) -> Result<(f64, f64), KinematicsError> {
        let r = positive("wheel_radius_m", wheel_radius_m)?;
        let w = self.wheel_speeds(twist)?;
        Ok((w.left_mps / r, w.right_mps / r))
    }

    /// Body twist from wheel angular speeds (left, right), rad/s:
    /// u = r_w(ω_R + ω_L)/2, ω = r_w(ω_R − ω_L)/b.
    pub fn twist_from_angular(
        &self,
        left_radps: f64,
        right_radps: f64,
        wheel_radius_m: f64,
    ) -> Result<Twist, KinematicsError> {
        let r = positive("wheel_radius_m", wheel_radius_m)?;
        self.twist(WheelSpeeds {
            left_mps: finite("left_radps", left_radps)? * r,
            right_mps: finite("right_radps", right_radps)? * r,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn report_appendix_a_factor_two() {
        // u = 0, ω = 1 rad/s, b = 0.34, r_w = 0.05: each wheel turns at ±b/(2 r_w) = ±3.4 rad/s.
        // The report's A.8 would give 6.8 rad/s for the right wheel.
        let d = DiffDrive::try_from(DiffDriveConfig {
            wheel_radius_m: 0.05,
            track_width_m: 0.34,
        })
        .unwrap();
        let (l, r) = d.wheel_angular_speeds(Twist::new(0.0, 1.0), 0.05).unwrap();
        assert_abs_diff_eq!(r, 3.4, epsilon = 1e-12);
        assert_abs_diff_eq!(l, -3.4, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_geometry_and_nan() {
        let bad = DiffDriveConfig {
            wheel_radius_m: 0.05,
            track_width_m: -1.0,
        };
        assert_eq!(
            DiffDrive::try_from(bad).unwrap_err(),
            KinematicsError::NotPositive {
                name: "track_width_m",
                value: -1.0
            }
        );
        assert!(
            DiffDrive::default()
                .wheel_speeds(Twist::new(f64::NAN, 0.0))
                .is_err()
        );
        assert!(DiffDrive::new(0.0).is_err());
        assert!(DiffDrive::new(f64::NAN).is_err());
        assert!(DiffDrive::new(11.0).is_err());
        assert!(
            WheelSpeeds {
                left_mps: 0.0,
                right_mps: f64::NAN
            }
            .validate()
            .is_err()
        );
    }

    proptest! {
        #[test]
        fn round_trip(u in -2.0f64..2.0, w in -10.0f64..10.0, rw in 0.01f64..0.2, b in 0.1f64..1.0) {
            let d = DiffDrive::try_from(DiffDriveConfig { wheel_radius_m: rw, track_width_m: b }).unwrap();
            let (l, r) = d.wheel_angular_speeds(Twist::new(u, w), rw).unwrap();
            let back = d.twist_from_angular(l, r, rw).unwrap();
            prop_assert!((back.linear_mps - u).abs() < 1e-9);
            prop_assert!((back.angular_radps - w).abs() < 1e-9);
        }
    }
}
