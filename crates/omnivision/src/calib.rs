//! Camera calibration: the radial table and the pixel ↔ floor geometry.
//!
//! Image coordinates (u, v): u to the right, v down, pixel centres at integers.
//! The robot's +x (driving direction) images upwards (−v); its +y images to the
//! left (−u), or to the right (+u) when the image is mirrored left-right.
//!
//! The mirror has a single effective viewpoint at height h_v. A floor point at
//! horizontal distance D images at radius ρ(D), given by the radial table. A point at
//! height z < h_v images where its viewing ray meets the floor, at the equivalent
//! distance D_eq = D·h_v/(h_v − z) (similar triangles between the viewpoint, the
//! point and the floor); points at z ≥ h_v are never seen.
//!
//! A camera turned on its mount images the robot's axes turned: a pixel's
//! robot-frame bearing is its bearing by the conventions above plus
//! `image_rotation_deg` (0 unless a calibration fitted it).

use field::{Point2, Robot};
use serde::{Deserialize, Serialize};

use crate::view::{ImageSize, SizeMismatch};

/// A position in the image, pixels (u right, v down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImagePoint {
    /// Column coordinate, pixels.
    pub u: f64,
    /// Row coordinate, pixels.
    pub v: f64,
}

/// Calibration as written in a TOML file (see docs/vision.md). Validate it with
/// [`Calibration::new`] or parse with [`Calibration::from_toml_str`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationConfig {
    /// Image width, pixels. Required.
    pub width_px: u32,
    /// Image height, pixels. Required.
    pub height_px: u32,
    /// Optical centre, column, pixels. Required.
    pub centre_u_px: f64,
    /// Optical centre, row, pixels. Required.
    pub centre_v_px: f64,
    /// True when the image is mirrored left-right (robot +y then images to the right). Required.
    pub mirrored: bool,
    /// Height of the mirror's effective single viewpoint above the floor, metres. Required.
    pub viewpoint_height_m: f64,
    /// Radius inside which the robot's own body is seen, pixels. Required.
    pub body_radius_px: f64,
    /// Radius of the mirror rim; black outside, pixels. Required.
    pub rim_radius_px: f64,
    /// (ρ px, D m) pairs, both strictly increasing, linearly interpolated. Required.
    pub radial_table: Vec<[f64; 2]>,
    /// Added to every pixel's bearing by the image conventions to give its
    /// robot-frame bearing, degrees in (−180, 180]; 0 when absent. Default: 0.0.
    #[serde(default)]
    pub image_rotation_deg: f64,
}

/// A calibration that is not physical, or a file that does not parse.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The TOML text does not parse (the message names line and column).
    #[error("calibration does not parse: {0}")]
    Toml(#[from] toml::de::Error),
    /// A scalar setting is out of its bound (named as in the file).
    #[error("calibration {0}")]
    Bound(#[from] bounds::BoundError),
    /// The radial table is too short.
    #[error("radial_table has {0} entries, at least 2 are needed")]
    TableTooShort(usize),
    /// A radial table entry holds NaN or an infinity.
    #[error("radial_table entry {index}{}: not a finite number", line_suffix(*.line))]
    TableNotFinite {
        /// Entry index, from 0.
        index: usize,
        /// Line in the file, from 1, when parsed from text.
        line: Option<usize>,
    },
    /// A `[colours]` table where only the geometry is read.
    #[error(
        "this calibration holds a [colours] table; read it as a whole camera calibration (omnivision::CameraCalibration)"
    )]
    ColoursNotRead,
    /// The `[colours]` table of a camera file is out of range.
    #[error("{0}")]
    Colours(bounds::BoundError),
    /// A radial table entry does not increase strictly in both ρ and D.
    #[error("radial_table entry {index}{}: ρ and D must both increase strictly", line_suffix(*.line))]
    TableNotMonotonic {
        /// Entry index, from 0.
        index: usize,
        /// Line in the file, from 1, when parsed from text.
        line: Option<usize>,
    },
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(" (line {l})")).unwrap_or_default()
}

