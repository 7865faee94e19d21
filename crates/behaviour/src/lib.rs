//! The goalkeeper's behaviour: from one cycle's raw input to a motion command.
//!
//! Pure library: no clock, file, socket or thread; the same code runs in the
//! simulator, the replay tool and on the robot. Its input and output messages
//! (`CycleInput`, `CycleOutput`, the ball estimate, behaviour and task names)
//! are the `messages` crate's, so the crates around it need not depend on it.
//!
//! One [`Goalkeeper::step`] runs, in this order and within the same cycle:
//! 1. the ball [`tracker`] (the report's method, a gated Kalman filter, or perfect
//!    knowledge);
//! 2. the [`predicates`] with the report's names, with hysteresis;
//! 3. one of three [`machine`]s as data (the report's original Fig. 3.1, the
//!    report's implemented Fig. 3.4, ours) — a switch takes effect at once;
//! 4. the behaviour's primitive task ([`tasks`]) and its control law, with the
//!    [`improvements`] each switchable in [`GoalkeeperConfig`].
//!
//! Scripted ball paths and situations for tests run the keeper through the
//! control cycle's core: they are the `cycle` crate's test support
//! (`crates/cycle/tests/common/scenarios.rs`), not part of this library.

pub mod beliefs;
pub mod config;
pub mod goalkeeper;
pub mod improvements;
pub mod laws;
pub mod machine;
pub mod predicates;
pub mod switching;
pub mod tasks;
pub mod tracker;

pub use beliefs::WorldSnapshot;
pub use config::{GoalkeeperConfig, Improvements, Preset};
pub use goalkeeper::Goalkeeper;
pub use machine::MachineKind;
pub use tracker::{BallTracker, TrackerKind};

/// A configuration that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BehaviourError {
    /// A parameter is out of its bound (named as in the TOML file).
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// A control-law parameter is out of range.
    #[error("control law: {0}")]
    Control(#[from] control::ControlError),
    /// A parameter of a control law's table out of its bound: the law names
    /// its field, `table` (`arc`, `final_approach.posture`) where it sits.
    #[error("{table}.{source}")]
    Law {
        /// The law's table in the keeper's configuration.
        table: &'static str,
        /// The law's error.
        source: control::ControlError,
    },
    /// The configuration text does not parse.
    #[error("behaviour configuration does not parse: {0}")]
    Toml(#[from] toml::de::Error),
    /// A preset could not be turned into TOML (a bug, reported rather than hidden).
    #[error("preset does not serialize: {0}")]
    Serialize(String),
}

impl BehaviourError {
    /// A parameter out of its bound: the table it sits in (keeper-relative,
    /// with its final dot: `arc.`; empty when the error names its table
    /// itself) and the error. None for any other error.
    #[must_use]
    pub fn bound(&self) -> Option<(String, bounds::BoundError)> {
        match self {
            Self::Bound(b) | Self::Control(control::ControlError::Bound(b)) => {
                Some((String::new(), *b))
            }
            Self::Law {
                table,
                source: control::ControlError::Bound(b),
            } => Some((format!("{table}."), *b)),
            _ => None,
        }
    }
}

/// A control law's error, named in the law's `table` of the keeper's
/// configuration.
pub(crate) fn in_table(table: &'static str) -> impl Fn(control::ControlError) -> BehaviourError {
    move |source| BehaviourError::Law { table, source }
}

/// The longest duration any behaviour parameter may name, s: an hour, longer
/// than a match (a time beyond it is a typo or garbage, not a setting).
pub(crate) const MAX_DURATION_S: f64 = 3600.0;
