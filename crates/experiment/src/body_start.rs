//! Where a bound's body starts: at rest at the keeper's pose at the kick, or
//! moving on as the keeper's body did (a series that carries its motion).
//!
//! The bounds' keeper does not act before it may know the shot: at rest it
//! stays where it is; moving, it brakes at the plant's own limits (the plant
//! stepped with a zero command), so its path until then is known. From then
//! on it may do anything, starting from the speeds it still has. A body at
//! speed |u| covers no more in τ than one at rest does in τ + t₀, t₀ the
//! time the rest profile needs to reach |u| (and |ω|): every speed it can
//! have later, the rest profile has t₀ later, and the reach only grows with
//! time. So a moving start is the rest bound's reach from the braked pose
//! with that head start (docs/simulation.md, "The oracles").

use field::{Goal, Pose2};
use kinematics::Twist;
use sim::{KeeperPlant, MAX_SHOT_TIME_S, PlantModel};

/// A bound's body from the kick on (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyStart {
    /// Its pose at every plant step from the kick (the first) up to the
    /// last step at or before the time it may know the shot.
    path: Vec<Pose2<Goal>>,
    /// The plant's step, s.
    step_s: f64,
    /// Its twist at the path's end.
    residual: Twist,
    /// Its twist at the kick (braking only slows it).
    kicked_with: Twist,
}

impl BodyStart {
    /// At rest at `pose` (a single shot; a series that stops the body).
    #[must_use]
    pub fn at_rest(pose: Pose2<Goal>) -> Self {
        Self {
            path: vec![pose],
            step_s: 0.0,
            residual: Twist::ZERO,
            kicked_with: Twist::ZERO,
        }
    }

    /// At `pose` moving at `twist` at the kick, braking on `plant` (stepped
    /// at `step_s`) until `knowledge_s`. A twist that is not finite counts as
    /// rest, as the plant takes it.
    #[must_use]
    pub fn braking(
        pose: Pose2<Goal>,
        twist: Twist,
        plant: PlantModel,
        step_s: f64,
        knowledge_s: f64,
    ) -> Self {
        if twist == Twist::ZERO || twist.validate().is_err() || step_s.is_nan() || step_s <= 0.0 {
            return Self::at_rest(pose);
        }
        // The last step at or before the knowledge, within a shot's longest
        // time (the knowledge is infinite for a shot never seen).
        let steps = (knowledge_s.max(0.0) / step_s + 1e-9)
            .floor()
            .min((MAX_SHOT_TIME_S / step_s).ceil()) as usize;
        let mut body = KeeperPlant::at_rest(pose, plant);
        body.twist = twist;
        let mut path = Vec::with_capacity(steps + 1);
        path.push(pose);
        for _ in 0..steps {
            body.step(Twist::ZERO, step_s);
            path.push(body.pose);
        }
        Self {
            path,
            step_s,
            residual: body.twist,
            kicked_with: twist,
        }
    }

    /// Whether it is at rest throughout (the bounds as they were).
    #[must_use]
    pub fn is_at_rest(&self) -> bool {
        self.kicked_with == Twist::ZERO
    }

    /// Where it is `t_s` after the kick, before it may know the shot (the
    /// step at or before; past the path, its end).
    #[must_use]
    pub fn pose_at(&self, t_s: f64) -> Pose2<Goal> {
        let k = if self.step_s > 0.0 {
            (t_s.max(0.0) / self.step_s).floor() as usize
        } else {
            0
        };
        self.path[k.min(self.path.len() - 1)]
    }

    /// Where it is when it may act: the path's end.
    #[must_use]
    pub fn acting_pose(&self) -> Pose2<Goal> {
        self.path[self.path.len() - 1]
    }

    /// From when it may act: `knowledge_s` at rest, else the path's end
    /// (the last plant step at or before it: never later).
    #[must_use]
    pub fn acting_from_s(&self, knowledge_s: f64) -> f64 {
        if self.is_at_rest() {
            knowledge_s
        } else {
            (self.path.len() - 1) as f64 * self.step_s
        }
    }

    /// The speeds it has when it may act.
    #[must_use]
    pub const fn residual(&self) -> Twist {
        self.residual
    }

    /// How far any point of a body within `radius_m` of its centre can move
    /// in one plant step of the path, m (a pose between two steps is within
    /// this of the one before): 0 at rest.
    #[must_use]
    pub fn step_sweep_m(&self, radius_m: f64) -> f64 {
        (self.kicked_with.linear_mps.abs() + radius_m * self.kicked_with.angular_radps.abs())
            * self.step_s
    }
}

/// The head start of a body at rest that reaches the speeds |`u`| and |`ω`|
/// under the per-step rates `accel × step` and `turn_accel × step` (in the
/// k-th step a speed is at most k × rate × step, see `DriveLimits::step_s`),
/// s: whole plant steps, rounded up.
#[must_use]
pub fn head_start_s(residual: Twist, accel_mps2: f64, turn_accel_radps2: f64, step_s: f64) -> f64 {
    let steps = |speed: f64, rate: f64| (speed.abs() / (rate * step_s) - 1e-9).ceil().max(0.0);
    steps(residual.linear_mps, accel_mps2).max(steps(residual.angular_radps, turn_accel_radps2))
        * step_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::ScoutDynamics;

    #[test]
    fn a_moving_body_brakes_on_its_plant_until_it_may_know_the_shot() {
        let plant = PlantModel::scout(ScoutDynamics::default()).unwrap();
        let pose = Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0);
        let b = BodyStart::braking(pose, Twist::new(1.0, 0.0), plant, 0.01, 0.405);
        // The last step at or before 0.405 s: 0.40 s, 40 steps.
        assert!((b.acting_from_s(0.405) - 0.40).abs() < 1e-12);
        // At most 1 m/s² down: still at least 0.6 m/s, so on past 0.3 m
        // (braking at 1 m/s² from the first step: 0.318 m); less than at 1 m/s.
        assert!(b.residual().linear_mps >= 0.6 - 1e-9, "{:?}", b.residual());
        let x = b.acting_pose().position.x;
        assert!(x > 0.3 && x < 0.4, "{x}");
        assert!(b.pose_at(0.2).position.x < x && b.pose_at(0.2).position.x > 0.0);
        // At rest nothing moves and the knowledge is kept as it is.
        let r = BodyStart::braking(pose, Twist::ZERO, plant, 0.01, 0.405);
        assert_eq!(r, BodyStart::at_rest(pose));
        assert_eq!(r.acting_from_s(0.405), 0.405);
        assert_eq!(r.step_sweep_m(0.3), 0.0);
    }

    #[test]
    fn the_head_start_reaches_both_speeds_in_whole_steps() {
        // 0.55 m/s at 1 m/s² per 0.01 s: 55 steps; 1.2 rad/s at 6 rad/s²: 20.
        let t = head_start_s(Twist::new(-0.55, 1.2), 1.0, 6.0, 0.01);
        assert!((t - 0.55).abs() < 1e-12, "{t}");
        assert_eq!(head_start_s(Twist::ZERO, 1.0, 6.0, 0.01), 0.0);
    }
}
