//! Settings of the simulated robot and its world.

use serde::{Deserialize, Serialize};
use sim::{CameraConfig, ScoutDynamics};

use crate::SimRobotError;
use crate::mouse::MouseModel;

/// How fast simulated time runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pace {
    /// As fast as the control loop can go (tests, sweeps, the README's first command).
    #[default]
    Fast,
    /// A frame is not delivered before its simulated time has passed on the wall clock.
    RealTime,
}

/// The stand-in for self-localization until the vision crate lands: in
/// `self` vision mode a frame reports the **true pose plus seeded Gaussian
/// noise** (or a failure). It says nothing about how well the real Hough
/// self-localizer will do.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LocalizationStandIn {
    /// Answer `self`-mode frames at all (off: no report ever arrives, like the
    /// shot simulator's keeper, which has no vision). Default: `true`.
    pub enabled: bool,
    /// Position noise standard deviation per axis, m. Default: 0.05.
    pub position_sd_m: f64,
    /// Heading noise standard deviation, rad. Default: 0.03.
    pub heading_sd_rad: f64,
    /// Probability that a `self` frame reports a failure instead of a pose. Default: 0.0.
    pub failure_probability: f64,
}

impl Default for LocalizationStandIn {
    fn default() -> Self {
        Self {
            enabled: true,
            position_sd_m: 0.05,
            heading_sd_rad: 0.03,
            failure_probability: 0.0,
        }
    }
}

/// Something between the keeper and every shot's kick-off point (or the placed
/// ball) that hides the ball from the keeper's camera: an opponent, reported as
/// one in every frame (with the camera's noise and misses) and drawn in
/// rendered frames (as a 0.25 m robot). View only: the contact model has no
/// opponents, the ball rolls through it. Its centre is `fraction` of the way
/// from the kick-off point to the goal centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Occluder {
    /// Where along kick-off → goal centre, in (0, 1). Default: 0.3.
    pub fraction: f64,
    /// Radius, m (an MSL robot: 0.25 m). Default: 0.25.
    pub radius_m: f64,
}

impl Default for Occluder {
    fn default() -> Self {
        Self {
            fraction: 0.3,
            radius_m: 0.25,
        }
    }
}

/// Everything the simulated robot is configured by.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimRobotConfig {
    /// Scout actuator model (wheel saturation, motor lag, acceleration limits).
    pub dynamics: ScoutDynamics,
    /// The ball camera: rate, latency, noise, misses. Default: its type's, except `rate_hz = 30.0`.
    pub camera: CameraConfig,
    /// Ball rolling deceleration, m/s². Default: 0.3.
    pub friction_mps2: f64,
    /// Physics step, s. Default: 0.01.
    pub dt_s: f64,
    /// Seed of the shot stream (frame phase, camera noise), as an experiment's (`sim::shot_seed`). Default: 2003.
    pub seed: u64,
    /// Odometry error: each wheel's measured travel is off by this fraction
    /// (standard deviation, drawn per physics step, seeded). 0 = perfect odometry. Default: 0.02.
    pub odometry_slip_sd: f64,
    /// Seed of the odometry and localization noise, per shot as `seed`
    /// (`sim::shot_seed`; kept apart from the shot stream so that turning them
    /// on does not change the shots' random draws). Default: 7.
    pub noise_seed: u64,
    /// The self-localization stand-in.
    pub localization: LocalizationStandIn,
    /// Sonar range limit, m (beyond it: no echo). Default: 6.5.
    pub sonar_max_range_m: f64,
    /// Distance of the sonar faces from the robot centre, m. Default: 0.2.
    pub sonar_ring_radius_m: f64,
    /// Time the kicker needs between kicks, s. Default: 1.0.
    pub kicker_recharge_s: f64,
    /// Simulated time pace. Default: `fast`.
    pub pace: Pace,
    /// An occluder hiding part of every shot from the keeper (none by default). Default: none.
    pub occluder: Option<Occluder>,
    /// The floor mouse's errors (the mouse is there once the program asks for it).
    pub mouse: MouseModel,
}

impl Default for SimRobotConfig {
    fn default() -> Self {
        Self {
            dynamics: ScoutDynamics::default(),
            camera: CameraConfig {
                rate_hz: 30.0,
                ..CameraConfig::default()
            },
            friction_mps2: 0.3,
            dt_s: 0.01,
            seed: 2003,
            odometry_slip_sd: 0.02,
            noise_seed: 7,
            localization: LocalizationStandIn::default(),
            sonar_max_range_m: 6.5,
            sonar_ring_radius_m: 0.2,
            kicker_recharge_s: 1.0,
            pace: Pace::Fast,
            occluder: None,
            mouse: MouseModel::default(),
        }
    }
}

impl SimRobotConfig {
    /// Checks the values `sim::SimSetup::new` does not check itself, naming the first bad one.
    ///
    /// # Errors
    /// [`SimRobotError::Sim`] ([`sim::SimError::Bound`]) naming the setting.
    pub fn validate(&self) -> Result<(), SimRobotError> {
        bounds::fields!(self, "sim.", finite_in(0.0..1.0): odometry_slip_sd)?;
        use bounds::ceiling::{
            BALL_DECELERATION_MPS2, FIELD_M, HALF_TURN_RAD, POSITION_SD_M, ROBOT_M,
        };
        bounds::fields!(self, "sim.", non_negative_at_most(BALL_DECELERATION_MPS2): friction_mps2)?;
        bounds::fields!(self.localization, "sim.localization.",
            non_negative_at_most(POSITION_SD_M): position_sd_m)?;
        bounds::fields!(self.localization, "sim.localization.",
            non_negative_at_most(HALF_TURN_RAD): heading_sd_rad)?;
        bounds::fields!(self.localization, "sim.localization.", probability: failure_probability)?;
        bounds::fields!(self, "sim.", positive_at_most(FIELD_M): sonar_max_range_m)?;
        bounds::fields!(self, "sim.", non_negative_at_most(ROBOT_M): sonar_ring_radius_m)?;
        bounds::fields!(self, "sim.", finite_in(0.0..=3600.0): kicker_recharge_s)?;
        self.mouse.validate()?;
        if let Some(o) = self.occluder {
            bounds::fields!(o, "sim.occluder.", finite_in(bounds::Interval::open(0.0, 1.0)): fraction)?;
            bounds::fields!(o, "sim.occluder.", finite_in(bounds::Interval::open(0.0, 5.0)): radius_m)?;
        }
        bounds::fields!(self, "sim.", finite_in(1e-5..=0.1): dt_s)?;
        Ok(())
    }
}
