//! FollowBall: the arc-tracking law (report §4.2, re-derived).
//!
//! Polar state about the goal centre: r, θ, α = φ − θ. On the arc the keeper is at
//! r = d with α = α*, where α* = ∓π/2 puts the kicker radially outward
//! (α* = −π/2 for a kicker on the left). Errors e₁ = d − r, e₂ = α* − α (wrapped).
//!
//! V = ½(h e₁² + e₂²), ė₁ = −ṙ = −u cos α, ė₂ = −α̇ = −ω + (u/r) sin α, so
//! V̇ = −h e₁ u cos α − e₂ (ω − (u/r) sin α). The law
//!
//! ω = (u/r) sin α + γ e₂ − h u e₁ sin(α*) sinc(e₂)
//!
//! gives V̇ = −γ e₂² for every u, because cos α = sin(α*) sin(e₂) exactly when
//! cos α* = 0. (The report's eq. 4.10 has −γ e₂: its eq. 4.8 drops the minus signs of
//! ė = −(ṙ, α̇); with the kinematics as written that sign makes e₂ grow.)
//!
//! Linear speed: a P-law on the bearing error, u = sin(α*) K_p (ψ − θ), so that
//! θ̇ = (u/r) sin α moves θ towards ψ; saturated at u_max before ω is computed.
//! Like every smooth static law for a unicycle (Brockett's condition) it cannot
//! stabilize the full posture: it converges to the arc only while u ≠ 0 (the
//! report's assumption 4.17), so a keeper that reaches ψ off the arc stops there.
//! [`crate::FinalApproach`] closes that gap with the posture law.

use field::{Goal, Point2, Pose2, normalize_angle};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::kicker_law::{KickerLaw, LawConfig};
use crate::{ControlError, check_pose, lyapunov, sinc};
use kinematics::Twist;

/// Parameters of the arc law. Defaults are the report's (§4.2.2, Fig. 4.6) except
/// where marked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArcLawConfig {
    /// Weight h of the radial error in V, rad²/m² (report: 4). Default: 4.0.
    pub h: f64,
    /// Convergence rate γ of the heading error, 1/s (report: 2). Default: 2.0.
    pub gamma_per_s: f64,
    /// Gain K_p of the bearing P-law, (m/s)/rad (report: 1.5). Default: 1.5.
    pub kp_mps_per_rad: f64,
    /// Linear speed limit, m/s (report: 0.8). Default: 0.8.
    pub u_max_mps: f64,
    /// Arc radius d, m (report: 1.2). Default: 1.2.
    pub radius_m: f64,
    /// ψ is clamped to [margin, π − margin] so the keeper is never sent behind the
    /// goal line, rad (ours: 0.15). Default: 0.15.
    pub psi_margin_rad: f64,
    /// Radius below which u/r is evaluated at this radius instead, m (ours: 0.05).
    /// Keeps ω finite at the goal centre, where θ is undefined. Default: 0.05.
    pub min_turn_radius_m: f64,
}

impl Default for ArcLawConfig {
    fn default() -> Self {
        Self {
            h: 4.0,
            gamma_per_s: 2.0,
            kp_mps_per_rad: 1.5,
            u_max_mps: 0.8,
            radius_m: 1.2,
            psi_margin_rad: 0.15,
            min_turn_radius_m: 0.05,
        }
    }
}

/// One evaluation of the arc law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArcOutput {
    /// The command (u, ω).
    pub twist: Twist,
    /// e₁ = d − r, m.
    pub e1_m: f64,
    /// e₂ = α* − α, rad.
    pub e2_rad: f64,
    /// V(e).
    pub lyapunov: f64,
    /// Keeper distance from the goal centre, m.
    pub r_m: f64,
    /// Keeper bearing θ from the goal centre, rad, in (−π/2, 3π/2] (continuous around the front).
    pub theta_rad: f64,
    /// The (clamped) target bearing ψ, rad.
    pub psi_rad: f64,
    /// The posture the law converges to: on the arc at ψ, heading α* from radial.
    pub target: Pose2<Goal>,
}

/// The validated arc law.
pub type ArcLaw = KickerLaw<ArcLawConfig>;