/// The same fields as [`CalibrationConfig`], with spans on the table entries so a
/// bad entry can be reported by its line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpannedConfig {
    /// Required.
    width_px: u32,
    /// Required.
    height_px: u32,
    /// Required.
    centre_u_px: f64,
    /// Required.
    centre_v_px: f64,
    /// Required.
    mirrored: bool,
    /// Required.
    viewpoint_height_m: f64,
    /// Required.
    body_radius_px: f64,
    /// Required.
    rim_radius_px: f64,
    /// Required.
    radial_table: Vec<toml::Spanned<[f64; 2]>>,
    /// Default: 0.0.
    #[serde(default)]
    image_rotation_deg: f64,
    /// Only in a whole camera file ([`crate::CameraCalibration`]). Default: none.
    #[serde(default)]
    colours: Option<crate::colour::ColourThresholds>,
}

/// A validated calibration. Construct with [`Calibration::new`] or
/// [`Calibration::from_toml_str`].
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    config: CalibrationConfig,
}

fn validate_table(table: &[[f64; 2]], lines: Option<&[usize]>) -> Result<(), CalibrationError> {
    if table.len() < 2 {
        return Err(CalibrationError::TableTooShort(table.len()));
    }
    let line = |i: usize| lines.and_then(|l| l.get(i).copied());
    for (index, e) in table.iter().enumerate() {
        if !(e[0].is_finite() && e[1].is_finite()) {
            return Err(CalibrationError::TableNotFinite {
                index,
                line: line(index),
            });
        }
        if e[0] < 0.0 || e[1] < 0.0 {
            return Err(CalibrationError::TableNotMonotonic {
                index,
                line: line(index),
            });
        }
        if index > 0 {
            let p = table[index - 1];
            if e[0] <= p[0] || e[1] <= p[1] {
                return Err(CalibrationError::TableNotMonotonic {
                    index,
                    line: line(index),
                });
            }
        }
    }
    Ok(())
}

impl Calibration {
    /// Validates a calibration: sizes positive, centre inside the image, viewpoint
    /// above the floor, 0 ≤ ρ_body < ρ_max, and a radial table of at least two
    /// finite, non-negative entries strictly increasing in both ρ and D.
    pub fn new(config: CalibrationConfig) -> Result<Self, CalibrationError> {
        Self::validate(config, None)
    }

    fn validate(
        config: CalibrationConfig,
        lines: Option<&[usize]>,
    ) -> Result<Self, CalibrationError> {
        let c = &config;
        bounds::count_at_least("width_px", c.width_px.into(), 1)?;
        bounds::count_at_least("height_px", c.height_px.into(), 1)?;
        bounds::finite_in(
            "centre_u_px",
            c.centre_u_px,
            0.0..=f64::from(c.width_px) - 1.0,
        )?;
        bounds::finite_in(
            "centre_v_px",
            c.centre_v_px,
            0.0..=f64::from(c.height_px) - 1.0,
        )?;
        bounds::fields!(c, "", positive: viewpoint_height_m)?;
        bounds::fields!(c, "", non_negative: body_radius_px)?;
        bounds::fields!(c, "", finite: rim_radius_px)?;
        bounds::require(
            "rim_radius_px",
            c.rim_radius_px,
            c.rim_radius_px > c.body_radius_px,
            "must exceed body_radius_px",
        )?;
        bounds::finite_in(
            "image_rotation_deg",
            c.image_rotation_deg,
            bounds::Interval::above(-180.0, 180.0),
        )?;
        validate_table(&c.radial_table, lines)?;
        Ok(Self { config })
    }

    /// Parses and validates a TOML calibration; errors name the line. A
    /// `[colours]` table is refused: a whole camera file is read with
    /// [`crate::CameraCalibration::from_toml_str`].
    pub fn from_toml_str(text: &str) -> Result<Self, CalibrationError> {
        let (calibration, colours) = Self::parse(text)?;
        if colours.is_some() {
            return Err(CalibrationError::ColoursNotRead);
        }
        Ok(calibration)
    }

