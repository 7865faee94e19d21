//! Omni-camera perception for the control cycle.
//!
//! [`OmniVision`] turns each frame of a [`hardware::Camera`] into a
//! [`messages::VisionFrame`]: the ball (largest orange blob, `omnivision`) in the
//! robot frame, and — when the behaviour asked for `self` mode — a goal-post
//! self-localization (`selfloc`). The frame is borrowed, never copied; the
//! localizer's buffers are reused from frame to frame.

use std::time::Duration;

use field::Field;
use hardware::{Camera, HardwareError};
use image::RgbImage;
use messages::{BallSeen, VisionFrame};
use messages::{LocalizationReport, VisionMode};
use omnivision::{BallDetector, Calibration, ColourTable, ColourThresholds, RgbView};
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
}

/// Smallest orange blob taken for the ball, pixels.
const MIN_BALL_PIXELS: u32 = 6;

/// Ball detection and self-localization on one omni frame.
pub struct FrameVision {
    ball: BallDetector,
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
        let localizer = Localizer::new(calibration, field, table, config)?;
        Ok(Self { ball, localizer })
    }

    /// The ball, and in `self` mode a localization (a refused frame is `Failed`).
    pub fn process(
        &mut self,
        frame: &RgbImage,
        mode: VisionMode,
    ) -> (Option<BallSeen>, Option<LocalizationReport>) {
        let view = RgbView::from(frame);
        let ball = self.ball.detect(view).map(|b| BallSeen {
            position: b.position,
            velocity_mps: None,
        });
        let localization = (mode == VisionMode::SelfLocalization).then(|| {
            match self.localizer.localize(view, None) {
                Ok(fix) => LocalizationReport::Pose(fix.pose),
                Err(_) => LocalizationReport::Failed,
            }
        });
        (ball, localization)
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
        let (ball, localization) = self.vision.process(&frame.image, mode);
        Ok(VisionFrame {
            sequence: frame.sequence,
            captured_at: frame.captured_at,
            mode,
            ball,
            localization,
        })
    }
}
