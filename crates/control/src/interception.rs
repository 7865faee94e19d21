//! Where a shot crosses the defending line and the goal line (report eqs. 4.30–4.31).
//!
//! A ball at (x_b, y_b) with constant velocity (v_x, v_y) reaches y = d after
//! T = (d − y_b)/v_y, at x = x_b + v_x T. (The report writes T = (y_b − d)/v_y,
//! which is negative for an approaching ball, v_y < 0.)

use field::{Goal, Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::ControlError;

/// When a ball counts as a shot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InterceptionConfig {
    /// A ball approaches the goal when v_y < −this, m/s (report: 0.8). Default: 0.8.
    pub min_approach_speed_mps: f64,
}

impl Default for InterceptionConfig {
    fn default() -> Self {
        Self {
            min_approach_speed_mps: 0.8,
        }
    }
}

/// A predicted crossing of a line y = const.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotCrossing {
    /// x where the ball crosses, m.
    pub x_m: f64,
    /// Time until it crosses, s (≥ 0).
    pub time_s: f64,
}

/// The interception predictor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interception {
    config: InterceptionConfig,
}

impl Interception {
    /// Validates the threshold.
    pub fn new(config: InterceptionConfig) -> Result<Self, ControlError> {
        bounds::positive_at_most(
            "min_approach_speed_mps",
            config.min_approach_speed_mps,
            bounds::ceiling::BALL_SPEED_MPS,
        )?;
        Ok(Self { config })
    }

    /// Where the ball crosses y = `line_y_m`, if it approaches faster than the
    /// threshold and has not crossed yet; `None` otherwise.
    pub fn crossing(
        &self,
        ball: Point2<Goal>,
        velocity_mps: Vector2<Goal>,
        line_y_m: f64,
    ) -> Result<Option<ShotCrossing>, ControlError> {
        let (bx, by) = (
            bounds::finite("ball x_m", ball.x)?,
            bounds::finite("ball y_m", ball.y)?,
        );
        let (vx, vy) = (
            bounds::finite("ball vx_mps", velocity_mps.x)?,
            bounds::finite("ball vy_mps", velocity_mps.y)?,
        );
        let d = bounds::finite("line_y_m", line_y_m)?;
        if vy >= -self.config.min_approach_speed_mps || by < d {
            return Ok(None);
        }
        let time_s = (d - by) / vy;
        Ok(Some(ShotCrossing {
            x_m: bx + vx * time_s,
            time_s,
        }))
    }

    /// Where the ball crosses the goal line (y = 0).
    pub fn goal_line_crossing(
        &self,
        ball: Point2<Goal>,
        velocity_mps: Vector2<Goal>,
    ) -> Result<Option<ShotCrossing>, ControlError> {
        self.crossing(ball, velocity_mps, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn slow_or_receding_balls_are_not_shots() {
        let i = Interception::new(InterceptionConfig::default()).unwrap();
        let b = Point2::new(1.0, 3.0);
        assert_eq!(i.crossing(b, Vector2::new(0.0, -0.5), 0.5).unwrap(), None);
        assert_eq!(i.crossing(b, Vector2::new(0.0, 2.0), 0.5).unwrap(), None);
        assert_eq!(
            i.crossing(Point2::new(0.0, 0.3), Vector2::new(0.0, -3.0), 0.5)
                .unwrap(),
            None
        );
        assert!(i.crossing(b, Vector2::new(f64::NAN, -3.0), 0.5).is_err());
    }

    proptest! {
        /// The predicted point lies on the ball's path and on the line.
        #[test]
        fn crossing_is_on_path_and_line(bx in -4.0f64..4.0, by in 0.6f64..6.0,
                                        vx in -3.0f64..3.0, vy in -6.0f64..-0.81, d in 0.0f64..0.5) {
            let i = Interception::new(InterceptionConfig::default()).unwrap();
            let c = i.crossing(Point2::new(bx, by), Vector2::new(vx, vy), d).unwrap().unwrap();
            prop_assert!(c.time_s >= 0.0);
            prop_assert!((by + vy * c.time_s - d).abs() < 1e-9);
            prop_assert!((bx + vx * c.time_s - c.x_m).abs() < 1e-9);
        }
    }
}
