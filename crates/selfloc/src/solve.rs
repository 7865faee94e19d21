//! Stage 5: posture from the two posts and the goal's foot points.
//!
//! Candidates come from closed forms (two ranges: intersecting circles, i.e. the
//! law of cosines; one range and two bearings: a 1-D root search over the
//! heading). Each is refined by Gauss–Newton (with Huber weights) on the post
//! bearings and on the distances of the foot points from the goal's U outline;
//! the candidate with the lowest cost wins.

use field::{Point2, Vector2, World, angle_difference, normalize_angle};
use nalgebra::{Matrix3, Vector3};

use crate::field_lines::FieldLines;
use crate::posts::{FootPoint, PostObservation};
use crate::segments;

/// White line points and the field's line model they are fitted to.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LineObservations<'a> {
    pub model: &'a FieldLines,
    /// Robot-frame line points (empty: lines unused).
    pub points: &'a [FootPoint],
}

/// What a posture is scored on: the own goal's geometry, the posts' bearings,
/// the goal's foot points and the white line points.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Evidence<'a> {
    pub goal: &'a GoalModel,
    pub bearings: &'a [Bearing],
    pub feet: &'a [FootPoint],
    pub lines: LineObservations<'a>,
}

/// The own goal's geometry in the world frame, posts in counter-clockwise order
/// as seen from the field.
#[derive(Clone, Copy, Debug)]
pub struct GoalModel {
    /// The post at the clockwise end of the goal seen from the field.
    pub start_post: Point2<World>,
    /// The post at the counter-clockwise end.
    pub end_post: Point2<World>,
    /// Inner faces: back wall and the two side walls, as segments.
    pub segments: [(Point2<World>, Point2<World>); 3],
}

impl GoalModel {
    /// The own goal of `field`.
    #[must_use]
    pub fn own(field: &field::Field) -> Self {
        let [p0, p1] = field.posts(field::GoalSide::Own);
        let depth = field.config().goal.depth_m;
        let back = Vector2::new(-depth, 0.0);
        let (b0, b1) = (p0 + back, p1 + back);
        // Seen from the field (+x), counter-clockwise runs from +y to −y.
        Self {
            start_post: p1,
            end_post: p0,
            segments: [(b0, b1), (p0, b0), (p1, b1)],
        }
    }

    /// Signed distance of world point `w` from the goal's U outline (inner
    /// faces' feet) and its gradient with respect to `w`.
    #[must_use]
    pub fn residual(&self, w: Point2<World>) -> (f64, Vector2<World>) {
        outline_residual(self, w)
    }
}

/// A pose as (x, y, heading).
pub(crate) type State = Vector3<f64>;

/// What the refinement returns.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fit {
    pub state: State,
    pub cost: f64,
    /// Inverse of the weighted normal matrix (before scaling).
    pub information_inverse: Matrix3<f64>,
    pub inliers: usize,
    pub rms_foot_m: f64,
    /// RMS of the inliers' residuals divided by their uncertainty.
    pub rms_normalized: f64,
    pub max_bearing_residual_rad: f64,
    /// Line points within the inlier bound, and their normalized RMS.
    pub line_inliers: usize,
    pub line_rms_normalized: f64,
}

fn heading_from(pos: Point2<World>, post: Point2<World>, bearing: f64) -> f64 {
    normalize_angle((post - pos).angle() - bearing)
}

/// Candidates from the two ranges (circle intersection on the field side).
pub(crate) fn two_range_candidate(
    goal: &GoalModel,
    s: &PostObservation,
    e: &PostObservation,
) -> Option<State> {
    let (rs, re) = (s.range_m?, e.range_m?);
    let base = goal.end_post - goal.start_post;
    let c = base.norm();
    // Law of cosines: distance along the base from the start post, and off it.
    let along = (rs * rs - re * re + c * c) / (2.0 * c);
    let off = (rs * rs - along * along).max(0.0).sqrt();
    let u = base * (1.0 / c);
    // The end post lies counter-clockwise of the start post by less than π, so
    // the robot stands left of the line start → end (for the own goal: +x).
    let normal = Vector2::new(-u.y, u.x);
    let pos = goal.start_post + u * along + normal * off;
    let h1 = heading_from(pos, goal.start_post, s.bearing_rad);
    let h2 = heading_from(pos, goal.end_post, e.bearing_rad);
    let h = normalize_angle(h1 + angle_difference(h2, h1) / 2.0);
    Some(State::new(pos.x, pos.y, h))
}

