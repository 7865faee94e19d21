//! The simulated robot: the [`hardware`] and [`perception`] traits over the
//! shot simulator's physics, in simulated time.
//!
//! One [`SimRobot`] owns a game (a [`Script`]: a series of shots, or a ball
//! lying still, in an [`Arena`]) and hands out one device per trait, all
//! sharing that game:
//!
//! | device | trait | model |
//! |---|---|---|
//! | [`SimBase`] | `DriveBase`, `RangeSensors` | `sim`'s Scout plant; odometry with seeded wheel slip; sonars to the field boundary; bumpers from contact with ball, posts and boundary (latched until read) |
//! | [`SimVision`] | `perception::Vision` | `sim::Sensor` (rate, latency, noise, misses) in the robot frame; in `self` mode the **stand-in** localization: true pose + noise |
//! | [`SimMouse`] | `MotionSensor` | the floor's true motion under the mouse in counts at the real CPI (`sim.mouse.cpi_error` off the configured one), with noise; nothing while carried. [`SimRobot::disturb`] slips, pushes or carries the body without its wheels |
//! | [`SimKicker`] | `Kicker` | fires and recharges; the ball model has no kick, so a kick does not move the ball |
//! | [`SimReferee`] | `perception::Referee` | a restart and a START per shot, the end after the last |
//! | [`SimClock`] | `hardware::Clock` | simulated time: physics steps × step |
//!
//! Time advances only inside [`SimVision`]'s `next_frame`, which steps the physics
//! until the next frame is delivered: the camera paces the control loop, as on
//! the robot. The per-shot physics is `sim::ShotRun`, the same code
//! `sim::simulate_shot` (and so `experiment::Experiment`) runs, with the same per-shot
//! seeds, so a game through this backend and an experiment over the same shots
//! see the same physics and the same camera draws.
//!
//! Modules, imports pointing down: `robot` (the handle) → `devices` → `game`
//! (scheduling, frame delivery, pacing, the physics step) → `odometry`,
//! `ranges`, `noise` (the seeded stream, the stand-in localization), `clock`;
//! `script` and `config` are plain values.

mod clock;
mod config;
mod devices;
mod game;
mod mouse;
mod noise;
mod odometry;
mod ranges;
mod rendered;
mod robot;
mod script;

pub use clock::SimClock;
pub use config::{LocalizationStandIn, Occluder, Pace, SimRobotConfig};
pub use devices::{SimBase, SimCamera, SimKicker, SimReferee, SimVision};
pub use game::Spectator;
pub use mouse::{Disturbance, MouseModel, SimMouse};
pub use robot::SimRobot;
pub use script::{Arena, Script, ShotOutcome};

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
