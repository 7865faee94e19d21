//! The ball as a hybrid automaton (report §6.2.1), in the own-goal frame.
//!
//! One location, "rolling": straight-line motion at constant velocity, or with
//! constant rolling deceleration when friction is on. Events: the ball's edge
//! reaches a side line (reset v_x ↦ −v_x), the far end line (v_y ↦ −v_y), its
//! centre crosses the own goal line (the shot ends), or it stops.

use field::{Goal, Point2, Vector2};
use kinematics::Rolling;
use serde::{Deserialize, Serialize};

/// Ball position and velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallState {
    /// Centre, m.
    pub position: Point2<Goal>,
    /// Velocity, m/s.
    pub velocity: Vector2<Goal>,
}

/// What ended a ball's flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BallEvent {
    /// The centre crossed y = 0 at `x_m`, `after_s` into the step.
    CrossedGoalLine {
        /// Where on the goal line, m.
        x_m: f64,
        /// Time into the step, s.
        after_s: f64,
    },
    /// The ball came to rest.
    Stopped,
    /// The ball's edge reached a field boundary with the walls off
    /// ([`BallModel::advance_open`]), `after_s` into the step.
    LeftField {
        /// Time into the step, s.
        after_s: f64,
    },
}

/// The ball's dynamics on a field (goal frame: x ∈ [−w/2, w/2], y ∈ [0, l]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallModel {
    /// Half the field width, m.
    pub half_width_m: f64,
    /// Field length, m.
    pub length_m: f64,
    /// Ball radius, m.
    pub radius_m: f64,
    /// Rolling deceleration, m/s² (0 = none).
    pub friction_mps2: f64,
}

const STOP_SPEED_MPS: f64 = 1e-6;

impl BallModel {
    /// Advances `state` by `dt_s`, handling every bounce inside the step. Returns the
    /// event that ends the flight, if one happens in this step.
    pub fn advance(&self, state: &mut BallState, dt_s: f64) -> Option<BallEvent> {
        self.advance_with(state, dt_s, true)
    }

    /// As [`Self::advance`], but the field boundary ends the flight instead of
    /// reflecting the ball (a deflected ball that leaves the field is out of play).
    pub fn advance_open(&self, state: &mut BallState, dt_s: f64) -> Option<BallEvent> {
        self.advance_with(state, dt_s, false)
    }

    fn advance_with(&self, state: &mut BallState, dt_s: f64, walls: bool) -> Option<BallEvent> {
        let mut left = dt_s;
        // A step holds at most a few bounces; the bound only guards degenerate input.
        for _ in 0..16 {
            let speed = state.velocity.norm();
            if speed < STOP_SPEED_MPS {
                state.velocity = Vector2::zeros();
                return Some(BallEvent::Stopped);
            }
            let dir = state.velocity * (1.0 / speed);
            let stop_time = self.rolling().stop_time_s(speed);
            // Times to reach each boundary along the current straight segment.
            let wall = |coord: f64, d: f64, limit: f64| -> f64 {
                if d.abs() < 1e-15 {
                    f64::INFINITY
                } else {
                    self.time_to_travel(speed, (limit - coord) / d)
                }
            };
            let x_limit = self.half_width_m - self.radius_m;
            let t_side = if dir.x > 0.0 {
                wall(state.position.x, dir.x, x_limit)
            } else {
                wall(state.position.x, dir.x, -x_limit)
            };
            let t_far = if dir.y > 0.0 {
                wall(state.position.y, dir.y, self.length_m - self.radius_m)
            } else {
                f64::INFINITY
            };
            let t_goal = if dir.y < 0.0 {
                wall(state.position.y, dir.y, 0.0)
            } else {
                f64::INFINITY
            };
            let t_event = t_side.min(t_far).min(t_goal).min(stop_time);
            if t_event > left {
                self.roll(state, speed, dir, left);
                return None;
            }
            self.roll(state, speed, dir, t_event);
            left -= t_event;
            if t_event == t_goal {
                return Some(BallEvent::CrossedGoalLine {
                    x_m: state.position.x,
                    after_s: dt_s - left,
                });
            }
            if t_event == stop_time {
                state.velocity = Vector2::zeros();
                return Some(BallEvent::Stopped);
            }
            if !walls {
                return Some(BallEvent::LeftField {
                    after_s: dt_s - left,
                });
            }
            if t_event == t_side {
                state.velocity = Vector2::new(-state.velocity.x, state.velocity.y);
            } else {
                state.velocity = Vector2::new(state.velocity.x, -state.velocity.y);
            }
        }
        None
    }

    /// The ball's rolling friction.
    #[must_use]
    pub const fn rolling(&self) -> Rolling {
        Rolling::new(self.friction_mps2)
    }

    /// Time to roll `distance` from `speed` (∞ if never, or if the distance is negative).
    fn time_to_travel(&self, speed: f64, distance: f64) -> f64 {
        self.rolling()
            .time_to_cover_s(speed, distance)
            .unwrap_or(f64::INFINITY)
    }

    fn roll(&self, state: &mut BallState, speed: f64, dir: Vector2<Goal>, t: f64) {
        let r = self.rolling();
        state.position = state.position + dir * r.distance_m(speed, t);
        state.velocity = dir * r.speed_mps(speed, t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn model(friction: f64) -> BallModel {
        BallModel {
            half_width_m: 2.5,
            length_m: 10.0,
            radius_m: 0.11,
            friction_mps2: friction,
        }
    }

    #[test]
    fn straight_shot_crosses_where_aimed() {
        let mut s = BallState {
            position: Point2::new(2.0, 4.0),
            velocity: Vector2::new(-0.5, -1.0),
        };
        let mut t = 0.0;
        let event = loop {
            if let Some(e) = model(0.0).advance(&mut s, 0.1) {
                break e;
            }
            t += 0.1;
        };
        match event {
            BallEvent::CrossedGoalLine { x_m, after_s } => {
                assert_abs_diff_eq!(x_m, 0.0, epsilon = 1e-12);
                assert_abs_diff_eq!(t + after_s, 4.0, epsilon = 1e-9);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn side_bounce_reflects_x() {
        let mut s = BallState {
            position: Point2::new(2.3, 5.0),
            velocity: Vector2::new(1.0, 0.0),
        };
        assert_eq!(model(0.0).advance(&mut s, 0.2), None);
        // Edge hit the line after 0.09 s, then 0.11 s back: x = 2.39 − 0.11.
        assert_abs_diff_eq!(s.position.x, 2.28, epsilon = 1e-12);
        assert_abs_diff_eq!(s.velocity.x, -1.0);
    }

    #[test]
    fn open_field_ends_at_the_boundary() {
        let mut s = BallState {
            position: Point2::new(2.3, 5.0),
            velocity: Vector2::new(1.0, 0.0),
        };
        match model(0.0).advance_open(&mut s, 0.2) {
            Some(BallEvent::LeftField { after_s }) => {
                assert_abs_diff_eq!(after_s, 0.09, epsilon = 1e-12)
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn friction_stops_the_ball_at_v2_over_2a() {
        let mut s = BallState {
            position: Point2::new(0.0, 5.0),
            velocity: Vector2::new(0.0, 0.6),
        };
        let m = model(0.3);
        let mut event = None;
        for _ in 0..100 {
            event = m.advance(&mut s, 0.1);
            if event.is_some() {
                break;
            }
        }
        assert_eq!(event, Some(BallEvent::Stopped));
        assert_abs_diff_eq!(s.position.y, 5.6, epsilon = 1e-9);
    }
}
