//! Calibrating the omni camera on the field (issue 23).
//!
//! - [`poses`]: the spots the calibration frames were taken at (`POSES.csv`).
//! - [`model`]: what the field model predicts a calibrated camera sees.
//! - [`looks`]: a provisional colour model taken from the frame itself.
//! - [`features`]: line points, goal feet and post edges found in a frame.
//! - [`fit`]: the robust fit of centre, rotation, radial table and poses.
//! - [`colours`]: the colour thresholds from the pixels the fitted model predicts.
//! - [`calibrate`]: the whole calibration, with its named errors.

pub mod calibrate;
pub mod colours;
pub mod features;
pub mod fit;
pub mod looks;
pub mod model;
pub mod poses;

pub use calibrate::{CalibrateError, GeometryFit, RimCircle, Shot, Step, calibrate, fit_geometry};
pub use colours::{ClassFit, ColourFit};
