//! A ball lying close in front of the keeper's kicker (issue 22): where the
//! kicker hides it from the omni camera and KICK_BALL has to clear it. The
//! shot sets cannot hold it (a shot ends when its ball stops), so each ball
//! lies still in the simulated robot's world ([`Script::PlacedBall`]) and the
//! keeper, fresh, has `duration_s` to kick it: a kick counts when the ball
//! truly lies in front of the kicker, within the kick's reach, as it fires (a
//! kick at a ball the keeper only believes is there clears nothing).

use field::{Goal, Point2, Pose2, Robot, Transform};
use messages::KickCommand;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::shot_seed;
use simrobot::{Script, SimWorld};

use crate::play::{Cycler, cycle_once};
use crate::{Experiment, ExperimentError};

/// Where the balls lie and how long the keeper has.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LyingBallConfig {
    /// Ball centre ahead of the keeper's centre along the kicker, m: from the
    /// body's side plus the ball's radius (touching) to `ball_in_front`'s
    /// 0.45 m, in [0, 2]. Default: `[0.35,0.45]`.
    pub distance_m: [f64; 2],
    /// The keeper's bearing on its arc from the goal centre, rad, in (0, π).
    /// Default: `[0.35,2.79]`.
    pub bearing_rad: [f64; 2],
    /// Time the keeper has, s, in (0, 60]. Default: 4.0.
    pub duration_s: f64,
}

impl Default for LyingBallConfig {
    fn default() -> Self {
        Self {
            distance_m: [0.35, 0.45],
            bearing_rad: [0.35, 2.79],
            duration_s: 4.0,
        }
    }
}

/// One placed ball: the keeper on its arc, kicker outward, the ball in front
/// of the kicker (goal frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LyingBall {
    /// The keeper's start, at rest.
    pub keeper: Pose2<Goal>,
    /// The ball's centre.
    pub ball: Point2<Goal>,
}

/// What the keeper did with one ball.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LyingRecord {
    /// The ball.
    pub placed: LyingBall,
    /// When the keeper first fired with the ball at the kicker, s after the start.
    pub kicked_at_s: Option<f64>,
    /// Kicks fired before that (or in all, without one), the ball elsewhere.
    pub missed_kicks: u32,
}

impl LyingBallConfig {
    /// Checks the ranges.
    ///
    /// # Errors
    /// A range not finite and ordered or out of its bound, by name.
    pub fn validate(self) -> Result<Self, ExperimentError> {
        bounds::range_in("lying.distance_m", self.distance_m, 0.0..=2.0)?;
        bounds::range_in(
            "lying.bearing_rad",
            self.bearing_rad,
            0.0..=std::f64::consts::PI,
        )?;
        bounds::positive_at_most("lying.duration_s", self.duration_s, 60.0)?;
        Ok(self)
    }

    /// `count` balls drawn from `seed` (ChaCha8) in front of the kicker of a
    /// keeper on `experiment`'s arc.
    ///
    /// # Errors
    /// See [`Self::validate`].
    pub fn balls(
        &self,
        experiment: &Experiment,
        count: usize,
        seed: u64,
    ) -> Result<Vec<LyingBall>, ExperimentError> {
        let c = self.validate()?;
        let start = crate::arc_start(&experiment.config().keeper);
        let mount = experiment.config().keeper.kicker.mount_rad();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |range| sim::shots::uniform(&mut rng, range);
        Ok((0..count)
            .map(|_| {
                let (b, d) = (draw(c.bearing_rad), draw(c.distance_m));
                let r = start.radius_m;
                let keeper =
                    Pose2::from_xy_heading(r * b.cos(), r * b.sin(), b + start.alpha_star_rad);
                let ahead = Point2::<Robot>::new(d * mount.cos(), d * mount.sin());
                LyingBall {
                    keeper,
                    ball: keeper.robot_to_frame().point(ahead),
                }
            })
            .collect())
    }
}

impl Experiment {
    /// Ball `index` of a set: the keeper, fresh (no warm-up: it meets a ball
    /// it has not seen), runs the program's cycle in the simulated robot's
    /// world for `duration_s`, seeded as shot `index`.
    ///
    /// # Errors
    /// The world cannot be built (settings were validated by [`Self::new`]).
    pub fn run_lying(
        &self,
        placed: &LyingBall,
        index: u64,
        duration_s: f64,
    ) -> Result<LyingRecord, ExperimentError> {
        let c = self.config();
        let to_world = c.keeper.field.goal_to_world();
        let script = Script::PlacedBall {
            ball: to_world.point(placed.ball),
            keeper: to_world.pose(placed.keeper),
        };
        let mut robot = self.robot;
        robot.seed = shot_seed(c.seed, index);
        let mut world = SimWorld::with_physics(
            std::sync::Arc::clone(&self.setup),
            robot,
            c.keeper.field,
            crate::arc_start(&c.keeper),
            script,
        )?;
        let mut core = cycle::CycleCore::new(c.keeper, crate::experiment::core_config(c))?;
        let at_kicker = |world: &SimWorld| {
            world
                .truth()
                .is_some_and(|(keeper, ball)| self.at_kicker(keeper, ball))
        };
        let start = world.now();
        let frames = (duration_s * c.camera.rate_hz.max(1.0) * 2.0).ceil() as usize + 10;
        let mut cycler = Cycler::new(false);
        let mut missed_kicks = 0;
        for _ in 0..frames {
            let t = world.now().saturating_since(start).as_secs_f64();
            if t > duration_s {
                break;
            }
            let Some(out) = cycle_once(&mut world, &mut core, &mut cycler) else {
                continue;
            };
            if out.kick == KickCommand::Kick {
                if at_kicker(&world) {
                    return Ok(LyingRecord {
                        placed: *placed,
                        kicked_at_s: Some(t),
                        missed_kicks,
                    });
                }
                missed_kicks += 1;
            }
        }
        Ok(LyingRecord {
            placed: *placed,
            kicked_at_s: None,
            missed_kicks,
        })
    }

    /// The ball's centre lies where the keeper's configuration says a kick
    /// reaches (`predicates.front_distance_m` of the centre, the distance
    /// KICK_BALL fires within), within the kicker's half-width (the blind
    /// sector's, 0.15 m) of its axis: a kick at the ball the keeper believes
    /// in, really there. How far a real kicker reaches is not known here.
    fn at_kicker(&self, keeper: Pose2<Goal>, ball: Point2<Goal>) -> bool {
        let k = &self.config().keeper;
        let to_robot: Transform<Goal, Robot> = keeper.robot_to_frame().inverse();
        let p = to_robot.point(ball);
        let (s, c) = k.kicker.mount_rad().sin_cos();
        let along = p.x * c + p.y * s;
        let across = -p.x * s + p.y * c;
        let reach = k.predicates.front_distance_m;
        along > 0.0 && along <= reach && across.abs() <= field::BlindSector::default().half_width_m
    }

    /// Every ball of `balls` on all cores, each seeded by its index.
    ///
    /// # Errors
    /// As [`Self::run_lying`].
    pub fn run_lying_all(
        &self,
        balls: &[LyingBall],
        duration_s: f64,
    ) -> Result<Vec<LyingRecord>, ExperimentError> {
        use rayon::prelude::*;
        balls
            .par_iter()
            .enumerate()
            .map(|(i, b)| self.run_lying(b, i as u64, duration_s))
            .collect()
    }
}
