//! The keeper's footprint: a convex polygon in the robot frame.

use field::{Goal, Point2, Pose2, Robot};
use serde::{Deserialize, Serialize};

use crate::SimError;

/// A convex footprint, vertices counter-clockwise in the robot frame (+x driving).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyShape {
    /// Vertices (x, y) in metres, robot frame. Required.
    pub vertices_m: Vec<[f64; 2]>,
}

impl BodyShape {
    /// The default Scout: a 0.41 m round body widened by its side bumpers to about
    /// 0.60 m along the driving axis (a stadium, 26 vertices). The bumper length is an
    /// ASSUMPTION; configure the real footprint.
    #[must_use]
    pub fn scout() -> Self {
        Self::stadium(0.60, 0.41, 13)
    }

    /// A disc of `radius_m`, as a 32-gon with its vertices on the circle.
    #[must_use]
    pub fn disc(radius_m: f64) -> Self {
        let n = 32;
        Self {
            vertices_m: (0..n)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    [radius_m * a.cos(), radius_m * a.sin()]
                })
                .collect(),
        }
    }

    /// A stadium of total `length_m` along x and `width_m` across, each cap
    /// approximated by `cap_vertices` points.
    #[must_use]
    pub fn stadium(length_m: f64, width_m: f64, cap_vertices: usize) -> Self {
        let r = width_m / 2.0;
        let straight = (length_m / 2.0 - r).max(0.0);
        let n = cap_vertices.max(2);
        let mut vertices_m = Vec::with_capacity(2 * n);
        for (cx, start) in [
            (straight, -std::f64::consts::FRAC_PI_2),
            (-straight, std::f64::consts::FRAC_PI_2),
        ] {
            for i in 0..n {
                let a = start + std::f64::consts::PI * i as f64 / (n - 1) as f64;
                vertices_m.push([cx + r * a.cos(), r * a.sin()]);
            }
        }
        Self { vertices_m }
    }

    /// Checks: at least three finite vertices, convex, counter-clockwise.
    pub fn validate(&self) -> Result<(), SimError> {
        let v = &self.vertices_m;
        if v.len() < 3 || v.iter().flatten().any(|c| !c.is_finite()) {
            return Err(SimError::Config {
                name: "body.vertices_m",
                reason: "needs at least 3 finite vertices",
            });
        }
        for i in 0..v.len() {
            let (a, b, c) = (v[i], v[(i + 1) % v.len()], v[(i + 2) % v.len()]);
            let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            if cross < -1e-12 {
                return Err(SimError::Config {
                    name: "body.vertices_m",
                    reason: "must be convex and counter-clockwise",
                });
            }
        }
        Ok(())
    }

    /// Radius of the smallest circle about the robot origin containing the body, m.
    #[must_use]
    pub fn circumscribed_radius_m(&self) -> f64 {
        self.vertices_m
            .iter()
            .map(|[x, y]| x.hypot(*y))
            .fold(0.0, f64::max)
    }

    /// Vertices placed at `pose` in the goal frame.
    #[must_use]
    pub fn placed(&self, pose: Pose2<Goal>) -> Vec<Point2<Goal>> {
        let t = pose.robot_to_frame();
        self.vertices_m
            .iter()
            .map(|&[x, y]| t.point(Point2::<Robot>::new(x, y)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scout_is_valid_and_sized() {
        let s = BodyShape::scout();
        s.validate().unwrap();
        assert!((s.circumscribed_radius_m() - 0.30).abs() < 1e-9);
        let xs = s.vertices_m.iter().map(|v| v[0]);
        let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(x), h.max(x)));
        assert!((hi - lo - 0.60).abs() < 1e-9);
        BodyShape::disc(0.2).validate().unwrap();
    }

    #[test]
    fn rejects_concave_and_nan() {
        let concave = BodyShape {
            vertices_m: vec![[0.0, 0.0], [1.0, 0.0], [0.2, 0.2], [0.0, 1.0]],
        };
        assert!(concave.validate().is_err());
        let nan = BodyShape {
            vertices_m: vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]],
        };
        assert!(nan.validate().is_err());
    }
}
