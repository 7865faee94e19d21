//! Other robots: black blobs standing on the floor.
//!
//! A vertical object images in the omni frame as a blob stretched along the
//! radius, its foot (where it meets the floor) nearest the mirror centre. The
//! foot's radius gives the near surface's floor distance D_n through the radial
//! table; the blob's angular width 2β (the same at every height for a
//! cylinder) gives the size: the centre lies at D_c = D_n / (1 − sin β), the
//! radius is r = D_c·sin β. Its top, where seen, gives a lower bound on its height
//! through z = h_v·(1 − D_n / D_eq). Derivation in docs/vision.md.
//!
//! Only geometry decides, never the renderer's shading: a blob is a robot when it
//! is wide enough (a boundary pole's black base is 0.1 m wide), not too wide (a
//! goal's dark inside is 2 m, two robots side by side are refused rather than
//! merged into one), tall enough (the pole's black base is 0.2 m tall, a field line's
//! shadow is flat), and its foot lies inside the annulus (a blob touching the own
//! body is the body or something touching it; one touching the rim is beyond sight).

use field::{Point2, Robot};
use serde::{Deserialize, Serialize};

use crate::blob::BlobFinder;
use crate::calib::Calibration;
use crate::classes::ClassMap;
use crate::colour::ColourClass;

/// What makes a black blob a robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotDetectorConfig {
    /// Smallest blob, pixels. Default: 12.
    pub min_pixels: u32,
    /// Narrowest robot, m (an MSL robot is ≥ 0.3 m; a pole 0.1 m). Default: 0.2.
    pub min_width_m: f64,
    /// Widest robot, m (an MSL robot is ≤ 0.52 m square, 0.74 m across its
    /// diagonal; a goal 2 m). Default: 0.9.
    pub max_width_m: f64,
    /// Least height seen, m (a pole's black base is 0.2 m; robots 0.4–0.8 m). Default: 0.3.
    pub min_height_m: f64,
    /// A foot closer than this to the body radius or the rim is refused, pixels. Default: 2.
    pub edge_margin_px: f64,
}

impl Default for RobotDetectorConfig {
    fn default() -> Self {
        Self {
            min_pixels: 12,
            min_width_m: 0.2,
            max_width_m: 0.9,
            min_height_m: 0.3,
            edge_margin_px: 2.0,
        }
    }
}

impl RobotDetectorConfig {
    /// Checks every value is finite and consistent.
    pub fn validate(&self) -> Result<(), bounds::BoundError> {
        bounds::fields!(self, "robots.", finite_in(0.0..=100.0): min_width_m, max_width_m,
            min_height_m, edge_margin_px)?;
        bounds::require(
            "robots.max_width_m",
            self.max_width_m,
            self.max_width_m > self.min_width_m,
            "must exceed min_width_m",
        )?;
        Ok(())
    }
}

/// A robot seen in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotObservation {
    /// Its centre on the floor, robot frame.
    pub centre: Point2<Robot>,
    /// Floor distance to its near surface, m.
    pub near_m: f64,
    /// Its width across the line of sight, m.
    pub width_m: f64,
    /// How tall its tall bearings are at least (at least half of its middle
    /// must reach `min_height_m`; the top may lie beyond the rim or the viewpoint), m.
    pub min_height_m: f64,
}

/// Bearing bins of the foot profile, rad (0.5°: a few pixels across a robot at
/// the edge of sight); wider near the centre, where a bin must hold pixels.
const BIN_RAD: f64 = 0.009;

/// Least bin width at the blob's foot, pixels.
const BIN_PX: f64 = 1.5;

/// A blob wider than this is cut to it, rad (the bins are a fixed buffer).
const MAX_BLOB_RAD: f64 = 3.0;

/// Finds robots without allocating after the first frames.
#[derive(Clone, Debug)]
pub struct RobotDetector {
    calibration: Calibration,
    config: RobotDetectorConfig,
    blobs: BlobFinder,
    /// (ρ px, bearing rad) of every pixel, computed once: no trigonometry per frame.
    polar: Vec<(f32, f32)>,
    /// Per bearing bin of the blob in hand: (foot ρ, top ρ), px; foot = ∞ when empty.
    bins: Vec<(f64, f64)>,
    found: Vec<RobotObservation>,
}

impl RobotDetector {
    /// A detector for `calibration`'s camera.
    pub fn new(
        calibration: Calibration,
        config: RobotDetectorConfig,
    ) -> Result<Self, bounds::BoundError> {
        config.validate()?;
        let w = calibration.width_px();
        let polar = (0..calibration.height_px())
            .flat_map(|v| (0..w).map(move |u| (u, v)))
            .map(|(u, v)| {
                let (rho, bearing) = calibration.pixel_polar(crate::calib::ImagePoint {
                    u: f64::from(u),
                    v: f64::from(v),
                });
                (rho as f32, bearing as f32)
            })
            .collect();
        Ok(Self {
            blobs: BlobFinder::new(&calibration),
            polar,
            calibration,
            config,
            bins: Vec::new(),
            found: Vec::new(),
        })
    }

