//! White field lines: their floor points in the frame, and the field's line model
//! (the report's "more features"), used when the own goal alone gives too little.
//!
//! A line point is the middle of a short white run between green cells along a
//! polar column: a line on the floor crossing that bearing. The goal's white outer
//! walls (taller than the viewpoint, so their white reaches the rim) and the
//! poles' white tops (black below them) are not bounded by green on both sides and
//! give no points.

use field::{Field, Point2, Vector2, World};
use omnivision::ColourClass;

use crate::polar::{PolarGrid, Segmentation};
use crate::posts::FootPoint;
use crate::segments;

/// White runs taken per column, nearest first.
const RUNS_PER_COLUMN: usize = 2;

/// The centre lines of the field's markings, world frame, as the renderer draws
/// them (border lines inside the field, goal-area lines inside the area).
#[derive(Clone, Debug)]
pub struct FieldLines {
    segments: Vec<(Point2<World>, Point2<World>)>,
    circle_radius_m: f64,
}

impl FieldLines {
    /// The line model of `field`.
    #[must_use]
    pub fn new(field: &Field) -> Self {
        let c = field.config();
        let (hx, hy) = (field.half_length_m(), field.half_width_m());
        let (bw, iw) = (c.border_line_width_m, c.inner_line_width_m);
        let (bx, by) = (hx - bw / 2.0, hy - bw / 2.0);
        let p = Point2::new;
        let mut segments = vec![
            (p(-bx, -by), p(bx, -by)),
            (p(bx, -by), p(bx, by)),
            (p(bx, by), p(-bx, by)),
            (p(-bx, by), p(-bx, -by)),
            (p(0.0, -hy), p(0.0, hy)),
        ];
        let front = hx - c.goal_area.depth_m - iw / 2.0;
        let half_area = c.goal_area.width_m / 2.0;
        let side = half_area - iw / 2.0;
        for s in [-1.0, 1.0] {
            segments.push((p(s * front, -half_area), p(s * front, half_area)));
            segments.push((p(s * front, -side), p(s * bx, -side)));
            segments.push((p(s * front, side), p(s * bx, side)));
        }
        Self {
            segments,
            circle_radius_m: c.centre_circle_radius_m,
        }
    }

    /// Signed distance of `w` from the nearest line centre and its gradient with
    /// respect to `w`.
    #[must_use]
    pub fn residual(&self, w: Point2<World>) -> (f64, Vector2<World>) {
        let Some((r, g, d2)) = segments::nearest(&self.segments, w) else {
            return (f64::INFINITY, Vector2::zeros());
        };
        let c = w.coords().norm();
        let on_circle = c - self.circle_radius_m;
        if on_circle * on_circle < d2 && c > 1e-12 {
            return (on_circle, w.coords() * (1.0 / c));
        }
        (r, g)
    }
}

/// Line points of every column out to `max_distance_m`, robot frame; `out` is
/// cleared and refilled (its capacity is never exceeded).
pub(crate) fn line_points(
    seg: &Segmentation,
    grid: &PolarGrid,
    max_distance_m: f64,
    max_width_m: f64,
    sigma_px: f64,
    out: &mut Vec<FootPoint>,
) {
    out.clear();
    let rows = grid
        .row_distance_m
        .iter()
        .take_while(|d| d.is_finite() && **d <= max_distance_m)
        .count();
    let (white, green) = (ColourClass::White, ColourClass::Green);
    for k in 0..grid.columns {
        let column = seg.column(k);
        let column = column.get(..rows).unwrap_or(column);
        let rows = column.len();
        let (sin, cos) = grid.column_sin_cos(k);
        let mut runs = 0;
        let mut j = 2;
        while j + 2 < rows && runs < RUNS_PER_COLUMN && out.len() < out.capacity() {
            // The next white cell with two green cells before it.
            let Some(off) = column[j..rows - 2].iter().position(|&c| c == white) else {
                break;
            };
            j += off;
            if column[j - 1] != green || column[j - 2] != green {
                j += 1;
                continue;
            }
            let first = j;
            while j < rows && column[j] == white {
                j += 1;
            }
            if j + 1 >= rows || column[j] != green || column[j + 1] != green {
                // Not bounded by green: a wall, a pole top or the rim.
                break;
            }
            let near = grid.distance_at_row(first as f64 - 0.5);
            let far = grid.distance_at_row(j as f64 - 0.5);
            let slope = grid.row_slope_m_per_px.get(j).copied().unwrap_or(f64::NAN);
            if far - near <= max_width_m && slope.is_finite() {
                let d = 0.5 * (near + far);
                out.push(FootPoint {
                    x: d * cos,
                    y: d * sin,
                    sigma_m: (sigma_px * slope).max(0.01),
                });
                runs += 1;
            }
        }
    }
}

