//! The differential-drive base: wheel or body velocity commands and odometry.

use field::{Pose2, World};
use serde::{Deserialize, Serialize};

use crate::{HardwareError, Timestamp};

/// Speeds of the two drive wheels' contact points, m/s, positive forwards.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelSpeeds {
    /// Left wheel, m/s.
    pub left_mps: f64,
    /// Right wheel, m/s.
    pub right_mps: f64,
}

impl WheelSpeeds {
    /// Both wheels at rest.
    pub const ZERO: Self = Self {
        left_mps: 0.0,
        right_mps: 0.0,
    };

    /// Rejects NaN and infinities.
    ///
    /// # Errors
    /// [`HardwareError::NonFinite`] naming the wheel.
    pub fn checked(self) -> Result<Self, HardwareError> {
        HardwareError::check_finite("left wheel speed (m/s)", self.left_mps)?;
        HardwareError::check_finite("right wheel speed (m/s)", self.right_mps)?;
        Ok(self)
    }
}

/// A body velocity of the base: forward speed u and turn rate ω.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyVelocity {
    /// u: speed along the robot's +x axis, m/s.
    pub forward_mps: f64,
    /// ω: turn rate, rad/s, counter-clockwise positive.
    pub turn_rate_radps: f64,
}

impl BodyVelocity {
    /// Rejects NaN and infinities.
    ///
    /// # Errors
    /// [`HardwareError::NonFinite`] naming the component.
    pub fn checked(self) -> Result<Self, HardwareError> {
        HardwareError::check_finite("forward speed (m/s)", self.forward_mps)?;
        HardwareError::check_finite("turn rate (rad/s)", self.turn_rate_radps)?;
        Ok(self)
    }
}

/// Geometry of a differential drive: two wheels on one axle through the robot's
/// origin, `track_width_m` apart.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiffDriveGeometry {
    track_width_m: f64,
}

impl DiffDriveGeometry {
    /// A geometry with the given distance between the wheels' contact points.
    ///
    /// # Errors
    /// [`HardwareError::OutOfRange`] unless `track_width_m` is finite and in (0, 10] m.
    pub fn new(track_width_m: f64) -> Result<Self, HardwareError> {
        HardwareError::check_finite("track width (m)", track_width_m)?;
        if track_width_m > 0.0 && track_width_m <= 10.0 {
            Ok(Self { track_width_m })
        } else {
            Err(HardwareError::OutOfRange {
                quantity: "track width (m)",
                value: track_width_m,
                min: f64::MIN_POSITIVE,
                max: 10.0,
            })
        }
    }

    /// Distance between the wheels' contact points, metres.
    #[must_use]
    pub const fn track_width_m(&self) -> f64 {
        self.track_width_m
    }

    /// Wheel speeds that realize `v`: v_r,l = u ± ω·b/2.
    #[must_use]
    pub fn wheels_for(&self, v: BodyVelocity) -> WheelSpeeds {
        let half = 0.5 * v.turn_rate_radps * self.track_width_m;
        WheelSpeeds {
            left_mps: v.forward_mps - half,
            right_mps: v.forward_mps + half,
        }
    }

    /// The body velocity that wheel speeds `w` produce: u = (v_r + v_l)/2,
    /// ω = (v_r − v_l)/b.
    #[must_use]
    pub fn body_for(&self, w: WheelSpeeds) -> BodyVelocity {
        BodyVelocity {
            forward_mps: 0.5 * (w.right_mps + w.left_mps),
            turn_rate_radps: (w.right_mps - w.left_mps) / self.track_width_m,
        }
    }
}

/// Acceleration limit the base's own controller enforces when ramping the wheels
/// to a new speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AccelerationLimits {
    /// Largest wheel acceleration, m/s², applied to each wheel.
    pub wheel_mps2: f64,
}

/// One odometry reading.
///
/// The pose is in the **odometry frame**: the frame fixed by the last
/// [`DriveBase::set_odometry`] (or the base's power-up origin). If that call was
/// given the robot's world pose, the odometry frame coincides with [`World`] at
/// that moment; afterwards the two drift apart by the accumulated odometry error
/// (wheel slip, bumps), which is why self-localization re-anchors it. It is typed
/// `Pose2<World>` for that reason, not because it is ground truth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OdometrySample {
    /// Integrated pose of the robot frame in the odometry frame.
    pub pose: Pose2<World>,
    /// Measured wheel speeds.
    pub wheels: WheelSpeeds,
    /// When the base measured it, on the backend's clock.
    pub measured_at: Timestamp,
}

