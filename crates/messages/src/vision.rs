//! Vision's side of the cycle: the mode the brain asks for, and one processed frame.

use serde::{Deserialize, Serialize};

use crate::{BallSeen, LocalizationReport, Timestamp, TrackedPose};

/// Which camera mode vision should run (the report's vision agent modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum VisionMode {
    /// Omni-directional camera, ball detection.
    #[default]
    #[serde(rename = "up")]
    Up,
    /// Front camera, ball close in front.
    #[serde(rename = "front")]
    Front,
    /// Omni-directional camera, self-localization from the goal posts.
    #[serde(rename = "self")]
    SelfLocalization,
}

/// What vision made of one camera frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VisionFrame {
    /// Frame counter; a gap means frames were dropped.
    pub sequence: u64,
    /// When the exposure happened, on the backend's clock.
    pub captured_at: Timestamp,
    /// The mode the frame was processed in.
    pub mode: VisionMode,
    /// The ball, or `None` when nothing orange was found.
    pub ball: Option<BallSeen>,
    /// In [`VisionMode::SelfLocalization`]: the fix, or why there is none.
    pub localization: Option<LocalizationReport>,
    /// The pose tracker's answer on this frame (every frame, in every mode),
    /// or `None` from a vision without a tracker (the stand-in, a blind camera).
    pub tracked: Option<TrackedPose>,
}
