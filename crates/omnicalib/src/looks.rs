//! A provisional colour model taken from the frame itself, for finding the
//! geometry before any colour threshold is fitted: the carpet is the colour
//! that fills the floor around the robot, white is what is brighter in its
//! weakest channel than almost everything else, the goal is the colour where
//! the model (through the starting calibration) puts its inner faces. Colours
//! are compared by chromaticity and log brightness, so a global gain, a tint and
//! vignetting move them little.

use omnivision::{Calibration, ImagePoint, RgbView};

use crate::model::Prediction;

/// Weight of log brightness against chromaticity (a 30 % vignetting moves a
/// colour by 0.05).
const BRIGHTNESS_WEIGHT: f32 = 0.15;
/// Most distance from a prototype to count as its colour.
const MAX_DISTANCE: f32 = 0.07;

/// A colour as compared here: chromaticity (r, g) and weighted log brightness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look([f32; 3]);

impl Look {
    /// The look of an RGB colour (0–255 per channel).
    #[must_use]
    pub fn of(rgb: [f32; 3]) -> Self {
        let s = rgb[0] + rgb[1] + rgb[2] + 3.0;
        Self([rgb[0] / s, rgb[1] / s, BRIGHTNESS_WEIGHT * s.ln()])
    }

    /// Distance between two looks.
    #[must_use]
    pub fn distance(self, other: Self) -> f32 {
        let d = |i: usize| self.0[i] - other.0[i];
        (d(0) * d(0) + d(1) * d(1) + d(2) * d(2)).sqrt()
    }
}

/// The frame's carpet and goal colours and its white level.
#[derive(Clone, Copy, Debug)]
pub struct Looks {
    /// The carpet's median colour.
    pub carpet: Look,
    /// The own goal's median colour, when the model shows enough of it.
    pub goal: Option<Look>,
    /// Weakest channel above which a pixel is bright enough to be white.
    pub white_level: f32,
    carpet_radius: f32,
    goal_radius: f32,
}

/// The weakest channel of a colour: high only for white (and greys).
#[must_use]
pub fn weakest(rgb: [f32; 3]) -> f32 {
    rgb[0].min(rgb[1]).min(rgb[2])
}

fn median(mut v: Vec<f32>) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let k = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(k, f32::total_cmp);
    Some(*m)
}

fn median_rgb(px: &[[f32; 3]]) -> Option<[f32; 3]> {
    Some([
        median(px.iter().map(|p| p[0]).collect())?,
        median(px.iter().map(|p| p[1]).collect())?,
        median(px.iter().map(|p| p[2]).collect())?,
    ])
}

/// How far a colour's chromaticity is from grey.
fn chroma(rgb: [f32; 3]) -> f32 {
    let s = rgb[0] + rgb[1] + rgb[2] + 3.0;
    let (r, g) = (rgb[0] / s - 1.0 / 3.0, rgb[1] / s - 1.0 / 3.0);
    r.hypot(g)
}

/// Pixel (u, v) as floats.
fn rgb_at(frame: RgbView<'_>, u: u32, v: u32) -> Option<[f32; 3]> {
    frame
        .pixel(u, v)
        .map(|p| [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])])
}

