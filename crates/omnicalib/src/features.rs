//! What a calibration frame shows of the field model, as image points found
//! without any calibration beyond a rough centre and annulus:
//!
//! - **line points**: the middle of each short bright run (the weakest channel
//!   above the frame's white level) with carpet on both sides, along rays out
//!   from the centre and along circles around it (lines seen across and along);
//! - **goal feet**: where a ray first passes from carpet into the own goal's
//!   colour (the foot of the goal's inner faces);
//! - **post edges**: where a circle passes into or out of the goal's colour with
//!   the same edge on the neighbouring circles (a vertical edge: a post).
//!
//! Every point is placed to a fraction of a pixel: a run's ends where the
//! weakest channel crosses the white level, an edge where the colour is halfway
//! between the two sides' colours.

use omnivision::{ImagePoint, RgbView};

use crate::looks::{Looks, sample, weakest};

/// Samples per pixel along a scan.
const STEP_PX: f64 = 0.5;
/// Rays out from the centre.
const RAYS: usize = 1440;
/// Radii between circle scans, pixels.
const CIRCLE_SPACING_PX: f64 = 2.0;
/// Longest line run, pixels (a 12.5 cm line 0.4 m away is about 15 px wide).
const MAX_RUN_PX: f64 = 24.0;
/// The carpet sought beside a run: samples 1.5–4 px beyond each end.
const BESIDE: std::ops::RangeInclusive<usize> = 3..=8;

/// The points of one frame.
#[derive(Clone, Debug, Default)]
pub struct Observations {
    /// Middles of line crossings.
    pub lines: Vec<ImagePoint>,
    /// Feet of the own goal's inner faces.
    pub feet: Vec<ImagePoint>,
    /// Points on the own goal's posts (vertical edges).
    pub edges: Vec<ImagePoint>,
}

/// Where to scan: the centre and the annulus, pixels.
#[derive(Clone, Copy, Debug)]
pub struct Annulus {
    /// Centre.
    pub centre: ImagePoint,
    /// Inner radius.
    pub inner_px: f64,
    /// Outer radius.
    pub outer_px: f64,
}

struct Scan {
    points: Vec<ImagePoint>,
    rgb: Vec<[f32; 3]>,
}

impl Scan {
    fn along(frame: RgbView<'_>, at: impl Iterator<Item = ImagePoint>) -> Self {
        let mut points = Vec::new();
        let mut rgb = Vec::new();
        for p in at {
            if let Some(c) = sample(frame, p) {
                points.push(p);
                rgb.push(c);
            }
        }
        Self { points, rgb }
    }

    /// The point at fractional sample index `t`.
    fn at(&self, t: f64) -> Option<ImagePoint> {
        let i = t.floor();
        if i < 0.0 {
            return None;
        }
        let i = i as usize;
        let a = *self.points.get(i)?;
        let b = *self.points.get(i + 1).unwrap_or(&a);
        let f = t - i as f64;
        Some(ImagePoint {
            u: a.u + f * (b.u - a.u),
            v: a.v + f * (b.v - a.v),
        })
    }

    /// Fraction of the samples at `indices` that are carpet.
    fn carpet_share(&self, looks: &Looks, indices: impl Iterator<Item = Option<usize>>) -> f32 {
        let (mut n, mut yes) = (0, 0);
        for i in indices {
            n += 1;
            if i.and_then(|i| self.rgb.get(i))
                .is_some_and(|c| looks.is_carpet(*c))
            {
                yes += 1;
            }
        }
        if n == 0 { 0.0 } else { yes as f32 / n as f32 }
    }

