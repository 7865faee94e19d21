//! The unicycle in polar coordinates about the goal centre.
//!
//! With r = |p|, θ = atan2(y, x) and α = φ − θ (heading relative to the radial
//! direction), differentiating p = r(cos θ, sin θ) against ṗ = u(cos φ, sin φ) gives
//! ṙ = u cos α, θ̇ = (u/r) sin α, α̇ = ω − (u/r) sin α.
//! (The report's eq. 4.2 labels θ̇ as φ̇; φ̇ is simply ω.)

use field::{Goal, Pose2, normalize_angle};

use crate::{KinematicsError, Twist};

/// Polar state of the keeper about the goal centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarState {
    /// Distance from the goal centre, m (> 0).
    pub r_m: f64,
    /// Bearing of the keeper from the goal centre, rad in (−π, π].
    pub theta_rad: f64,
    /// Heading relative to the outward radial direction, α = φ − θ, rad in (−π, π].
    pub alpha_rad: f64,
}

/// Time derivatives of a [`PolarState`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarRates {
    /// ṙ, m/s.
    pub r_mps: f64,
    /// θ̇, rad/s.
    pub theta_radps: f64,
    /// α̇, rad/s.
    pub alpha_radps: f64,
}

impl PolarState {
    /// Converts a goal-frame pose. Fails at the goal centre, where θ is undefined,
    /// and on non-finite input.
    pub fn from_pose(pose: Pose2<Goal>) -> Result<Self, KinematicsError> {
        let x = bounds::finite("x_m", pose.position.x)?;
        let y = bounds::finite("y_m", pose.position.y)?;
        let phi = bounds::finite("heading_rad", pose.heading())?;
        let r_m = x.hypot(y);
        if r_m < f64::EPSILON {
            return Err(KinematicsError::AtOrigin { r_m });
        }
        let theta_rad = y.atan2(x);
        Ok(Self {
            r_m,
            theta_rad,
            alpha_rad: normalize_angle(phi - theta_rad),
        })
    }

    /// Rates under `twist`.
    #[must_use]
    pub fn rates(&self, twist: Twist) -> PolarRates {
        let u = twist.linear_mps;
        let (s, c) = self.alpha_rad.sin_cos();
        let tangential = u / self.r_m * s;
        PolarRates {
            r_mps: u * c,
            theta_radps: tangential,
            alpha_radps: twist.angular_radps - tangential,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate_exact;
    use proptest::prelude::*;

    proptest! {
        /// The polar rates match finite differences of the Cartesian motion.
        #[test]
        fn rates_match_cartesian_motion(x in -3.0f64..3.0, y in 0.2f64..4.0, h in -3.1f64..3.1,
                                        u in -1.0f64..1.0, w in -3.0f64..3.0) {
            let pose = Pose2::<Goal>::from_xy_heading(x, y, h);
            let t = Twist::new(u, w);
            let dt = 1e-6;
            let s0 = PolarState::from_pose(pose).unwrap();
            let s1 = PolarState::from_pose(integrate_exact(pose, t, dt)).unwrap();
            let rates = s0.rates(t);
            prop_assert!(((s1.r_m - s0.r_m) / dt - rates.r_mps).abs() < 1e-4);
            prop_assert!((normalize_angle(s1.theta_rad - s0.theta_rad) / dt - rates.theta_radps).abs() < 1e-3);
            prop_assert!((normalize_angle(s1.alpha_rad - s0.alpha_rad) / dt - rates.alpha_radps).abs() < 1e-3);
        }
    }

    #[test]
    fn origin_and_nan_are_rejected() {
        assert!(matches!(
            PolarState::from_pose(Pose2::default()),
            Err(KinematicsError::AtOrigin { .. })
        ));
        assert!(matches!(
            PolarState::from_pose(Pose2::from_xy_heading(f64::NAN, 1.0, 0.0)),
            Err(KinematicsError::Bound(bounds::BoundError {
                name: "x_m",
                ..
            }))
        ));
    }
}