/// A differential-drive base.
pub trait DriveBase: Send {
    /// The base's wheel geometry, used to convert body to wheel velocities.
    fn geometry(&self) -> DiffDriveGeometry;

    /// Commands both wheel speeds. A backend may scale both down together (keeping
    /// the path curvature) to respect its speed limit; it never changes their ratio.
    ///
    /// # Errors
    /// [`HardwareError::NonFinite`] for NaN/infinite speeds (nothing is sent); any
    /// device failure.
    fn set_wheel_speeds(&mut self, wheels: WheelSpeeds) -> Result<(), HardwareError>;

    /// Commands a body velocity (u, ω), converted with [`Self::geometry`].
    ///
    /// # Errors
    /// As [`Self::set_wheel_speeds`].
    fn set_velocity(&mut self, velocity: BodyVelocity) -> Result<(), HardwareError> {
        let v = velocity.checked()?;
        self.set_wheel_speeds(self.geometry().wheels_for(v))
    }

    /// Brings both wheels to rest, actively braking.
    ///
    /// # Errors
    /// Any device failure.
    fn stop(&mut self) -> Result<(), HardwareError>;

    /// Removes power from the motors so the base can be pushed by hand.
    ///
    /// # Errors
    /// Any device failure.
    fn limp(&mut self) -> Result<(), HardwareError>;

    /// Sets the acceleration limit of the base's own ramp.
    ///
    /// # Errors
    /// [`HardwareError::NonFinite`] / [`HardwareError::OutOfRange`] for a bad
    /// limit; any device failure.
    fn set_acceleration_limits(&mut self, limits: AccelerationLimits) -> Result<(), HardwareError>;

    /// The latest odometry: pose, wheel speeds and their timestamp.
    ///
    /// # Errors
    /// Any device failure.
    fn odometry(&mut self) -> Result<OdometrySample, HardwareError>;

    /// Defines the current pose of the robot in the odometry frame (see
    /// [`OdometrySample`]).
    ///
    /// # Errors
    /// [`HardwareError::NonFinite`] for a non-finite pose; any device failure.
    fn set_odometry(&mut self, pose: Pose2<World>) -> Result<(), HardwareError>;

    /// Makes the current pose the odometry origin.
    ///
    /// # Errors
    /// As [`Self::set_odometry`].
    fn zero_odometry(&mut self) -> Result<(), HardwareError> {
        self.set_odometry(Pose2::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn turning_left_spins_the_right_wheel_faster() {
        let g = DiffDriveGeometry::new(0.34).unwrap();
        let w = g.wheels_for(BodyVelocity {
            forward_mps: 0.0,
            turn_rate_radps: 1.0,
        });
        assert_abs_diff_eq!(w.right_mps, 0.17, epsilon = 1e-12);
        assert_abs_diff_eq!(w.left_mps, -0.17, epsilon = 1e-12);
    }

    #[test]
    fn bad_geometry_and_non_finite_commands_are_rejected() {
        assert!(DiffDriveGeometry::new(0.0).is_err());
        assert!(DiffDriveGeometry::new(f64::NAN).is_err());
        assert!(DiffDriveGeometry::new(-0.3).is_err());
        let v = BodyVelocity {
            forward_mps: f64::INFINITY,
            turn_rate_radps: 0.0,
        };
        assert!(matches!(v.checked(), Err(HardwareError::NonFinite { .. })));
        let w = WheelSpeeds {
            left_mps: 0.0,
            right_mps: f64::NAN,
        };
        assert!(w.checked().is_err());
    }

    proptest! {
        #[test]
        fn body_and_wheel_velocities_round_trip(u in -3.0f64..3.0, w in -10.0f64..10.0, b in 0.1f64..1.0) {
            let g = DiffDriveGeometry::new(b).unwrap();
            let back = g.body_for(g.wheels_for(BodyVelocity { forward_mps: u, turn_rate_radps: w }));
            prop_assert!((back.forward_mps - u).abs() < 1e-9);
            prop_assert!((back.turn_rate_radps - w).abs() < 1e-9);
        }
    }
}