    /// Parses the geometry and, when present, the `[colours]` table (not yet
    /// validated).
    pub(crate) fn parse(
        text: &str,
    ) -> Result<(Self, Option<crate::colour::ColourThresholds>), CalibrationError> {
        let raw: SpannedConfig = toml::from_str(text)?;
        let lines: Vec<usize> = raw
            .radial_table
            .iter()
            .map(|s| {
                1 + text
                    .get(..s.span().start)
                    .map_or(0, |t| t.matches('\n').count())
            })
            .collect();
        let config = CalibrationConfig {
            width_px: raw.width_px,
            height_px: raw.height_px,
            centre_u_px: raw.centre_u_px,
            centre_v_px: raw.centre_v_px,
            mirrored: raw.mirrored,
            viewpoint_height_m: raw.viewpoint_height_m,
            body_radius_px: raw.body_radius_px,
            rim_radius_px: raw.rim_radius_px,
            radial_table: raw
                .radial_table
                .into_iter()
                .map(toml::Spanned::into_inner)
                .collect(),
            image_rotation_deg: raw.image_rotation_deg,
        };
        Ok((Self::validate(config, Some(&lines))?, raw.colours))
    }

    /// The calibration as a TOML document, one radial table entry per line (so a
    /// bad entry is named by its line). Floats print in their shortest exact form.
    pub fn to_toml_string(&self) -> Result<String, std::fmt::Error> {
        use std::fmt::Write as _;
        let c = &self.config;
        let mut s = String::new();
        writeln!(s, "width_px = {}", c.width_px)?;
        writeln!(s, "height_px = {}", c.height_px)?;
        writeln!(s, "centre_u_px = {:?}", c.centre_u_px)?;
        writeln!(s, "centre_v_px = {:?}", c.centre_v_px)?;
        writeln!(s, "mirrored = {}", c.mirrored)?;
        writeln!(s, "viewpoint_height_m = {:?}", c.viewpoint_height_m)?;
        writeln!(s, "body_radius_px = {:?}", c.body_radius_px)?;
        writeln!(s, "rim_radius_px = {:?}", c.rim_radius_px)?;
        if c.image_rotation_deg != 0.0 {
            writeln!(s, "image_rotation_deg = {:?}", c.image_rotation_deg)?;
        }
        writeln!(
            s,
            "# [image radius px, floor distance m], both strictly increasing"
        )?;
        writeln!(s, "radial_table = [")?;
        for [rho, d] in &c.radial_table {
            writeln!(s, "    [{rho:?}, {d:?}],")?;
        }
        writeln!(s, "]")?;
        Ok(s)
    }

    /// The validated settings.
    #[must_use]
    pub const fn config(&self) -> &CalibrationConfig {
        &self.config
    }

    /// Image width, pixels.
    #[must_use]
    pub const fn width_px(&self) -> u32 {
        self.config.width_px
    }

    /// The size of the frames this calibration reads.
    #[must_use]
    pub const fn size(&self) -> ImageSize {
        ImageSize {
            width: self.config.width_px,
            height: self.config.height_px,
        }
    }

    /// Ok when a frame of size `got` is of this calibration's size.
    ///
    /// # Errors
    /// Another size: both named.
    pub fn check_size(&self, got: ImageSize) -> Result<(), SizeMismatch> {
        let want = self.size();
        if got == want {
            Ok(())
        } else {
            Err(SizeMismatch { got, want })
        }
    }

    /// Image height, pixels.
    #[must_use]
    pub const fn height_px(&self) -> u32 {
        self.config.height_px
    }

    /// The optical centre.
    #[must_use]
    pub const fn centre(&self) -> ImagePoint {
        ImagePoint {
            u: self.config.centre_u_px,
            v: self.config.centre_v_px,
        }
    }

    /// Viewpoint height h_v, metres.
    #[must_use]
    pub const fn viewpoint_height_m(&self) -> f64 {
        self.config.viewpoint_height_m
    }

    /// Radius of the own body, pixels.
    #[must_use]
    pub const fn body_radius_px(&self) -> f64 {
        self.config.body_radius_px
    }

    /// Radius of the mirror rim, pixels.
    #[must_use]
    pub const fn rim_radius_px(&self) -> f64 {
        self.config.rim_radius_px
    }

    /// True when pixel (u, v)'s centre lies in the annulus between the own body
    /// and the mirror rim (both radii included): the pixels worth classifying.
    #[must_use]
    pub fn pixel_in_annulus(&self, u: u32, v: u32) -> bool {
        let c = self.centre();
        let rho2 = (f64::from(u) - c.u).powi(2) + (f64::from(v) - c.v).powi(2);
        (self.body_radius_px().powi(2)..=self.rim_radius_px().powi(2)).contains(&rho2)
    }

