//! The front camera beside the omni vision: `front_camera` on the real robot
//! (a V4L2 device or a set of front frames), `sim.camera.front` on the
//! simulated robot with rendered vision. Either way `frontvision` measures its
//! frames and serves `VisionMode::Front` from them (docs/robot.md "The front
//! camera's frames and its ball detector").

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, Result};
use frameset::{Ending, FrontSet, SetCamera};
use frontvision::{FrontBallDetector, WithFrontCamera};
use hardware::{Camera, CameraId, Clock};
use omnivision::ColourThresholds;
use perception::Vision;
use pinhole::{Pinhole, PinholeConfig};

use crate::config::{CameraSpec, Config};

/// The front camera's calibration: `front_camera_calibration` (a pinhole
/// TOML file) when set, else `default`.
///
/// # Errors
/// The file cannot be read or is no valid calibration (named with the file).
pub fn calibration(c: &Config, default: PinholeConfig) -> Result<Pinhole> {
    match &c.robot.front_camera_calibration {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("front_camera_calibration {}", path.display()))?;
            Pinhole::from_toml_str(&text)
                .with_context(|| format!("front_camera_calibration {}", path.display()))
        }
        None => Pinhole::new(default).context("front camera calibration"),
    }
}

/// `omni` with `camera`'s frames (calibrated by `pinhole`) serving
/// `VisionMode::Front`, orange by the default colour thresholds.
///
/// # Errors
/// A ball radius the detector refuses.
pub fn with_front<C: Camera + 'static>(
    c: &Config,
    omni: Box<dyn Vision>,
    camera: C,
    pinhole: Pinhole,
) -> Result<Box<dyn Vision>> {
    let detector = FrontBallDetector::new(
        pinhole,
        ColourThresholds::default(),
        c.keeper.field.config().ball_radius_m,
    )
    .context("front camera detector")?;
    Ok(Box::new(WithFrontCamera::new(omni, camera, detector)))
}

/// The real robot's `omni` vision with the front camera of `spec` on `clock`.
///
/// # Errors
/// A set or calibration that cannot be loaded, a device that cannot start,
/// or a `v4l:` camera in a build without the `v4l2` feature.
pub fn front_vision(
    c: &Config,
    spec: &CameraSpec,
    omni: Box<dyn Vision>,
    clock: Arc<dyn Clock>,
) -> Result<Box<dyn Vision>> {
    match spec {
        CameraSpec::Frames(dir) => {
            let given = match c.robot.front_camera_calibration {
                Some(_) => Some(calibration(c, PinholeConfig::philips_740k())?),
                None => None,
            };
            let set = FrontSet::load(dir, given)
                .with_context(|| format!("front_camera frames:{}", dir.display()))?;
            let pinhole = set.calibration;
            let camera = SetCamera::new(set, CameraId::Front, clock, Ending::Loop)
                .with_context(|| format!("front_camera frames:{}", dir.display()))?;
            with_front(c, omni, camera, pinhole)
        }
        CameraSpec::V4l2(path) => v4l2(c, path, omni, clock),
    }
}

#[cfg(feature = "v4l2")]
fn v4l2(
    c: &Config,
    path: &Path,
    omni: Box<dyn Vision>,
    clock: Arc<dyn Clock>,
) -> Result<Box<dyn Vision>> {
    use std::time::Duration;

    use v4l2camera::{CameraSettings, CaptureCamera, PixelFormat, StreamFormat, V4l2Device};
    let pinhole = calibration(c, PinholeConfig::philips_740k())?;
    let want = StreamFormat {
        format: PixelFormat::Yuyv,
        width: pinhole.config().width_px,
        height: pinhole.config().height_px,
    };
    let device = V4l2Device::new(
        path.display().to_string(),
        want,
        Duration::from_millis(c.robot.frame_timeout_ms),
    );
    let camera = CaptureCamera::spawn_with(
        device,
        CameraId::Front,
        clock,
        Duration::from_secs(1),
        CameraSettings::default(),
        None,
    )
    .context("starting the front camera thread")?;
    with_front(c, omni, camera, pinhole)
}

#[cfg(not(feature = "v4l2"))]
fn v4l2(_: &Config, path: &Path, _: Box<dyn Vision>, _: Arc<dyn Clock>) -> Result<Box<dyn Vision>> {
    anyhow::bail!(
        "front_camera v4l:{}: this build has no V4L2 support; build with `cargo build --release -p goalkeeper --features v4l2` (needs libclang, see docs/robot.md)",
        path.display()
    )
}