/// Candidates from one post's range and both bearings: headings where the other
/// post appears at its measured bearing. Writes up to `out.len()` states.
pub(crate) fn one_range_candidates(
    anchor: Point2<World>,
    anchor_obs: &PostObservation,
    other: Point2<World>,
    other_bearing: f64,
    out: &mut [State],
) -> usize {
    let Some(r) = anchor_obs.range_m else {
        return 0;
    };
    let position = |h: f64| anchor - Vector2::from_angle(h + anchor_obs.bearing_rad) * r;
    let f = |h: f64| angle_difference((other - position(h)).angle() - h, other_bearing);
    const STEPS: usize = 180;
    let mut found = 0;
    let step = std::f64::consts::TAU / STEPS as f64;
    let mut prev = f(-std::f64::consts::PI);
    for i in 1..=STEPS {
        let h = -std::f64::consts::PI + i as f64 * step;
        let cur = f(h);
        // A sign change with small values is a root; large values are the ±π wrap.
        if prev.signum() != cur.signum() && prev.abs() < 1.0 && cur.abs() < 1.0 && found < out.len()
        {
            let (mut lo, mut hi, mut flo) = (h - step, h, prev);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                let fm = f(mid);
                if fm.signum() == flo.signum() {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            let hh = 0.5 * (lo + hi);
            let p = position(hh);
            out[found] = State::new(p.x, p.y, normalize_angle(hh));
            found += 1;
        }
        prev = cur;
    }
    found
}

/// Candidates from the two posts' bearings alone (both ranges unknown): the robot
/// stands on the arc from which the goal's mouth subtends the angle between the
/// bearings (the inscribed-angle circle through both posts), on the field side.
/// The arc is scanned and the local minima of the cost kept (best first), up to
/// `out.len()`.
pub(crate) fn two_bearing_candidates(ev: &Evidence<'_>, out: &mut [State]) -> usize {
    let goal = ev.goal;
    let [s, e] = ev.bearings else {
        return 0;
    };
    // The angle the mouth subtends, counter-clockwise from the start post.
    let gamma = normalize_angle(e.bearing_rad - s.bearing_rad);
    if !(gamma > 0.0 && gamma < std::f64::consts::PI) {
        return 0;
    }
    let base = goal.end_post - goal.start_post;
    let c = base.norm();
    let u = base * (1.0 / c);
    let normal = Vector2::new(-u.y, u.x);
    // Centre on the bisector, on the field side when the angle is acute.
    let radius = c / (2.0 * gamma.sin());
    let centre = goal.start_post + u * (c / 2.0) + normal * (c / (2.0 * gamma.tan()));
    // Points of the arc on the field side: angles from the centre between the
    // directions to the two posts, going round through the field side.
    let to = |p: Point2<World>| (p - centre).angle();
    let (a0, a1) = (to(goal.end_post), to(goal.start_post));
    let sweep = (a1 - a0).rem_euclid(std::f64::consts::TAU);
    const STEPS: usize = 96;
    let state = |i: usize| {
        let t = a0 + sweep * (i as f64 + 0.5) / STEPS as f64;
        let p = centre + Vector2::from_angle(t) * radius;
        let h1 = heading_from(p, s.at, s.bearing_rad);
        let h2 = heading_from(p, e.at, e.bearing_rad);
        State::new(
            p.x,
            p.y,
            normalize_angle(h1 + angle_difference(h2, h1) / 2.0),
        )
    };
    scan_minima::<STEPS>(ev, false, state, out)
}

/// Residual and gradient (w.r.t. world point) of a point's distance to the outline.
pub(crate) fn outline_residual(goal: &GoalModel, w: Point2<World>) -> (f64, Vector2<World>) {
    segments::nearest(&goal.segments, w)
        .map_or((f64::INFINITY, Vector2::zeros()), |(r, g, _)| (r, g))
}

/// A landmark seen at a bearing.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bearing {
    /// Where it stands.
    pub at: Point2<World>,
    /// Robot-frame bearing measured, radians.
    pub bearing_rad: f64,
    /// Its uncertainty, radians.
    pub sigma_rad: f64,
}

