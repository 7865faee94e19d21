//! A ball rolling in a straight line under rolling friction: a constant
//! deceleration along its motion, which stops it and keeps it still. The one
//! model of a rolling ball: the simulator's ball, the tracker's prediction, the
//! keeper's walk along the ball's path and the oracle bound all call it.
//!
//! With speed v, deceleration a and τ = min(t, v/a): distance v τ − ½ a τ²,
//! speed max(v − a t, 0); without friction (a ≤ 0) v t and v.

use field::{Frame, Vector2};

/// Rolling friction of one deceleration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rolling {
    /// Deceleration along the motion, m/s² (≤ 0: none, the ball keeps its speed).
    pub deceleration_mps2: f64,
}

impl Rolling {
    /// Rolling friction of `deceleration_mps2`.
    #[must_use]
    pub const fn new(deceleration_mps2: f64) -> Self {
        Self { deceleration_mps2 }
    }

    fn decelerates(self) -> bool {
        self.deceleration_mps2 > 0.0
    }

    /// Time until a ball at `speed_mps` stops, s (infinite without friction).
    #[must_use]
    pub fn stop_time_s(self, speed_mps: f64) -> f64 {
        if self.decelerates() {
            speed_mps / self.deceleration_mps2
        } else {
            f64::INFINITY
        }
    }

    /// Distance a ball at `speed_mps` covers in `t_s`, m (beyond its stop: the
    /// stopping distance).
    #[must_use]
    pub fn distance_m(self, speed_mps: f64, t_s: f64) -> f64 {
        if self.decelerates() {
            let a = self.deceleration_mps2;
            let t = t_s.min(speed_mps / a);
            speed_mps * t - 0.5 * a * t * t
        } else {
            speed_mps * t_s
        }
    }

    /// Speed of a ball at `speed_mps` after `t_s`, m/s.
    #[must_use]
    pub fn speed_mps(self, speed_mps: f64, t_s: f64) -> f64 {
        if self.decelerates() {
            (speed_mps - self.deceleration_mps2 * t_s).max(0.0)
        } else {
            speed_mps
        }
    }

    /// Time a ball at `speed_mps` takes to cover `distance_m`, s; `None` if it
    /// stops first or the distance is negative.
    #[must_use]
    pub fn time_to_cover_s(self, speed_mps: f64, distance_m: f64) -> Option<f64> {
        if distance_m < 0.0 {
            return None;
        }
        if !self.decelerates() {
            return Some(distance_m / speed_mps);
        }
        let a = self.deceleration_mps2;
        let disc = speed_mps * speed_mps - 2.0 * a * distance_m;
        (disc >= 0.0).then(|| (speed_mps - disc.sqrt()) / a)
    }

    /// Displacement of a ball rolling from velocity `velocity` for `t_s`.
    #[must_use]
    pub fn displacement<F: Frame>(self, velocity: Vector2<F>, t_s: f64) -> Vector2<F> {
        let speed = velocity.norm();
        if !self.decelerates() || speed <= 0.0 {
            return velocity * t_s;
        }
        velocity * (self.distance_m(speed, t_s) / speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use field::World;

    #[test]
    fn a_ball_stops_after_v_over_a_at_v2_over_2a() {
        let r = Rolling::new(0.5);
        assert_eq!(r.stop_time_s(2.0), 4.0);
        assert_eq!(r.distance_m(2.0, 4.0), 4.0);
        assert_eq!(r.distance_m(2.0, 100.0), 4.0, "still after the stop");
        assert_eq!(r.speed_mps(2.0, 1.0), 1.5);
        assert_eq!(r.speed_mps(2.0, 10.0), 0.0);
        assert_eq!(r.time_to_cover_s(2.0, 4.0), Some(4.0));
        assert_eq!(r.time_to_cover_s(2.0, 4.1), None);
        assert_eq!(r.time_to_cover_s(2.0, -1.0), None);
        let d = r.displacement(Vector2::<World>::new(0.0, -2.0), 10.0);
        assert_eq!((d.x, d.y), (0.0, -4.0));
    }

    #[test]
    fn without_friction_the_speed_is_kept() {
        for r in [Rolling::new(0.0), Rolling::new(-1.0)] {
            assert_eq!(r.stop_time_s(2.0), f64::INFINITY);
            assert_eq!(r.distance_m(2.0, 3.0), 6.0);
            assert_eq!(r.speed_mps(2.0, 3.0), 2.0);
            assert_eq!(r.time_to_cover_s(2.0, 6.0), Some(3.0));
        }
    }

    #[test]
    fn covering_a_distance_inverts_the_distance() {
        let r = Rolling::new(0.3);
        for (v, t) in [(3.0, 0.5), (2.0, 3.0), (8.0, 0.01)] {
            let s = r.distance_m(v, t);
            let back = r.time_to_cover_s(v, s).unwrap();
            assert!((back - t).abs() < 1e-9, "{v} {t}: {back}");
        }
    }
}