/// The field lines' orientation in the robot frame, modulo 90° (they all run
/// along the world axes): the peak of the directions between line points of
/// neighbouring columns, if at least `min_votes` agree.
pub(crate) fn dominant_orientation(points: &[FootPoint], min_votes: u32) -> Option<f64> {
    const BINS: usize = 90;
    const SPAN: usize = 6;
    let quarter = std::f64::consts::FRAC_PI_2;
    let mut votes = [0u32; BINS];
    let mut sum = [0.0f64; BINS];
    for (i, p) in points.iter().enumerate() {
        for q in points.iter().skip(i + 1).take(SPAN) {
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            let d = dx.hypot(dy);
            if !(0.005..0.6).contains(&d) {
                continue;
            }
            let a = dy.atan2(dx).rem_euclid(quarter);
            let bin = ((a / quarter * BINS as f64) as usize).min(BINS - 1);
            votes[bin] += 1;
            sum[bin] += a;
        }
    }
    let window = |b: usize| (0..5).map(move |i| (b + BINS + i - 2) % BINS);
    let peak = (0..BINS).max_by_key(|&b| window(b).map(|i| votes[i]).sum::<u32>())?;
    let total: u32 = window(peak).map(|i| votes[i]).sum();
    if total < min_votes {
        return None;
    }
    // Mean of the window, unwrapped around the peak bin.
    let centre = (peak as f64 + 0.5) / BINS as f64 * quarter;
    let mean = window(peak)
        .filter(|&i| votes[i] > 0)
        .map(|i| {
            let m = sum[i] / f64::from(votes[i]);
            let off = (m - centre + quarter / 2.0).rem_euclid(quarter) - quarter / 2.0;
            f64::from(votes[i]) * (centre + off)
        })
        .sum::<f64>()
        / f64::from(total);
    Some(mean.rem_euclid(quarter))
}

/// World x of the lines across the field (goal lines, goal-area fronts, halfway)
/// and world y of the lines along it (side lines, goal-area sides).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxisLines {
    pub across_x: [f64; 5],
    pub along_y: [f64; 4],
}

impl AxisLines {
    pub fn new(field: &Field) -> Self {
        let c = field.config();
        let (hx, hy) = (field.half_length_m(), field.half_width_m());
        let (bx, by) = (
            hx - c.border_line_width_m / 2.0,
            hy - c.border_line_width_m / 2.0,
        );
        let front = hx - c.goal_area.depth_m - c.inner_line_width_m / 2.0;
        let side = c.goal_area.width_m / 2.0 - c.inner_line_width_m / 2.0;
        Self {
            across_x: [-bx, -front, 0.0, front, bx],
            along_y: [-by, -side, side, by],
        }
    }
}

/// A 1-D vote over positions `lo + i·step`; returns the best two peaks (each the
/// sum over three bins), strongest first, at least `step·3` apart.
pub(crate) fn two_peaks<const N: usize>(votes: &[u32; N], lo: f64, step: f64) -> [(f64, u32); 2] {
    let score = |i: usize| {
        votes[i] + if i > 0 { votes[i - 1] } else { 0 } + votes.get(i + 1).copied().unwrap_or(0)
    };
    let mut best = [(0.0, 0u32); 2];
    let mut best_i = [usize::MAX; 2];
    for i in 0..N {
        let s = score(i);
        if s > best[0].1 {
            if best_i[0] == usize::MAX || best_i[0].abs_diff(i) > 3 {
                best[1] = best[0];
                best_i[1] = best_i[0];
            }
            best[0] = (lo + i as f64 * step, s);
            best_i[0] = i;
        } else if s > best[1].1 && best_i[0].abs_diff(i) > 3 {
            best[1] = (lo + i as f64 * step, s);
            best_i[1] = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn residual_is_distance_to_the_nearest_line_centre() {
        let lines = FieldLines::new(&Field::default());
        // The own goal line's centre is at x = −5 + 0.0625.
        let (r, g) = lines.residual(Point2::new(-4.8, 0.2));
        assert_abs_diff_eq!(r.abs(), 0.1375, epsilon = 1e-9);
        assert_abs_diff_eq!(g.x * r.signum(), 1.0, epsilon = 1e-9);
        // On the centre circle.
        let (r, _) = lines.residual(Point2::new(0.6, 0.8));
        assert_abs_diff_eq!(r, 0.0, epsilon = 1e-9);
        // The goal area's front line, drawn inside the area (x = −4.5 + 0.025).
        let (r, _) = lines.residual(Point2::new(-4.475, 1.0));
        assert_abs_diff_eq!(r, 0.0, epsilon = 1e-9);
    }

    #[test]
    fn orientation_of_two_crossing_lines_modulo_a_right_angle() {
        let a = 0.5_f64; // radians
        let (c, s) = (a.cos(), a.sin());
        let point = |x: f64, y: f64| FootPoint {
            x: c * x - s * y,
            y: s * x + c * y,
            sigma_m: 0.01,
        };
        // One line along the rotated x axis, one along the rotated y axis.
        let mut points: Vec<FootPoint> = (0..20)
            .map(|i| point(1.0 + 0.05 * f64::from(i), 0.5))
            .collect();
        points.extend((0..20).map(|i| point(-0.8, 0.05 * f64::from(i))));
        let got = dominant_orientation(&points, 15).unwrap();
        assert_abs_diff_eq!(got, a, epsilon = 1e-6);
        // Five points give ten pairs, fewer than the votes asked for.
        assert!(dominant_orientation(&points[..5], 15).is_none());
    }

    #[test]
    fn orientation_of_a_far_line_whose_points_are_noisier_than_their_spacing() {
        // A line 3 m out seen through a compressing mirror: neighbouring points
        // 2.6 cm apart, each off the line by up to ±2.5 cm (a row's
        // quantization; seeded xorshift). Pairs of neighbours alone point
        // anywhere; pairs up to six apart agree.
        let a = 0.3_f64;
        let (c, s) = (a.cos(), a.sin());
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let points: Vec<FootPoint> = (0..40)
            .map(|i| {
                let along = 0.026 * f64::from(i);
                let off = 3.0 + 0.025 * uniform();
                FootPoint {
                    x: c * along - s * off,
                    y: s * along + c * off,
                    sigma_m: 0.02,
                }
            })
            .collect();
        let got = dominant_orientation(&points, 15).unwrap();
        assert!((got - a).abs() < 6f64.to_radians(), "{got}");
    }
}
