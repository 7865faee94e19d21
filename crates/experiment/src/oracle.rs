//! The upper bound no keeper of the same speed and acceleration can beat.
//!
//! The oracle is a holonomic disc with the radius of the keeper body's
//! circumscribed circle, at rest at the keeper's start, that knows the whole shot
//! from `knowledge_s` on and dashes in a straight line with the best 1-D profile
//! (full acceleration, then full speed). It saves a shot when at some time t before
//! the ball's centre crosses the goal line it can have its disc touch the ball:
//! reach(dist(t)) ≤ t − knowledge_s, with dist the gap between the discs. The
//! proof that this bounds the `scout` plant is in docs/simulation.md.

use field::{Goal, Point2};
use kinematics::Rolling;
use serde::{Deserialize, Serialize};

use sim::Shot;

/// The oracle's limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OracleKeeper {
    /// Radius of the disc (the body's circumscribed circle), m.
    pub radius_m: f64,
    /// Top speed, m/s.
    pub max_speed_mps: f64,
    /// Acceleration, m/s².
    pub max_accel_mps2: f64,
}

/// Fewest seconds to move `distance_m` from rest under the speed and acceleration
/// limits: √(2s/a) while accelerating (s ≤ v²/2a), s/v + v/2a beyond.
#[must_use]
pub fn reach_time_s(distance_m: f64, max_speed_mps: f64, max_accel_mps2: f64) -> f64 {
    let s = distance_m.max(0.0);
    let (v, a) = (max_speed_mps, max_accel_mps2);
    if s <= v * v / (2.0 * a) {
        (2.0 * s / a).sqrt()
    } else {
        s / v + v / (2.0 * a)
    }
}

/// Where the ball's centre is `t_s` after the kick (straight line, rolling friction).
fn ball_at(shot: &Shot, friction_mps2: f64, t_s: f64) -> Point2<Goal> {
    let v = shot.speed_mps;
    let travelled = Rolling::new(friction_mps2).distance_m(v, t_s);
    let dir = shot.velocity() * (1.0 / v);
    shot.start + dir * travelled
}

/// Time until the ball's centre reaches the goal line, or `None` if friction stops it first.
#[must_use]
pub fn goal_line_time_s(shot: &Shot, friction_mps2: f64) -> Option<f64> {
    let d = (Point2::new(shot.aim_x_m, 0.0) - shot.start).norm();
    Rolling::new(friction_mps2).time_to_cover_s(shot.speed_mps, d)
}

/// Samples per shot of the gap function; the gap changes by at most
/// (ball speed + keeper speed)·Δt between samples, so with ≥ 2000 samples the
/// verdict can only differ from the exact one within about a millimetre of contact.
const SAMPLES: usize = 2000;

impl OracleKeeper {
    /// Could the oracle, starting at rest at `start` and knowing the shot from
    /// `knowledge_s` on, touch the ball before it crosses the goal line? A ball
    /// that never reaches the line is no threat: `None`.
    #[must_use]
    pub fn can_save(
        &self,
        shot: &Shot,
        ball_radius_m: f64,
        friction_mps2: f64,
        start: Point2<Goal>,
        knowledge_s: f64,
    ) -> Option<bool> {
        let t_end = goal_line_time_s(shot, friction_mps2)?;
        let touch = self.radius_m + ball_radius_m;
        let saved = (0..=SAMPLES).any(|i| {
            let t = t_end * i as f64 / SAMPLES as f64;
            let gap = ball_at(shot, friction_mps2, t).distance(start) - touch;
            gap <= 0.0
                || (t > knowledge_s
                    && reach_time_s(gap, self.max_speed_mps, self.max_accel_mps2)
                        <= t - knowledge_s)
        });
        Some(saved)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn reach_time_profile() {
        assert_abs_diff_eq!(reach_time_s(0.5, 1.0, 1.0), 1.0);
        assert_abs_diff_eq!(reach_time_s(2.0, 1.0, 1.0), 2.5);
        assert_eq!(reach_time_s(-1.0, 1.0, 1.0), 0.0);
    }

    fn oracle() -> OracleKeeper {
        OracleKeeper {
            radius_m: 0.3,
            max_speed_mps: 1.0,
            max_accel_mps2: 1.0,
        }
    }

    #[test]
    fn straight_at_the_keeper_is_saved_far_post_with_no_time_is_not() {
        let at_keeper = Shot {
            start: Point2::new(0.0, 3.0),
            aim_x_m: 0.0,
            speed_mps: 4.0,
        };
        assert_eq!(
            oracle().can_save(&at_keeper, 0.11, 0.0, Point2::new(0.0, 1.0), 10.0),
            Some(true)
        );
        // From 1.5 m at 10 m/s to the far post, keeper at the other post: 0.15 s is not
        // enough to cover the 1.6 m gap.
        let far = Shot {
            start: Point2::new(0.9, 1.5),
            aim_x_m: 0.85,
            speed_mps: 10.0,
        };
        assert_eq!(
            oracle().can_save(&far, 0.11, 0.0, Point2::new(-0.9, 0.3), 0.0),
            Some(false)
        );
    }

    #[test]
    fn a_straight_dash_that_works_is_found() {
        // Ball passes 1 m beside the keeper's start, 2.5 s to go: a 0.59 m dash takes ~1.1 s.
        let shot = Shot {
            start: Point2::new(1.0, 5.0),
            aim_x_m: 1.0 - 1e-9,
            speed_mps: 2.0,
        };
        assert_eq!(
            oracle().can_save(&shot, 0.11, 0.0, Point2::new(0.0, 1.0), 0.0),
            Some(true)
        );
        // With 2.4 s of sensing delay it is too late.
        assert_eq!(
            oracle().can_save(&shot, 0.11, 0.0, Point2::new(0.0, 1.0), 2.4),
            Some(false)
        );
    }

    #[test]
    fn friction_stopping_the_ball_is_no_threat() {
        let slow = Shot {
            start: Point2::new(0.0, 8.0),
            aim_x_m: 0.0,
            speed_mps: 2.0,
        };
        assert_eq!(
            oracle().can_save(&slow, 0.11, 0.3, Point2::new(0.0, 1.0), 0.0),
            None
        );
    }
}