    /// Every black blob part that passes as a robot, nearest first; none when
    /// the map has the wrong size.
    pub fn detect(&mut self, classes: &ClassMap) -> &[RobotObservation] {
        self.found.clear();
        let (cal, config, lut) = (&self.calibration, &self.config, &self.polar);
        let (bins, found) = (&mut self.bins, &mut self.found);
        let polar = |i: u32| {
            lut.get(i as usize)
                .map_or((f64::INFINITY, 0.0), |&(r, b)| (f64::from(r), f64::from(b)))
        };
        self.blobs.for_each(classes, ColourClass::Black, |members| {
            split(cal, config, members, &polar, bins, found);
        });
        self.found.sort_by(|a, b| a.near_m.total_cmp(&b.near_m));
        &self.found
    }
}

/// Splits a blob into the objects standing in it and keeps those shaped like a
/// robot. Each bearing bin holds the blob's foot (nearest pixel) and top
/// (farthest) there; a nearer robot in front of a farther one (or of a pole, or
/// a goal) shows as a jump of the foot's floor distance between neighbouring
/// bins, so the blob is cut at every jump and at every empty bin.
fn split(
    cal: &Calibration,
    config: &RobotDetectorConfig,
    members: &[u32],
    polar: &impl Fn(u32) -> (f64, f64),
    bins: &mut Vec<(f64, f64)>,
    found: &mut Vec<RobotObservation>,
) {
    if members.len() < config.min_pixels.max(1) as usize {
        return;
    }
    // Bearings relative to the first pixel's, so a blob across ±π does not wrap.
    let Some(&first) = members.first() else {
        return;
    };
    let (_, reference) = polar(first);
    let relative = |b: f64| field::angle_difference(b, reference);
    let (mut lo, mut nearest) = (f64::INFINITY, f64::INFINITY);
    for &i in members {
        let (rho, b) = polar(i);
        lo = lo.min(relative(b));
        nearest = nearest.min(rho);
    }
    let lo = lo.max(-MAX_BLOB_RAD);
    let bin_rad = BIN_RAD.max(BIN_PX / nearest.max(1.0));
    let n = (2.0 * MAX_BLOB_RAD / bin_rad) as usize + 1;
    bins.clear();
    bins.resize(n, (f64::INFINITY, f64::NEG_INFINITY));
    let mut used = 0;
    for &i in members {
        let (rho, b) = polar(i);
        let k = ((relative(b) - lo) / bin_rad) as usize;
        if let Some(bin) = bins.get_mut(k) {
            *bin = (bin.0.min(rho), bin.1.max(rho));
            used = used.max(k + 1);
        }
    }
    let distance = |rho: f64| cal.distance_at_radius(rho);
    let mut start = 0;
    for k in 1..=used {
        let cut = k == used || {
            let (a, b) = (bins[k - 1].0, bins[k].0);
            match (distance(a), distance(b)) {
                (Some(da), Some(db)) => (da - db).abs() > (0.15f64).max(0.1 * da.min(db)),
                _ => true,
            }
        };
        if cut {
            let part = bins.get(start..k).unwrap_or_default();
            if let Some(r) = judge(cal, config, part, bin_rad) {
                let bearing = reference + lo + bin_rad * 0.5 * (start + k) as f64;
                found.push(RobotObservation {
                    centre: Point2::new(r.0 * bearing.cos(), r.0 * bearing.sin()),
                    near_m: r.1,
                    width_m: r.2,
                    min_height_m: r.3,
                });
            }
            start = k;
        }
    }
}

/// One object's bearing bins as a robot: (centre distance, near distance,
/// width, least height), or `None` when its geometry is not a robot's.
fn judge(
    cal: &Calibration,
    config: &RobotDetectorConfig,
    bins: &[(f64, f64)],
    bin_rad: f64,
) -> Option<(f64, f64, f64, f64)> {
    if bins.is_empty() || bins.iter().any(|b| !b.0.is_finite()) {
        return None;
    }
    // The foot and the height along the central half: the near face's middle,
    // away from the silhouette's curved corners.
    let q = bins.len() / 4;
    let centre = bins.get(q..bins.len() - q).unwrap_or(bins);
    let foot = centre.iter().map(|b| b.0).fold(f64::INFINITY, f64::min);
    let margin = config.edge_margin_px;
    if foot < cal.body_radius_px() + margin || foot > cal.rim_radius_px() - margin {
        return None;
    }
    let near_m = cal.distance_at_radius(foot)?;
    let beta = (0.5 * bin_rad * bins.len() as f64).min(1.2);
    let centre_m = near_m / (1.0 - beta.sin());
    let width_m = 2.0 * centre_m * beta.sin();
    // Each bin's height from its own foot and top (a row of short poles seen
    // along its line reaches far, but no bin of it is tall); the lower of the
    // middle bins' heights counts.
    let h = cal.viewpoint_height_m();
    let bin_height = |&(foot, top): &(f64, f64)| {
        let d = cal
            .distance_at_radius(foot)
            .unwrap_or_else(|| cal.max_distance_m());
        let d_top = cal
            .distance_at_radius(top)
            .unwrap_or_else(|| cal.max_distance_m());
        h * (1.0 - d / d_top.max(d))
    };
    let (mut tall, mut min_height_m) = (0, f64::INFINITY);
    for b in centre {
        let z = bin_height(b);
        if z >= config.min_height_m {
            tall += 1;
            min_height_m = min_height_m.min(z);
        }
    }
    if 2 * tall < centre.len() {
        return None;
    }
    (config.min_width_m..=config.max_width_m)
        .contains(&width_m)
        .then_some((centre_m, near_m, width_m, min_height_m))
}