    /// The largest floor distance the table reaches, metres.
    #[must_use]
    pub fn max_distance_m(&self) -> f64 {
        self.config.radial_table.last().map_or(0.0, |e| e[1])
    }

    /// Floor distance D for image radius ρ, by linear interpolation; `None` outside
    /// the table or not finite.
    #[must_use]
    pub fn distance_at_radius(&self, rho_px: f64) -> Option<f64> {
        interpolate(&self.config.radial_table, rho_px, 0, 1)
    }

    /// Image radius ρ of a floor point at distance D; `None` outside the table.
    #[must_use]
    pub fn radius_at_distance(&self, distance_m: f64) -> Option<f64> {
        interpolate(&self.config.radial_table, distance_m, 1, 0)
    }

    /// dD/dρ at radius ρ (metres per pixel), the table segment's slope.
    #[must_use]
    pub fn metres_per_pixel_at(&self, rho_px: f64) -> Option<f64> {
        let t = &self.config.radial_table;
        let i = segment(t, rho_px, 0)?;
        Some((t[i + 1][1] - t[i][1]) / (t[i + 1][0] - t[i][0]))
    }

    /// D_eq = D·h_v/(h_v − z): where the ray to a point at height z and horizontal
    /// distance D meets the floor. `None` for z ≥ h_v (never seen) or non-finite input.
    #[must_use]
    pub fn equivalent_floor_distance(&self, distance_m: f64, height_m: f64) -> Option<f64> {
        let h = self.config.viewpoint_height_m;
        if !(distance_m.is_finite() && height_m.is_finite()) || height_m >= h || distance_m < 0.0 {
            return None;
        }
        Some(distance_m * h / (h - height_m))
    }

    /// The inverse of [`Self::equivalent_floor_distance`]: horizontal distance of a
    /// point at height z whose ray meets the floor at `equivalent_m`.
    #[must_use]
    pub fn distance_from_equivalent(&self, equivalent_m: f64, height_m: f64) -> Option<f64> {
        let h = self.config.viewpoint_height_m;
        if !(equivalent_m.is_finite() && height_m.is_finite())
            || height_m >= h
            || equivalent_m < 0.0
        {
            return None;
        }
        Some(equivalent_m * (h - height_m) / h)
    }

    /// The image rotation, radians.
    #[must_use]
    pub fn image_rotation_rad(&self) -> f64 {
        self.config.image_rotation_deg.to_radians()
    }

    /// Polar form of a pixel: (ρ px, bearing in the robot frame, radians).
    #[must_use]
    pub fn pixel_polar(&self, p: ImagePoint) -> (f64, f64) {
        let du = p.u - self.config.centre_u_px;
        let dv = p.v - self.config.centre_v_px;
        let x = -dv;
        let y = if self.config.mirrored { du } else { -du };
        let bearing = y.atan2(x);
        if self.config.image_rotation_deg == 0.0 {
            return (du.hypot(dv), bearing);
        }
        (
            du.hypot(dv),
            field::normalize_angle(bearing + self.image_rotation_rad()),
        )
    }

    /// The pixel at radius ρ and robot-frame bearing.
    #[must_use]
    pub fn polar_pixel(&self, rho_px: f64, bearing_rad: f64) -> ImagePoint {
        let (s, c) = (bearing_rad - self.image_rotation_rad()).sin_cos();
        let side = if self.config.mirrored { 1.0 } else { -1.0 };
        ImagePoint {
            u: self.config.centre_u_px + side * rho_px * s,
            v: self.config.centre_v_px - rho_px * c,
        }
    }

    /// True when radius ρ lies in the usable annulus [ρ_body, ρ_max].
    #[must_use]
    pub fn in_annulus(&self, rho_px: f64) -> bool {
        rho_px >= self.config.body_radius_px && rho_px <= self.config.rim_radius_px
    }

