//! The real robot's omni camera, from `robot.camera`: a V4L2 device or a set
//! of frames, with the real vision (`omnipercept`) over it.

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use frameset::{Dataset, Ending, SetCamera};
use hardware::{Camera, CameraId, Clock};
use omnipercept::{FrameVision, OmniVision};
use omnivision::{Calibration, ColourThresholds};
use perception::Vision;

use crate::config::{CameraSpec, Config};

/// The robot's omni vision (ball, tracked pose, self-localization) over
/// `camera`'s frames: what the simulated camera, a frame set and a V4L2 device
/// all run.
///
/// # Errors
/// Invalid colour thresholds.
pub fn vision_over<C: Camera + 'static>(
    c: &Config,
    camera: C,
    calibration: Calibration,
    colours: ColourThresholds,
) -> Result<Box<dyn Vision>> {
    let mut pipeline =
        FrameVision::with_defaults(calibration, c.keeper.field, colours).context("omni vision")?;
    let r = &c.robot;
    let simulated = r.backend == crate::config::BackendKind::Sim;
    if let Some(sector) = r.kicker.masked_sector(simulated, r.sim.camera.blind_sector) {
        pipeline = pipeline.with_blind_sector(sector);
    }
    Ok(Box::new(OmniVision::new(camera, pipeline)))
}

/// Vision over the configured camera on `clock`.
///
/// # Errors
/// A set or calibration that cannot be loaded, a camera that cannot start, or a
/// `v4l:` camera in a build without the `v4l2` feature.
pub fn omni_vision(
    c: &Config,
    spec: &CameraSpec,
    clock: Arc<dyn Clock>,
) -> Result<Box<dyn Vision>> {
    match spec {
        CameraSpec::Frames(dir) => {
            let set = Dataset::load_with(dir, c.robot.camera_calibration.as_deref())
                .with_context(|| format!("camera frames:{}", dir.display()))?;
            let (calibration, colours) = (set.calibration.clone(), set.colours);
            let camera = SetCamera::new(set, CameraId::Omni, clock, Ending::Loop)?;
            vision_over(c, camera, calibration, colours)
        }
        CameraSpec::V4l2(path) => v4l2(c, path, clock),
    }
}

#[cfg(feature = "v4l2")]
fn v4l2(c: &Config, path: &Path, clock: Arc<dyn Clock>) -> Result<Box<dyn Vision>> {
    use std::time::Duration;

    use v4l2camera::servo::Annulus;
    use v4l2camera::{CaptureCamera, PixelFormat, StreamFormat, V4l2Device};
    let Some(cal_path) = &c.robot.camera_calibration else {
        bail!(
            "camera v4l:{}: set camera_calibration to the camera's calibration (calibrate --out)",
            path.display()
        );
    };
    let file = frameset::read_camera_file(cal_path).context("camera_calibration")?;
    let (calibration, colours) = (
        file.geometry.clone(),
        file.colours_or(ColourThresholds::default()),
    );
    let want = StreamFormat {
        format: PixelFormat::Yuyv,
        width: calibration.width_px(),
        height: calibration.height_px(),
    };
    let device = V4l2Device::new(
        path.display().to_string(),
        want,
        Duration::from_millis(c.robot.frame_timeout_ms),
    );
    // The field lines are sought in the calibrated annulus.
    let c0 = calibration.centre();
    let annulus = Annulus {
        centre_u: c0.u,
        centre_v: c0.v,
        inner: calibration.body_radius_px(),
        outer: calibration.rim_radius_px(),
    };
    let camera = CaptureCamera::spawn_with(
        device,
        CameraId::Omni,
        clock,
        Duration::from_secs(1),
        c.robot.camera_settings.clone(),
        Some(annulus),
    )
    .context("starting the camera thread")?;
    vision_over(c, camera, calibration, colours)
}

#[cfg(not(feature = "v4l2"))]
fn v4l2(_: &Config, path: &Path, _: Arc<dyn Clock>) -> Result<Box<dyn Vision>> {
    bail!(
        "camera v4l:{}: this build has no V4L2 support; build with `cargo build --release -p goalkeeper --features v4l2` (needs libclang, see docs/robot.md)",
        path.display()
    )
}
