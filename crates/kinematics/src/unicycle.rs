//! The unicycle model and its exact discretization.

use field::{Frame, Point2, Pose2};
use serde::{Deserialize, Serialize};

use crate::KinematicsError;

/// A velocity command: linear speed along the heading and turn rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear speed u, m/s (positive forwards along the robot's +x).
    pub linear_mps: f64,
    /// Angular speed ω, rad/s (positive counter-clockwise).
    pub angular_radps: f64,
}

impl Twist {
    /// A twist (u, ω).
    #[must_use]
    pub const fn new(linear_mps: f64, angular_radps: f64) -> Self {
        Self {
            linear_mps,
            angular_radps,
        }
    }
    /// Standing still.
    pub const ZERO: Self = Self::new(0.0, 0.0);

    /// Both components finite, else the name of the bad one.
    pub fn validate(self) -> Result<Self, KinematicsError> {
        bounds::finite("linear_mps", self.linear_mps)?;
        bounds::finite("angular_radps", self.angular_radps)?;
        Ok(self)
    }
}

/// (ẋ, ẏ, φ̇) of the unicycle at `pose` under `twist`.
#[must_use]
pub fn unicycle_rates<F: Frame>(pose: Pose2<F>, twist: Twist) -> (f64, f64, f64) {
    let (s, c) = pose.heading().sin_cos();
    (
        twist.linear_mps * c,
        twist.linear_mps * s,
        twist.angular_radps,
    )
}

/// Below this |ω·dt| the arc is integrated with a series expansion (no 0/0).
const SMALL_TURN_RAD: f64 = 1e-6;

/// Integrates the unicycle exactly over `dt_s` with constant `twist`: a circular
/// arc of radius u/ω, or a straight segment when ω = 0.
///
/// With Δφ = ω·dt the displacement is u·dt·(sinc-type factors):
/// Δx = u dt [sin(Δφ/2)/(Δφ/2)] cos(φ + Δφ/2), Δy likewise with sin; this form is
/// exact for any ω and needs no special case beyond the small-angle limit.
#[must_use]
pub fn integrate_exact<F: Frame>(pose: Pose2<F>, twist: Twist, dt_s: f64) -> Pose2<F> {
    let dphi = twist.angular_radps * dt_s;
    let half = 0.5 * dphi;
    let chord_factor = if half.abs() < SMALL_TURN_RAD {
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    let chord = twist.linear_mps * dt_s * chord_factor;
    let mid_heading = pose.heading() + half;
    let (s, c) = mid_heading.sin_cos();
    Pose2::new(
        Point2::new(pose.position.x + chord * c, pose.position.y + chord * s),
        pose.heading() + dphi,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use field::World;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn full_circle_returns_home() {
        let start = Pose2::<World>::from_xy_heading(1.0, -2.0, 0.3);
        let end = integrate_exact(start, Twist::new(0.5, 2.0 * PI), 1.0);
        assert_abs_diff_eq!(end.position.x, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(end.position.y, -2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(end.heading(), 0.3, epsilon = 1e-12);
    }

    #[test]
    fn quarter_turn_lands_on_circle() {
        // Radius u/ω = 1 m, start at origin heading +x, turning left: ends at (1, 1) heading +y.
        let end = integrate_exact(
            Pose2::<World>::default(),
            Twist::new(PI / 2.0, PI / 2.0),
            1.0,
        );
        assert_abs_diff_eq!(end.position.x, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(end.position.y, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(end.heading(), PI / 2.0, epsilon = 1e-12);
    }

    proptest! {
        /// Exact steps compose: one step of dt equals two of dt/2.
        #[test]
        fn steps_compose(x in -5.0f64..5.0, y in -5.0f64..5.0, h in -3.2f64..3.2,
                         u in -2.0f64..2.0, w in -6.0f64..6.0, dt in 0.0f64..1.0) {
            let p = Pose2::<World>::from_xy_heading(x, y, h);
            let t = Twist::new(u, w);
            let one = integrate_exact(p, t, dt);
            let two = integrate_exact(integrate_exact(p, t, dt / 2.0), t, dt / 2.0);
            prop_assert!(one.position.distance(two.position) < 1e-9);
            prop_assert!(field::angle_difference(one.heading(), two.heading()).abs() < 1e-9);
        }

        /// Agrees with a fine Euler integration of the ODE.
        #[test]
        fn matches_fine_euler(u in -2.0f64..2.0, w in -6.0f64..6.0, h in -3.2f64..3.2) {
            let mut p = Pose2::<World>::from_xy_heading(0.0, 0.0, h);
            let t = Twist::new(u, w);
            let n = 20_000;
            let dt = 0.2 / n as f64;
            for _ in 0..n {
                let (dx, dy, dphi) = unicycle_rates(p, t);
                p = Pose2::from_xy_heading(p.position.x + dx * dt, p.position.y + dy * dt, p.heading() + dphi * dt);
            }
            let exact = integrate_exact(Pose2::<World>::from_xy_heading(0.0, 0.0, h), t, 0.2);
            prop_assert!(exact.position.distance(p.position) < 1e-4);
        }
    }
}
