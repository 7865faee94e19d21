//! The geometry fit: one robust least-squares problem over every frame.
//!
//! Unknowns: the optical centre (u, v), the image rotation, a smooth
//! correction of the starting radial table (its log at `KNOTS` radii from the
//! body to the rim, linear between them: D(ρ) = D₀(ρ)·e^{s(ρ)}), and each
//! frame's pose. Residuals, all in pixels:
//!
//! - a line point's distance from the nearest line centre of the field, and a
//!   goal foot's from the goal's U outline, each divided by how many metres a
//!   pixel spans across that line there (radially dD/dρ, tangentially D/ρ);
//! - a post edge's bearing from the post's, times its radius (a vertical edge
//!   images along a ray through the true centre: this is what pins the centre).
//!
//! Priors (as residuals): each pose near where it was placed (σ 3 cm, 3°: a
//! uniform ±5 cm / ±5°), the rotation near its start (σ 10°; with the headings
//! free it is known only to the placing accuracy), the centre within 25 px,
//! the correction within 20 % and smooth (its second difference σ 1 %).
//!
//! Iteratively reweighted: Cauchy weights at 2.4 σ with σ the residuals'
//! robust scale, nothing beyond 6 σ, each pass solved by Levenberg–Marquardt
//! on a forward-difference Jacobian (27 unknowns for 5 frames; a frame's
//! residuals depend on its own pose only, so those columns cost one frame each).
//! Hand-written on nalgebra rather than a solver crate: the reweighting and the
//! frozen pixel scales are recomputed between passes, which a generic
//! least-squares driver does not model, and the loop is fifty lines.

use field::{Point2, Pose2, Vector2, World, normalize_angle};
use nalgebra::{DMatrix, DVector};
use omnivision::{Calibration, ImagePoint};
use selfloc::{FieldLines, GoalModel};

use crate::features::Observations;

/// Radii of the table correction, body to rim.
pub const KNOTS: usize = 9;
/// Prior standard deviation of a placed position, metres.
pub const PLACED_SIGMA_M: f64 = 0.03;
/// Prior standard deviation of a placed heading, radians (3°).
pub const PLACED_SIGMA_RAD: f64 = 0.052;
const ROTATION_SIGMA_RAD: f64 = 0.175;
const CENTRE_SIGMA_PX: f64 = 25.0;
const CORRECTION_SIGMA: f64 = 0.2;
const CURVATURE_SIGMA: f64 = 0.01;
/// Cauchy scale and cut-off, in units of the residuals' robust scale.
const CAUCHY: f64 = 2.4;
const CUT: f64 = 6.0;
/// Smallest noise scale assumed, pixels.
const MIN_SCALE_PX: f64 = 0.3;

/// What one observation is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// On a field line.
    Line,
    /// On the goal's U outline.
    Foot,
    /// On a post's vertical edge.
    Edge,
}

/// One frame's observations and where its robot was placed.
#[derive(Clone, Debug)]
pub struct FrameData {
    /// Image points and what they are.
    pub points: Vec<(ImagePoint, Kind)>,
    /// The placed pose.
    pub placed: Pose2<World>,
}

impl FrameData {
    /// The frame's points from its observations.
    #[must_use]
    pub fn new(obs: &Observations, placed: Pose2<World>) -> Self {
        let mut points = Vec::with_capacity(obs.lines.len() + obs.feet.len() + obs.edges.len());
        points.extend(obs.lines.iter().map(|p| (*p, Kind::Line)));
        points.extend(obs.feet.iter().map(|p| (*p, Kind::Foot)));
        points.extend(obs.edges.iter().map(|p| (*p, Kind::Edge)));
        Self { points, placed }
    }
}

/// The field model the residuals measure against.
pub struct Model {
    lines: FieldLines,
    goal: GoalModel,
    posts: [Point2<World>; 2],
}

impl Model {
    /// The model of `field`.
    #[must_use]
    pub fn new(field: &field::Field) -> Self {
        Self {
            lines: FieldLines::new(field),
            goal: GoalModel::own(field),
            posts: field.posts(field::GoalSide::Own),
        }
    }
}

/// The unknowns, packed: centre u, v, rotation, the correction's knots, then
/// x, y, heading per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Params(pub DVector<f64>);

const SHARED: usize = 3 + KNOTS;

