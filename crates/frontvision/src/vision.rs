//! The robot's vision with its second camera: the omni vision for every frame
//! (it paces the loop and tracks the pose), and in [`VisionMode::Front`] the
//! ball from the front camera's frame taken with it.

use std::time::Duration;

use hardware::{Camera, CameraFrame, HardwareError, Timestamp};
use messages::{BallSeen, VisionFrame, VisionMode};
use omnivision::RgbView;
use perception::{OdometryNews, Vision};
use tracing::{info, warn};

use crate::ball::{FrontBall, FrontBallDetector};

/// What the front camera saw in one frame: the ball, robot frame, at the
/// frame's capture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontSighting {
    /// When the exposure happened, on the camera's clock.
    pub captured_at: Timestamp,
    /// The front camera's frame counter.
    pub sequence: u64,
    /// The ball, or `None` when no orange blob was found.
    pub ball: Option<FrontBall>,
}

impl FrontBallDetector {
    /// The ball on a captured frame, with the frame's capture time.
    pub fn sight(&mut self, frame: &CameraFrame) -> FrontSighting {
        FrontSighting {
            captured_at: frame.captured_at,
            sequence: frame.sequence,
            ball: self.detect(RgbView::from(&*frame.image)),
        }
    }
}

/// The longest the loop waits for the front camera's frame after the omni
/// camera's (a free-running 30 Hz camera has a new one within 33 ms).
pub const FRONT_WAIT: Duration = Duration::from_millis(40);

/// A front frame whose capture is further than this from the omni frame's
/// is not taken for it (two unsynchronised 30 Hz cameras are at most one
/// period apart; a simulated pair has the same instant).
pub const MAX_SKEW: Duration = Duration::from_millis(40);

/// The omni vision and the front camera: in [`VisionMode::Front`] the ball of
/// each frame is the front camera's (none when it sees none, as the shot
/// experiments' `sim::Sensor` has it); everything else (the tracked pose,
/// opponents, the free sector, the capture time) is the omni frame's.
pub struct WithFrontCamera<C: Camera> {
    omni: Box<dyn Vision>,
    front: C,
    detector: FrontBallDetector,
    /// Front frames failed in a row (logged when the outage starts and ends).
    failures: u64,
}

impl<C: Camera> WithFrontCamera<C> {
    /// `omni` with `front`'s frames measured by `detector`.
    pub fn new(omni: Box<dyn Vision>, front: C, detector: FrontBallDetector) -> Self {
        Self {
            omni,
            front,
            detector,
            failures: 0,
        }
    }

    /// The front camera's ball for an omni frame captured at `omni_capture`.
    fn front_ball(&mut self, omni_capture: Timestamp, timeout: Duration) -> Option<BallSeen> {
        match self.front.next_frame(timeout.min(FRONT_WAIT)) {
            Ok(frame) => {
                if self.failures > 0 {
                    info!(
                        failed = self.failures,
                        "front camera back after {} failed frames", self.failures
                    );
                    self.failures = 0;
                }
                let skew = frame
                    .captured_at
                    .saturating_since(omni_capture)
                    .max(omni_capture.saturating_since(frame.captured_at));
                if skew > MAX_SKEW {
                    return None;
                }
                self.detector.sight(&frame).ball.map(|b| BallSeen {
                    position: b.position,
                    velocity_mps: None,
                })
            }
            Err(e) => {
                if self.failures == 0 {
                    warn!(error = %e, "front camera: no frame; front-mode frames have no ball until it is back");
                }
                self.failures += 1;
                None
            }
        }
    }
}

impl<C: Camera> Vision for WithFrontCamera<C> {
    fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        let mut frame = self.omni.next_frame(mode, timeout)?;
        if mode == VisionMode::Front {
            frame.ball = self.front_ball(frame.captured_at, timeout);
        }
        Ok(frame)
    }

    fn odometry(&mut self, news: OdometryNews) {
        self.omni.odometry(news);
    }
}
