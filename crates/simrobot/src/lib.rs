//! The simulated robot: the [`hardware`] and [`perception`] traits over the
//! shot simulator's physics, in simulated time.
//!
//! One [`SimRobot`] owns a world (a series of shots, or a ball lying still) and
//! hands out one device per trait, all sharing that world:
//!
//! | device | trait | model |
//! |---|---|---|
//! | [`SimBase`] | `DriveBase`, `RangeSensors` | `sim`'s Scout plant; odometry with seeded wheel slip; sonars to the field boundary; bumpers from ball contact |
//! | [`SimVision`] | `perception::Vision` | `sim::Sensor` (rate, latency, noise, misses) in the robot frame; in `self` mode the **stand-in** localization: true pose + noise |
//! | [`SimKicker`] | `Kicker` | fires and recharges; the ball model has no kick, so a kick does not move the ball |
//! | [`SimReferee`] | `perception::Referee` | a restart per shot, the end after the last |
//! | [`SimClock`] | `Clock` | simulated time: physics steps × step |
//!
//! Time advances only inside [`SimVision::next_frame`], which steps the physics
//! until the next frame is delivered: the camera paces the control loop, as on
//! the robot. The per-shot physics is `sim::ShotRun`, the same code
//! `sim::simulate_shot` (and so `experiment::Experiment`) runs, with the same per-shot
//! seeds, so a game through this backend and an experiment over the same shots
//! see the same physics and the same camera draws.

mod config;
mod devices;
mod rendered;
mod world;

pub use config::{LocalizationStandIn, Pace, SimRobotConfig};
pub use devices::{SimBase, SimCamera, SimClock, SimKicker, SimReferee, SimVision};
pub use world::{Arena, Script, ShotOutcome, SimRobot};

/// A simulated robot that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimRobotError {
    /// A setting is invalid.
    #[error("{name}: {reason}")]
    Config {
        /// Dotted name of the setting.
        name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The shot simulator refused the setup.
    #[error("simulator: {0}")]
    Sim(#[from] sim::SimError),
}
