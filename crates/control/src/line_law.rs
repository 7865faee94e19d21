//! InterceptBall: the line-tracking law (report §4.3, re-derived).
//!
//! The keeper tracks the line y = d with heading φ* along it, chosen so the kicker
//! faces the field (+y): φ* = π/2 − mount, i.e. 0 for a kicker on the left.
//! Errors e₁ = d − y, e₂ = φ − φ* (wrapped). V = ½(h e₁² + e₂²),
//! V̇ = −h e₁ u sin φ + e₂ ω. The law
//!
//! ω = −γ e₂ + h e₁ u cos(φ*) sinc(e₂)
//!
//! gives V̇ = −γ e₂² for every u, because sin φ = cos(φ*) sin(e₂) when sin φ* = 0.
//! (The report's eq. 4.28 has −h: its eq. 4.27 drops the minus sign of ė₁ = −ẏ.)
//!
//! Linear speed: a P-law on the position along the line, u = cos(φ*) K_p (x_t − x),
//! towards a target x_t (the ball's bearing or a predicted interception point). The
//! report's u = K_p(ψ − θ) sends the keeper away from the ball with φ* = 0, since
//! driving +x decreases θ; a position error in metres has no such trap.

use field::{Goal, Point2, Pose2, normalize_angle};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

use crate::kicker_law::{KickerLaw, LawConfig};
use crate::{ControlError, check_pose, lyapunov, sinc};
use kinematics::Twist;

/// Parameters of the line law. Defaults are the report's (§4.3.2) except where marked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LineLawConfig {
    /// Weight h of the line error in V, rad²/m² (report: 5). Default: 5.0.
    pub h: f64,
    /// Convergence rate γ of the heading error, 1/s (report: 2). Default: 2.0.
    pub gamma_per_s: f64,
    /// Gain K_p of the position P-law, 1/s (ours: 3, the report's 1.5 (m/s)/rad
    /// expressed along a line 0.5 m from the goal centre at θ = π/2). Default: 3.0.
    pub kp_per_s: f64,
    /// Linear speed limit, m/s (report: 0.6). Default: 0.6.
    pub u_max_mps: f64,
    /// y of the defending line, m (report: 0.5). Default: 0.5.
    pub line_y_m: f64,
    /// Targets on the line are clamped to |x| ≤ this, m (ours: 1.3, just past the posts). Default: 1.3.
    pub target_x_limit_m: f64,
}

impl Default for LineLawConfig {
    fn default() -> Self {
        Self {
            h: 5.0,
            gamma_per_s: 2.0,
            kp_per_s: 3.0,
            u_max_mps: 0.6,
            line_y_m: 0.5,
            target_x_limit_m: 1.3,
        }
    }
}

/// One evaluation of the line law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineOutput {
    /// The command (u, ω).
    pub twist: Twist,
    /// e₁ = d − y, m.
    pub e1_m: f64,
    /// e₂ = φ − φ*, rad.
    pub e2_rad: f64,
    /// V(e).
    pub lyapunov: f64,
    /// The (clamped) target x on the line, m.
    pub target_x_m: f64,
    /// The posture the law converges to: at the target on the line, heading φ*.
    pub target: Pose2<Goal>,
}

/// The validated line law.
pub type LineLaw = KickerLaw<LineLawConfig>;

impl LawConfig for LineLawConfig {
    fn validated(self) -> Result<Self, ControlError> {
        use bounds::ceiling::{FIELD_M, RATE_PER_S, ROBOT_SPEED_MPS, WEIGHT};
        bounds::fields!(self, "", positive_at_most(WEIGHT): h)?;
        bounds::fields!(self, "", positive_at_most(RATE_PER_S): gamma_per_s, kp_per_s)?;
        bounds::fields!(self, "", positive_at_most(ROBOT_SPEED_MPS): u_max_mps)?;
        bounds::fields!(self, "", positive_at_most(FIELD_M): line_y_m, target_x_limit_m)?;
        Ok(self)
    }
}

impl LineLaw {
    /// Equilibrium heading along the line, φ*.
    #[must_use]
    pub fn phi_star(&self) -> f64 {
        normalize_angle(FRAC_PI_2 - self.kicker.mount_rad())
    }

    /// Where the segment from `ball` to the goal centre crosses the line y = `line_y_m`,
    /// clamped to the target limit: standing there minimizes the exposed goal. A ball
    /// at or below the line gives its own x.
    pub fn target_for_ball(&self, ball: Point2<Goal>, line_y_m: f64) -> Result<f64, ControlError> {
        let bx = bounds::finite("ball x_m", ball.x)?;
        let by = bounds::finite("ball y_m", ball.y)?;
        let d = bounds::positive("line_y_m", line_y_m)?;
        let x = if by > d { bx * d / by } else { bx };
        let lim = self.config.target_x_limit_m;
        Ok(x.clamp(-lim, lim))
    }