impl Params {
    /// The start: `start`'s centre and rotation, no correction, the placed poses.
    #[must_use]
    pub fn start(start: &Calibration, frames: &[FrameData]) -> Self {
        let mut v = DVector::zeros(SHARED + 3 * frames.len());
        v[0] = start.centre().u;
        v[1] = start.centre().v;
        v[2] = start.image_rotation_rad();
        for (f, frame) in frames.iter().enumerate() {
            let p = frame.placed;
            v[SHARED + 3 * f] = p.position.x;
            v[SHARED + 3 * f + 1] = p.position.y;
            v[SHARED + 3 * f + 2] = p.heading();
        }
        Self(v)
    }

    /// The optical centre.
    #[must_use]
    pub fn centre(&self) -> ImagePoint {
        ImagePoint {
            u: self.0[0],
            v: self.0[1],
        }
    }

    /// The image rotation, radians.
    #[must_use]
    pub fn rotation_rad(&self) -> f64 {
        self.0[2]
    }

    /// The table correction's knots (log of the distance factor).
    #[must_use]
    pub fn knots(&self) -> &[f64] {
        &self.0.as_slice()[3..SHARED]
    }

    /// Frame `f`'s pose.
    #[must_use]
    pub fn pose(&self, f: usize) -> Pose2<World> {
        let i = SHARED + 3 * f;
        Pose2::from_xy_heading(self.0[i], self.0[i + 1], self.0[i + 2])
    }

    /// Index of frame `f`'s first pose unknown.
    #[must_use]
    pub const fn pose_index(f: usize) -> usize {
        SHARED + 3 * f
    }
}

/// The radii of the knots and the starting calibration.
pub struct Geometry<'a> {
    /// The starting calibration: its table is what the correction multiplies.
    pub start: &'a Calibration,
    /// Whether the image is mirrored.
    pub mirrored: bool,
    knot_px: [f64; KNOTS],
}

impl<'a> Geometry<'a> {
    /// Knots evenly from `start`'s body radius to its rim.
    #[must_use]
    pub fn new(start: &'a Calibration, mirrored: bool) -> Self {
        let (a, b) = (start.body_radius_px(), start.rim_radius_px());
        let mut knot_px = [0.0; KNOTS];
        for (k, r) in knot_px.iter_mut().enumerate() {
            *r = a + (b - a) * k as f64 / (KNOTS - 1) as f64;
        }
        Self {
            start,
            mirrored,
            knot_px,
        }
    }

    /// The knots' radii.
    #[must_use]
    pub const fn knot_px(&self) -> &[f64; KNOTS] {
        &self.knot_px
    }

    /// The correction s(ρ) and its slope, and each knot's weight in it.
    #[must_use]
    pub fn correction(&self, knots: &[f64], rho: f64) -> (f64, f64, [f64; KNOTS]) {
        let mut basis = [0.0; KNOTS];
        let r = &self.knot_px;
        if rho <= r[0] {
            basis[0] = 1.0;
            return (knots[0], 0.0, basis);
        }
        if rho >= r[KNOTS - 1] {
            basis[KNOTS - 1] = 1.0;
            return (knots[KNOTS - 1], 0.0, basis);
        }
        let k = r.partition_point(|x| *x <= rho).clamp(1, KNOTS - 1) - 1;
        let span = r[k + 1] - r[k];
        let t = (rho - r[k]) / span;
        basis[k] = 1.0 - t;
        basis[k + 1] = t;
        (
            knots[k] + t * (knots[k + 1] - knots[k]),
            (knots[k + 1] - knots[k]) / span,
            basis,
        )
    }

    /// Floor distance D and dD/dρ at radius ρ under the correction `knots`.
    #[must_use]
    pub fn distance(&self, knots: &[f64], rho: f64) -> Option<(f64, f64)> {
        let d0 = self.start.distance_at_radius(rho)?;
        let slope0 = self.start.metres_per_pixel_at(rho)?;
        let (s, ds, _) = self.correction(knots, rho);
        let e = s.exp();
        Some((d0 * e, e * (slope0 + d0 * ds)))
    }

    /// Image radius and robot-frame bearing of `q` about the centre in `x`.
    #[must_use]
    pub fn polar(&self, x: &Params, q: ImagePoint) -> (f64, f64) {
        let c = x.centre();
        let (du, dv) = (q.u - c.u, q.v - c.v);
        let y = if self.mirrored { du } else { -du };
        (
            du.hypot(dv),
            normalize_angle(y.atan2(-dv) + x.rotation_rad()),
        )
    }
}

