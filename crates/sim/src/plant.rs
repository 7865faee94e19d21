//! The keeper's body dynamics: the report's kinematic model and the Scout's.

use field::{Goal, Pose2, Vector2};
use kinematics::{
    AccelerationLimits, DiffDrive, DiffDriveConfig, Twist, integrate_exact, saturate_wheel_speeds,
};
use serde::{Deserialize, Serialize};

use crate::SimError;

/// Actuator model of the Scout (all values configurable; assumptions marked).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScoutDynamics {
    /// Wheel geometry.
    pub drive: DiffDriveConfig,
    /// Wheel rim speed limit, m/s (Scout: 1 m/s). Default: 1.0.
    pub max_wheel_mps: f64,
    /// Acceleration limits (Scout: 1 m/s²; angular 6 rad/s² ASSUMED).
    pub acceleration: AccelerationLimits,
    /// First-order motor lag time constant, s (0.1 s ASSUMED), at most
    /// [`MAX_MOTOR_LAG_S`]. Default: 0.1.
    pub motor_lag_s: f64,
}

impl Default for ScoutDynamics {
    fn default() -> Self {
        Self {
            drive: DiffDriveConfig::default(),
            max_wheel_mps: 1.0,
            acceleration: AccelerationLimits::default(),
            motor_lag_s: 0.1,
        }
    }
}

/// Which body model moves the keeper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantModel {
    /// The report's CheckMate model: the commanded (u, ω) is the motion, at once.
    Kinematic,
    /// The Scout: wheel saturation keeping the curvature, motor lag, acceleration limits.
    Scout {
        /// Validated wheel geometry.
        drive: DiffDrive,
        /// The dynamics parameters.
        dynamics: ScoutDynamics,
    },
}

/// The longest motor lag, s: a robot that needs more than three of them
/// (6 s) to reach a commanded speed cannot play.
pub const MAX_MOTOR_LAG_S: f64 = 2.0;

impl ScoutDynamics {
    /// Checks every setting against its ceiling, named `dynamics.…`: wheel
    /// radius and track a robot's size at most (`bounds::ceiling::ROBOT_M`),
    /// the shared speed and acceleration ceilings, the lag
    /// [`MAX_MOTOR_LAG_S`].
    ///
    /// # Errors
    /// The first setting out of its range.
    pub fn validate(self) -> Result<Self, SimError> {
        use bounds::ceiling::{ROBOT_M, ROBOT_SPEED_MPS};
        bounds::fields!(self.drive, "dynamics.drive.", positive_at_most(ROBOT_M): wheel_radius_m,
            track_width_m)?;
        bounds::fields!(self, "dynamics.", positive_at_most(ROBOT_SPEED_MPS): max_wheel_mps)?;
        bounds::fields!(self, "dynamics.", non_negative_at_most(MAX_MOTOR_LAG_S): motor_lag_s)?;
        self.acceleration.validate_as(
            "dynamics.acceleration.linear_mps2",
            "dynamics.acceleration.angular_radps2",
        )?;
        Ok(self)
    }
}

impl PlantModel {
    /// Validates a Scout model.
    pub fn scout(dynamics: ScoutDynamics) -> Result<Self, SimError> {
        let dynamics = dynamics.validate()?;
        let drive = DiffDrive::try_from(dynamics.drive).map_err(|_| SimError::Config {
            name: "dynamics.drive",
            reason: "wheel radius and track must be positive",
        })?;
        Ok(Self::Scout { drive, dynamics })
    }
}

/// The keeper's moving body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeeperPlant {
    /// Current pose.
    pub pose: Pose2<Goal>,
    /// Current actual twist.
    pub twist: Twist,
    model: PlantModel,
}

impl KeeperPlant {
    /// A keeper at rest at `pose`.
    #[must_use]
    pub fn at_rest(pose: Pose2<Goal>, model: PlantModel) -> Self {
        Self {
            pose,
            twist: Twist::ZERO,
            model,
        }
    }

    /// World-frame (goal-frame) velocity of the body centre.
    #[must_use]
    pub fn velocity(&self) -> Vector2<Goal> {
        Vector2::from_angle(self.pose.heading()) * self.twist.linear_mps
    }

    /// Applies `command` for `dt_s`. Returns the twist the body actually moved with
    /// over the step (used for contact over the same step).
    pub fn step(&mut self, command: Twist, dt_s: f64) -> Twist {
        let command = if command.validate().is_ok() {
            command
        } else {
            Twist::ZERO
        };
        let next = match self.model {
            PlantModel::Kinematic => command,
            PlantModel::Scout { drive, dynamics } => {
                let wanted = saturate_wheel_speeds(&drive, command, dynamics.max_wheel_mps)
                    .unwrap_or(Twist::ZERO);
                let k = if dynamics.motor_lag_s > 0.0 {
                    1.0 - (-dt_s / dynamics.motor_lag_s).exp()
                } else {
                    1.0
                };
                let lagged = Twist::new(
                    self.twist.linear_mps + k * (wanted.linear_mps - self.twist.linear_mps),
                    self.twist.angular_radps
                        + k * (wanted.angular_radps - self.twist.angular_radps),
                );
                dynamics
                    .acceleration
                    .limit(self.twist, lagged, dt_s)
                    .unwrap_or(Twist::ZERO)
            }
        };
        self.pose = integrate_exact(self.pose, next, dt_s);
        self.twist = next;
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scout_accelerates_at_most_one_mps2_and_tops_at_one_mps() {
        let model = PlantModel::scout(ScoutDynamics::default()).unwrap();
        let mut p = KeeperPlant::at_rest(Pose2::default(), model);
        let mut prev = 0.0;
        for _ in 0..300 {
            let t = p.step(Twist::new(5.0, 0.0), 0.01);
            assert!(t.linear_mps - prev <= 0.01 + 1e-12);
            assert!(t.linear_mps <= 1.0 + 1e-12);
            prev = t.linear_mps;
        }
        assert!(prev > 0.95, "{prev}");
    }

    #[test]
    fn kinematic_model_obeys_at_once_and_nan_stops() {
        let mut p = KeeperPlant::at_rest(Pose2::default(), PlantModel::Kinematic);
        assert_eq!(p.step(Twist::new(0.8, 0.0), 0.1).linear_mps, 0.8);
        assert_eq!(p.step(Twist::new(f64::NAN, 0.0), 0.1), Twist::ZERO);
    }

    #[test]
    fn invalid_dynamics_named() {
        let bad = ScoutDynamics {
            max_wheel_mps: -1.0,
            ..ScoutDynamics::default()
        };
        assert!(matches!(
            PlantModel::scout(bad),
            Err(SimError::Bound(bounds::BoundError {
                name: "dynamics.max_wheel_mps",
                ..
            }))
        ));
    }
}
