//! Loading a set: calibration, optional colours and field, manifest, frames.

use std::path::{Path, PathBuf};

use field::{Field, FieldConfig};
use image::{DynamicImage, RgbImage};
use omnivision::{
    Calibration, CalibrationError, CameraCalibration, ColourThresholds, ImageSize, RgbView,
    SizeMismatch,
};

use crate::manifest::{self, Entry, ManifestError};

/// A loaded set.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// The directory.
    pub dir: PathBuf,
    /// Camera calibration.
    pub calibration: Calibration,
    /// Colour thresholds.
    pub colours: ColourThresholds,
    /// Field.
    pub field: Field,
    /// Frames.
    pub entries: Vec<Entry>,
}

/// A set that cannot be used; each names its file and, where known, the line.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// A file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The calibration is invalid.
    #[error("{path}{}: {source}", line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Calibration {
        /// The file.
        path: PathBuf,
        /// The line of the offending setting, when it can be found.
        line: Option<usize>,
        /// Why (boxed: the TOML error is large).
        source: Box<CalibrationError>,
    },
    /// Colours in both `calibration.toml`'s `[colours]` table and `colours.toml`.
    #[error("{path}: colours are given twice, in its [colours] table and in {other}; keep one")]
    ColoursTwice {
        /// The calibration file.
        path: PathBuf,
        /// The colours file.
        other: PathBuf,
    },
    /// The colour thresholds or field description are invalid.
    #[error("{path}: {message}")]
    Config {
        /// The file.
        path: PathBuf,
        /// Why (the TOML parser names the line).
        message: String,
    },
    /// The manifest is invalid.
    #[error("{path}: {source}")]
    Manifest {
        /// The file.
        path: PathBuf,
        /// Why, with the line.
        source: ManifestError,
    },
}

/// A frame that cannot be localized; the run goes on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// The file does not exist or cannot be read.
    #[error("missing frame {0}")]
    Missing(String),
    /// The file does not decode.
    #[error("corrupt frame {0}: {1}")]
    Corrupt(String, String),
    /// A grey-scale frame: no colours to classify.
    #[error("grey-scale frame {0}")]
    Greyscale(String),
    /// Not 8-bit RGB.
    #[error("frame {0} is not 8-bit RGB")]
    NotRgb8(String),
    /// Not the calibrated size.
    #[error("frame {file}: {size}")]
    WrongSize {
        /// The file.
        file: String,
        /// Its size and the calibration's.
        size: omnivision::SizeMismatch,
    },
}

pub(crate) fn read(path: &Path) -> Result<String, DatasetError> {
    std::fs::read_to_string(path).map_err(|source| DatasetError::Io {
        path: path.to_owned(),
        source,
    })
}

/// The line of `text` that sets `name` (for errors that carry only the name).
fn line_of(text: &str, name: &str) -> Option<usize> {
    text.lines()
        .position(|l| l.trim_start().starts_with(name) && l.contains('='))
        .map(|i| i + 1)
}

/// The set's field: its `field.toml` (a `field::FieldConfig`), else the 2002
/// field.
///
/// # Errors
/// A `field.toml` that cannot be read or is not a field.
pub fn read_field(dir: &Path) -> Result<Field, DatasetError> {
    let field_path = dir.join("field.toml");
    if field_path.exists() {
        Field::from_toml_str(&read(&field_path)?).map_err(|e| DatasetError::Config {
            path: field_path.clone(),
            message: e.to_string(),
        })
    } else {
        Field::new(FieldConfig::msl_2002()).map_err(|e| DatasetError::Config {
            path: field_path.clone(),
            message: e.to_string(),
        })
    }
}

/// Reads the manifest of the set in `dir`, naming the file.
pub(crate) fn read_manifest(dir: &Path) -> Result<Vec<Entry>, DatasetError> {
    let manifest_path = dir.join("manifest.csv");
    manifest::read(read(&manifest_path)?.as_bytes()).map_err(|source| DatasetError::Manifest {
        path: manifest_path.clone(),
        source,
    })
}

/// Reads a camera file (geometry and optional `[colours]`), naming the file and
/// the offending line.
pub fn read_camera_file(path: &Path) -> Result<CameraCalibration, DatasetError> {
    let text = read(path)?;
    CameraCalibration::from_toml_str(&text).map_err(|source| {
        let line = match &source {
            CalibrationError::Bound(b) => line_of(&text, b.name),
            // `colours.green.from_deg`: the key is the last part.
            CalibrationError::Colours(e) => {
                line_of(&text, e.name.rsplit('.').next().unwrap_or(e.name))
            }
            // These name their line themselves.
            CalibrationError::TableNotFinite { .. }
            | CalibrationError::TableNotMonotonic { .. } => None,
            CalibrationError::TableTooShort(_) => line_of(&text, "radial_table"),
            CalibrationError::Toml(_) | CalibrationError::ColoursNotRead => None,
        };
        DatasetError::Calibration {
            path: path.to_owned(),
            line,
            source: Box::new(source),
        }
    })
}

