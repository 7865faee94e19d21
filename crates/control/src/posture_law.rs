//! Posture stabilization: drive a unicycle to a position *and* heading.
//!
//! The arc and line laws track a path; at rest they cannot remove a path error,
//! and no smooth static feedback can stabilize a unicycle's posture (Brockett's
//! condition). The polar-coordinates law of Aicardi, Casalino, Bicchi and
//! Balestrino (1995) sidesteps that by being smooth in polar coordinates about the
//! target (discontinuous only at the target itself).
//!
//! In the target's frame, with the robot at distance e, θ the direction from the
//! robot to the target and α = θ − φ the heading error towards it:
//! ė = −u cos α, α̇ = −ω + (u/e) sin α, θ̇ = (u/e) sin α. With
//! V = ½(e² + α² + h θ²) the law u = c e cos α,
//! ω = k α + c cos α sinc(α) (α + h θ) gives V̇ = −c e² cos²α − k α² ≤ 0
//! for any c > 0, so saturating u by shrinking c keeps the proof.

use std::f64::consts::{FRAC_PI_2, PI};

use field::{Frame, Pose2, angle_difference, normalize_angle};
use kinematics::Twist;
use serde::{Deserialize, Serialize};

use crate::{ControlError, sinc};

/// A target closer than this is never driven to backwards, m.
const REVERSE_BEYOND_M: f64 = 0.1;

/// Parameters of the posture law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PostureLawConfig {
    /// Speed gain c, 1/s. Default: 1.5.
    pub speed_gain_per_s: f64,
    /// Heading gain k, 1/s. Default: 4.0.
    pub turn_gain_per_s: f64,
    /// Weight h of the final-heading error θ. Default: 1.5.
    pub h: f64,
    /// Speed limit, m/s. Default: 0.8.
    pub u_max_mps: f64,
    /// Closer than this the target counts as reached and only the heading is turned, m. Default: 1e-3.
    pub arrival_m: f64,
}

impl Default for PostureLawConfig {
    fn default() -> Self {
        Self {
            speed_gain_per_s: 1.5,
            turn_gain_per_s: 4.0,
            h: 1.5,
            u_max_mps: 0.8,
            arrival_m: 1e-3,
        }
    }
}

/// The polar state of a robot relative to a target posture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostureError {
    /// Distance to the target, m.
    pub distance_m: f64,
    /// Heading error towards the target, α = θ − φ, rad.
    pub alpha_rad: f64,
    /// Direction from the robot to the target in the target's frame, rad.
    pub theta_rad: f64,
    /// Heading relative to the target heading, rad.
    pub heading_error_rad: f64,
}

impl PostureError {
    /// Computes the polar error of `pose` relative to `target`.
    #[must_use]
    pub fn new<F: Frame>(pose: Pose2<F>, target: Pose2<F>) -> Self {
        let d = pose.position - target.position;
        let (s, c) = target.heading().sin_cos();
        // Robot position in the target frame.
        let (x, y) = (c * d.x + s * d.y, -s * d.x + c * d.y);
        let heading_error_rad = normalize_angle(pose.heading() - target.heading());
        let theta_rad = (-y).atan2(-x);
        Self {
            distance_m: x.hypot(y),
            alpha_rad: normalize_angle(theta_rad - heading_error_rad),
            theta_rad,
            heading_error_rad,
        }
    }
}

/// The validated posture law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostureLaw {
    config: PostureLawConfig,
}

impl PostureLaw {
    /// Validates the parameters.
    pub fn new(config: PostureLawConfig) -> Result<Self, ControlError> {
        use bounds::ceiling::{FIELD_M, RATE_PER_S, ROBOT_SPEED_MPS, WEIGHT};
        bounds::fields!(config, "", positive_at_most(RATE_PER_S): speed_gain_per_s,
            turn_gain_per_s)?;
        bounds::fields!(config, "", positive_at_most(WEIGHT): h)?;
        bounds::fields!(config, "", positive_at_most(ROBOT_SPEED_MPS): u_max_mps)?;
        bounds::fields!(config, "", positive_at_most(FIELD_M): arrival_m)?;
        Ok(Self { config })
    }

    /// The parameters.
    #[must_use]
    pub const fn config(&self) -> &PostureLawConfig {
        &self.config
    }

    /// [`Self::command`], driving backwards when the target lies behind: a
    /// unicycle flipped by π with u negated moves identically, so the law runs
    /// on the flipped pose and target and its u is negated.
    ///
    /// # Errors
    /// As [`Self::command`].
    pub fn command_either_way<F: Frame>(
        &self,
        pose: Pose2<F>,
        target: Pose2<F>,
        u_max_mps: f64,
    ) -> Result<Twist, ControlError> {
        let d = target.position - pose.position;
        let behind = d.norm() > REVERSE_BEYOND_M
            && angle_difference(d.angle(), pose.heading()).abs() > FRAC_PI_2;
        if !behind {
            return self.command(pose, target, u_max_mps);
        }
        let flip = |p: Pose2<F>| Pose2::new(p.position, p.heading() + PI);
        let t = self.command(flip(pose), flip(target), u_max_mps)?;
        Ok(Twist::new(-t.linear_mps, t.angular_radps))
    }

