//! What the keeper is told each cycle, and the beliefs it forms from it.
//!
//! The input is raw: this frame's ball detection (or none), the pose estimate
//! from odometry or self-localization, optional teammates and opponents, the
//! time. Nothing here reads a clock or a sensor; the caller hands everything in.

use field::{Point2, Pose2, Vector2, World};
use serde::{Deserialize, Serialize};

/// Where the keeper's pose estimate comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseSource {
    /// Dead reckoning from the wheel encoders (drifts, and is wrong after bumps).
    #[default]
    Odometry,
    /// Odometry reset by a self-localization fix `age_s` ago.
    SelfLocalization,
    /// Known exactly (simulation, or an external tracking system).
    Truth,
}

/// The keeper's pose estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseEstimate {
    /// The estimated pose, world frame.
    pub pose: Pose2<World>,
    /// Its source.
    pub source: PoseSource,
    /// Time since the source last fixed the pose (for odometry: since start or
    /// the last reset), s.
    pub age_s: f64,
    /// Set by the caller when it knows the pose is suspect (a bump, a wheel
    /// slip, a lift) — the report's "hangs on the side of another robot".
    pub suspect: bool,
}

/// One raw ball detection: the centre of the largest orange blob, world frame.
/// It may be a ghost (something orange that is not the ball).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallDetection {
    /// Detected position, m.
    pub position: Point2<World>,
    /// A velocity, when the source knows it (a simulator's perfect ball
    /// knowledge for the report's chapter-6 model). Real vision leaves it `None`.
    pub velocity_mps: Option<Vector2<World>>,
}

impl BallDetection {
    /// A detection at `position` with no velocity.
    #[must_use]
    pub const fn at(position: Point2<World>) -> Self {
        Self {
            position,
            velocity_mps: None,
        }
    }
}

/// The outcome of a self-localization request, reported by vision in `self` mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LocalizationReport {
    /// The algorithm found a posture.
    Pose(Pose2<World>),
    /// The algorithm gave up (too few goal posts, …), report Table 5.1.
    Failed,
}

/// Everything the keeper receives in one cycle. Borrowed slices keep the step
/// free of allocation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CycleInput<'a> {
    /// Time of this cycle, s (any origin; must not run backwards).
    pub time_s: f64,
    /// This frame's ball detection, or `None` when vision saw nothing orange.
    pub ball: Option<BallDetection>,
    /// The keeper's pose estimate.
    pub keeper: PoseEstimate,
    /// Measured (odometry) body velocity, if known; else the last command is assumed.
    pub keeper_twist: Option<kinematics::Twist>,
    /// Result of a pending self-localization, if one arrived this cycle.
    pub localization: Option<LocalizationReport>,
    /// Teammate positions, world frame.
    pub teammates: &'a [Point2<World>],
    /// Opponent positions, world frame.
    pub opponents: &'a [Point2<World>],
}

/// The keeper's beliefs for one cycle: the pose estimate, the tracker's ball
/// estimate and the rest of the input. [`crate::Goalkeeper::step`] builds it from a
/// [`CycleInput`]; [`crate::Goalkeeper::step_world`] takes it directly (a replay of
/// logged beliefs, or a ball estimated elsewhere).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WorldSnapshot<'a> {
    /// Time of this cycle, s.
    pub time_s: f64,
    /// The keeper's pose estimate.
    pub keeper: PoseEstimate,
    /// Measured body velocity, if known.
    pub keeper_twist: Option<kinematics::Twist>,
    /// The ball estimate (world frame).
    pub ball: crate::tracker::BallEstimate,
    /// Result of a pending self-localization, if one arrived this cycle.
    pub localization: Option<LocalizationReport>,
    /// Teammate positions, world frame.
    pub teammates: &'a [Point2<World>],
    /// Opponent positions, world frame.
    pub opponents: &'a [Point2<World>],
}