    /// Middles of the short bright runs with carpet on both sides.
    fn line_points(&self, looks: &Looks, out: &mut Vec<ImagePoint>) {
        let m: Vec<f32> = self.rgb.iter().map(|c| weakest(*c)).collect();
        let t = looks.white_level;
        let max_len = (MAX_RUN_PX / STEP_PX) as usize;
        let mut i = 1;
        while i < m.len() {
            if !(m[i] > t && m[i - 1] <= t) {
                i += 1;
                continue;
            }
            let start = i;
            while i < m.len() && m[i] > t {
                i += 1;
            }
            if i >= m.len() || i - start > max_len {
                continue;
            }
            let end = i; // first sample below again
            // Fractional crossings of the white level at both ends.
            let cross = |a: usize, b: usize| {
                let (ma, mb) = (m[a], m[b]);
                a as f64 + f64::from((t - ma) / (mb - ma))
            };
            let first = cross(start - 1, start);
            let last = cross(end - 1, end);
            let before = BESIDE.map(|k| start.checked_sub(k));
            let after = BESIDE.map(|k| Some(end - 1 + k));
            if self.carpet_share(looks, before) >= 0.5
                && self.carpet_share(looks, after) >= 0.5
                && let Some(p) = self.at(0.5 * (first + last))
            {
                out.push(p);
            }
        }
    }

    /// Where the colour passes from plateau `a` (samples before `i`) to plateau
    /// `b` (from `j` on): the fractional index where it is halfway between them.
    fn halfway(&self, i: usize, j: usize) -> Option<f64> {
        let mean = |r: std::ops::Range<usize>| {
            let mut s = [0.0f32; 3];
            let n = r.len() as f32;
            for k in r {
                let c = self.rgb.get(k)?;
                for (sk, ck) in s.iter_mut().zip(c) {
                    *sk += ck / n;
                }
            }
            Some(s)
        };
        let a = mean(i.checked_sub(4)?..i)?;
        let b = mean(j..j + 4)?;
        let ab: [f32; 3] = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len2 = ab.iter().map(|x| x * x).sum::<f32>();
        if len2 < 100.0 {
            return None; // the sides hardly differ
        }
        let frac = |k: usize| -> Option<f32> {
            let c = self.rgb.get(k)?;
            Some((0..3).map(|q| (c[q] - a[q]) * ab[q]).sum::<f32>() / len2)
        };
        // The last sample below one half, then interpolate to the next.
        let mut prev = (i.checked_sub(1)?, frac(i.checked_sub(1)?)?);
        for k in i..=j {
            let f = frac(k)?;
            if f >= 0.5 {
                let (pk, pf) = prev;
                let t = if f > pf { (0.5 - pf) / (f - pf) } else { 0.5 };
                return Some(pk as f64 + f64::from(t.clamp(0.0, 1.0)) * (k - pk) as f64);
            }
            prev = (k, f);
        }
        None
    }

    /// Transitions from at least three carpet samples into at least five goal
    /// samples (at most three mixed samples between), as fractional indices;
    /// with `first_only`, the first one.
    fn goal_feet(&self, looks: &Looks, first_only: bool, out: &mut Vec<f64>) {
        self.transitions(looks, first_only, true, out);
    }

    /// Transitions between the goal's colour (at least five samples) and any
    /// steady other colour (at least four samples), either way.
    fn goal_edges(&self, looks: &Looks, out: &mut Vec<f64>) {
        self.transitions(looks, false, false, out);
    }