/// Gauss–Newton with Huber weights from `start`.
pub(crate) fn refine(ev: &Evidence<'_>, start: State, max_iterations: usize) -> Fit {
    let (goal, bearings, feet, lines) = (ev.goal, ev.bearings, ev.feet, ev.lines);
    const HUBER: f64 = 2.5;
    let mut x = start;
    let mut info = Matrix3::identity();
    let mut cost = f64::INFINITY;
    for iteration in 0..max_iterations {
        let mut jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        cost = 0.0;
        let (s, c) = x.z.sin_cos();
        let pos = Point2::<World>::new(x.x, x.y);
        let mut add = |r: f64, j: Vector3<f64>, sigma: f64| {
            let z = r / sigma;
            let w = if z.abs() <= HUBER {
                1.0
            } else {
                HUBER / z.abs()
            };
            let wj = j * (w / (sigma * sigma));
            jtj += wj * j.transpose();
            jtr += wj * r;
            cost += if z.abs() <= HUBER {
                z * z
            } else {
                2.0 * HUBER * z.abs() - HUBER * HUBER
            };
        };
        for b in bearings {
            let d = b.at - pos;
            let q = d.dot(d);
            let r = angle_difference(d.angle() - x.z, b.bearing_rad);
            add(r, Vector3::new(d.y / q, -d.x / q, -1.0), b.sigma_rad);
        }
        for f in feet {
            let w = Point2::new(x.x + c * f.x - s * f.y, x.y + s * f.x + c * f.y);
            let (r, g) = outline_residual(goal, w);
            // ∂w/∂heading = perp(w − pos).
            let dh = Vector2::<World>::new(-(w.y - x.y), w.x - x.x);
            add(r, Vector3::new(g.x, g.y, g.dot(dh)), f.sigma_m);
        }
        for f in lines.points {
            let w = Point2::new(x.x + c * f.x - s * f.y, x.y + s * f.x + c * f.y);
            let (r, g) = lines.model.residual(w);
            let dh = Vector2::<World>::new(-(w.y - x.y), w.x - x.x);
            add(r, Vector3::new(g.x, g.y, g.dot(dh)), f.sigma_m);
        }
        let Some(inv) = jtj.try_inverse() else {
            break;
        };
        info = inv;
        let step = -(inv * jtr);
        x += step;
        x.z = normalize_angle(x.z);
        if step.xy().norm() < 1e-6 && step.z.abs() < 1e-7 && iteration > 0 {
            break;
        }
    }
    // Final statistics at the solution.
    let (s, c) = x.z.sin_cos();
    let pos = Point2::<World>::new(x.x, x.y);
    let mut sum2 = 0.0;
    let mut sum2_normalized = 0.0;
    let mut inliers = 0;
    for f in feet {
        let w = Point2::new(x.x + c * f.x - s * f.y, x.y + s * f.x + c * f.y);
        let (r, _) = outline_residual(goal, w);
        if (r / f.sigma_m).abs() <= 3.0 * HUBER {
            sum2 += r * r;
            sum2_normalized += (r / f.sigma_m).powi(2);
            inliers += 1;
        }
    }
    let (mut line_inliers, mut line_sum2) = (0, 0.0);
    for f in lines.points {
        let w = Point2::new(x.x + c * f.x - s * f.y, x.y + s * f.x + c * f.y);
        let z = lines.model.residual(w).0 / f.sigma_m;
        if z.abs() <= 3.0 * HUBER {
            line_sum2 += z * z;
            line_inliers += 1;
        }
    }
    let max_bearing = bearings
        .iter()
        .map(|b| angle_difference((b.at - pos).angle() - x.z, b.bearing_rad).abs())
        .fold(0.0, f64::max);
    Fit {
        state: x,
        cost,
        information_inverse: info,
        inliers,
        rms_foot_m: rms(sum2, inliers),
        rms_normalized: rms(sum2_normalized, inliers),
        max_bearing_residual_rad: max_bearing,
        line_inliers,
        line_rms_normalized: rms(line_sum2, line_inliers),
    }
}

