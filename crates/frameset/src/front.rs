//! Sets of front-camera frames: the same manifest and PNGs as an omni set,
//! with the front camera's own calibration (`front.toml`, a
//! `pinhole::PinholeConfig`) instead of `calibration.toml`.

use std::path::{Path, PathBuf};

use image::RgbImage;
use omnivision::ImageSize;
use pinhole::{Pinhole, PinholeConfig};

use crate::dataset::{DatasetError, FrameError, FrameSource, decode_frame, read, read_manifest};
use crate::manifest::Entry;

/// A loaded set of front frames.
#[derive(Clone, Debug)]
pub struct FrontSet {
    /// The directory.
    pub dir: PathBuf,
    /// The front camera's calibration.
    pub calibration: Pinhole,
    /// Frames.
    pub entries: Vec<Entry>,
}

impl FrontSet {
    /// Loads the set in `dir`: its `manifest.csv` and frames, calibrated by
    /// `calibration` when given, else by the set's own `front.toml`, else as
    /// the report's Philips 740K (`PinholeConfig::philips_740k`).
    ///
    /// # Errors
    /// A manifest or `front.toml` that cannot be read or is invalid, named.
    pub fn load(dir: &Path, calibration: Option<Pinhole>) -> Result<Self, DatasetError> {
        let own = dir.join("front.toml");
        let calibration = match calibration {
            Some(c) => c,
            None if own.exists() => {
                Pinhole::from_toml_str(&read(&own)?).map_err(|e| DatasetError::Config {
                    path: own.clone(),
                    message: e.to_string(),
                })?
            }
            None => {
                Pinhole::new(PinholeConfig::philips_740k()).map_err(|e| DatasetError::Config {
                    path: own.clone(),
                    message: e.to_string(),
                })?
            }
        };
        Ok(Self {
            dir: dir.to_owned(),
            calibration,
            entries: read_manifest(dir)?,
        })
    }
}

impl FrameSource for FrontSet {
    fn dir(&self) -> &Path {
        &self.dir
    }

    fn entries(&self) -> &[Entry] {
        &self.entries
    }

    fn load_frame(&self, entry: &Entry) -> Result<RgbImage, FrameError> {
        let c = self.calibration.config();
        let size = ImageSize {
            width: c.width_px,
            height: c.height_px,
        };
        decode_frame(&self.dir, entry, size)
    }
}