/// A residual before weighting, pixels, and the pixel scale it was divided by.
fn residual(
    g: &Geometry<'_>,
    model: &Model,
    x: &Params,
    pose: Pose2<World>,
    q: ImagePoint,
    kind: Kind,
    scale: Option<f64>,
) -> Option<(f64, f64)> {
    let (rho, bearing) = g.polar(x, q);
    if rho < 1.0 {
        return None;
    }
    match kind {
        Kind::Line | Kind::Foot => {
            let (d, slope) = g.distance(x.knots(), rho)?;
            let phi = pose.heading() + bearing;
            let (s, c) = phi.sin_cos();
            let w = Point2::<World>::new(pose.position.x + d * c, pose.position.y + d * s);
            let (r, n) = match kind {
                Kind::Line => model.lines.residual(w),
                _ => model.goal.residual(w),
            };
            if !r.is_finite() {
                return None;
            }
            let scale = scale.unwrap_or_else(|| metres_per_pixel(n, c, s, slope, d / rho));
            Some((r / scale, scale))
        }
        Kind::Edge => {
            let best = model
                .posts
                .iter()
                .map(|p| {
                    let to: Vector2<World> = *p - pose.position;
                    normalize_angle(bearing - (to.angle() - pose.heading()))
                })
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))?;
            Some((rho * best, 1.0))
        }
    }
}

/// Metres per pixel across a line of world normal `n`, at a ray of world
/// direction (c, s) where a pixel spans `radial` m along the ray and
/// `tangential` m across it.
fn metres_per_pixel(n: Vector2<World>, c: f64, s: f64, radial: f64, tangential: f64) -> f64 {
    let nr = n.x * c + n.y * s;
    let nt = -n.x * s + n.y * c;
    (nr * radial).hypot(nt * tangential).max(1e-6)
}

/// The weighted problem of one pass: which points count, their weights and
/// frozen scales.
pub struct Pass<'a> {
    /// Geometry.
    pub geometry: &'a Geometry<'a>,
    /// Field model.
    pub model: &'a Model,
    /// The frames.
    pub frames: &'a [FrameData],
    /// Per frame, per point: (weight, frozen metres-per-pixel scale).
    pub weights: Vec<Vec<(f64, f64)>>,
    /// The residuals' robust scale, pixels.
    pub sigma_px: f64,
    /// The start of the priors.
    pub start: Params,
}

/// Data residuals of frame `f` (weighted, in units of σ), appended to `out`.
fn frame_residuals(pass: &Pass<'_>, x: &Params, f: usize, out: &mut Vec<f64>) {
    let pose = x.pose(f);
    for ((q, kind), (w, scale)) in pass.frames[f].points.iter().zip(&pass.weights[f]) {
        if *w <= 0.0 {
            continue;
        }
        let r = residual(pass.geometry, pass.model, x, pose, *q, *kind, Some(*scale))
            .map_or(0.0, |(r, _)| r);
        out.push(w.sqrt() * r / pass.sigma_px);
    }
}

/// The priors as residuals.
fn prior_residuals(pass: &Pass<'_>, x: &Params, out: &mut Vec<f64>) {
    let s = &pass.start;
    out.push((x.0[0] - s.0[0]) / CENTRE_SIGMA_PX);
    out.push((x.0[1] - s.0[1]) / CENTRE_SIGMA_PX);
    out.push(normalize_angle(x.0[2] - s.0[2]) / ROTATION_SIGMA_RAD);
    let k = x.knots();
    out.extend(k.iter().map(|v| v / CORRECTION_SIGMA));
    out.extend(
        k.windows(3)
            .map(|w| (w[0] - 2.0 * w[1] + w[2]) / CURVATURE_SIGMA),
    );
    for f in 0..pass.frames.len() {
        let (a, b) = (x.pose(f), pass.frames[f].placed);
        out.push((a.position.x - b.position.x) / PLACED_SIGMA_M);
        out.push((a.position.y - b.position.y) / PLACED_SIGMA_M);
        out.push(normalize_angle(a.heading() - b.heading()) / PLACED_SIGMA_RAD);
    }
}

