//! Shot experiments: the goalkeeper's brain over `sim`'s shot physics.
//!
//! - [`Experiment`]: one keeper design on one model (the report's kinematic
//!   model or the Scout's), run over a shot set in parallel, with the three
//!   [`oracle`] bounds next to every result;
//! - [`sweep`]: the report's chapter-6 tests as data and the comparison of
//!   keeper designs;
//! - [`play`]: a shot played by the goalkeeper program's control cycle
//!   (`cycle::CycleCore`, the same the robot binary runs) in the simulated
//!   robot's world (`simrobot::SimWorld`), read as the robot loop reads the
//!   simulated robot's devices: one driver of the shot physics for the
//!   experiments and the simulated game.
//! - [`series`]: a set played as consecutive shots with the same keeper (no
//!   restart, the keeper where the last shot left it, optional ghosts): a
//!   script of the same world, played by the same [`play`].
//!
//! - [`lying`]: balls lying close in front of the kicker, for KICK_BALL to
//!   clear (where the kicker hides them from the omni camera).
//!
//! `sim` only moves bodies and measures; everything that needs the keeper's
//! configuration or logic is here.

pub mod body_start;
pub mod experiment;
pub mod gap_knowledge;
pub mod lying;
pub mod oracle;
pub mod play;
pub mod series;
pub mod sweep;

pub use body_start::BodyStart;
pub use experiment::{
    Experiment, ExperimentConfig, ModelKind, ShotRecord, Summary, TracedCycle, arc_start,
    scout_footprint, wilson_95,
};
pub use gap_knowledge::{KickPointBound, NestedBound, PoseBound, PoseGrid, gap_reach, gap_support};
pub use lying::{LyingBall, LyingBallConfig, LyingRecord};
pub use oracle::{
    Bounds, DriveLimits, DriveOracle, OracleKeeper, ShotQuery, StartSpread, reach_time_s,
};
pub use play::{Cycler, WarmUp, cycle_once, play, warm_up, warm_up_seeing};
pub use series::{SeriesConfig, SeriesTrace};
pub use sweep::{
    Row, SweepPoint, Variant, comparison_variants, report_sweep, run_comparison, run_sweep,
};

/// An experiment that cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    /// An experiment setting out of its bound.
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// The simulator refused a setting (its message names the setting; with
    /// a prefix here, `{:#}` printed the message twice, as this and as its source).
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// The keeper's behaviour configuration is invalid.
    #[error("keeper: {0}")]
    Keeper(#[from] behaviour::BehaviourError),
    /// The control cycle's core refused its setting.
    #[error("control cycle: {0}")]
    Core(String),
    /// The simulated robot refused a setting.
    #[error("simulated robot: {0}")]
    Robot(#[from] simrobot::SimRobotError),
}

impl From<cycle::CoreError> for ExperimentError {
    fn from(e: cycle::CoreError) -> Self {
        match e {
            cycle::CoreError::Behaviour(b) => Self::Keeper(b),
            cycle::CoreError::Geometry(g) => Self::Core(g),
        }
    }
}
