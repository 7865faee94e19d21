//! The exposed goal area: which part of the goal mouth a ball can still reach in a
//! straight line, given bodies standing between it and the goal.
//!
//! Everything is in the own-goal frame, where the mouth is the segment
//! x ∈ [−w/2, w/2] on y = 0. A ray from the ball b leaving at angle γ from
//! "straight down" (towards −y) meets the goal line at x = b.x + b.y·tan γ, which is
//! monotonic in γ on (−π/2, π/2); so the shadow of a body is the image of its
//! angular extent as seen from the ball.

use std::f64::consts::FRAC_PI_2;

use crate::angle::normalize_angle;
use crate::frames::{Goal, Point2};

/// A body that can block the ball, in the goal frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    /// A disc (a round robot, or any body's circumscribed circle).
    Disc {
        /// Centre.
        centre: Point2<Goal>,
        /// Radius, metres.
        radius_m: f64,
    },
    /// A convex polygon, vertices in any order (a keeper's footprint).
    ConvexPolygon(Vec<Point2<Goal>>),
}

/// An interval of the goal line, goal-frame x in metres, `low <= high`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouthInterval {
    /// Lower end, metres.
    pub low_m: f64,
    /// Upper end, metres.
    pub high_m: f64,
}

impl MouthInterval {
    /// Length of the interval, metres.
    #[must_use]
    pub fn width_m(&self) -> f64 {
        self.high_m - self.low_m
    }
}

/// The part of the goal mouth a ball sees unblocked.
#[derive(Clone, Debug, PartialEq)]
pub struct ExposedGoal {
    /// Unblocked parts of the mouth, sorted, disjoint.
    pub intervals: Vec<MouthInterval>,
    /// Width of the whole mouth, metres.
    pub mouth_width_m: f64,
}

impl ExposedGoal {
    /// Total unblocked width, metres.
    #[must_use]
    pub fn exposed_width_m(&self) -> f64 {
        self.intervals.iter().map(MouthInterval::width_m).sum()
    }

    /// Unblocked share of the mouth, in [0, 1].
    #[must_use]
    pub fn exposed_fraction(&self) -> f64 {
        self.exposed_width_m() / self.mouth_width_m
    }

    /// Computes the exposed mouth of width `mouth_width_m` seen from `ball`.
    ///
    /// A ball on or behind the goal line (y ≤ 0) sees nothing. Obstacles are assumed
    /// to stand in front of the goal line; one whose centre is behind it casts no
    /// shadow. A ball inside an obstacle sees nothing.
    #[must_use]
    pub fn compute(ball: Point2<Goal>, mouth_width_m: f64, obstacles: &[Obstacle]) -> Self {
        let half = mouth_width_m / 2.0;
        if !ball.is_finite() || ball.y <= 0.0 {
            return Self {
                intervals: Vec::new(),
                mouth_width_m,
            };
        }
        let mut shadows: Vec<(f64, f64)> = obstacles
            .iter()
            .filter_map(|o| shadow_on_goal_line(ball, o))
            .collect();
        shadows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut intervals = Vec::new();
        let mut cursor = -half;
        for (lo, hi) in shadows {
            if lo > cursor {
                let high = lo.min(half);
                if high > cursor {
                    intervals.push(MouthInterval {
                        low_m: cursor,
                        high_m: high,
                    });
                }
            }
            cursor = cursor.max(hi);
            if cursor >= half {
                break;
            }
        }
        if cursor < half {
            intervals.push(MouthInterval {
                low_m: cursor,
                high_m: half,
            });
        }
        Self {
            intervals,
            mouth_width_m,
        }
    }
}

/// Angle of the direction from `ball` to `p`, measured from straight down (−y),
/// counter-clockwise, in (−π, π].
fn angle_from_down(ball: Point2<Goal>, p: Point2<Goal>) -> f64 {
    normalize_angle((p - ball).angle() + FRAC_PI_2)
}

fn goal_line_x(ball: Point2<Goal>, gamma: f64) -> f64 {
    if gamma <= -FRAC_PI_2 {
        f64::NEG_INFINITY
    } else if gamma >= FRAC_PI_2 {
        f64::INFINITY
    } else {
        ball.x + ball.y * gamma.tan()
    }
}

