//! The shot simulator (report §6, made honest).
//!
//! The simulator only moves bodies and produces measurements; the keeper's
//! decisions come from the behaviour crate.

pub mod ball;
pub mod body;
pub mod bounce;
pub mod contact;
pub mod experiment;
pub mod keeper;
pub mod oracle;
pub mod plant;
pub mod sensing;
pub mod shots;
pub mod simulate;
pub mod sweep;

pub use ball::{BallEvent, BallModel, BallState};
pub use body::BodyShape;
pub use bounce::ContactConfig;
pub use contact::{Contact, ContactModel};
pub use experiment::{
    Experiment, ExperimentConfig, ModelKind, ShotRecord, Summary, shot_seed, wilson_95,
};
pub use keeper::BehaviourBrain;
pub use oracle::{OracleKeeper, reach_time_s};
pub use plant::{KeeperPlant, PlantModel, ScoutDynamics};
pub use sensing::{CameraConfig, Measurement, Sensing, Sensor};
pub use shots::{GridConfig, MonteCarloConfig, Shot};
pub use simulate::{
    Brain, Observation, Outcome, ShotResult, ShotRun, SimSetup, simulate_shot, start_on_arc,
};
pub use sweep::{
    Row, SweepPoint, Variant, comparison_variants, report_sweep, run_comparison, run_sweep,
};

/// A simulation setting that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A configuration value is invalid.
    #[error("{name}: {reason}")]
    Config {
        /// Which setting.
        name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The keeper's behaviour configuration is invalid.
    #[error("keeper: {0}")]
    Keeper(#[from] behaviour::BehaviourError),
}
