//! The differential-drive base: wheel or body velocity commands and odometry.

use field::{Odometry, Pose2, World};
use kinematics::{AccelerationLimits, DiffDrive, Twist, WheelSpeeds};
use serde::{Deserialize, Serialize};

use crate::{HardwareError, Timestamp};

/// One odometry reading.
///
/// The pose is in the [`Odometry`] frame: the frame fixed by the last
/// [`DriveBase::set_odometry`] (or the base's power-up origin). That call is
/// given the robot's world pose, so the odometry frame coincides with [`World`]
/// at that moment ([`Odometry::aligned`]); afterwards the two drift apart by the
/// accumulated odometry error (wheel slip, bumps), which is why
/// self-localization re-anchors it (a `Transform<Odometry, World>`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OdometrySample {
    /// Integrated pose of the robot frame in the odometry frame.
    pub pose: Pose2<Odometry>,
    /// Measured wheel speeds.
    pub wheels: WheelSpeeds,
    /// When the base measured it, on the backend's clock.
    pub measured_at: Timestamp,
}

/// A differential-drive base.
pub trait DriveBase: Send {
    /// The base's wheel geometry, used to convert body to wheel velocities.
    fn geometry(&self) -> DiffDrive;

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
    fn set_velocity(&mut self, velocity: Twist) -> Result<(), HardwareError> {
        self.set_wheel_speeds(self.geometry().wheel_speeds(velocity)?)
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

    /// Sets the acceleration limits of the base's own ramp. A base that ramps
    /// each wheel alone takes the largest wheel acceleration that keeps both:
    /// min(linear, angular · b/2).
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

    /// Defines the odometry frame on the world frame: the robot, at `pose` in
    /// the world, reads `pose` in odometry from now on (see [`OdometrySample`]).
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

    /// A base that only records the wheel speeds it is given.
    struct Recorder(Option<WheelSpeeds>);

    impl DriveBase for Recorder {
        fn geometry(&self) -> DiffDrive {
            DiffDrive::new(0.34).unwrap()
        }
        fn set_wheel_speeds(&mut self, wheels: WheelSpeeds) -> Result<(), HardwareError> {
            self.0 = Some(wheels.validate()?);
            Ok(())
        }
        fn stop(&mut self) -> Result<(), HardwareError> {
            Ok(())
        }
        fn limp(&mut self) -> Result<(), HardwareError> {
            Ok(())
        }
        fn set_acceleration_limits(&mut self, _: AccelerationLimits) -> Result<(), HardwareError> {
            Ok(())
        }
        fn odometry(&mut self) -> Result<OdometrySample, HardwareError> {
            Err(HardwareError::Unsupported("odometry"))
        }
        fn set_odometry(&mut self, _: Pose2<World>) -> Result<(), HardwareError> {
            Ok(())
        }
    }

    #[test]
    fn turning_left_spins_the_right_wheel_faster() {
        let mut b = Recorder(None);
        b.set_velocity(Twist::new(0.0, 1.0)).unwrap();
        let w = b.0.unwrap();
        assert!((w.right_mps - 0.17).abs() < 1e-12 && (w.left_mps + 0.17).abs() < 1e-12);
    }

    #[test]
    fn non_finite_commands_are_rejected_before_anything_is_sent() {
        let mut b = Recorder(None);
        let e = b.set_velocity(Twist::new(f64::INFINITY, 0.0));
        assert!(matches!(e, Err(HardwareError::NonFinite { .. })), "{e:?}");
        assert!(b.0.is_none());
        let w = WheelSpeeds {
            left_mps: 0.0,
            right_mps: f64::NAN,
        };
        assert!(matches!(
            b.set_wheel_speeds(w),
            Err(HardwareError::NonFinite { .. })
        ));
    }
}