/// The root mean square of `count` residuals whose squares sum to `sum2`;
/// infinite when there are none (no inlier explains nothing).
fn rms(sum2: f64, count: usize) -> f64 {
    if count > 0 {
        (sum2 / count as f64).sqrt()
    } else {
        f64::INFINITY
    }
}

/// Outline cost of a pose on `feet` (Huber, as in [`refine`]) plus bearings.
pub(crate) fn cost(ev: &Evidence<'_>, x: State) -> f64 {
    let (goal, bearings, feet, lines) = (ev.goal, ev.bearings, ev.feet, ev.lines);
    const HUBER: f64 = 2.5;
    let huber = |z: f64| {
        if z.abs() <= HUBER {
            z * z
        } else {
            2.0 * HUBER * z.abs() - HUBER * HUBER
        }
    };
    let (s, c) = x.z.sin_cos();
    let pos = Point2::<World>::new(x.x, x.y);
    let mut total = 0.0;
    for b in bearings {
        total += huber(angle_difference((b.at - pos).angle() - x.z, b.bearing_rad) / b.sigma_rad);
    }
    for f in feet {
        let w = Point2::new(x.x + c * f.x - s * f.y, x.y + s * f.x + c * f.y);
        total += huber(outline_residual(goal, w).0 / f.sigma_m);
    }
    for f in lines.points {
        let w = Point2::new(x.x + c * f.x - s * f.y, x.y + s * f.x + c * f.y);
        total += huber(lines.model.residual(w).0 / f.sigma_m);
    }
    total
}

/// Candidates from one post's range and bearing alone: the robot lies on a circle
/// around the post, one point per heading. The headings are scanned and the local
/// minima of the cost kept (best first), up to `out.len()`.
pub(crate) fn one_post_candidates(
    ev: &Evidence<'_>,
    post: Point2<World>,
    obs: &PostObservation,
    out: &mut [State],
) -> usize {
    let Some(r) = obs.range_m else {
        return 0;
    };
    const STEPS: usize = 90;
    let state = |i: usize| {
        let h = -std::f64::consts::PI + i as f64 * std::f64::consts::TAU / STEPS as f64;
        let p = post - Vector2::from_angle(h + obs.bearing_rad) * r;
        State::new(p.x, p.y, h)
    };
    scan_minima::<STEPS>(ev, true, state, out)
}

/// The cost of the `N` states of a scan (`state(i)`), and its local minima
/// (see [`local_minima`]).
fn scan_minima<const N: usize>(
    ev: &Evidence<'_>,
    circular: bool,
    state: impl Fn(usize) -> State,
    out: &mut [State],
) -> usize {
    let mut costs = [0.0; N];
    for (i, c) in costs.iter_mut().enumerate() {
        *c = cost(ev, state(i));
    }
    local_minima(&costs, circular, state, out)
}

/// The local minima of a scan's `costs` (the scan closes on itself when
/// `circular`), best first: the states of up to `out.len()` (at most 4) of them
/// are written to `out`; returns how many.
fn local_minima(
    costs: &[f64],
    circular: bool,
    state: impl Fn(usize) -> State,
    out: &mut [State],
) -> usize {
    let n = costs.len();
    let at = |i: Option<usize>| {
        i.and_then(|i| costs.get(i))
            .copied()
            .unwrap_or(f64::INFINITY)
    };
    let mut picked = [(f64::INFINITY, 0usize); 4];
    for (i, &c) in costs.iter().enumerate() {
        let (prev, next) = if circular {
            (at(Some((i + n - 1) % n)), at(Some((i + 1) % n)))
        } else {
            (at(i.checked_sub(1)), at(Some(i + 1)))
        };
        if c <= prev && c <= next {
            keep_lowest(&mut picked, c, i);
        }
    }
    let mut found = 0;
    for &(c, i) in picked.iter().take(out.len()) {
        if c.is_finite() {
            out[found] = state(i);
            found += 1;
        }
    }
    found
}

