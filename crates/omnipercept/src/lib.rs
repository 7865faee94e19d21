//! Omni-camera perception for the control cycle.
//!
//! [`OmniVision`] turns each frame of a [`hardware::Camera`] into a
//! [`messages::VisionFrame`]: the ball (largest orange blob, `omnivision`) and
//! the other robots (black blobs of a robot's size) in the robot frame, and —
//! when the behaviour asked for `self` mode — a goal-post self-localization
//! (`selfloc`). The frame is borrowed, never copied; the
//! localizer's buffers are reused from frame to frame.

use std::time::Duration;

use field::Field;
use hardware::{Camera, HardwareError};
use image::RgbImage;
use messages::{BallSeen, LocalizationReport, OpponentsSeen, VisionFrame, VisionMode};
use omnivision::{
    BallDetector, Calibration, ColourTable, ColourThresholds, RgbView, RobotDetector,
    RobotDetectorConfig,
};
use perception::Vision;
use selfloc::{Localizer, LocalizerConfig};

/// The vision pipeline could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The colour thresholds are invalid.
    #[error("colour thresholds: {0}")]
    Colours(#[from] omnivision::ThresholdError),
    /// The localizer's settings are invalid.
    #[error("self-localizer: {0}")]
    Localizer(#[from] selfloc::ConfigError),
    /// The robot detector's settings are invalid.
    #[error("{0}")]
    Robots(#[from] omnivision::RobotConfigError),
}

/// What one frame showed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameResult {
    /// The ball, robot frame.
    pub ball: Option<BallSeen>,
    /// Other robots' centres, robot frame, nearest first.
    pub opponents: OpponentsSeen,
    /// In `self` mode: the fix, or `Failed`.
    pub localization: Option<LocalizationReport>,
}

/// Smallest orange blob taken for the ball, pixels.
const MIN_BALL_PIXELS: u32 = 6;

/// Ball and robot detection and self-localization on one omni frame.
pub struct FrameVision {
    ball: BallDetector,
    robots: RobotDetector,
    localizer: Localizer,
}

impl FrameVision {
    /// The pipeline for a calibrated camera on `field`.
    pub fn new(
        calibration: Calibration,
        field: Field,
        colours: ColourThresholds,
        config: LocalizerConfig,
    ) -> Result<Self, SetupError> {
        let table = ColourTable::new(colours)?;
        let ball = BallDetector::new(
            calibration.clone(),
            table.clone(),
            field.config().ball_radius_m,
            MIN_BALL_PIXELS,
        );
        let robots = RobotDetector::new(
            calibration.clone(),
            table.clone(),
            RobotDetectorConfig::default(),
        )?;
        let localizer = Localizer::new(calibration, field, table, config)?;
        Ok(Self {
            ball,
            robots,
            localizer,
        })
    }

    /// The ball, the robots, and in `self` mode a localization (a refused frame
    /// is `Failed`).
    pub fn process(&mut self, frame: &RgbImage, mode: VisionMode) -> FrameResult {
        let view = RgbView::from(frame);
        let ball = self.ball.detect(view).map(|b| BallSeen {
            position: b.position,
            velocity_mps: None,
        });
        let mut opponents = OpponentsSeen::default();
        for r in self.robots.detect(view) {
            if !opponents.push(r.centre) {
                break;
            }
        }
        let localization = (mode == VisionMode::SelfLocalization).then(|| {
            match self.localizer.localize(view, None) {
                Ok(fix) => LocalizationReport::Pose(fix.pose),
                Err(_) => LocalizationReport::Failed,
            }
        });
        FrameResult {
            ball,
            opponents,
            localization,
        }
    }
}

/// [`perception::Vision`] over a camera.
pub struct OmniVision<C: Camera> {
    camera: C,
    vision: FrameVision,
}

impl<C: Camera> OmniVision<C> {
    /// Vision on `camera`'s frames.
    pub fn new(camera: C, vision: FrameVision) -> Self {
        Self { camera, vision }
    }
}

impl<C: Camera> Vision for OmniVision<C> {
    fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        let frame = self.camera.next_frame(timeout)?;
        let seen = self.vision.process(&frame.image, mode);
        Ok(VisionFrame {
            sequence: frame.sequence,
            captured_at: frame.captured_at,
            mode,
            ball: seen.ball,
            localization: seen.localization,
            opponents: seen.opponents,
        })
    }
}
