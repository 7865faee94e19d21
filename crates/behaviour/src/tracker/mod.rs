//! Ball trackers: from raw detections (with misses and orange ghosts) to a ball
//! estimate the predicates can trust.
//!
//! - [`ReportTracker`]: the report's method, kept as the baseline —
//!   `checkBallMovement` after a loss, every detection taken while tracking, and
//!   the velocity from the last three measurements.
//! - [`KalmanTracker`]: our default — a constant-velocity Kalman filter with
//!   Mahalanobis gating, a two-point start that locks onto a shot on its third
//!   frame, a challenger track that takes over after a deflection, a coast
//!   timeout, optional rolling friction and a velocity with its uncertainty.
//! - [`PassThrough`]: perfect ball knowledge (the report's chapter-6 model).

mod kalman;
mod pass_through;
mod report;

pub use kalman::{KalmanConfig, KalmanTracker};
pub use pass_through::PassThrough;
pub use report::{ReportTracker, ReportTrackerConfig};

use field::{Point2, World};
use messages::{BallDetection, BallEstimate};
use serde::{Deserialize, Serialize};

use crate::BehaviourError;

/// Which tracker the keeper runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackerKind {
    /// The report's `checkBallMovement` and three-sample velocity.
    Report,
    /// The gated constant-velocity Kalman filter.
    #[default]
    Kalman,
    /// Every detection believed, with the detection's own velocity when given.
    PassThrough,
}

impl TrackerKind {
    /// Frames with the ball the tracker needs before it gives a velocity: the
    /// report's three-sample difference 3, the Kalman filter's two-point start
    /// 2, perfect knowledge 1. Bounds how early any keeper using it can react.
    #[must_use]
    pub const fn frames_to_velocity(self) -> u32 {
        match self {
            Self::Report => 3,
            Self::Kalman => 2,
            Self::PassThrough => 1,
        }
    }
}

/// Tracker choice and the parameters of each kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Which tracker runs.
    pub kind: TrackerKind,
    /// Parameters of the report's method.
    pub report: ReportTrackerConfig,
    /// Parameters of the Kalman filter.
    pub kalman: KalmanConfig,
}

/// One of the trackers, chosen by configuration. Held inline (no box): the step
/// must not allocate, and there is one tracker per keeper.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum BallTracker {
    /// The report's method.
    Report(ReportTracker),
    /// The Kalman filter.
    Kalman(KalmanTracker),
    /// Perfect knowledge.
    PassThrough(PassThrough),
}

impl BallTracker {
    /// Builds the configured tracker, validating its parameters.
    pub fn new(config: &TrackerConfig) -> Result<Self, BehaviourError> {
        Ok(match config.kind {
            TrackerKind::Report => Self::Report(ReportTracker::new(config.report)?),
            TrackerKind::Kalman => Self::Kalman(KalmanTracker::new(config.kalman)?),
            TrackerKind::PassThrough => Self::PassThrough(PassThrough::default()),
        })
    }

    /// Feeds one frame (a detection or none) at `time_s`; returns the new estimate.
    /// A detection with a non-finite coordinate counts as no detection.
    pub fn update(&mut self, time_s: f64, detection: Option<BallDetection>) -> BallEstimate {
        let detection = detection
            .filter(|d| d.position.is_finite() && d.velocity_mps.is_none_or(|v| v.is_finite()));
        match self {
            Self::Report(t) => t.update(time_s, detection),
            Self::Kalman(t) => t.update(time_s, detection),
            Self::PassThrough(t) => t.update(time_s, detection),
        }
    }

    /// Deceleration the tracker assumes for a rolling ball, m/s².
    #[must_use]
    pub fn friction_mps2(&self) -> f64 {
        match self {
            Self::Kalman(t) => t.config().rolling_friction_mps2,
            Self::Report(_) | Self::PassThrough(_) => 0.0,
        }
    }
}

/// A timestamped point, for the short histories the trackers keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stamped {
    pub time_s: f64,
    pub position: Point2<World>,
}
