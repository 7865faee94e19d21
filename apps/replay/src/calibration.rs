//! `calibrate` over a set's frames at marked spots, and what it prints: each
//! fitted figure with its uncertainty, the residual per frame, the colour
//! classes, and (for a rendered set) how far the start and the fit are from
//! the truth.

use std::fmt::Write as _;
use std::path::Path;

use omnicalib::{ColourFit, GeometryFit, Step};
use omnivision::{Calibration, CameraCalibration, ColourThresholds, ImagePoint};

use crate::dataset::{Dataset, read_camera_file, read_field};
use crate::manifest::Entry;

/// A calibration made from a set's frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibrated {
    /// The set's `calibration.toml`: the starting guess.
    pub start: CameraCalibration,
    /// The fitted geometry with its figures and residuals.
    pub geometry: GeometryFit,
    /// The whole camera calibration (geometry and colours) to write.
    pub camera: CameraCalibration,
    /// The fitted colours with what they rest on.
    pub colours: ColourFit,
}

/// Calibrates from the frames in `dir` that `poses` (a `POSES.csv`) lists,
/// starting from `dir`'s `calibration.toml` (and its `field.toml`, else the
/// 2002 field); a `manifest.csv` is not needed.
///
/// # Errors
/// The set, the poses file or a listed frame that cannot be read (naming the
/// file and line), or the calibration's own named error.
pub fn calibrate_dir(
    dir: &Path,
    poses: &Path,
    progress: &mut dyn FnMut(Step),
) -> Result<Calibrated, String> {
    let start = read_camera_file(&dir.join("calibration.toml")).map_err(|e| e.to_string())?;
    // The frames POSES.csv names: no manifest is needed.
    let set = Dataset {
        dir: dir.to_owned(),
        calibration: start.geometry.clone(),
        colours: start.colours_or(ColourThresholds::default()),
        field: read_field(dir).map_err(|e| e.to_string())?,
        entries: Vec::new(),
    };
    let text = std::fs::read_to_string(poses).map_err(|e| format!("{}: {e}", poses.display()))?;
    let spots =
        omnicalib::poses::read(text.as_bytes()).map_err(|e| format!("{}: {e}", poses.display()))?;
    let mut images = Vec::with_capacity(spots.len());
    for s in &spots {
        let entry = Entry {
            line: s.line,
            frame: s.line,
            time_s: 0.0,
            file: s.file.clone(),
            odometry: None,
            truth: None,
            occluders: None,
        };
        let img = set
            .load_frame(&entry)
            .map_err(|e| format!("{} line {}: {e}", poses.display(), s.line))?;
        images.push(img);
    }
    let shots: Vec<omnicalib::Shot<'_>> = spots
        .iter()
        .zip(&images)
        .map(|(s, img)| omnicalib::Shot {
            file: &s.file,
            frame: img.into(),
            placed: s.pose,
            ball: s.ball,
        })
        .collect();
    let (geometry, camera, colours) =
        omnicalib::calibrate(&shots, &start, &set.field, progress).map_err(|e| e.to_string())?;
    Ok(Calibrated {
        start,
        geometry,
        camera,
        colours,
    })
}

/// A calibration against the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Error {
    /// Distance of the optical centre from the true one, pixels.
    pub centre_px: f64,
    /// Largest relative error of a pixel's floor distance, over the pixels
    /// that truly see the floor 0.3–4 m away.
    pub distance: f64,
    /// Image rotation minus the true one, degrees.
    pub rotation_deg: f64,
}

impl Error {
    /// `c` against `truth`.
    #[must_use]
    pub fn of(c: &Calibration, truth: &Calibration) -> Self {
        let (a, t) = (c.centre(), truth.centre());
        let mut worst: f64 = 0.0;
        let (w, h) = (truth.width_px(), truth.height_px());
        for v in (0..h).step_by(2) {
            for u in (0..w).step_by(2) {
                let p = ImagePoint {
                    u: f64::from(u),
                    v: f64::from(v),
                };
                let Some(d_true) = truth.pixel_to_floor(p).map(|f| f.coords().norm()) else {
                    continue;
                };
                if !(0.3..=4.0).contains(&d_true) {
                    continue;
                }
                let (rho, _) = c.pixel_polar(p);
                let d = c.distance_at_radius(rho).unwrap_or(f64::INFINITY);
                worst = worst.max((d / d_true - 1.0).abs());
            }
        }
        Self {
            centre_px: (a.u - t.u).hypot(a.v - t.v),
            distance: worst,
            rotation_deg: field::normalize_angle(
                c.image_rotation_rad() - truth.image_rotation_rad(),
            )
            .to_degrees(),
        }
    }
}

/// The starting and the fitted calibration against the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    /// The start's errors.
    pub start: Error,
    /// The fit's errors.
    pub fitted: Error,
}