impl Dataset {
    /// Loads the set in `dir`.
    pub fn load(dir: &Path) -> Result<Self, DatasetError> {
        Self::load_with(dir, None)
    }

    /// Loads the set in `dir` with the camera file `calibration` instead of
    /// its own `calibration.toml` (when given): its geometry, and its
    /// `[colours]` when it has them (else the set's colours).
    pub fn load_with(dir: &Path, calibration: Option<&Path>) -> Result<Self, DatasetError> {
        let cal_path = dir.join("calibration.toml");
        let own = read_camera_file(&cal_path)?;
        let colours_path = dir.join("colours.toml");
        let colours = if colours_path.exists() {
            if own.colours.is_some() {
                return Err(DatasetError::ColoursTwice {
                    path: cal_path,
                    other: colours_path,
                });
            }
            let t: ColourThresholds =
                toml::from_str(&read(&colours_path)?).map_err(|e| DatasetError::Config {
                    path: colours_path.clone(),
                    message: e.to_string(),
                })?;
            t.validate().map_err(|e| DatasetError::Config {
                path: colours_path.clone(),
                message: e.to_string(),
            })?;
            t
        } else {
            own.colours_or(ColourThresholds::default())
        };
        let (calibration, colours): (Calibration, ColourThresholds) = match calibration {
            Some(path) => {
                let given = read_camera_file(path)?;
                let colours = given.colours_or(colours);
                (given.geometry, colours)
            }
            None => (own.geometry, colours),
        };
        let field = read_field(dir)?;
        let entries = read_manifest(dir)?;
        Ok(Self {
            dir: dir.to_owned(),
            calibration,
            colours,
            field,
            entries,
        })
    }

    /// Decodes one frame, checking it is 8-bit RGB of the calibrated size.
    pub fn load_frame(&self, entry: &Entry) -> Result<RgbImage, FrameError> {
        decode_frame(&self.dir, entry, self.calibration.size())
    }
}

/// A set of frames a [`crate::SetCamera`] plays: its directory, its
/// manifest's entries, and how one frame is decoded.
pub trait FrameSource: Send {
    /// The set's directory.
    fn dir(&self) -> &Path;
    /// Its frames, in manifest order.
    fn entries(&self) -> &[Entry];
    /// Decodes one frame.
    ///
    /// # Errors
    /// The frame is missing, corrupt, not 8-bit RGB or of another size.
    fn load_frame(&self, entry: &Entry) -> Result<RgbImage, FrameError>;
}

impl FrameSource for Dataset {
    fn dir(&self) -> &Path {
        &self.dir
    }

    fn entries(&self) -> &[Entry] {
        &self.entries
    }

    fn load_frame(&self, entry: &Entry) -> Result<RgbImage, FrameError> {
        Self::load_frame(self, entry)
    }
}

/// Reads `entry`'s file in `dir`, checking it is 8-bit RGB of size `want`.
pub(crate) fn decode_frame(
    dir: &Path,
    entry: &Entry,
    want: ImageSize,
) -> Result<RgbImage, FrameError> {
    let path = dir.join(&entry.file);
    let bytes = std::fs::read(&path).map_err(|_| FrameError::Missing(entry.file.clone()))?;
    let decoded = image::load_from_memory(&bytes)
        .map_err(|e| FrameError::Corrupt(entry.file.clone(), e.to_string()))?;
    let rgb = match decoded {
        DynamicImage::ImageRgb8(img) => img,
        DynamicImage::ImageRgba8(_) => decoded.to_rgb8(),
        DynamicImage::ImageLuma8(_)
        | DynamicImage::ImageLumaA8(_)
        | DynamicImage::ImageLuma16(_)
        | DynamicImage::ImageLumaA16(_) => {
            return Err(FrameError::Greyscale(entry.file.clone()));
        }
        _ => return Err(FrameError::NotRgb8(entry.file.clone())),
    };
    let got = RgbView::from(&rgb).size();
    if got != want {
        return Err(FrameError::WrongSize {
            file: entry.file.clone(),
            size: SizeMismatch { got, want },
        });
    }
    Ok(rgb)
}