impl Looks {
    /// The looks of `frame`: the carpet from the inner third of the annulus
    /// about `calibration`'s centre, white from the brightest weakest channels
    /// of the annulus, the goal from the pixels `predicted` puts well inside the
    /// goal's inner faces (`goal` names that surface). `None` when the frame
    /// shows no carpet around the robot.
    #[must_use]
    pub fn of_frame(
        frame: RgbView<'_>,
        calibration: &Calibration,
        predicted: Option<&Prediction>,
        goal: omnirender::Surface,
    ) -> Option<Self> {
        let (w, h) = (frame.width(), frame.height());
        let c = calibration.centre();
        let body = calibration.body_radius_px();
        let rim = calibration.rim_radius_px();
        let near = body + 0.35 * (rim - body);
        let mut ring = Vec::new();
        let mut weak = Vec::new();
        // Every other pixel: plenty for medians and percentiles.
        for v in (0..h).step_by(2) {
            for u in (0..w).step_by(2) {
                let rho = (f64::from(u) - c.u).hypot(f64::from(v) - c.v);
                if rho < body + 4.0 || rho > rim - 4.0 {
                    continue;
                }
                let Some(p) = rgb_at(frame, u, v) else {
                    continue;
                };
                weak.push(weakest(p));
                if rho < near {
                    ring.push(p);
                }
            }
        }
        if ring.len() < 100 {
            return None;
        }
        let carpet_rgb = median_rgb(&ring)?;
        // Lines, the goals' outer faces and the poles' tops are a few per cent
        // of the annulus: the 99.5th percentile of the weakest channel is white.
        weak.sort_by(f32::total_cmp);
        let top = weak[((weak.len() as f32 * 0.995) as usize).min(weak.len() - 1)];
        let white_level = 0.5 * (weakest(carpet_rgb) + top);
        let carpet = Look::of(carpet_rgb);
        // The goal where the starting model puts its inner faces: only the
        // saturated pixels there that are not the carpet (the start may be a
        // few pixels and degrees off, so some of the region is something else).
        let goal_rgb = predicted.and_then(|p| {
            let mut px = Vec::new();
            for (i, s) in p.surfaces.iter().enumerate() {
                if *s == goal && p.interior_px[i] > 6.0 {
                    let (u, v) = (i as u32 % p.width, i as u32 / p.width);
                    if let Some(c) = rgb_at(frame, u, v)
                        && Look::of(c).distance(carpet) > 2.0 * MAX_DISTANCE
                        && chroma(c) > 0.06
                    {
                        px.push(c);
                    }
                }
            }
            (px.len() >= 100).then(|| median_rgb(&px)).flatten()
        });
        let goal_look = goal_rgb.map(Look::of);
        // Each colour owns at most half the way to the other.
        let apart = goal_look.map_or(f32::INFINITY, |g| g.distance(carpet));
        let radius = MAX_DISTANCE.min(0.45 * apart);
        Some(Self {
            carpet,
            goal: goal_look,
            white_level,
            carpet_radius: radius,
            goal_radius: radius,
        })
    }

    /// True when `rgb` looks like the carpet.
    #[must_use]
    pub fn is_carpet(&self, rgb: [f32; 3]) -> bool {
        Look::of(rgb).distance(self.carpet) <= self.carpet_radius
    }

    /// True when `rgb` looks like the own goal.
    #[must_use]
    pub fn is_goal(&self, rgb: [f32; 3]) -> bool {
        self.goal
            .is_some_and(|g| Look::of(rgb).distance(g) <= self.goal_radius)
    }

    /// True when `rgb` is bright enough in its weakest channel to be white.
    #[must_use]
    pub fn is_bright(&self, rgb: [f32; 3]) -> bool {
        weakest(rgb) > self.white_level
    }
}

/// Bilinear RGB at a fractional pixel; `None` outside the frame.
#[must_use]
pub fn sample(frame: RgbView<'_>, p: ImagePoint) -> Option<[f32; 3]> {
    let (w, h) = (f64::from(frame.width()), f64::from(frame.height()));
    if !(p.u >= 0.0 && p.v >= 0.0 && p.u <= w - 1.0 && p.v <= h - 1.0) {
        return None;
    }
    let (u0, v0) = (p.u.floor(), p.v.floor());
    let (fu, fv) = ((p.u - u0) as f32, (p.v - v0) as f32);
    let (u0, v0) = (u0 as u32, v0 as u32);
    let (u1, v1) = (
        (u0 + 1).min(frame.width() - 1),
        (v0 + 1).min(frame.height() - 1),
    );
    let (a, b, c, d) = (
        rgb_at(frame, u0, v0)?,
        rgb_at(frame, u1, v0)?,
        rgb_at(frame, u0, v1)?,
        rgb_at(frame, u1, v1)?,
    );
    let mut out = [0.0; 3];
    for k in 0..3 {
        let top = a[k] + fu * (b[k] - a[k]);
        let bottom = c[k] + fu * (d[k] - c[k]);
        out[k] = top + fv * (bottom - top);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looks_ignore_gain_mostly_and_tell_colours_apart() {
        let carpet = Look::of([40.0, 130.0, 40.0]);
        let dim = Look::of([20.0, 65.0, 20.0]);
        let white = Look::of([230.0, 230.0, 230.0]);
        let blue = Look::of([20.0, 60.0, 190.0]);
        // Half the light moves a colour by 0.15·ln 2 ≈ 0.10 at most.
        assert!(carpet.distance(dim) < 0.11);
        assert!(carpet.distance(white) > 0.2);
        assert!(carpet.distance(blue) > 0.2);
        assert_eq!(weakest([40.0, 130.0, 20.0]), 20.0);
    }
}