    /// The floor point (z = 0) a pixel sees, in the robot frame; `None` for pixels on
    /// the body, past the rim, or beyond the radial table.
    #[must_use]
    pub fn pixel_to_floor(&self, p: ImagePoint) -> Option<Point2<Robot>> {
        let (rho, bearing) = self.pixel_polar(p);
        if !self.in_annulus(rho) {
            return None;
        }
        let d = self.distance_at_radius(rho)?;
        Some(Point2::new(d * bearing.cos(), d * bearing.sin()))
    }

    /// The pixel that sees the robot-frame floor point; `None` if it images on the
    /// body, past the rim, or beyond the table.
    #[must_use]
    pub fn floor_to_pixel(&self, p: Point2<Robot>) -> Option<ImagePoint> {
        self.point_to_pixel(p, 0.0)
    }

    /// The pixel that sees a point at height `height_m` above robot-frame `p`
    /// (through D_eq); `None` if it is not seen.
    #[must_use]
    pub fn point_to_pixel(&self, p: Point2<Robot>, height_m: f64) -> Option<ImagePoint> {
        if !p.is_finite() {
            return None;
        }
        let d = p.coords().norm();
        let d_eq = self.equivalent_floor_distance(d, height_m)?;
        let rho = self.radius_at_distance(d_eq)?;
        if !self.in_annulus(rho) {
            return None;
        }
        Some(self.polar_pixel(rho, p.y.atan2(p.x)))
    }
}

/// Index i of the table segment [i, i+1] holding `x` in column `col`.
fn segment(table: &[[f64; 2]], x: f64, col: usize) -> Option<usize> {
    if !x.is_finite() || table.len() < 2 {
        return None;
    }
    let first = table.first()?[col];
    let last = table.last()?[col];
    if x < first || x > last {
        return None;
    }
    // Columns increase strictly, so the partition point is well defined.
    let upper = table.partition_point(|e| e[col] <= x);
    Some(upper.saturating_sub(1).min(table.len() - 2))
}