/// The shadow an obstacle casts on the goal line, as an x interval (may be infinite
/// on one side), or `None` if it casts none.
fn shadow_on_goal_line(ball: Point2<Goal>, obstacle: &Obstacle) -> Option<(f64, f64)> {
    let (centre_gamma, low_offset, high_offset) = match obstacle {
        Obstacle::Disc { centre, radius_m } => {
            if !centre.is_finite() || centre.y <= 0.0 || !radius_m.is_finite() {
                return None;
            }
            let dist = ball.distance(*centre);
            if dist <= *radius_m {
                return Some((f64::NEG_INFINITY, f64::INFINITY));
            }
            let half_angle = (radius_m / dist).asin();
            (angle_from_down(ball, *centre), -half_angle, half_angle)
        }
        Obstacle::ConvexPolygon(vertices) => {
            if vertices.is_empty() {
                return None;
            }
            let n = vertices.len() as f64;
            let cx = vertices.iter().map(|v| v.x).sum::<f64>() / n;
            let cy = vertices.iter().map(|v| v.y).sum::<f64>() / n;
            let centroid = Point2::new(cx, cy);
            if !centroid.is_finite() || centroid.y <= 0.0 {
                return None;
            }
            let g0 = angle_from_down(ball, centroid);
            let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
            for v in vertices {
                let d = normalize_angle(angle_from_down(ball, *v) - g0);
                lo = lo.min(d);
                hi = hi.max(d);
            }
            (g0, lo, hi)
        }
    };
    let low = centre_gamma + low_offset;
    let high = centre_gamma + high_offset;
    if low >= FRAC_PI_2 || high <= -FRAC_PI_2 {
        return None;
    }
    Some((goal_line_x(ball, low), goal_line_x(ball, high)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn no_obstacle_exposes_whole_mouth() {
        let e = ExposedGoal::compute(Point2::new(0.3, 3.0), 2.0, &[]);
        assert_abs_diff_eq!(e.exposed_width_m(), 2.0);
        assert_abs_diff_eq!(e.exposed_fraction(), 1.0);
    }

    #[test]
    fn centred_disc_blocks_centre_by_similar_triangles() {
        // Ball at (0, 4), disc of radius 0.3 at (0, 2): tangent half-angle asin(0.3/2),
        // shadow half-width on the goal line 4·tan(asin(0.15)).
        let e = ExposedGoal::compute(
            Point2::new(0.0, 4.0),
            2.0,
            &[Obstacle::Disc {
                centre: Point2::new(0.0, 2.0),
                radius_m: 0.3,
            }],
        );
        let half_shadow = 4.0 * (0.15f64).asin().tan();
        assert_eq!(e.intervals.len(), 2);
        assert_abs_diff_eq!(
            e.exposed_width_m(),
            2.0 - 2.0 * half_shadow,
            epsilon = 1e-12
        );
        assert_abs_diff_eq!(e.intervals[0].high_m, -half_shadow, epsilon = 1e-12);
    }

    #[test]
    fn ball_behind_line_sees_nothing_and_inside_obstacle_sees_nothing() {
        assert_abs_diff_eq!(
            ExposedGoal::compute(Point2::new(0.0, -0.5), 2.0, &[]).exposed_width_m(),
            0.0
        );
        let inside = ExposedGoal::compute(
            Point2::new(0.0, 1.0),
            2.0,
            &[Obstacle::Disc {
                centre: Point2::new(0.0, 1.1),
                radius_m: 0.3,
            }],
        );
        assert_abs_diff_eq!(inside.exposed_width_m(), 0.0);
    }

    #[test]
    fn polygon_matches_its_vertex_rays() {
        let square = vec![
            Point2::new(-0.2, 0.8),
            Point2::new(0.2, 0.8),
            Point2::new(0.2, 1.2),
            Point2::new(-0.2, 1.2),
        ];
        let ball = Point2::new(1.0, 3.0);
        let e = ExposedGoal::compute(ball, 2.0, &[Obstacle::ConvexPolygon(square.clone())]);
        // Shadow edges are the extreme vertex rays projected onto y = 0.
        let xs: Vec<f64> = square
            .iter()
            .map(|v| ball.x + (v.x - ball.x) * ball.y / (ball.y - v.y))
            .collect();
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_abs_diff_eq!(
            e.exposed_width_m(),
            2.0 - (hi.min(1.0) - lo.max(-1.0)),
            epsilon = 1e-9
        );
    }

    proptest! {
        #[test]
        fn exposure_is_bounded_and_monotone_in_obstacles(
            bx in -3.0f64..3.0, by in 0.5f64..6.0,
            ox in -2.0f64..2.0, oy in 0.1f64..3.0, r in 0.05f64..0.5,
        ) {
            let ball = Point2::new(bx, by);
            let disc = Obstacle::Disc { centre: Point2::new(ox, oy), radius_m: r };
            let bigger = Obstacle::Disc { centre: Point2::new(ox, oy), radius_m: r * 1.5 };
            let one = ExposedGoal::compute(ball, 2.0, std::slice::from_ref(&disc));
            let more = ExposedGoal::compute(ball, 2.0, &[bigger]);
            prop_assert!(one.exposed_width_m() >= -1e-12 && one.exposed_width_m() <= 2.0 + 1e-12);
            prop_assert!(more.exposed_width_m() <= one.exposed_width_m() + 1e-9);
            for w in one.intervals.windows(2) {
                prop_assert!(w[0].high_m <= w[1].low_m);
            }
        }
    }
}
