//! The shot simulator's physics and sensing (report §6, made honest).
//!
//! Bodies move and sensors measure; nothing here decides. A shot is stepped one
//! physics step at a time ([`ShotRun`]), with the keeper's command held over
//! each step, by the simulated robot's world (`simrobot::SimWorld`: the
//! experiments and the simulated game), or by [`simulate_shot`] with a
//! [`Brain`] (the test keepers of the oracle's checks). The keeper's logic,
//! the experiments over shot sets and the oracle bound are in the
//! `experiment` crate.

pub mod ball;
pub mod body;
pub mod bounce;
pub mod contact;
pub mod plant;
pub mod sensing;
pub mod shots;
pub mod simulate;

pub use ball::{BallEvent, BallModel, BallState};
pub use body::BodyShape;
pub use bounce::ContactConfig;
pub use contact::{Contact, ContactModel};
pub use plant::{KeeperPlant, PlantModel, ScoutDynamics};
pub use sensing::{CameraConfig, FrontCameraConfig, Measurement, Sensing, Sensor};
pub use shots::{GridConfig, KickerBallConfig, MonteCarloConfig, Shot};
pub use simulate::{
    ArcStart, Brain, MAX_SHOT_TIME_S, Observation, Outcome, ShotResult, ShotRun, SimSetup,
    shot_seed, simulate_shot, start_on_arc,
};

/// A simulation setting that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A number out of its bound.
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// A configuration value is invalid (not a number out of bounds: a shape, a list).
    #[error("{name}: {reason}")]
    Config {
        /// Which setting.
        name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
}