    /// The command towards `ball`'s bearing on the configured line.
    pub fn command_for_ball(
        &self,
        pose: Pose2<Goal>,
        ball: Point2<Goal>,
    ) -> Result<LineOutput, ControlError> {
        let d = self.config.line_y_m;
        self.command(pose, self.target_for_ball(ball, d)?, d)
    }

    /// The command to reach `target_x_m` on the line y = `line_y_m`.
    pub fn command(
        &self,
        pose: Pose2<Goal>,
        target_x_m: f64,
        line_y_m: f64,
    ) -> Result<LineOutput, ControlError> {
        check_pose(pose)?;
        let c = &self.config;
        let lim = c.target_x_limit_m;
        let target = bounds::finite("target_x_m", target_x_m)?.clamp(-lim, lim);
        let d = bounds::finite("line_y_m", line_y_m)?;
        let phi_star = self.phi_star();
        let cos_star = phi_star.cos().round(); // exactly ±1
        let e1 = d - pose.position.y;
        let e2 = normalize_angle(pose.heading() - phi_star);
        let u_p = cos_star * c.kp_per_s * (target - pose.position.x);
        let u = u_p.clamp(-c.u_max_mps, c.u_max_mps);
        let omega = -c.gamma_per_s * e2 + c.h * e1 * u * cos_star * sinc(e2);
        Ok(LineOutput {
            twist: Twist::new(u, omega),
            e1_m: e1,
            e2_rad: e2,
            lyapunov: lyapunov(c.h, e1, e2),
            target_x_m: target,
            target: Pose2::from_xy_heading(target, d, phi_star),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::KickerSide;
    use kinematics::unicycle_rates;
    use proptest::prelude::*;

    proptest! {
        /// V̇ from the unicycle rates under the commanded twist equals −γ e₂².
        #[test]
        fn lyapunov_derivative_is_minus_gamma_e2_squared(
            x in -3.0f64..3.0, y in -0.5f64..4.0, h_rad in -3.2f64..3.2, target in -2.0f64..2.0,
            d in 0.2f64..2.0, hh in 0.1f64..10.0, gamma in 0.1f64..5.0, right in any::<bool>(),
        ) {
            let kicker = if right { KickerSide::Right } else { KickerSide::Left };
            let law = LineLaw::new(LineLawConfig { h: hh, gamma_per_s: gamma, ..LineLawConfig::default() }, kicker).unwrap();
            let pose = Pose2::<Goal>::from_xy_heading(x, y, h_rad);
            let out = law.command(pose, target, d).unwrap();
            let (_, y_dot, phi_dot) = unicycle_rates(pose, out.twist);
            let v_dot = hh * out.e1_m * (-y_dot) + out.e2_rad * phi_dot;
            let expected = -gamma * out.e2_rad * out.e2_rad;
            prop_assert!((v_dot - expected).abs() < 1e-9 * (1.0 + expected.abs()), "{v_dot} vs {expected}");
        }

        #[test]
        fn finite_in_finite_out(x in -1e3f64..1e3, y in -1e3f64..1e3, h_rad in -10.0f64..10.0, t in -1e3f64..1e3) {
            let out = LineLaw::new(LineLawConfig::default(), KickerSide::Left).unwrap()
                .command(Pose2::from_xy_heading(x, y, h_rad), t, 0.5).unwrap();
            prop_assert!(out.twist.linear_mps.is_finite() && out.twist.angular_radps.is_finite());
            prop_assert!(out.twist.linear_mps.abs() <= 0.6 + 1e-12);
        }
    }

    #[test]
    fn moves_towards_the_ball_side() {
        // On the line, facing +x: a ball to the right (+x) gives u > 0 (towards it).
        let law = LineLaw::new(LineLawConfig::default(), KickerSide::Left).unwrap();
        let pose = Pose2::<Goal>::from_xy_heading(0.0, 0.5, 0.0);
        assert!(
            law.command_for_ball(pose, Point2::new(2.0, 3.0))
                .unwrap()
                .twist
                .linear_mps
                > 0.0
        );
        assert!(
            law.command_for_ball(pose, Point2::new(-2.0, 3.0))
                .unwrap()
                .twist
                .linear_mps
                < 0.0
        );
        // Kicker on the right: the keeper faces −x on the line and still moves to the ball.
        let right = LineLaw::new(
            LineLawConfig {
                ..LineLawConfig::default()
            },
            KickerSide::Right,
        )
        .unwrap();
        let pose = Pose2::<Goal>::from_xy_heading(0.0, 0.5, std::f64::consts::PI);
        assert!(
            right
                .command_for_ball(pose, Point2::new(2.0, 3.0))
                .unwrap()
                .twist
                .linear_mps
                < 0.0
        );
    }

    #[test]
    fn target_is_on_the_ball_to_goal_line() {
        let law = LineLaw::new(LineLawConfig::default(), KickerSide::Left).unwrap();
        let x = law.target_for_ball(Point2::new(2.0, 4.0), 0.5).unwrap();
        assert!((x - 0.25).abs() < 1e-12);
        assert!(
            law.target_for_ball(Point2::new(f64::NAN, 4.0), 0.5)
                .is_err()
        );
    }
}
