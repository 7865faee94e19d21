//! The ball: what vision saw in one frame, and what the tracker believes.

use field::{Point2, Robot, Vector2, World};
use serde::{Deserialize, Serialize};

/// The ball in one camera frame, as vision measured it: robot frame (that is
/// what a camera on the robot measures). The frame's capture time is in the
/// [`crate::VisionFrame`] that holds it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallSeen {
    /// Ball centre, robot frame, m.
    pub position: Point2<Robot>,
    /// Ball velocity relative to the ground, expressed in the robot frame, m/s:
    /// only a simulator's perfect knowledge has it; real vision leaves `None`.
    pub velocity_mps: Option<Vector2<Robot>>,
}

/// One raw ball detection handed to the keeper: the centre of the largest orange
/// blob, world frame. It may be a ghost (something orange that is not the ball).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallDetection {
    /// Detected position, m.
    pub position: Point2<World>,
    /// A velocity, when the source knows it (a simulator's perfect ball
    /// knowledge for the report's chapter-6 model). Real vision leaves it `None`.
    pub velocity_mps: Option<Vector2<World>>,
    /// When the frame it comes from was captured, on the keeper's clock
    /// ([`crate::CycleInput::time_s`]), s: the instant the position is valid for.
    pub captured_s: f64,
}

impl BallDetection {
    /// A detection at `position`, captured at `captured_s`, with no velocity.
    #[must_use]
    pub const fn at(position: Point2<World>, captured_s: f64) -> Self {
        Self {
            position,
            velocity_mps: None,
            captured_s,
        }
    }
}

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
    /// Time since the cycle that accepted the last detection, s (0 in that
    /// cycle: the frame's own age is in the prediction to now, not here).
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
        self.position + kinematics::Rolling::new(friction_mps2).displacement(v, dt_s)
    }
}

/// A teammate's ball belief as the keeper's cycle gets it from the team
/// blackboard, its age brought up to the time of reading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TeamBall {
    /// The teammate.
    pub robot: u8,
    /// Position, world frame, m.
    pub position: Point2<World>,
    /// Velocity, world frame, m/s, when the teammate gives one.
    pub velocity_mps: Option<Vector2<World>>,
    /// Time since the teammate saw the ball, s.
    pub age_s: f64,
    /// Position standard deviation, m, when the teammate gives one.
    pub spread_m: Option<f64>,
}

/// Where the detection the tracker got this cycle came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BallSource {
    /// No detection this cycle.
    #[default]
    None,
    /// The keeper's own vision.
    Own,
    /// A teammate's ball (the keeper had none of its own).
    Team {
        /// The teammate.
        robot: u8,
    },
}
