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
    /// Odometry re-anchored on every frame by vision's pose tracker
    /// ([`TrackedPose`]), `age_s` since the last tracked frame.
    Tracking,
    /// Odometry since vision's pose tracker declared its track lost: the pose
    /// may be anywhere, and only a self-localization fix ends it.
    Lost,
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

impl PoseEstimate {
    /// A pose known exactly (a simulation's, an external tracker's): fresh,
    /// not suspect.
    pub fn truth(pose: Pose2<World>) -> Self {
        Self {
            pose,
            source: PoseSource::Truth,
            age_s: 0.0,
            suspect: false,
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

/// Whether vision's pose tracker vouches for its pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseTrackStatus {
    /// Tracked and confirmed by this frame (or predicted over a frame that
    /// showed too little): use it.
    Tracking,
    /// Tracked, but this frame contradicted the prediction (a kidnap, a
    /// collision): do not act on it; the tracker decides within a few frames.
    Doubtful,
    /// No pose: not yet initialized, or lost. The keeper has to stop and look.
    Lost,
}

/// Vision's tracked pose for one frame: where the robot was at the frame's
/// capture, with its uncertainty.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackedPose {
    /// The pose at capture, world frame (while lost: dead-reckoned, not to be used).
    pub pose: Pose2<World>,
    /// Covariance of (x m, y m, heading rad), row-major.
    pub covariance: [[f64; 3]; 3],
    /// Whether to use it.
    pub status: PoseTrackStatus,
}

impl TrackedPose {
    /// The larger standard deviation of x and y, m (NaN when the covariance is).
    #[must_use]
    pub fn position_sigma_m(&self) -> f64 {
        self.covariance[0][0].max(self.covariance[1][1]).sqrt()
    }
}
