//! Replay of the self-localizer over a recorded or rendered set of frames, and
//! the generator of rendered test sets.
//!
//! A set is a directory holding (see docs/vision.md):
//! - `calibration.toml`: the camera calibration ([`omnivision::CalibrationConfig`]);
//! - `colours.toml` (optional): colour thresholds ([`omnivision::ColourThresholds`]);
//! - `field.toml` (optional): the field ([`field::FieldConfig`]), else the 2002 field;
//! - `manifest.csv`: one row per frame ([`manifest::ManifestRow`]);
//! - the frames, 8-bit RGB PNG.

pub mod dataset;
pub mod debug;
pub mod manifest;
pub mod region;
pub mod report;
pub mod testset;