fn all_residuals(pass: &Pass<'_>, x: &Params) -> (Vec<f64>, Vec<usize>) {
    let mut out = Vec::new();
    let mut starts = Vec::with_capacity(pass.frames.len() + 1);
    for f in 0..pass.frames.len() {
        starts.push(out.len());
        frame_residuals(pass, x, f, &mut out);
    }
    starts.push(out.len());
    prior_residuals(pass, x, &mut out);
    (out, starts)
}

/// Forward-difference steps of each unknown.
fn step(i: usize) -> f64 {
    match i {
        0 | 1 => 1e-3,
        _ => 1e-6,
    }
}

/// The Jacobian of [`all_residuals`] at `x`.
fn jacobian(pass: &Pass<'_>, x: &Params, r0: &[f64], starts: &[usize]) -> DMatrix<f64> {
    let n = x.0.len();
    let mut j = DMatrix::zeros(r0.len(), n);
    let frames = pass.frames.len();
    let data_end = starts[frames];
    let mut buf = Vec::with_capacity(r0.len());
    for i in 0..n {
        let h = step(i);
        let mut xp = x.clone();
        xp.0[i] += h;
        buf.clear();
        if i < SHARED {
            for f in 0..frames {
                frame_residuals(pass, &xp, f, &mut buf);
            }
            for (k, r) in buf.iter().enumerate() {
                j[(k, i)] = (r - r0[k]) / h;
            }
        } else {
            let f = (i - SHARED) / 3;
            frame_residuals(pass, &xp, f, &mut buf);
            for (k, r) in buf.iter().enumerate() {
                let row = starts[f] + k;
                j[(row, i)] = (r - r0[row]) / h;
            }
        }
        buf.clear();
        prior_residuals(pass, &xp, &mut buf);
        for (k, r) in buf.iter().enumerate() {
            j[(data_end + k, i)] = (r - r0[data_end + k]) / h;
        }
    }
    j
}

/// What a solve returns.
#[derive(Clone, Debug)]
pub struct Solved {
    /// The unknowns.
    pub params: Params,
    /// Covariance of the unknowns (inverse normal matrix, residuals in σ units).
    pub covariance: DMatrix<f64>,
    /// Σ of squared weighted residuals (data and priors).
    pub cost: f64,
}

