//! The spots the calibration frames were taken at (`POSES.csv`): columns
//! `file,x_m,y_m,heading_rad` in the world frame (as a set's manifest), and
//! optionally `ball_x_m,ball_y_m` where a ball was placed for the colours.

use std::io::{Read, Write};

use field::{Point2, Pose2, World};
use serde::{Deserialize, Serialize};

/// A marked spot of the procedure: where the robot stands and where the ball
/// is laid beside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarkedSpot {
    /// The robot's pose on the spot, world frame.
    pub pose: Pose2<World>,
    /// Where the ball lies, world frame.
    pub ball: Point2<World>,
}

/// The marked spots a calibration is taken at, in order (use the first 3–5):
/// the goal area's front line at its middle, the goal area's two front
/// corners, the centre spot, the centre circle where the halfway line crosses
/// it. Field lines then cross the view at every distance up to 4 m, both own
/// posts are seen from the first three, and those three are not symmetric
/// across the field's long axis (so the mirroring is decided). Headings vary
/// so the camera's rotation is averaged over the placing errors; the ball lies
/// 1–1.5 m from the robot on the carpet.
#[must_use]
pub fn marked_spots(field: &field::Field) -> [MarkedSpot; 5] {
    let c = field.config();
    let front = -field.half_length_m() + c.goal_area.depth_m;
    let corner = c.goal_area.width_m / 2.0;
    // (x, y, heading, ball distance, ball bearing from the robot)
    let spots = [
        (front, 0.0, 0.0, 1.2, 0.6),
        (front, corner, -1.2, 1.0, -0.5),
        (front, -corner, 0.9, 1.5, 2.4),
        (0.0, 0.0, 2.6, 1.3, -2.0),
        (0.0, c.centre_circle_radius_m, -1.9, 1.1, 1.0),
    ];
    spots.map(|(x, y, heading, d, bearing): (f64, f64, f64, f64, f64)| {
        let pose = Pose2::from_xy_heading(x, y, heading);
        MarkedSpot {
            pose,
            ball: pose
                .robot_to_frame()
                .point(Point2::new(d * bearing.cos(), d * bearing.sin())),
        }
    })
}

/// One row of `POSES.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseRow {
    /// The frame's file, as in the set's manifest. Required.
    pub file: String,
    /// Where the robot was placed, world x, metres. Required.
    pub x_m: f64,
    /// World y, metres. Required.
    pub y_m: f64,
    /// Heading, radians. Required.
    pub heading_rad: f64,
    /// Where a ball was placed, world x, metres (empty: no ball). Default: none.
    #[serde(default)]
    pub ball_x_m: Option<f64>,
    /// Ball world y, metres. Default: none.
    #[serde(default)]
    pub ball_y_m: Option<f64>,
}

/// A spot as read: the placed pose and ball.
#[derive(Clone, Debug, PartialEq)]
pub struct Spot {
    /// Line in the file, from 1.
    pub line: u64,
    /// The frame's file.
    pub file: String,
    /// Where the robot was placed (roughly: ±5 cm, ±5°).
    pub pose: Pose2<World>,
    /// Where a ball was placed, if one was.
    pub ball: Option<Point2<World>>,
}

/// A `POSES.csv` that cannot be read; every variant names the line.
#[derive(Debug, thiserror::Error)]
pub enum PosesError {
    /// CSV syntax, a missing column or a field of the wrong type.
    #[error("line {line}: {source}")]
    Csv {
        /// Line, from 1.
        line: u64,
        /// The parser's complaint.
        source: csv::Error,
    },
    /// A value that is not usable.
    #[error("line {line}: {reason}")]
    Invalid {
        /// Line, from 1.
        line: u64,
        /// What is wrong.
        reason: String,
    },
}

/// Reads `POSES.csv`.
pub fn read(input: impl Read) -> Result<Vec<Spot>, PosesError> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let mut out = Vec::new();
    for record in r.deserialize::<PoseRow>() {
        let record = record.map_err(|source| PosesError::Csv {
            line: source.position().map_or(0, csv::Position::line),
            source,
        })?;
        let line = out.len() as u64 + 2;
        let bad = |reason: &str| PosesError::Invalid {
            line,
            reason: reason.to_owned(),
        };
        if record.file.is_empty() {
            return Err(bad("file is empty"));
        }
        if ![record.x_m, record.y_m, record.heading_rad]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(bad("x_m, y_m and heading_rad must be finite numbers"));
        }
        if record.heading_rad.abs() > 2.0 * std::f64::consts::PI {
            return Err(bad("heading_rad must lie in [-2π, 2π]"));
        }
        let ball = match (record.ball_x_m, record.ball_y_m) {
            (None, None) => None,
            (Some(x), Some(y)) if x.is_finite() && y.is_finite() => Some(Point2::new(x, y)),
            (Some(_), Some(_)) => return Err(bad("ball_x_m and ball_y_m must be finite")),
            _ => return Err(bad("ball_x_m and ball_y_m are both given or both empty")),
        };
        if out.iter().any(|s: &Spot| s.file == record.file) {
            return Err(bad(&format!("{} is listed twice", record.file)));
        }
        out.push(Spot {
            line,
            file: record.file,
            pose: Pose2::from_xy_heading(record.x_m, record.y_m, record.heading_rad),
            ball,
        });
    }
    Ok(out)
}

/// Writes `POSES.csv` with its header.
pub fn write(output: impl Write, rows: &[PoseRow]) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(output);
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_with_and_without_the_ball_columns_and_names_bad_lines() {
        let text = "file,x_m,y_m,heading_rad\na.png,-4.5,0,0\nb.png,-4.5,1.5,1.57\n";
        let spots = read(text.as_bytes()).unwrap();
        assert_eq!(spots.len(), 2);
        assert_eq!(spots[1].line, 3);
        assert!(spots[0].ball.is_none());
        let text = "file,x_m,y_m,heading_rad,ball_x_m,ball_y_m\na.png,-4.5,0,0,-3.2,0.4\nb.png,0,0,3.1,,\n";
        let spots = read(text.as_bytes()).unwrap();
        assert_eq!(spots[0].ball, Some(Point2::new(-3.2, 0.4)));
        assert!(spots[1].ball.is_none());
        for (bad, want) in [
            ("file,x_m,y_m,heading_rad\na.png,nan,0,0\n", "line 2"),
            (
                "file,x_m,y_m,heading_rad\na.png,0,0,0\na.png,1,0,0\n",
                "twice",
            ),
            ("file,x_m,y_m,heading_rad\na.png,0,zero,0\n", "line 2"),
            ("file,x_m,y_m\na.png,0,0\n", "heading_rad"),
            (
                "file,x_m,y_m,heading_rad,ball_x_m,ball_y_m\na.png,0,0,0,1,\n",
                "both",
            ),
        ] {
            let e = read(bad.as_bytes()).unwrap_err().to_string();
            assert!(e.contains(want), "{bad:?}: {e}");
        }
        let rows = vec![PoseRow {
            file: "a.png".into(),
            x_m: 1.0,
            y_m: 2.0,
            heading_rad: 0.5,
            ball_x_m: Some(1.5),
            ball_y_m: Some(2.0),
        }];
        let mut buf = Vec::new();
        write(&mut buf, &rows).unwrap();
        assert_eq!(
            read(buf.as_slice()).unwrap()[0].ball,
            Some(Point2::new(1.5, 2.0))
        );
    }
}
