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
//!
//! Every tracker runs on capture times: a detection updates the track at its
//! frame's `captured_s` and the estimate handed on is predicted to the cycle's
//! time (now), so a frame's varying age is compensated, not a fixed latency.
//! [`CaptureClock`] decides which detections are admitted: a capture time that
//! is non-finite, later than now (beyond [`FUTURE_TOLERANCE_S`]), older than
//! [`MAX_DETECTION_AGE_S`], or not newer than the newest one already taken
//! (out of sequence, or a duplicate) is refused — the track never rewinds, and
//! a refused detection counts as no detection.

mod kalman;
mod pass_through;
mod report;

pub use kalman::{KalmanConfig, KalmanTracker};
pub use pass_through::PassThrough;
pub use report::{ReportTracker, ReportTrackerConfig};

use field::{Point2, Vector2, World};
use messages::{BallDetection, BallEstimate};
use serde::{Deserialize, Serialize};

use crate::BehaviourError;

/// Position of a ball seen at `from` moving at `velocity` (constant), at `to_s`:
/// the last detection predicted to now by the trackers without a motion model.
fn predicted(from: Stamped, velocity: Option<Vector2<World>>, to_s: f64) -> Point2<World> {
    let dt = to_s - from.time_s;
    match velocity {
        Some(v) if dt.is_finite() && dt > 0.0 => from.position + v * dt,
        _ => from.position,
    }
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
    /// Which tracker runs. Default: `kalman`.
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

    /// Feeds one frame (a detection or none) in the cycle at `time_s` (now),
    /// seen from `observer` (the camera's position, world frame, for the
    /// Kalman filter's range-dependent noise; `None` if unknown); returns the
    /// estimate at now. A detection with a non-finite coordinate counts as no
    /// detection, as does one [`CaptureClock`] refuses.
    pub fn update(
        &mut self,
        time_s: f64,
        detection: Option<BallDetection>,
        observer: Option<Point2<World>>,
    ) -> BallEstimate {
        let detection = detection
            .filter(|d| d.position.is_finite() && d.velocity_mps.is_none_or(|v| v.is_finite()));
        let observer = observer.filter(|o| o.is_finite());
        match self {
            Self::Report(t) => t.update(time_s, detection),
            Self::Kalman(t) => t.update(time_s, detection, observer),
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

/// A capture time may lie this far after the cycle's time (the camera's and the
/// cycle's clocks read apart), s; it is then taken as now.
pub const FUTURE_TOLERANCE_S: f64 = 0.01;

/// A detection captured longer ago than this is refused, s: no pipeline of ours
/// delivers a frame a second late, and a track predicted over more would be a guess.
pub const MAX_DETECTION_AGE_S: f64 = 1.0;

/// Which detections a tracker admits, and the capture time of each frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CaptureClock {
    /// Capture time of the newest detection admitted, s.
    newest_s: Option<f64>,
    /// Age of that detection when it arrived, s.
    lag_s: f64,
}

/// One cycle's detection as a tracker takes it, from [`CaptureClock::admit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerInput {
    /// The cycle's time, s.
    pub now_s: f64,
    /// The frame's capture time: the detection's, or — with none — now less the
    /// last detection's age (the frame that found nothing was as old), s.
    pub captured_s: f64,
    /// The detection admitted, with its capture time at most now.
    pub detection: Option<BallDetection>,
}

impl CaptureClock {
    /// Admits this cycle's detection or refuses it (see the module notes).
    pub fn admit(&mut self, now_s: f64, detection: Option<BallDetection>) -> TrackerInput {
        let detection = detection
            .filter(|d| {
                let age_s = now_s - d.captured_s;
                age_s.is_finite()
                    && (-FUTURE_TOLERANCE_S..=MAX_DETECTION_AGE_S).contains(&age_s)
                    && self.newest_s.is_none_or(|t| d.captured_s.min(now_s) > t)
            })
            .map(|d| BallDetection {
                captured_s: d.captured_s.min(now_s),
                ..d
            });
        if let Some(d) = detection {
            self.newest_s = Some(d.captured_s);
            self.lag_s = now_s - d.captured_s;
        }
        let captured_s = detection.map_or(now_s - self.lag_s, |d| d.captured_s);
        TrackerInput {
            now_s,
            captured_s,
            detection,
        }
    }
}

/// A timestamped point, for the short histories the trackers keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Stamped {
    pub time_s: f64,
    pub position: Point2<World>,
}
