//! What a contact does: the ball bounces off the keeper's body and off the goal
//! posts, and the keeper's body is stopped by the posts and the field boundary.
//! A touch is no longer a save: the shot goes on until the ball stops, leaves, or
//! crosses the goal line (see `simulate`).

use field::{Goal, Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::{BallState, SimError};

/// Contact response settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactConfig {
    /// Coefficient of restitution ball–keeper, normal direction (0.5 ASSUMED: a
    /// rubber bumper; 0 = the ball keeps only the body's own speed along the normal). Default: 0.5.
    pub keeper_restitution: f64,
    /// Coefficient of restitution ball–post (0.5 ASSUMED). Default: 0.5.
    pub post_restitution: f64,
    /// Radius of each goal post, m (0.05 ASSUMED); the posts stand on the goal line
    /// just outside the mouth, their inner edges at ±mouth/2. Default: 0.05.
    pub post_radius_m: f64,
    /// A deflected ball moving away from the goal farther than this from the goal
    /// centre is cleared: the shot ends, m. Default: 3.0.
    pub clear_distance_m: f64,
}

impl Default for ContactConfig {
    fn default() -> Self {
        Self {
            keeper_restitution: 0.5,
            post_restitution: 0.5,
            post_radius_m: 0.05,
            clear_distance_m: 3.0,
        }
    }
}

impl ContactConfig {
    /// Checks every value.
    pub fn validate(self) -> Result<Self, SimError> {
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        if !unit(self.keeper_restitution) || !unit(self.post_restitution) {
            return Err(SimError::Config {
                name: "contact.restitution",
                reason: "must be in [0, 1]",
            });
        }
        if !(self.post_radius_m.is_finite() && self.post_radius_m > 0.0 && self.post_radius_m < 1.0)
        {
            return Err(SimError::Config {
                name: "contact.post_radius_m",
                reason: "must be in (0, 1) m",
            });
        }
        if !(self.clear_distance_m.is_finite() && self.clear_distance_m > 0.0) {
            return Err(SimError::Config {
                name: "contact.clear_distance_m",
                reason: "must be positive",
            });
        }
        Ok(self)
    }

    /// Centres of the two posts for a mouth of half-width `half_mouth_m`.
    #[must_use]
    pub fn posts(&self, half_mouth_m: f64) -> [Point2<Goal>; 2] {
        let x = half_mouth_m + self.post_radius_m;
        [Point2::new(-x, 0.0), Point2::new(x, 0.0)]
    }
}

/// The ball's velocity after an impact with a surface moving at `surface_mps` at
/// the contact point, `normal` pointing from the surface into the ball: the normal
/// part of the relative velocity is reversed and scaled by `restitution`, the
/// tangential part kept (no friction at the impact). A separating ball is unchanged.
#[must_use]
pub fn reflect(
    ball_mps: Vector2<Goal>,
    surface_mps: Vector2<Goal>,
    normal: Vector2<Goal>,
    restitution: f64,
) -> Vector2<Goal> {
    let vn = (ball_mps - surface_mps).dot(normal);
    if vn >= 0.0 {
        ball_mps
    } else {
        ball_mps - normal * ((1.0 + restitution) * vn)
    }
}

/// First time within `dt_s` at which the ball (straight line over the step)
/// touches a post of `post_radius_m` at `post`; `None` if not, or if moving apart.
#[must_use]
pub fn post_hit(
    ball: &BallState,
    ball_radius_m: f64,
    post: Point2<Goal>,
    post_radius_m: f64,
    dt_s: f64,
) -> Option<f64> {
    let d = ball.position - post;
    let v = ball.velocity;
    let reach = ball_radius_m + post_radius_m;
    let b = d.dot(v);
    if b >= 0.0 {
        return None;
    }
    let c = d.dot(d) - reach * reach;
    if c <= 0.0 {
        return Some(0.0);
    }
    let a = v.dot(v);
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (t <= dt_s).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn head_on_bounce_keeps_half_the_speed_and_a_moving_body_adds_its_own() {
        let n = Vector2::new(0.0, 1.0);
        let v = reflect(Vector2::new(0.0, -4.0), Vector2::zeros(), n, 0.5);
        assert_abs_diff_eq!(v.y, 2.0);
        // A body moving into the ball at 1 m/s: relative speed 5, out at 2.5 + 1.
        let v = reflect(Vector2::new(0.0, -4.0), Vector2::new(0.0, 1.0), n, 0.5);
        assert_abs_diff_eq!(v.y, 3.5);
        // Tangential part kept; a separating ball untouched.
        let v = reflect(Vector2::new(1.0, -2.0), Vector2::zeros(), n, 0.0);
        assert_abs_diff_eq!(v.x, 1.0);
        assert_abs_diff_eq!(v.y, 0.0);
        let away = Vector2::new(0.0, 3.0);
        assert_eq!(reflect(away, Vector2::zeros(), n, 0.5), away);
    }

    #[test]
    fn post_hit_time() {
        let ball = BallState {
            position: Point2::new(1.05, 1.0),
            velocity: Vector2::new(0.0, -2.0),
        };
        // Centre line through the post: contact when 0.16 m apart, after 0.42 s.
        let t = post_hit(&ball, 0.11, Point2::new(1.05, 0.0), 0.05, 1.0).unwrap();
        assert_abs_diff_eq!(t, 0.42, epsilon = 1e-12);
        assert_eq!(
            post_hit(&ball, 0.11, Point2::new(1.05, 0.0), 0.05, 0.4),
            None
        );
        assert_eq!(
            post_hit(&ball, 0.11, Point2::new(1.3, 0.0), 0.05, 1.0),
            None
        );
        assert!(
            ContactConfig {
                keeper_restitution: 1.5,
                ..ContactConfig::default()
            }
            .validate()
            .is_err()
        );
    }
}
