//! The keeper's pose: its estimate, where it comes from, and self-localization.

use field::{Pose2, World};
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

/// The outcome of a self-localization request, reported by vision in `self` mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LocalizationReport {
    /// The algorithm found a posture.
    Pose(Pose2<World>),
    /// The algorithm gave up (too few goal posts, …), report Table 5.1.
    Failed,
}

/// A self-localization result with the capture time of the frame it was
/// computed from: the posture is where the robot was then.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalizationFix {
    /// When the frame was captured, on the keeper's clock
    /// ([`crate::CycleInput::time_s`]), s.
    pub captured_s: f64,
    /// The result.
    pub report: LocalizationReport,
}
