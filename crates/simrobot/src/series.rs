//! A [`Series`] in play: the gap before each kick, the keeper's pose carried
//! from one run to the next, the ghosts its camera sees.

use field::{Goal, Point2, Pose2, Vector2};
use kinematics::Twist;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{SimSetup, shot_seed};

use crate::SimRobotError;
use crate::script::Series;

/// Distinguishes the gap's and the ghosts' random streams from the shot's.
pub(crate) const GAP_SEED: u64 = 0x6761_7073;
const GHOST_SEED: u64 = 0x6768_6f73;

/// The state of a series between and across its runs.
#[derive(Debug)]
pub(crate) struct InGame {
    /// Physics steps of each gap.
    gap_steps: u64,
    /// Steps left of the gap before the next kick: `None` before it began,
    /// 0 once it is over.
    pub(crate) gap_left: Option<u64>,
    /// Where the keeper's body stood when the last run ended (`None` before
    /// the first shot: that one places it).
    pub(crate) keeper: Option<Pose2<Goal>>,
    /// How the body moved then (at rest unless the series carries its motion).
    pub(crate) keeper_twist: Twist,
    pub(crate) carry_motion: bool,
    ghost_rate: f64,
    /// The next ball's speed back to its kick point, m/s (`None`: a teleport).
    return_mps: Option<f64>,
    /// Where the last shot's ball ended.
    pub(crate) ball_end: Option<Point2<Goal>>,
    /// The ball rolling back in the gap in play.
    roll: Option<Roll>,
    /// The physics step, s.
    dt_s: f64,
    ghosts: ChaCha8Rng,
    /// The own half, goal frame: x within ± this, y in [0, `half_length_m`).
    half_width_m: f64,
    half_length_m: f64,
}

impl InGame {
    /// `series` on `setup`'s physics; the ghosts seeded from `seed` (the
    /// world's) and the series' first index.
    pub(crate) fn new(series: &Series, setup: &SimSetup, seed: u64) -> Result<Self, SimRobotError> {
        let gap_s = bounds::finite_in("series.gap_s", series.gap_s, 0.0..=60.0)?;
        let ghost_rate = bounds::finite_in("series.ghost_rate", series.ghost_rate, 0.0..=1.0)?;
        let return_mps = series
            .ball_return_mps
            .map(|v| bounds::finite_in("series.ball_return_mps", v, 0.0..=12.0))
            .transpose()?
            .filter(|v| *v > 0.0);
        Ok(Self {
            gap_steps: (gap_s / setup.dt_s).round() as u64,
            gap_left: None,
            keeper: None,
            keeper_twist: Twist::ZERO,
            carry_motion: series.carry_motion,
            ghost_rate,
            return_mps,
            ball_end: None,
            roll: None,
            dt_s: setup.dt_s,
            ghosts: ChaCha8Rng::seed_from_u64(shot_seed(
                seed ^ GHOST_SEED,
                series.first_index as u64,
            )),
            half_width_m: setup.ball.half_width_m,
            half_length_m: 0.5 * setup.ball.length_m,
        })
    }

    /// The run that ended left the body at `pose` moving at `twist`.
    pub(crate) fn keeper_left(&mut self, pose: Pose2<Goal>, twist: Twist) {
        self.keeper = Some(pose);
        if self.carry_motion {
            self.keeper_twist = twist;
        }
    }

    /// Whether the gap before the kick at `kick` is still to play: begins it
    /// if so, and gives where its ball starts (the kick point, or where the
    /// last ball ended when it rolls back).
    pub(crate) fn begin_gap(&mut self, kick: Point2<Goal>) -> Option<Point2<Goal>> {
        if self.gap_left.is_some() {
            self.gap_left = None;
            self.roll = None;
            return None;
        }
        let roll = self
            .return_mps
            .zip(self.ball_end)
            .map(|(speed, from)| Roll::new(from, kick, speed, self.dt_s))
            .filter(|r| r.steps > 0);
        let steps = self.gap_steps + roll.map_or(0, |r| r.steps);
        if steps == 0 {
            return None;
        }
        self.gap_left = Some(steps);
        self.roll = roll;
        Some(roll.map_or(kick, |r| r.from))
    }

