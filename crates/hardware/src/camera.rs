//! Cameras: frames with capture timestamps, handed over without copying.

use std::sync::Arc;
use std::time::Duration;

use image::RgbImage;
use serde::{Deserialize, Serialize};

use crate::{HardwareError, Timestamp};

/// Which of the robot's cameras.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraId {
    /// The omni-directional catadioptric camera on top (camera under a mirror).
    Omni,
    /// The front camera, looking along the robot's +x axis.
    Front,
}

/// One captured frame.
///
/// The pixels are behind an [`Arc`]: a capture thread hands the frame to the
/// control loop (and the recorder) by bumping a reference count, never by copying
/// 640 × 480 × 3 bytes.
#[derive(Clone, Debug)]
pub struct CameraFrame {
    /// Which camera took it.
    pub camera: CameraId,
    /// The pixels, row-major RGB.
    pub image: Arc<RgbImage>,
    /// When the exposure happened (as close to it as the backend knows), on the
    /// backend's [`Clock`](crate::Clock).
    pub captured_at: Timestamp,
    /// Frame counter of this camera; a gap means frames were dropped.
    pub sequence: u64,
}

/// A camera. One instance per physical camera (omni, front), so each can run in
/// its own capture thread and fail without taking the other down.
pub trait Camera: Send {
    /// Which camera this is.
    fn id(&self) -> CameraId;

    /// Blocks until the next frame newer than the last one returned, or `timeout`.
    ///
    /// # Errors
    /// [`HardwareError::Timeout`] when no frame arrived in time; any device failure.
    fn next_frame(&mut self, timeout: Duration) -> Result<CameraFrame, HardwareError>;
}