/// Levenberg–Marquardt on one pass, from `x`.
#[must_use]
pub fn solve(pass: &Pass<'_>, x: Params, iterations: usize) -> Solved {
    let mut x = x;
    let mut lambda = 1e-3;
    let (mut r, mut starts) = all_residuals(pass, &x);
    let mut cost: f64 = r.iter().map(|v| v * v).sum();
    let mut normal = DMatrix::identity(x.0.len(), x.0.len());
    for _ in 0..iterations {
        let j = jacobian(pass, &x, &r, &starts);
        let rv = DVector::from_column_slice(&r);
        normal = j.transpose() * &j;
        let grad = j.transpose() * rv;
        let mut improved = false;
        for _ in 0..8 {
            let mut a = normal.clone();
            for d in 0..a.nrows() {
                a[(d, d)] += lambda * (a[(d, d)] + 1e-9);
            }
            let Some(delta) = a.cholesky().map(|c| c.solve(&(-&grad))) else {
                lambda *= 10.0;
                continue;
            };
            let candidate = Params(&x.0 + &delta);
            let (rc, sc) = all_residuals(pass, &candidate);
            let c: f64 = rc.iter().map(|v| v * v).sum();
            if c.is_finite() && c < cost {
                let small = delta.amax() < 1e-7;
                x = candidate;
                r = rc;
                starts = sc;
                cost = c;
                lambda = (lambda * 0.3).max(1e-9);
                improved = !small;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let covariance = normal
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::from_element(normal.nrows(), normal.ncols(), f64::NAN));
    Solved {
        params: x,
        covariance,
        cost,
    }
}

/// Every point's residual in pixels at `x` (NaN where it has none), per frame,
/// with the pixel scale each was divided by.
#[must_use]
pub fn residuals_px(
    g: &Geometry<'_>,
    model: &Model,
    frames: &[FrameData],
    x: &Params,
) -> Vec<Vec<(f64, f64)>> {
    frames
        .iter()
        .enumerate()
        .map(|(f, frame)| {
            let pose = x.pose(f);
            frame
                .points
                .iter()
                .map(|(q, kind)| {
                    residual(g, model, x, pose, *q, *kind, None).unwrap_or((f64::NAN, 1.0))
                })
                .collect()
        })
        .collect()
}

/// The robust scale (1.4826 × median absolute residual) of `r`, pixels.
#[must_use]
pub fn robust_scale(r: impl Iterator<Item = f64>) -> f64 {
    let mut a: Vec<f64> = r.filter(|v| v.is_finite()).map(f64::abs).collect();
    if a.is_empty() {
        return f64::INFINITY;
    }
    let k = a.len() / 2;
    let (_, m, _) = a.select_nth_unstable_by(k, f64::total_cmp);
    (1.4826 * *m).max(MIN_SCALE_PX)
}

/// Cauchy weight of a residual of `r` σ, zero beyond the cut.
#[must_use]
pub fn weight(r_sigma: f64) -> f64 {
    if !r_sigma.is_finite() || r_sigma.abs() > CUT {
        return 0.0;
    }
    1.0 / (1.0 + (r_sigma / CAUCHY).powi(2))
}

/// True when a residual of `r` σ is an inlier (within three σ).
#[must_use]
pub fn inlier(r_sigma: f64) -> bool {
    r_sigma.is_finite() && r_sigma.abs() <= 3.0
}

/// Fits from `x`, priors about `prior`: reweighting passes (at most
/// `passes`) until the unknowns settle. With `near_m`, only points whose floor
/// distance (at the current unknowns) is within it count: the coarse stage,
/// where far points are still too far off to be matched to the right line.
#[must_use]
pub fn fit(
    g: &Geometry<'_>,
    model: &Model,
    frames: &[FrameData],
    prior: &Params,
    x: Params,
    near_m: Option<f64>,
    passes: usize,
) -> Solved {
    let mut x = x;
    let mut last = None;
    for _ in 0..passes.max(1) {
        let res = residuals_px(g, model, frames, &x);
        let counts = |f: usize, k: usize| {
            let Some(limit) = near_m else {
                return true;
            };
            let (rho, _) = g.polar(&x, frames[f].points[k].0);
            g.distance(x.knots(), rho).is_some_and(|(d, _)| d <= limit)
        };
        let sigma = robust_scale(
            res.iter()
                .enumerate()
                .flat_map(|(f, r)| r.iter().enumerate().map(move |(k, v)| (f, k, v.0)))
                .filter(|(f, k, _)| counts(*f, *k))
                .map(|(_, _, v)| v),
        );
        let weights = res
            .iter()
            .enumerate()
            .map(|(f, r)| {
                r.iter()
                    .enumerate()
                    .map(|(k, (v, scale))| {
                        let w = if counts(f, k) { weight(v / sigma) } else { 0.0 };
                        (w, *scale)
                    })
                    .collect()
            })
            .collect();
        let pass = Pass {
            geometry: g,
            model,
            frames,
            weights,
            sigma_px: sigma,
            start: prior.clone(),
        };
        let solved = solve(&pass, x.clone(), 6);
        let moved = (&solved.params.0 - &x.0).amax();
        x = solved.params.clone();
        last = Some(solved);
        if moved < 1e-4 {
            break;
        }
    }
    last.unwrap_or_else(|| Solved {
        covariance: DMatrix::from_element(x.0.len(), x.0.len(), f64::NAN),
        params: x,
        cost: f64::INFINITY,
    })
}

/// A score to compare fits on the same points: each point's squared residual
/// in units of `sigma_px`, capped at 3² (an outlier costs the same whatever
/// it is), plus the priors' squares about `prior`. Unlike the fits' own costs
/// it does not depend on which points each fit took as inliers, nor on the
/// scale each estimated.
#[must_use]
pub fn score(
    g: &Geometry<'_>,
    model: &Model,
    frames: &[FrameData],
    prior: &Params,
    x: &Params,
    sigma_px: f64,
) -> f64 {
    let data: f64 = residuals_px(g, model, frames, x)
        .iter()
        .flatten()
        .map(|(r, _)| {
            let z = r / sigma_px;
            if z.is_finite() { (z * z).min(9.0) } else { 9.0 }
        })
        .sum();
    let pass = Pass {
        geometry: g,
        model,
        frames,
        weights: Vec::new(),
        sigma_px,
        start: prior.clone(),
    };
    let mut priors = Vec::new();
    prior_residuals(&pass, x, &mut priors);
    data + priors.iter().map(|v| v * v).sum::<f64>()
}
