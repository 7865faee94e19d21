//! The manifest: one CSV row per frame.

use std::io::{Read, Write};

use field::{Pose2, World};
use serde::{Deserialize, Serialize};

/// One frame of a set. Poses are world-frame (metres, radians); the optional
/// groups are all empty or all given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestRow {
    /// Frame number.
    pub frame: u64,
    /// Capture time, seconds.
    pub time_s: f64,
    /// PNG file, relative to the set's directory.
    pub file: String,
    /// Odometry x, metres.
    pub odom_x_m: Option<f64>,
    /// Odometry y, metres.
    pub odom_y_m: Option<f64>,
    /// Odometry heading, radians.
    pub odom_heading_rad: Option<f64>,
    /// Whether odometry is trusted (gates the result).
    pub odom_trusted: Option<bool>,
    /// Ground-truth x, metres.
    pub truth_x_m: Option<f64>,
    /// Ground-truth y, metres.
    pub truth_y_m: Option<f64>,
    /// Ground-truth heading, radians.
    pub truth_heading_rad: Option<f64>,
    /// Other robots in the scene, when known (rendered sets).
    pub occluders: Option<u32>,
}

impl ManifestRow {
    /// The row of a rendered frame: its ground truth always known, its
    /// odometry pose (and whether it is trusted) when one is written, and the
    /// `occluders` other robots in its scene.
    #[must_use]
    pub fn rendered(
        frame: u64,
        time_s: f64,
        file: String,
        truth: Pose2<World>,
        odometry: Option<(Pose2<World>, bool)>,
        occluders: u32,
    ) -> Self {
        let odom = odometry.map(|(p, _)| p);
        Self {
            frame,
            time_s,
            file,
            odom_x_m: odom.map(|p| p.position.x),
            odom_y_m: odom.map(|p| p.position.y),
            odom_heading_rad: odom.map(|p| p.heading()),
            odom_trusted: odometry.map(|(_, trusted)| trusted),
            truth_x_m: Some(truth.position.x),
            truth_y_m: Some(truth.position.y),
            truth_heading_rad: Some(truth.heading()),
            occluders: Some(occluders),
        }
    }
}

/// A frame entry, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Line in the manifest, from 1.
    pub line: u64,
    /// Frame number.
    pub frame: u64,
    /// Capture time, seconds.
    pub time_s: f64,
    /// PNG file, relative to the set's directory.
    pub file: String,
    /// Odometry pose and whether it is trusted.
    pub odometry: Option<(Pose2<World>, bool)>,
    /// Ground truth.
    pub truth: Option<Pose2<World>>,
    /// Other robots in the scene, when known.
    pub occluders: Option<u32>,
}

/// A manifest that cannot be read; every variant names the line.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// CSV syntax or a field of the wrong type.
    #[error("manifest line {line}: {source}")]
    Csv {
        /// Line, from 1.
        line: u64,
        /// The parser's complaint.
        source: csv::Error,
    },
    /// A value that is not usable.
    #[error("manifest line {line}: {reason}")]
    Invalid {
        /// Line, from 1.
        line: u64,
        /// What is wrong.
        reason: String,
    },
}

fn pose(
    line: u64,
    what: &str,
    x: Option<f64>,
    y: Option<f64>,
    h: Option<f64>,
) -> Result<Option<Pose2<World>>, ManifestError> {
    match (x, y, h) {
        (None, None, None) => Ok(None),
        (Some(x), Some(y), Some(h)) if x.is_finite() && y.is_finite() && h.is_finite() => {
            Ok(Some(Pose2::from_xy_heading(x, y, h)))
        }
        (Some(_), Some(_), Some(_)) => Err(ManifestError::Invalid {
            line,
            reason: format!("{what} pose is not finite"),
        }),
        _ => Err(ManifestError::Invalid {
            line,
            reason: format!("{what} pose needs all of x, y and heading"),
        }),
    }
}

/// Reads and checks a manifest.
pub fn read(input: impl Read) -> Result<Vec<Entry>, ManifestError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let headers = reader
        .headers()
        .map_err(|source| ManifestError::Csv { line: 1, source })?
        .clone();
    let mut entries = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|source| ManifestError::Csv {
            line: source.position().map_or(0, csv::Position::line),
            source,
        })?;
        let line = record.position().map_or(0, csv::Position::line);
        let row: ManifestRow = record
            .deserialize(Some(&headers))
            .map_err(|source| ManifestError::Csv { line, source })?;
        if !row.time_s.is_finite() {
            return Err(ManifestError::Invalid {
                line,
                reason: "time_s is not finite".into(),
            });
        }
        if row.file.is_empty() {
            return Err(ManifestError::Invalid {
                line,
                reason: "file is empty".into(),
            });
        }
        let odometry = pose(
            line,
            "odometry",
            row.odom_x_m,
            row.odom_y_m,
            row.odom_heading_rad,
        )?
        .map(|p| (p, row.odom_trusted.unwrap_or(false)));
        let truth = pose(
            line,
            "truth",
            row.truth_x_m,
            row.truth_y_m,
            row.truth_heading_rad,
        )?;
        entries.push(Entry {
            line,
            frame: row.frame,
            time_s: row.time_s,
            file: row.file,
            odometry,
            truth,
            occluders: row.occluders,
        });
    }
    Ok(entries)
}

/// Writes a manifest.
pub fn write(output: impl Write, rows: &[ManifestRow]) -> Result<(), csv::Error> {
    let mut writer = csv::Writer::from_writer(output);
    for row in rows {
        writer.serialize(row)?;
    }
    writer.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "frame,time_s,file,odom_x_m,odom_y_m,odom_heading_rad,odom_trusted,truth_x_m,truth_y_m,truth_heading_rad,occluders\n";

    #[test]
    fn round_trip_and_optional_groups() {
        let rows = vec![
            ManifestRow {
                frame: 0,
                time_s: 0.0,
                file: "f0.png".into(),
                odom_x_m: Some(-4.0),
                odom_y_m: Some(0.5),
                odom_heading_rad: Some(0.1),
                odom_trusted: Some(true),
                truth_x_m: Some(-4.0),
                truth_y_m: Some(0.4),
                truth_heading_rad: Some(0.2),
                occluders: Some(2),
            },
            ManifestRow {
                frame: 1,
                time_s: 0.04,
                file: "f1.png".into(),
                odom_x_m: None,
                odom_y_m: None,
                odom_heading_rad: None,
                odom_trusted: None,
                truth_x_m: None,
                truth_y_m: None,
                truth_heading_rad: None,
                occluders: None,
            },
        ];
        let mut buf = Vec::new();
        write(&mut buf, &rows).unwrap();
        let entries = read(buf.as_slice()).unwrap();
        assert_eq!(entries.len(), 2);
        assert_eq!(entries[0].line, 2);
        assert!(entries[0].odometry.unwrap().1);
        assert!(entries[1].truth.is_none());
        assert_eq!(entries[0].occluders, Some(2));
    }

    #[test]
    fn errors_name_the_line() {
        let text = format!("{HEADER}0,0.0,a.png,,,,,1,2,3,\n1,0.1,b.png,1,,,,,,,\n");
        let e = read(text.as_bytes()).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("odometry"), "{e}");
        let text = format!("{HEADER}0,zero,a.png,,,,,,,,\n");
        let e = read(text.as_bytes()).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
        let text = format!("{HEADER}0,0.0,a.png,,,,,nan,1,1,\n");
        assert!(
            read(text.as_bytes())
                .unwrap_err()
                .to_string()
                .contains("not finite")
        );
    }
}
