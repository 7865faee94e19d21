//! The omni-directional (catadioptric) camera as the goalkeeper sees through it.
//!
//! - [`Calibration`]: image size, optical centre, mirroring, a monotonic radial table
//!   (image radius ρ ↔ floor distance D), the single viewpoint height h_v, and the
//!   annulus between the robot's own body and the mirror rim. Conversions pixel ↔
//!   robot-frame floor point, and the height model D_eq = D·h_v/(h_v − z).
//! - [`CameraCalibration`]: one camera's whole calibration file, the geometry and
//!   an optional `[colours]` table.
//! - [`ColourTable`]: colour classes through a 32³ lookup table, built from thresholds
//!   in HSV, which tolerate changes of brightness, and from [`ColourModels`]
//!   fitted at a venue.
//! - [`ClassMap`]: the class of every annulus pixel of a frame, classified once in
//!   one row-major pass and read by the detectors and the self-localizer.
//! - [`BallDetector`]: the largest orange blob's centroid as a floor position.
//! - [`RobotDetector`]: black blobs with a robot's width and height, their centres.
//! - [`EmptySpotFinder`]: the report's `emptyspot` mode, the widest sector of free
//!   field around the robot, its width and the nearest obstacle in it.
//! - [`RgbView`]: a borrowed RGB frame (no copy).
//!
//! Pure: parsing takes strings handed in by the caller; no file or camera I/O here.

mod ball;
mod blob;
mod calib;
mod camera_file;
mod classes;
mod colour;
mod colour_model;
mod emptyspot;
mod robots;
mod view;

pub use ball::{BallDetector, BallObservation};
pub use calib::{Calibration, CalibrationConfig, CalibrationError, ImagePoint};
pub use camera_file::CameraCalibration;
pub use classes::ClassMap;
pub use colour::{ColourClass, ColourTable, ColourThresholds, HueRange, hsv};
pub use colour_model::{ClassModel, ColourModels, Explanation};
pub use emptyspot::{EmptySpot, EmptySpotConfig, EmptySpotFinder};
pub use robots::{RobotDetector, RobotDetectorConfig, RobotObservation};
pub use view::{ImageSize, RgbView, SizeMismatch, ViewError};
