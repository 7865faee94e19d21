//! The simulated Scout's odometry: the body's actual motion integrated with each
//! wheel's travel off by a seeded slip fraction. With no slip it is integrated
//! exactly like the body itself, so it stays bit-equal to the true pose.

use field::{Goal, Pose2};
use kinematics::{DiffDrive, Twist, WheelSpeeds, integrate_exact};
use rand_chacha::ChaCha8Rng;

use crate::noise::gauss;

/// The odometry's pose (goal frame) and the wheel speeds it last measured.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct WheelOdometry {
    /// Integrated pose, goal frame.
    pub(crate) pose: Pose2<Goal>,
    /// Measured wheel speeds.
    pub(crate) wheels: WheelSpeeds,
}

impl WheelOdometry {
    /// Defined at `pose`, wheels at rest (the robot placed).
    pub(crate) fn placed(pose: Pose2<Goal>) -> Self {
        Self {
            pose,
            wheels: WheelSpeeds::ZERO,
        }
    }

    /// One step of `dt_s` in which the body moved with `moved`; each wheel's
    /// travel is off by a Gaussian fraction of standard deviation `slip_sd`.
    pub(crate) fn advance(
        &mut self,
        geometry: &DiffDrive,
        moved: Twist,
        slip_sd: f64,
        noise: &mut ChaCha8Rng,
        dt_s: f64,
    ) {
        let measured = if slip_sd > 0.0 {
            let w = geometry.wheel_speeds(moved).unwrap_or(WheelSpeeds::ZERO);
            let noisy = WheelSpeeds {
                left_mps: w.left_mps * (1.0 + gauss(noise, slip_sd)),
                right_mps: w.right_mps * (1.0 + gauss(noise, slip_sd)),
            };
            geometry.twist(noisy).unwrap_or(Twist::ZERO)
        } else {
            moved
        };
        self.wheels = geometry.wheel_speeds(measured).unwrap_or(WheelSpeeds::ZERO);
        self.pose = integrate_exact(self.pose, measured, dt_s);
    }
}