impl LawConfig for ArcLawConfig {
    fn validated(self) -> Result<Self, ControlError> {
        use bounds::ceiling::{FIELD_M, RATE_PER_S, ROBOT_SPEED_MPS, WEIGHT};
        bounds::fields!(self, "", positive_at_most(WEIGHT): h)?;
        bounds::fields!(self, "", positive_at_most(RATE_PER_S): gamma_per_s, kp_mps_per_rad)?;
        bounds::fields!(self, "", positive_at_most(ROBOT_SPEED_MPS): u_max_mps)?;
        bounds::fields!(self, "", positive_at_most(FIELD_M): radius_m, min_turn_radius_m)?;
        bounds::finite_in("psi_margin_rad", self.psi_margin_rad, 0.0..FRAC_PI_2)?;
        Ok(self)
    }
}

/// Bearing of a goal-frame point, mapped to (−π/2, 3π/2] so that it is continuous
/// over the whole half-plane in front of the goal and beside it.
#[must_use]
pub fn front_bearing(p: Point2<Goal>) -> f64 {
    let theta = p.y.atan2(p.x);
    if theta <= -FRAC_PI_2 {
        theta + TAU
    } else {
        theta
    }
}

impl ArcLaw {
    /// Equilibrium heading relative to the radial direction, α*.
    #[must_use]
    pub fn alpha_star(&self) -> f64 {
        -self.kicker.mount_rad()
    }

    /// The target bearing for a ball: its bearing from the goal centre, clamped to
    /// [margin, π − margin]. A ball behind the goal line maps to the nearer end.
    pub fn psi_for_ball(&self, ball: Point2<Goal>) -> Result<f64, ControlError> {
        bounds::finite("ball x_m", ball.x)?;
        bounds::finite("ball y_m", ball.y)?;
        let m = self.config.psi_margin_rad;
        Ok(front_bearing(ball).clamp(m, PI - m))
    }

    /// The command towards `ball` on the configured arc.
    pub fn command_for_ball(
        &self,
        pose: Pose2<Goal>,
        ball: Point2<Goal>,
    ) -> Result<ArcOutput, ControlError> {
        self.command(pose, self.psi_for_ball(ball)?, self.config.radius_m)
    }