    /// The command driving `pose` to `target`, with `u_max_mps` overriding the
    /// configured limit when lower.
    pub fn command<F: Frame>(
        &self,
        pose: Pose2<F>,
        target: Pose2<F>,
        u_max_mps: f64,
    ) -> Result<Twist, ControlError> {
        for (name, v) in [
            ("pose x_m", pose.position.x),
            ("pose y_m", pose.position.y),
            ("pose heading_rad", pose.heading()),
            ("target x_m", target.position.x),
            ("target y_m", target.position.y),
            ("target heading_rad", target.heading()),
        ] {
            bounds::finite(name, v)?;
        }
        let u_max = bounds::positive("u_max_mps", u_max_mps)?.min(self.config.u_max_mps);
        let c = &self.config;
        let err = PostureError::new(pose, target);
        if err.distance_m < c.arrival_m {
            return Ok(Twist::new(0.0, -c.turn_gain_per_s * err.heading_error_rad));
        }
        let (e, a, th) = (err.distance_m, err.alpha_rad, err.theta_rad);
        let cos_a = a.cos();
        let wanted = c.speed_gain_per_s * e * cos_a.abs();
        let gain = if wanted > u_max {
            c.speed_gain_per_s * u_max / wanted
        } else {
            c.speed_gain_per_s
        };
        let u = gain * e * cos_a;
        let omega = c.turn_gain_per_s * a + gain * cos_a * sinc(a) * (a + c.h * th);
        Ok(Twist::new(u, omega))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use field::Goal;
    use kinematics::integrate_exact;
    use proptest::prelude::*;

    fn v(law: &PostureLaw, p: Pose2<Goal>, t: Pose2<Goal>) -> f64 {
        let e = PostureError::new(p, t);
        0.5 * (e.distance_m.powi(2) + e.alpha_rad.powi(2) + law.config().h * e.theta_rad.powi(2))
    }

    proptest! {
        /// V decreases along the exact motion under the law, as V̇ = −c e² cos²α − k α².
        #[test]
        fn lyapunov_decreases(x in -2.0f64..2.0, y in -2.0f64..2.0, h in -3.0f64..3.0,
                              tx in -2.0f64..2.0, ty in -2.0f64..2.0, th in -3.0f64..3.0) {
            let law = PostureLaw::new(PostureLawConfig::default()).unwrap();
            let p = Pose2::<Goal>::from_xy_heading(x, y, h);
            let t = Pose2::<Goal>::from_xy_heading(tx, ty, th);
            let e = PostureError::new(p, t);
            // Stay clear of the θ = ±π seam, where V itself is discontinuous.
            prop_assume!(e.distance_m > 0.05 && e.theta_rad.abs() < 3.0 && e.alpha_rad.abs() < 3.0);
            let twist = law.command(p, t, 10.0).unwrap();
            let dt = 1e-6;
            let v_dot = (v(&law, integrate_exact(p, twist, dt), t) - v(&law, p, t)) / dt;
            let cos_a = e.alpha_rad.cos();
            let gain = twist.linear_mps / (e.distance_m * cos_a);
            let expected = if cos_a.abs() < 1e-9 { -law.config().turn_gain_per_s * e.alpha_rad.powi(2) } else {
                -gain * e.distance_m.powi(2) * cos_a * cos_a - law.config().turn_gain_per_s * e.alpha_rad.powi(2)
            };
            prop_assert!((v_dot - expected).abs() < 1e-3 * (1.0 + expected.abs()), "{v_dot} vs {expected}");
            prop_assert!(twist.linear_mps.abs() <= 0.8 + 1e-12);
        }

        /// From any start within 2 m, at 10 Hz, the target posture is reached.
        #[test]
        fn reaches_the_posture(x in -2.0f64..2.0, y in -2.0f64..2.0, h in -3.1f64..3.1, th in -3.1f64..3.1) {
            let law = PostureLaw::new(PostureLawConfig::default()).unwrap();
            let target = Pose2::<Goal>::from_xy_heading(0.0, 0.0, th);
            let mut p = Pose2::<Goal>::from_xy_heading(x, y, h);
            for _ in 0..150 {
                p = integrate_exact(p, law.command(p, target, 0.8).unwrap(), 0.1);
            }
            prop_assert!(p.position.distance(target.position) < 0.02, "{p:?}");
            prop_assert!(field::angle_difference(p.heading(), th).abs() < 0.05, "{p:?}");
        }
    }
}