    fn transitions(&self, looks: &Looks, first_only: bool, from_carpet: bool, out: &mut Vec<f64>) {
        let goal: Vec<bool> = self.rgb.iter().map(|c| looks.is_goal(*c)).collect();
        let n = goal.len();
        let steady = |r: std::ops::Range<usize>, want: bool| {
            r.end <= n && goal[r.clone()].iter().all(|g| *g == want)
        };
        let mut k = 4;
        while k + 5 < n {
            // k: first goal sample after a non-goal one.
            if !goal[k] || goal[k - 1] {
                k += 1;
                continue;
            }
            // Up to three mixed samples between the other side's plateau and here.
            let found = (1..=4usize).find_map(|gap| {
                let end = k.checked_sub(gap)?; // last sample of the other side
                let other = end.checked_sub(3)?..end + 1;
                let ok = steady(other.clone(), false)
                    && (!from_carpet || other.clone().all(|q| looks.is_carpet(self.rgb[q])));
                ok.then_some(end + 1)
            });
            if let Some(i) = found
                && steady(k..k + 5, true)
                && let Some(t) = self.halfway(i, k)
            {
                out.push(t);
                if first_only {
                    return;
                }
            }
            k += 1;
        }
        if from_carpet {
            return;
        }
        // The other way: out of the goal into a steady other colour.
        let mut k = 5;
        while k + 4 < n {
            if goal[k] || !goal[k - 1] {
                k += 1;
                continue;
            }
            let found = (0..=3usize).find_map(|gap| {
                let start = k + gap;
                steady(start..start + 4, false).then_some(start)
            });
            if let Some(j) = found
                && steady(k - 5..k, true)
                && let Some(t) = self.halfway(k, j)
            {
                out.push(t);
            }
            k += 1;
        }
    }
}

/// The points of `frame` inside `annulus`.
#[must_use]
pub fn observe(frame: RgbView<'_>, annulus: Annulus, looks: &Looks) -> Observations {
    let mut obs = Observations::default();
    let c = annulus.centre;
    let (r0, r1) = (annulus.inner_px + 3.0, annulus.outer_px - 3.0);
    if r1 <= r0 {
        return obs;
    }
    let steps = ((r1 - r0) / STEP_PX) as usize;
    let mut marks = Vec::new();
    for k in 0..RAYS {
        let a = std::f64::consts::TAU * k as f64 / RAYS as f64;
        let (s, co) = a.sin_cos();
        let scan = Scan::along(
            frame,
            (0..=steps).map(|i| {
                let r = r0 + i as f64 * STEP_PX;
                ImagePoint {
                    u: c.u + r * co,
                    v: c.v + r * s,
                }
            }),
        );
        scan.line_points(looks, &mut obs.lines);
        marks.clear();
        scan.goal_feet(looks, true, &mut marks);
        obs.feet.extend(marks.iter().filter_map(|t| scan.at(*t)));
    }
    // Circles: lines seen along, and the goal's vertical edges.
    let mut edges_by_circle: Vec<Vec<ImagePoint>> = Vec::new();
    let mut r = r0;
    while r <= r1 {
        let n = (std::f64::consts::TAU * r / STEP_PX).ceil() as usize;
        let scan = Scan::along(
            frame,
            (0..n).map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                ImagePoint {
                    u: c.u + r * a.cos(),
                    v: c.v + r * a.sin(),
                }
            }),
        );
        scan.line_points(looks, &mut obs.lines);
        marks.clear();
        scan.goal_edges(looks, &mut marks);
        edges_by_circle.push(marks.iter().filter_map(|t| scan.at(*t)).collect());
        r += CIRCLE_SPACING_PX;
    }
    // A post is vertical: its edge continues on the circles inside and outside.
    let near = |p: &ImagePoint, ring: Option<&Vec<ImagePoint>>| {
        ring.is_some_and(|ps| ps.iter().any(|q| (q.u - p.u).hypot(q.v - p.v) < 3.0))
    };
    for (k, ring) in edges_by_circle.iter().enumerate() {
        for p in ring {
            let inside = k.checked_sub(1).and_then(|j| edges_by_circle.get(j));
            if near(p, inside) && near(p, edges_by_circle.get(k + 1)) {
                obs.edges.push(*p);
            }
        }
    }
    thin(&mut obs.lines, 2.0);
    obs
}

/// Keeps one point per `cell_px` square (near the centre the rays crowd).
fn thin(points: &mut Vec<ImagePoint>, cell_px: f64) {
    let mut seen = std::collections::HashSet::new();
    points.retain(|p| {
        seen.insert((
            (p.u / cell_px).floor() as i64,
            (p.v / cell_px).floor() as i64,
        ))
    });
}