impl Comparison {
    /// `start` and `fitted` against `truth`.
    #[must_use]
    pub fn of(start: &Calibration, fitted: &Calibration, truth: &Calibration) -> Self {
        Self {
            start: Error::of(start, truth),
            fitted: Error::of(fitted, truth),
        }
    }
}

/// The report.
#[must_use]
pub fn report(
    start: &Calibration,
    g: &GeometryFit,
    colours: &ColourFit,
    truth: Option<&Comparison>,
) -> String {
    let mut s = String::new();
    let c = start.centre();
    let _ = writeln!(
        s,
        "optical centre   u {:8.2} ± {:.2} px   v {:8.2} ± {:.2} px   (start {:.2}, {:.2}; moved {:.2} px)",
        g.centre[0].value,
        g.centre[0].sigma,
        g.centre[1].value,
        g.centre[1].sigma,
        c.u,
        c.v,
        (g.centre[0].value - c.u).hypot(g.centre[1].value - c.v)
    );
    let _ = writeln!(
        s,
        "image rotation   {:+.2} ± {:.2}°  (with the headings free it is known only as well as the robot was placed)",
        g.rotation_deg.value, g.rotation_deg.sigma
    );
    let _ = writeln!(
        s,
        "mirrored         {}  (the other way costs {:.0} more, in σ²)",
        g.mirrored.0, g.mirrored.1
    );
    let _ = write!(
        s,
        "annulus          body {:.1} px, rim {:.2} px",
        g.calibration.body_radius_px(),
        g.calibration.rim_radius_px()
    );
    let _ = writeln!(
        s,
        "{}",
        g.rim.map_or_else(
            || "  (the rim not found: 10 px beyond the start's)".to_owned(),
            |c| format!(
                "  (the rim's circle: {:.2} px, its centre {:.2} px from the optical centre)",
                c.radius_px, c.offset_px
            )
        )
    );
    let _ = writeln!(
        s,
        "radial table     fitted distance / start distance at the same radius:"
    );
    for t in &g.table {
        let _ = writeln!(
            s,
            "  {:4.1} m  (ρ {:6.1} px)   {:.4} ± {:.4}",
            t.distance_m, t.radius_px, t.factor.value, t.factor.sigma
        );
    }
    let _ = writeln!(
        s,
        "residuals        robust scale {:.2} px; per frame (refined pose ± σ, from the spot, points lines/feet/edges, inliers, RMS):",
        g.noise_px
    );
    for f in &g.frames {
        let _ = writeln!(
            s,
            "  {:<16} x {:+.3} ± {:.3}  y {:+.3} ± {:.3} m  heading {:+7.2} ± {:.2}°  moved {:.3} m {:.2}°  points {}/{}/{}  inliers {}  RMS {:.2} px",
            f.file,
            f.pose.position.x,
            f.pose_sigma[0],
            f.pose.position.y,
            f.pose_sigma[1],
            f.pose.heading().to_degrees(),
            f.pose_sigma[2].to_degrees(),
            f.moved.0,
            f.moved.1.to_degrees(),
            f.points[0],
            f.points[1],
            f.points[2],
            f.inliers,
            f.rms_px
        );
    }
    let t = &colours.thresholds;
    let _ = writeln!(
        s,
        "colours          black below V {:.3}; white S ≤ {:.3}, V ≥ {:.3}; chromatic S ≥ {:.3}",
        t.black_max_value, t.achromatic_max_saturation, t.white_min_value, t.min_saturation
    );
    for (name, r) in [
        ("green", t.green),
        ("blue", t.blue),
        ("yellow", t.yellow),
        ("orange", t.orange),
    ] {
        let _ = writeln!(s, "  {name:<7} hue {:5.1}–{:5.1}°", r.from_deg, r.to_deg);
    }
    if let Some(m) = &t.fitted {
        for (name, m) in m.named() {
            let _ = writeln!(
                s,
                "  {name:<7} model RGB ({:.0}, {:.0}, {:.0}), spread {:.3}, brightness {:.2}–{:.2}",
                m.rgb[0], m.rgb[1], m.rgb[2], m.spread, m.brightness[0], m.brightness[1]
            );
        }
    }
    for c in &colours.classes {
        let _ = writeln!(
            s,
            "  {:<8} {}: {} pixels sampled ({} dropped as occluders), {:.1} % of them given the class",
            format!("{:?}", c.class),
            if c.fitted {
                "fitted"
            } else {
                "kept from the start (too few pixels)"
            },
            c.samples,
            c.dropped,
            100.0 * c.recall
        );
    }
    if let Some(cmp) = truth {
        for (name, e) in [("start", cmp.start), ("fitted", cmp.fitted)] {
            let _ = writeln!(
                s,
                "against the truth, {name:<6}: centre {:.2} px off, floor distances up to 4 m within {:.2} %, rotation {:+.2}°",
                e.centre_px,
                100.0 * e.distance,
                e.rotation_deg
            );
        }
    }
    s
}
