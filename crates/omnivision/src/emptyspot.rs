//! The report's `emptyspot` vision mode: "with the up cam to determine the
//! region around the robot with the largest amount of green". Each bearing is
//! walked outward over the floor until something that is not field (a robot,
//! a goal, the grey floor beyond the carpet); the widest run of bearings free
//! out to the radius is the empty spot.

use crate::calib::{Calibration, ImagePoint};
use crate::classes::ClassMap;
use crate::colour::ColourClass;

/// Settings of the search.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmptySpotConfig {
    /// A bearing is free when it is field out to this floor distance, m. Default: 2.0.
    pub radius_m: f64,
    /// Bearings around the robot. Default: 72 (5° each).
    pub bearings: u32,
    /// Floor samples along a bearing, this far apart, m. Default: 0.05.
    pub step_m: f64,
}

impl Default for EmptySpotConfig {
    fn default() -> Self {
        Self {
            radius_m: 2.0,
            bearings: 72,
            step_m: 0.05,
        }
    }
}

/// A setting out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("emptyspot.{name} = {value}: {reason}")]
pub struct EmptySpotError {
    /// The setting.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong.
    pub reason: &'static str,
}

/// The emptiest sector around the robot, robot frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EmptySpot {
    /// The sector's middle bearing, rad.
    pub bearing_rad: f64,
    /// Its width, rad (one bearing's width when no bearing is free to the radius).
    pub width_rad: f64,
    /// How far the field is free in it: the nearest obstacle over its bearings,
    /// m (`None`: none within what the camera sees).
    pub nearest_obstacle_m: Option<f64>,
    /// The radius the sector is free to (or, when none is, its free distance), m.
    pub free_m: f64,
}

/// Floor classes a ball can roll over.
const fn is_field(c: ColourClass) -> bool {
    matches!(
        c,
        ColourClass::Green | ColourClass::White | ColourClass::Orange
    )
}

/// The search, its samples precomputed for one calibration.
#[derive(Clone, Debug)]
pub struct EmptySpotFinder {
    config: EmptySpotConfig,
    /// Per bearing: (pixel index, floor distance m) outward; pixels hidden from
    /// the camera (the kicker) are left out.
    rays: Vec<Vec<(usize, f64)>>,
    /// Per-bearing free distance, reused.
    free: Vec<(f64, Option<f64>)>,
}

impl EmptySpotFinder {
    /// The samples for `calibration`, leaving out the pixels `hidden` says are
    /// covered (the same mask the class map has).
    ///
    /// # Errors
    /// A radius outside (0, 12] m, fewer than 8 or more than 720 bearings, a
    /// step outside [0.01, 0.5] m.
    pub fn new(
        calibration: &Calibration,
        config: EmptySpotConfig,
        hidden: impl Fn(u32, u32) -> bool,
    ) -> Result<Self, EmptySpotError> {
        let c = config;
        let bad = |name, value, reason| EmptySpotError {
            name,
            value,
            reason,
        };
        if !(c.radius_m.is_finite() && c.radius_m > 0.0 && c.radius_m <= 12.0) {
            return Err(bad("radius_m", c.radius_m, "must be in (0, 12] m"));
        }
        if !(8..=720).contains(&c.bearings) {
            return Err(bad(
                "bearings",
                f64::from(c.bearings),
                "must be in [8, 720]",
            ));
        }
        if !(c.step_m.is_finite() && (0.01..=0.5).contains(&c.step_m)) {
            return Err(bad("step_m", c.step_m, "must be in [0.01, 0.5] m"));
        }
        let (w, h) = (calibration.width_px(), calibration.height_px());
        let far = calibration.max_distance_m();
        let rays = (0..c.bearings)
            .map(|k| {
                let bearing = std::f64::consts::TAU * f64::from(k) / f64::from(c.bearings);
                let mut ray = Vec::new();
                let mut d = c.step_m;
                while d <= far {
                    if let Some(rho) = calibration.radius_at_distance(d)
                        && calibration.in_annulus(rho)
                    {
                        let ImagePoint { u, v } = calibration.polar_pixel(rho, bearing);
                        let (u, v) = (u.round(), v.round());
                        if u >= 0.0 && v >= 0.0 && u < f64::from(w) && v < f64::from(h) {
                            let (u, v) = (u as u32, v as u32);
                            if !hidden(u, v) {
                                ray.push((v as usize * w as usize + u as usize, d));
                            }
                        }
                    }
                    d += c.step_m;
                }
                ray
            })
            .collect();
        Ok(Self {
            config,
            rays,
            free: Vec::with_capacity(c.bearings as usize),
        })
    }

    /// The settings.
    #[must_use]
    pub const fn config(&self) -> EmptySpotConfig {
        self.config
    }

    /// The emptiest sector of a classified frame; `None` when no bearing has a
    /// single sample (a map of another size: every pixel `Unknown` gives
    /// obstacles at the first sample instead).
    pub fn find(&mut self, classes: &ClassMap) -> Option<EmptySpot> {
        let c = self.config;
        let n = self.rays.len();
        self.free.clear();
        for ray in &self.rays {
            let obstacle = ray
                .iter()
                .find(|&&(i, _)| !is_field(classes.at(i)))
                .map(|&(_, d)| d);
            let free = obstacle.unwrap_or(f64::INFINITY).min(c.radius_m);
            self.free.push((free, obstacle));
        }
        if self.rays.iter().all(Vec::is_empty) {
            return None;
        }
        let step = std::f64::consts::TAU / n as f64;
        let open = |k: usize| self.free[k % n].0 >= c.radius_m;
        // Widest circular run of open bearings; start scanning after a closed one.
        let mut best: Option<(usize, usize)> = None;
        if let Some(start) = (0..n).find(|&k| !open(k)) {
            let mut k = start + 1;
            while k <= start + n {
                if open(k) {
                    let first = k;
                    while k <= start + n && open(k) {
                        k += 1;
                    }
                    let len = k - first;
                    if best.is_none_or(|(_, l)| len > l) {
                        best = Some((first, len));
                    }
                } else {
                    k += 1;
                }
            }
        } else {
            best = Some((0, n));
        }
        let (first, len, free_m) = match best {
            Some((first, len)) => (first, len, c.radius_m),
            // Nothing free to the radius: the bearing free the farthest.
            None => {
                let k = (0..n)
                    .max_by(|&a, &b| self.free[a].0.total_cmp(&self.free[b].0))
                    .unwrap_or(0);
                (k, 1, self.free[k].0)
            }
        };
        let nearest_obstacle_m = (first..first + len)
            .filter_map(|k| self.free[k % n].1)
            .min_by(f64::total_cmp);
        let mid = (first as f64 + (len as f64 - 1.0) / 2.0) * step;
        Some(EmptySpot {
            bearing_rad: field::normalize_angle(mid),
            width_rad: len as f64 * step,
            nearest_obstacle_m,
            free_m,
        })
    }
}