    /// The rolling ball after one more physics step of the gap, if it rolls.
    pub(crate) fn roll_step(&mut self) -> Option<(Point2<Goal>, Vector2<Goal>)> {
        let r = self.roll.as_mut()?;
        r.done = r.done.saturating_add(1);
        Some(r.at(self.dt_s))
    }

    /// A physics step of the gap in play (if one is) is done; true when that
    /// ended the gap.
    pub(crate) fn gap_stepped(&mut self) -> bool {
        match self.gap_left {
            Some(n) if n > 0 => {
                self.gap_left = Some(n - 1);
                n == 1
            }
            _ => false,
        }
    }

    /// A ghost for this measurement, at the configured rate.
    pub(crate) fn ghost(&mut self) -> Option<Point2<Goal>> {
        if self.ghost_rate > 0.0 && self.ghosts.random_range(0.0..1.0) < self.ghost_rate {
            Some(Point2::new(
                self.ghosts
                    .random_range(-self.half_width_m..self.half_width_m),
                self.ghosts.random_range(0.0..self.half_length_m),
            ))
        } else {
            None
        }
    }
}

/// A ball rolled back to its kick point: off at `speed` from where the last
/// shot's ball ended, decelerating uniformly to rest there.
#[derive(Clone, Copy, Debug)]
struct Roll {
    from: Point2<Goal>,
    /// Unit direction to the kick point.
    direction: Vector2<Goal>,
    distance_m: f64,
    speed_mps: f64,
    /// Physics steps to the kick point.
    steps: u64,
    /// Steps done.
    done: u64,
}

impl Roll {
    fn new(from: Point2<Goal>, to: Point2<Goal>, speed_mps: f64, dt_s: f64) -> Self {
        let d = to - from;
        let distance_m = d.norm();
        // Uniform deceleration to rest over the distance: 2d / v₀.
        let steps = (2.0 * distance_m / speed_mps / dt_s).ceil() as u64;
        let direction = if distance_m > 0.0 {
            d * (1.0 / distance_m)
        } else {
            Vector2::zeros()
        };
        Self {
            from,
            direction,
            distance_m,
            speed_mps,
            steps,
            done: 0,
        }
    }

    /// Where it is and how it moves after the steps done.
    fn at(&self, dt_s: f64) -> (Point2<Goal>, Vector2<Goal>) {
        let (t, stop_s) = (
            self.done as f64 * dt_s,
            2.0 * self.distance_m / self.speed_mps,
        );
        if self.done >= self.steps || t >= stop_s {
            return (
                self.from + self.direction * self.distance_m,
                Vector2::zeros(),
            );
        }
        let decel = self.speed_mps / stop_s;
        let along = self.speed_mps * t - 0.5 * decel * t * t;
        let speed = self.speed_mps - decel * t;
        (
            self.from + self.direction * along.min(self.distance_m),
            self.direction * speed,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ball_rolled_back_slows_uniformly_to_rest_at_its_kick_point() {
        let (from, kick) = (Point2::<Goal>::new(0.0, 0.0), Point2::new(3.0, 4.0));
        let mut r = Roll::new(from, kick, 2.0, 0.01);
        // 5 m from 2 m/s to rest: 5 s.
        assert_eq!(r.steps, 500);
        let (mut last_along, mut last_speed) = (0.0, 2.0 + 1e-9);
        for _ in 0..r.steps {
            r.done += 1;
            let (p, v) = r.at(0.01);
            let along = (p - from).norm();
            assert!(along >= last_along && v.norm() <= last_speed, "{p:?} {v:?}");
            // Along the straight line to the kick point.
            assert!((p - from).perp_dot(kick - from).abs() < 1e-9);
            (last_along, last_speed) = (along, v.norm());
        }
        let (p, v) = r.at(0.01);
        assert!(p.distance(kick) < 1e-9 && v.norm() == 0.0, "{p:?} {v:?}");
        // Its first step leaves at the speed asked for.
        let mut first = Roll::new(from, kick, 2.0, 0.01);
        first.done = 1;
        assert!((first.at(0.01).1.norm() - 2.0).abs() < 0.01);
    }
}
