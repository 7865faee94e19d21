//! Self-localization the way the robot does it: the omni frame the camera would
//! see, rendered from the true scene (`omnirender`), handed to the real goal-post
//! localizer (`selfloc`). Slower than the stand-in (one render per request), so
//! it is chosen by `sim.localization.rendered`.

use behaviour::LocalizationReport;
use field::{Field, Point2, Pose2, World};
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::{ColourTable, ColourThresholds, RgbView};
use selfloc::{Localizer, LocalizerConfig};

use crate::SimRobotError;

/// Renderer and localizer, built once per simulated robot.
pub(crate) struct RenderedLocalizer {
    field: Field,
    renderer: Renderer,
    localizer: Localizer,
    lighting: Lighting,
    seed: u64,
    frames: u64,
}

impl RenderedLocalizer {
    /// The 2002 default camera, default colour thresholds and localizer settings.
    pub(crate) fn new(field: Field, seed: u64) -> Result<Self, SimRobotError> {
        let camera = CameraModel::default_2002();
        let setup = |reason| SimRobotError::Config {
            name: "sim.localization.rendered",
            reason,
        };
        let calibration = camera
            .calibration()
            .map_err(|_| setup("the default camera has no valid calibration"))?;
        let table = ColourTable::new(ColourThresholds::default())
            .map_err(|_| setup("invalid colour thresholds"))?;
        let localizer = Localizer::new(calibration, field, table, LocalizerConfig::default())
            .map_err(|_| setup("invalid localizer configuration"))?;
        Ok(Self {
            field,
            renderer: Renderer::new(camera),
            localizer,
            lighting: Lighting::default(),
            seed,
            frames: 0,
        })
    }

    /// Renders what the robot at `truth` sees (with the ball, if given) and
    /// localizes from it; a refused frame is a failed localization.
    pub(crate) fn fix(
        &mut self,
        truth: Pose2<World>,
        ball: Option<Point2<World>>,
    ) -> LocalizationReport {
        self.frames += 1;
        let scene = Scene {
            field: self.field,
            robot: truth,
            obstacles: Vec::new(),
            ball,
        };
        let Ok(frame) = self
            .renderer
            .render(&scene, &self.lighting, self.seed ^ self.frames)
        else {
            return LocalizationReport::Failed;
        };
        match self.localizer.localize(RgbView::from(&frame), None) {
            Ok(fix) => LocalizationReport::Pose(fix.pose),
            Err(_) => LocalizationReport::Failed,
        }
    }
}
