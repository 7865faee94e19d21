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

use field::{Point2, Vector2, World};
use serde::{Deserialize, Serialize};

use crate::BehaviourError;
use crate::world::BallDetection;

/// How much the tracker believes in its ball.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackStatus {
    /// No ball (never seen, or not confirmed for longer than the timeout).
    #[default]
    Lost,
    /// Detections that may be a ball, not yet confirmed: not to be acted on.
    Tentative,
    /// Confirmed and measured this cycle.
    Tracking,
    /// Confirmed, not measured this cycle: the position is a prediction.
    Coasting,
}

/// A velocity estimate with its standard deviation when the tracker knows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VelocityEstimate {
    /// Velocity, world frame, m/s.
    pub velocity_mps: Vector2<World>,
    /// Standard deviation of each component (the larger axis), m/s; `None` when
    /// the method gives no uncertainty (the report's three-sample difference).
    pub std_mps: Option<f64>,
}

/// The tracker's belief about the ball after one cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BallEstimate {
    /// Confidence.
    pub status: TrackStatus,
    /// Best position, world frame (the last one known when lost), m.
    pub position: Point2<World>,
    /// Position standard deviation (the larger axis), m; `None` if unknown.
    pub position_std_m: Option<f64>,
    /// Velocity, only when the tracker can give one.
    pub velocity: Option<VelocityEstimate>,
    /// Time since the last accepted detection, s.
    pub age_s: f64,
    /// A detection was accepted this cycle (moved the estimate).
    pub accepted_detection: bool,
}

impl BallEstimate {
    /// The estimate may be acted on (confirmed, tracked or coasting).
    #[must_use]
    pub fn is_valid(&self) -> bool {
        matches!(self.status, TrackStatus::Tracking | TrackStatus::Coasting)
    }

    /// The velocity, or zero when unknown.
    #[must_use]
    pub fn velocity_or_zero(&self) -> Vector2<World> {
        self.velocity.map_or(Vector2::zeros(), |v| v.velocity_mps)
    }

    /// Where the ball will be after `dt_s`, rolling with deceleration
    /// `friction_mps2` along its velocity (0: constant velocity). A ball without a
    /// velocity stays put.
    #[must_use]
    pub fn predicted_position(&self, dt_s: f64, friction_mps2: f64) -> Point2<World> {
        let v = self.velocity_or_zero();
        self.position + rolled_displacement(v, dt_s, friction_mps2)
    }
}

/// Displacement of a ball rolling from velocity `v` for `dt_s` under a constant
/// deceleration `friction_mps2` along its motion, which stops it and keeps it still.
#[must_use]
pub fn rolled_displacement(v: Vector2<World>, dt_s: f64, friction_mps2: f64) -> Vector2<World> {
    let speed = v.norm();
    if friction_mps2 <= 0.0 || speed <= 0.0 {
        return v * dt_s;
    }
    let stop_s = speed / friction_mps2;
    let t = dt_s.min(stop_s);
    let travelled = speed * t - 0.5 * friction_mps2 * t * t;
    v * (travelled / speed)
}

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