/// Inserts `item` into `best` (sorted by ascending cost) when `cost` beats one of
/// its entries; the last entry drops out.
pub(crate) fn keep_lowest<T: Copy>(best: &mut [(f64, T)], cost: f64, item: T) {
    if let Some(slot) = best.iter().position(|b| cost < b.0) {
        let last = best.len() - 1;
        best.copy_within(slot..last, slot + 1);
        best[slot] = (cost, item);
    }
}

/// How much worse a rival posture fits than `best`: the cost difference divided
/// by `best`'s cost per degree of freedom (its residual variance, at least 1, so
/// a fit whose σ's are too small is not over-trusted). A rival that converged to
/// `best` itself (within 0.25 m and 15°) is no rival: infinite margin.
pub(crate) fn rival_margin(best: &Fit, rival: &Fit, bearings: usize) -> f64 {
    let apart = (best.state.xy() - rival.state.xy()).norm() > 0.25
        || angle_difference(best.state.z, rival.state.z).abs() > 15f64.to_radians();
    if !apart || !rival.cost.is_finite() || !rival.state.iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let dof = (best.inliers + best.line_inliers + bearings)
        .saturating_sub(3)
        .max(1) as f64;
    (rival.cost - best.cost) / (best.cost / dof).max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use field::Field;

    /// Both posts' bearings and feet along the back wall, as seen from `truth`.
    fn seen_from(goal: &GoalModel, truth: State) -> ([Bearing; 2], Vec<FootPoint>) {
        let pos = Point2::<World>::new(truth.x, truth.y);
        let bearing = |at: Point2<World>| Bearing {
            at,
            bearing_rad: normalize_angle((at - pos).angle() - truth.z),
            sigma_rad: 0.005,
        };
        let (s, c) = truth.z.sin_cos();
        let (a, b) = goal.segments[0];
        let feet = (0..20)
            .map(|i| {
                let d = a + (b - a) * (f64::from(i) / 19.0) - pos;
                FootPoint {
                    x: c * d.x + s * d.y,
                    y: -s * d.x + c * d.y,
                    sigma_m: 0.01,
                }
            })
            .collect();
        ([bearing(goal.start_post), bearing(goal.end_post)], feet)
    }

    #[test]
    fn the_arc_of_the_two_bearings_holds_the_pose_when_no_post_range_is_known() {
        let field = Field::default();
        let goal = GoalModel::own(&field);
        let model = FieldLines::new(&field);
        let lines = LineObservations {
            model: &model,
            points: &[],
        };
        for truth in [
            State::new(-3.5, 0.4, 2.9),
            State::new(-4.2, -1.6, 0.8),
            State::new(-2.0, 2.0, -2.5),
        ] {
            let (bearings, feet) = seen_from(&goal, truth);
            let ev = Evidence {
                goal: &goal,
                bearings: &bearings,
                feet: &feet,
                lines,
            };
            let mut out = [State::zeros(); 3];
            let n = two_bearing_candidates(&ev, &mut out);
            assert!(n >= 1, "{truth:?}");
            let best = out[..n]
                .iter()
                .map(|&c| refine(&ev, c, 8))
                .min_by(|a, b| a.cost.total_cmp(&b.cost))
                .unwrap();
            assert!(
                (best.state - truth).norm() < 1e-3,
                "{truth:?}: {:?}",
                best.state
            );
        }
        // One bearing, or posts seen in the wrong order, give no arc.
        let (bearings, feet) = seen_from(&goal, State::new(-3.0, 0.0, 3.0));
        let mut out = [State::zeros(); 3];
        let swapped = [bearings[1], bearings[0]];
        for seen in [&bearings[..1], &swapped[..]] {
            let ev = Evidence {
                goal: &goal,
                bearings: seen,
                feet: &feet,
                lines,
            };
            assert_eq!(two_bearing_candidates(&ev, &mut out), 0);
        }
    }
}