fn interpolate(table: &[[f64; 2]], x: f64, from: usize, to: usize) -> Option<f64> {
    let i = segment(table, x, from)?;
    let (a, b) = (table[i], table[i + 1]);
    let t = (x - a[from]) / (b[from] - a[from]);
    Some(a[to] + t * (b[to] - a[to]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    /// The shipped frames' profile, ρ = 235·(1 − e^(−D/1.8)), sampled every 2 px.
    fn test_config(mirrored: bool) -> CalibrationConfig {
        let table = (0..117)
            .map(|i| {
                let rho = 2.0 * f64::from(i);
                [rho, -1.8 * (1.0 - rho / 235.0).ln()]
            })
            .collect();
        CalibrationConfig {
            width_px: 640,
            height_px: 480,
            centre_u_px: 319.5,
            centre_v_px: 239.5,
            mirrored,
            viewpoint_height_m: 0.7,
            body_radius_px: 30.0,
            rim_radius_px: 235.0,
            radial_table: table,
            image_rotation_deg: 0.0,
        }
    }

    #[test]
    fn bearing_conventions() {
        for mirrored in [false, true] {
            let c = Calibration::new(test_config(mirrored)).unwrap();
            let ahead = c.floor_to_pixel(Point2::new(1.0, 0.0)).unwrap();
            assert!(ahead.v < 239.5 && (ahead.u - 319.5).abs() < 1e-9);
            let left = c.floor_to_pixel(Point2::new(0.0, 1.0)).unwrap();
            assert_eq!(left.u > 319.5, mirrored, "mirrored = {mirrored}");
        }
    }

    #[test]
    fn image_rotation_turns_bearings_and_round_trips() {
        for mirrored in [false, true] {
            let mut cfg = test_config(mirrored);
            cfg.image_rotation_deg = 10.0;
            let turned = Calibration::new(cfg).unwrap();
            let plain = Calibration::new(test_config(mirrored)).unwrap();
            // The pixel that plainly sees bearing 0.3 sees 0.3 + 10° when turned.
            let px = plain.polar_pixel(100.0, 0.3);
            let (rho, bearing) = turned.pixel_polar(px);
            assert_abs_diff_eq!(rho, 100.0, epsilon = 1e-9);
            assert_abs_diff_eq!(bearing, 0.3 + 10f64.to_radians(), epsilon = 1e-12);
            let back = turned.polar_pixel(rho, bearing);
            assert_abs_diff_eq!(back.u, px.u, epsilon = 1e-9);
            assert_abs_diff_eq!(back.v, px.v, epsilon = 1e-9);
        }
        let mut cfg = test_config(true);
        cfg.image_rotation_deg = -180.0;
        assert!(Calibration::new(cfg).is_err());
    }

    #[test]
    fn height_model() {
        let c = Calibration::new(test_config(true)).unwrap();
        assert_abs_diff_eq!(c.equivalent_floor_distance(2.0, 0.35).unwrap(), 4.0);
        assert!(c.equivalent_floor_distance(2.0, 0.7).is_none());
        assert_abs_diff_eq!(c.distance_from_equivalent(4.0, 0.35).unwrap(), 2.0);
        // A point higher up images farther out on the same bearing.
        let low = c.point_to_pixel(Point2::new(1.0, 1.0), 0.0).unwrap();
        let high = c.point_to_pixel(Point2::new(1.0, 1.0), 0.3).unwrap();
        assert!(c.pixel_polar(high).0 > c.pixel_polar(low).0);
    }

    #[test]
    fn toml_round_trip() {
        let c = Calibration::new(test_config(true)).unwrap();
        assert_eq!(
            Calibration::from_toml_str(&c.to_toml_string().unwrap()).unwrap(),
            c
        );
    }

    #[test]
    fn rejects_bad_tables_naming_the_line() {
        let mut text = Calibration::new(test_config(true))
            .unwrap()
            .to_toml_string()
            .unwrap();
        assert!(Calibration::from_toml_str(&text).is_ok());
        // Break the 4th entry: make it smaller than the 3rd.
        let entry = "[6.0, ";
        let pos = text.find(entry).unwrap();
        text.replace_range(pos..pos + entry.len(), "[3.0, ");
        let err = Calibration::from_toml_str(&text).unwrap_err();
        let line = 1 + text[..pos].matches('\n').count();
        match err {
            CalibrationError::TableNotMonotonic {
                index: 3,
                line: Some(l),
            } => assert_eq!(l, line),
            other => panic!("{other}"),
        }
        let nan = text.replace("[3.0, ", "[nan, ");
        assert!(matches!(
            Calibration::from_toml_str(&nan),
            Err(CalibrationError::TableNotFinite { index: 3, .. })
        ));
        let mut c = test_config(true);
        c.radial_table.truncate(1);
        assert!(matches!(
            Calibration::new(c),
            Err(CalibrationError::TableTooShort(1))
        ));
        let mut c = test_config(true);
        c.rim_radius_px = 10.0;
        assert!(
            Calibration::new(c)
                .unwrap_err()
                .to_string()
                .contains("rim_radius_px")
        );
        let unknown = Calibration::new(test_config(true))
            .unwrap()
            .to_toml_string()
            .unwrap()
            .replace("mirrored", "mirored");
        let msg = Calibration::from_toml_str(&unknown)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("line"), "{msg}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn pixel_floor_pixel_round_trip(rho in 31.0f64..232.0, bearing in -3.0f64..3.0, mirrored: bool, rotation_deg in -179.0f64..180.0) {
            let mut cfg = test_config(mirrored);
            cfg.image_rotation_deg = rotation_deg;
            let c = Calibration::new(cfg).unwrap();
            let px = c.polar_pixel(rho, bearing);
            let floor = c.pixel_to_floor(px).unwrap();
            let back = c.floor_to_pixel(floor).unwrap();
            prop_assert!((back.u - px.u).abs() < 1e-6 && (back.v - px.v).abs() < 1e-6);
        }

        #[test]
        fn floor_pixel_floor_round_trip(x in -6.0f64..6.0, y in -6.0f64..6.0, mirrored: bool) {
            let c = Calibration::new(test_config(mirrored)).unwrap();
            let p = Point2::<Robot>::new(x, y);
            if let Some(px) = c.floor_to_pixel(p) {
                let back = c.pixel_to_floor(px).unwrap();
                prop_assert!(back.distance(p) < 1e-6);
            } else {
                let d = p.coords().norm();
                prop_assert!(c.radius_at_distance(d).is_none_or(|r| !c.in_annulus(r)));
            }
        }
    }
}
