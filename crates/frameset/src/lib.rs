//! Sets of omni-camera frames, recorded on a robot or rendered, and their
//! playback as a camera.
//!
//! A set is a directory holding (see docs/vision.md):
//! - `calibration.toml`: the camera calibration ([`omnivision::CalibrationConfig`]);
//! - `colours.toml` (optional): colour thresholds ([`omnivision::ColourThresholds`]),
//!   unless `calibration.toml` has them as its `[colours]` table (a whole camera
//!   file, [`omnivision::CameraCalibration`]);
//! - `field.toml` (optional): the field ([`field::FieldConfig`]), else the 2002 field;
//! - `manifest.csv`: one row per frame ([`manifest::ManifestRow`]);
//! - the frames, 8-bit RGB PNG.
//!
//! A front-camera set ([`FrontSet`]) has the same manifest and frames, and
//! the front camera's calibration in `front.toml` (`pinhole::PinholeConfig`;
//! optional: the Philips 740K by default).
//!
//! [`SetCamera`] plays a set as a [`hardware::Camera`] at the pace of the
//! manifest's `time_s`, so a whole robot program can run on recorded frames.

mod camera;
pub mod dataset;
mod front;
pub mod manifest;

pub use camera::{Ending, SetCamera};
pub use dataset::{Dataset, DatasetError, FrameError, FrameSource, read_camera_file};
pub use front::FrontSet;