    /// The command to reach bearing `psi_rad` on the arc of radius `radius_m`.
    pub fn command(
        &self,
        pose: Pose2<Goal>,
        psi_rad: f64,
        radius_m: f64,
    ) -> Result<ArcOutput, ControlError> {
        check_pose(pose)?;
        let c = &self.config;
        let m = c.psi_margin_rad;
        let psi = bounds::finite("psi_rad", psi_rad)?.clamp(m, PI - m);
        let d = bounds::positive("radius_m", radius_m)?;
        let r = pose.position.x.hypot(pose.position.y);
        // At the goal centre θ is undefined: take the bearing that puts the keeper
        // at its equilibrium heading, so only the radial error acts.
        let alpha_star = self.alpha_star();
        let theta = if r > 0.0 {
            front_bearing(pose.position)
        } else {
            pose.heading() - alpha_star
        };
        let alpha = normalize_angle(pose.heading() - theta);
        let e1 = d - r;
        let e2 = normalize_angle(alpha_star - alpha);
        let s = alpha_star.sin();
        let u_p = s * c.kp_mps_per_rad * (psi - theta);
        let u = u_p.clamp(-c.u_max_mps, c.u_max_mps);
        let r_turn = r.max(c.min_turn_radius_m);
        let omega = u / r_turn * alpha.sin() + c.gamma_per_s * e2 - c.h * u * e1 * s * sinc(e2);
        Ok(ArcOutput {
            twist: Twist::new(u, omega),
            e1_m: e1,
            e2_rad: e2,
            lyapunov: lyapunov(c.h, e1, e2),
            r_m: r,
            theta_rad: theta,
            psi_rad: psi,
            target: Pose2::from_xy_heading(d * psi.cos(), d * psi.sin(), psi + alpha_star),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::KickerSide;
    use kinematics::PolarState;
    use proptest::prelude::*;

    fn law(h: f64, gamma: f64, kicker: KickerSide) -> ArcLaw {
        ArcLaw::new(
            ArcLawConfig {
                h,
                gamma_per_s: gamma,
                ..ArcLawConfig::default()
            },
            kicker,
        )
        .unwrap()
    }

    proptest! {
        /// V̇, computed from the kinematics crate's polar rates under the commanded
        /// twist, equals −γ e₂² for random states and parameters.
        #[test]
        fn lyapunov_derivative_is_minus_gamma_e2_squared(
            x in -3.0f64..3.0, y in 0.1f64..4.0, h_rad in -3.2f64..3.2,
            psi in 0.2f64..2.9, d in 0.3f64..2.5, hh in 0.1f64..10.0, gamma in 0.1f64..5.0,
            right in any::<bool>(),
        ) {
            let kicker = if right { KickerSide::Right } else { KickerSide::Left };
            let law = law(hh, gamma, kicker);
            let pose = Pose2::<Goal>::from_xy_heading(x, y, h_rad);
            prop_assume!(x.hypot(y) >= law.config().min_turn_radius_m);
            let out = law.command(pose, psi, d).unwrap();
            let rates = PolarState::from_pose(pose).unwrap().rates(out.twist);
            let v_dot = hh * out.e1_m * (-rates.r_mps) + out.e2_rad * (-rates.alpha_radps);
            let expected = -gamma * out.e2_rad * out.e2_rad;
            prop_assert!((v_dot - expected).abs() < 1e-9 * (1.0 + expected.abs()), "{v_dot} vs {expected}");
        }

        /// Every output is finite for every finite input, including the goal centre.
        #[test]
        fn finite_in_finite_out(x in -1e3f64..1e3, y in -1e3f64..1e3, h_rad in -10.0f64..10.0,
                                psi in -10.0f64..10.0, d in 0.01f64..10.0) {
            let out = law(4.0, 2.0, KickerSide::Left).command(Pose2::from_xy_heading(x, y, h_rad), psi, d).unwrap();
            prop_assert!(out.twist.linear_mps.is_finite() && out.twist.angular_radps.is_finite());
            prop_assert!(out.twist.linear_mps.abs() <= 0.8 + 1e-12);
            prop_assert!(out.lyapunov.is_finite());
        }
    }

    #[test]
    fn goal_centre_and_nan() {
        let l = law(4.0, 2.0, KickerSide::Left);
        let out = l.command(Pose2::default(), 1.0, 1.2).unwrap();
        assert!(out.twist.angular_radps.is_finite() && out.twist.linear_mps.is_finite());
        assert!(matches!(
            l.command(Pose2::from_xy_heading(f64::NAN, 1.0, 0.0), 1.0, 1.2),
            Err(ControlError::Bound(bounds::BoundError {
                name: "keeper x_m",
                ..
            }))
        ));
        assert!(matches!(
            l.command(Pose2::default(), f64::INFINITY, 1.2),
            Err(ControlError::Bound(bounds::BoundError {
                bound: bounds::Bound::Finite,
                ..
            }))
        ));
    }

    #[test]
    fn at_rest_on_the_arc_only_turns() {
        // On the arc at the ball's bearing but facing the wrong way: u = 0 and ω = γ e₂
        // (the report's convergence proof needs u ≠ 0; here there is nothing left to do
        // but turn in place).
        let l = law(4.0, 2.0, KickerSide::Left);
        let psi: f64 = 1.2;
        let pose = Pose2::<Goal>::from_xy_heading(1.2 * psi.cos(), 1.2 * psi.sin(), psi);
        let out = l.command(pose, psi, 1.2).unwrap();
        assert!(out.twist.linear_mps.abs() < 1e-12);
        assert!((out.twist.angular_radps - 2.0 * out.e2_rad).abs() < 1e-12);
    }

    #[test]
    fn psi_never_behind_the_goal_line() {
        let l = law(4.0, 2.0, KickerSide::Left);
        for ball in [
            Point2::new(3.0, -1.0),
            Point2::new(-3.0, -1.0),
            Point2::new(0.0, -2.0),
        ] {
            let psi = l.psi_for_ball(ball).unwrap();
            assert!((0.15..=PI - 0.15).contains(&psi), "{ball:?} -> {psi}");
        }
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let e = ArcLaw::new(
            ArcLawConfig {
                gamma_per_s: -1.0,
                ..ArcLawConfig::default()
            },
            KickerSide::Left,
        )
        .unwrap_err();
        assert!(e.to_string().contains("gamma_per_s"));
        assert!(ArcLaw::from_toml_str("radius_m = 1.0\nbogus = 2", KickerSide::Left).is_err());
        let l = ArcLaw::from_toml_str("radius_m = 0.6", KickerSide::Right).unwrap();
        assert_eq!(l.config().radius_m, 0.6);
        assert_eq!(l.kicker(), KickerSide::Right);
    }
}
