//! A configured experiment: one keeper design on one model, run over a shot set in
//! parallel, with the three oracle bounds next to every result.

use std::sync::Arc;

use behaviour::{GoalkeeperConfig, Preset};
use cycle::{CoreConfig, CycleCore, PoseSourceKind};
use messages::{CycleOutput, VisionMode};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sim::{
    ArcStart, BodyShape, CameraConfig, ContactConfig, Outcome, PlantModel, ScoutDynamics, Sensing,
    Shot, ShotResult, SimSetup, shot_seed,
};
use simrobot::{LocalizationStandIn, Script, ShotOutcome, SimRobotConfig, SimWorld};

use crate::play::{Cycler, WarmUp, cycle_once, play, warm_up_seeing};
use crate::{Bounds, ExperimentError};

/// The keeper and world model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// The report's CheckMate model: kinematics only, perfect knowledge, no delay,
    /// a round keeper, no friction.
    Seed,
    /// The real robot: Scout dynamics, the camera, the body's footprint, friction.
    Scout,
}

/// Everything that defines an experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Which model. Required.
    pub model: ModelKind,
    /// The keeper's behaviour configuration. Required.
    pub keeper: GoalkeeperConfig,
    /// Scout actuator model (scout model only). Required.
    pub dynamics: ScoutDynamics,
    /// Camera (scout model only). Required.
    pub camera: CameraConfig,
    /// The scout model's footprint, any convex polygon; `None`: a stadium of the
    /// behaviour's body length and width. Default: none.
    pub body: Option<BodyShape>,
    /// Control rate under perfect sensing (seed model), Hz. Required.
    pub perfect_rate_hz: f64,
    /// Radius of the seed model's round keeper, m; `None`: half the body width
    /// (0.21 m). The report does not say what counted as a save; a small radius
    /// models a point keeper. Default: none.
    pub seed_keeper_radius_m: Option<f64>,
    /// Ball rolling deceleration, m/s². Required.
    pub friction_mps2: f64,
    /// Bounces off the keeper and the posts.
    #[serde(default)]
    pub contact: ContactConfig,
    /// The keeper watches the ball lying at the kick point this long before the
    /// kick ([`crate::warm_up`]); 0: it starts blind at the kick, s. Default: 0.0.
    #[serde(default)]
    pub pre_kick_s: f64,
    /// Physics step, s. Required.
    pub dt_s: f64,
    /// Seed of the shots' random draws (frame phase, camera noise). Required.
    pub seed: u64,
    /// Where the keeper's pose comes from: `truth` (default) trusts the
    /// simulated odometry as ground truth, exact without slip until a post or
    /// the boundary pushes the body; `odometry` re-anchors it on the stand-in
    /// localization's fixes, as the robot does. Default: `truth`.
    #[serde(default = "ground_truth")]
    pub pose_source: PoseSourceKind,
    /// Odometry slip: each wheel's travel off by this fraction (standard
    /// deviation per physics step), as the simulated robot's
    /// `sim.odometry_slip_sd`; 0: perfect odometry. Default: 0.0.
    #[serde(default)]
    pub odometry_slip_sd: f64,
    /// The stand-in self-localization answering the keeper's `self` frames (off
    /// by default: the experiments' keeper has no vision).
    #[serde(default = "no_stand_in")]
    pub localization: LocalizationStandIn,
    /// Seed of the odometry and localization noise (per shot, as the simulated
    /// robot's `sim.noise_seed`). Default: 7.
    #[serde(default = "default_noise_seed")]
    pub noise_seed: u64,
}

const fn ground_truth() -> PoseSourceKind {
    PoseSourceKind::Truth
}

fn no_stand_in() -> LocalizationStandIn {
    LocalizationStandIn {
        enabled: false,
        ..LocalizationStandIn::default()
    }
}

fn default_noise_seed() -> u64 {
    SimRobotConfig::default().noise_seed
}

impl ExperimentConfig {
    /// The report's experiment: the chapter-6 keeper (FollowBall ⇄ InterceptBall on
    /// the danger zone, perfect knowledge) on the kinematic model.
    #[must_use]
    pub fn seed_model() -> Self {
        Self {
            model: ModelKind::Seed,
            keeper: GoalkeeperConfig::preset(Preset::Chapter6),
            dynamics: ScoutDynamics::default(),
            camera: CameraConfig::default(),
            body: None,
            perfect_rate_hz: 50.0,
            seed_keeper_radius_m: None,
            friction_mps2: 0.0,
            contact: ContactConfig::default(),
            // One second of the ball lying at the kick point (docs/simulation.md).
            pre_kick_s: 1.0,
            dt_s: 0.01,
            seed: 2003,
            pose_source: ground_truth(),
            odometry_slip_sd: 0.0,
            localization: no_stand_in(),
            noise_seed: default_noise_seed(),
        }
    }

    /// The honest model with a given keeper.
    #[must_use]
    pub fn scout_model(keeper: GoalkeeperConfig) -> Self {
        Self {
            model: ModelKind::Scout,
            keeper,
            friction_mps2: 0.3,
            ..Self::seed_model()
        }
    }
}

/// One shot's record: what happened and what the oracle says.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotRecord {
    /// The shot.
    pub shot: Shot,
    /// The simulated outcome.
    pub result: ShotResult,
    /// The oracle with knowledge at the kick: `None` if the shot is no threat.
    pub oracle_body: Option<bool>,
    /// The oracle with knowledge after the sensing delay.
    pub oracle_sensor: Option<bool>,
    /// Control cycles the keeper ran in the shot (after the kick).
    pub cycles: u32,
    /// The body-shaped, drive-limited oracle with knowledge from this shot's
    /// own frames ([`crate::oracle::frame_knowledge_s`]).
    #[serde(default)]
    pub oracle_drive: Option<bool>,
}

/// One control cycle of a traced shot ([`Experiment::trace_shot`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TracedCycle {
    /// When the cycle ran (its frame delivered), s after the kick.
    pub after_kick_s: f64,
    /// The keeper's true pose when the cycle's command was applied, goal frame.
    pub keeper: field::Pose2<field::Goal>,
    /// The ball's true centre then, goal frame.
    pub ball: field::Point2<field::Goal>,
    /// What the keeper's control cycle decided (its trace holds the tracker's
    /// estimate, the behaviour and the task).
    pub output: CycleOutput,
}

/// Plays `world` as [`play`] does, handing each control cycle to `traced`
/// with the world after it; `after_kick_s` counts from the world's start (the
/// first kick).
pub(crate) fn play_traced(
    world: &mut SimWorld,
    core: &mut CycleCore,
    keep_on_restart: bool,
    mut traced: impl FnMut(&SimWorld, TracedCycle),
) {
    let mut cycler = Cycler::new(keep_on_restart);
    let kick = world.now();
    while !cycler.ended {
        let output = cycle_once(world, core, &mut cycler);
        if let (Some(output), Some((keeper, ball))) = (output, world.truth()) {
            traced(
                world,
                TracedCycle {
                    after_kick_s: world.now().saturating_since(kick).as_secs_f64(),
                    keeper,
                    ball,
                    output,
                },
            );
        }
    }
}

/// A validated, ready experiment.
#[derive(Debug)]
pub struct Experiment {
    config: ExperimentConfig,
    pub(crate) setup: Arc<SimSetup>,
    /// The simulated robot's device models (odometry, localization stand-in).
    pub(crate) robot: SimRobotConfig,
    bounds: Bounds,
}

impl Experiment {
    /// Validates the configuration and builds the simulator.
    pub fn new(config: ExperimentConfig) -> Result<Self, ExperimentError> {
        let keeper = config.keeper.validate()?;
        bounds::finite_in("pre_kick_s", config.pre_kick_s, 0.0..=60.0)?;
        let field = keeper.field;
        let (plant, sensing, body) = match config.model {
            ModelKind::Seed => (
                PlantModel::Kinematic,
                Sensing::Perfect {
                    control_rate_hz: bounds::positive("perfect_rate_hz", config.perfect_rate_hz)?,
                },
                // CheckMate's keeper had only a position: a round Scout (0.41 m).
                BodyShape::disc(bounds::positive(
                    "seed_keeper_radius_m",
                    config
                        .seed_keeper_radius_m
                        .unwrap_or(keeper.body.width_m / 2.0),
                )?),
            ),
            ModelKind::Scout => (
                PlantModel::scout(config.dynamics)?,
                Sensing::Camera(config.camera.validate()?),
                config
                    .body
                    .clone()
                    .unwrap_or_else(|| scout_footprint(&keeper)),
            ),
        };
        let setup = SimSetup::new(
            &field,
            &body,
            plant,
            sensing,
            config.friction_mps2,
            config.dt_s,
        )?
        .with_contact(config.contact)?;
        let bounds = Bounds::new(&config, &keeper, &body, &setup)?;
        let robot = SimRobotConfig {
            dynamics: config.dynamics,
            camera: config.camera,
            friction_mps2: config.friction_mps2,
            dt_s: config.dt_s,
            seed: config.seed,
            odometry_slip_sd: config.odometry_slip_sd,
            noise_seed: config.noise_seed,
            localization: config.localization,
            ..SimRobotConfig::default()
        };
        robot.validate()?;
        // The keeper's core must build too (its track width is the robot's).
        CycleCore::new(keeper, core_config(&config))?;
        Ok(Self {
            config: ExperimentConfig { keeper, ..config },
            setup: Arc::new(setup),
            robot,
            bounds,
        })
    }

    /// The configuration (validated).
    #[must_use]
    pub const fn config(&self) -> &ExperimentConfig {
        &self.config
    }

    /// The simulator built from the configuration: ball model, plant, contact,
    /// sensing, step and time limit.
    #[must_use]
    pub fn setup(&self) -> &SimSetup {
        &self.setup
    }

    /// The keeper's start for `shot` in [`Self::run_shot`]: on the arc, kicker outward.
    #[must_use]
    pub fn keeper_start(&self, shot: &Shot) -> field::Pose2<field::Goal> {
        arc_start(&self.config.keeper).for_shot(shot)
    }

    /// The earliest time the keeper's sensing can know a shot, s.
    #[must_use]
    pub const fn knowledge_s(&self) -> f64 {
        self.bounds.knowledge_s()
    }

    /// The three bounds of the model's keeper.
    #[must_use]
    pub const fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// The field the shots roll on: half its width and its length, m.
    #[must_use]
    pub fn field_size_m(&self) -> [f64; 2] {
        [self.setup.ball.half_width_m, self.setup.ball.length_m]
    }

    /// Runs shot number `index` of a set (its random streams depend on the
    /// index only): the goalkeeper program's control cycle in the simulated
    /// robot's world, the one driver of the physics ([`crate::play`]).
    ///
    /// # Errors
    /// None in practice: the settings were validated by [`Self::new`].
    pub fn run_shot(&self, shot: &Shot, index: u64) -> Result<ShotRecord, ExperimentError> {
        let script = Script::OneShot {
            shot: *shot,
            index: usize::try_from(index).unwrap_or(usize::MAX),
        };
        let (mut world, mut core, warm) = self.prepare(script, shot)?;
        let cycles = play(&mut world, &mut core, warm);
        let outcome = world
            .results()
            .first()
            .ok_or(ExperimentError::Core("the shot did not end".into()))?;
        Ok(ShotRecord {
            cycles,
            ..self.record(outcome)
        })
    }

    /// [`Self::run_shot`], recording every control cycle: the truth when the
    /// cycle ran and what the keeper decided (`shootout shots --trace N`).
    ///
    /// # Errors
    /// As [`Self::run_shot`].
    pub fn trace_shot(
        &self,
        shot: &Shot,
        index: u64,
    ) -> Result<(ShotRecord, Vec<TracedCycle>), ExperimentError> {
        let script = Script::OneShot {
            shot: *shot,
            index: usize::try_from(index).unwrap_or(usize::MAX),
        };
        let (mut world, mut core, warm) = self.prepare(script, shot)?;
        let mut cycles = Vec::new();
        play_traced(&mut world, &mut core, warm, |_, c| cycles.push(c));
        let outcome = world
            .results()
            .first()
            .ok_or(ExperimentError::Core("the shot did not end".into()))?;
        let record = ShotRecord {
            cycles: u32::try_from(cycles.len()).unwrap_or(u32::MAX),
            ..self.record(outcome)
        };
        Ok((record, cycles))
    }

    /// A fresh keeper core and the simulated robot's world playing `script`,
    /// whose first shot is `opening`; the keeper watches `opening`'s ball
    /// before its kick for the configured warm-up, if any (then true: the
    /// restart keeps what it saw).
    pub(crate) fn prepare(
        &self,
        script: Script,
        opening: &Shot,
    ) -> Result<(SimWorld, CycleCore, bool), ExperimentError> {
        let c = &self.config;
        let mut core = CycleCore::new(c.keeper, core_config(c))?;
        let mut world = SimWorld::with_physics(
            Arc::clone(&self.setup),
            self.robot,
            c.keeper.field,
            arc_start(&c.keeper),
            script,
        )?;
        let warm = c.pre_kick_s > 0.0;
        if warm {
            let (period_s, latency_s) = match c.model {
                ModelKind::Seed => (1.0 / c.perfect_rate_hz, 0.0),
                ModelKind::Scout => (1.0 / c.camera.rate_hz, c.camera.latency_s),
            };
            let clip = WarmUp {
                duration_s: c.pre_kick_s,
                period_s,
                latency_s,
            };
            let keeper = self.keeper_start(opening);
            let ball_radius_m = c.keeper.field.config().ball_radius_m;
            // The Scout model's camera may not show the ball lying in front
            // of the kicker; the seed model's knowledge is perfect.
            let shows = |mode| {
                c.model == ModelKind::Seed
                    || c.camera.shows(
                        opening.start,
                        keeper,
                        mode == VisionMode::Front,
                        ball_radius_m,
                    )
            };
            let kick = warm_up_seeing(&mut core, opening.start, keeper, clip, shows);
            world = world.starting_at(kick);
        }
        Ok((world, core, warm))
    }

    /// [`Bounds::drive_knowing_earlier`] for shot `index` of a set (its frames
    /// drawn as [`Self::record`] draws them) against a keeper at rest at `start`.
    ///
    /// # Errors
    /// `earlier_s` not finite, negative or beyond the time limit.
    pub fn drive_bound_knowing_earlier(
        &self,
        shot: &Shot,
        index: usize,
        start: field::Pose2<field::Goal>,
        earlier_s: f64,
    ) -> Result<Option<bool>, ExperimentError> {
        let seed = shot_seed(self.config.seed, index as u64);
        Ok(self
            .bounds
            .drive_knowing_earlier(&self.setup, shot, start, seed, earlier_s)?)
    }

    /// A finished shot's record, with the bounds for a keeper where it stood
    /// at the kick, as it moved then (at rest, or in a series that carries
    /// its motion moving on); its cycles are the frames the camera delivered.
    pub(crate) fn record(&self, o: &ShotOutcome) -> ShotRecord {
        let seed = shot_seed(self.config.seed, o.index as u64);
        let (oracle_body, oracle_sensor, oracle_drive) =
            self.bounds
                .judge(&self.setup, &o.shot, o.kicked_from, o.kicked_with, seed);
        ShotRecord {
            shot: o.shot,
            result: o.result,
            oracle_body,
            oracle_sensor,
            oracle_drive,
            cycles: o.frames,
        }
    }

    /// Runs every shot on all cores; `progress` is called once per finished shot.
    /// The result is the same whatever the number of threads.
    pub fn run_all(
        &self,
        shots: &[Shot],
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        shots
            .par_iter()
            .enumerate()
            .map(|(i, shot)| {
                let r = self.run_shot(shot, i as u64);
                progress();
                r
            })
            .collect()
    }
}

/// The keeper's core in an experiment: each frame with the pose at its
/// capture, interpolated with the wheel speeds, as the robot does.
pub(crate) fn core_config(c: &ExperimentConfig) -> CoreConfig {
    CoreConfig {
        pose_source: c.pose_source,
        pose_history: true,
        pose_rates: true,
        track_width_m: c.dynamics.drive.track_width_m,
    }
}

/// Where `keeper` starts each shot: on its arc, kicker outward, and clear of the
/// ball by its body's half-length, the ball's radius and 5 cm.
#[must_use]
pub fn arc_start(keeper: &GoalkeeperConfig) -> ArcStart {
    ArcStart {
        radius_m: keeper.arc.radius_m,
        alpha_star_rad: -keeper.kicker.mount_rad(),
        ball_gap_m: 0.5 * keeper.body.length_m.max(keeper.body.width_m)
            + keeper.field.config().ball_radius_m
            + START_CLEARANCE_M,
    }
}

/// Air between the keeper's body and a ball lying on its arc at the start, m.
const START_CLEARANCE_M: f64 = 0.05;

/// The Scout model's footprint for `keeper`: a stadium of its body length and width.
#[must_use]
pub fn scout_footprint(keeper: &GoalkeeperConfig) -> BodyShape {
    BodyShape::stadium(keeper.body.length_m, keeper.body.width_m, 13)
}

/// Counts and rates over a set of shot records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Shots run.
    pub shots: usize,
    /// Saves.
    pub saves: usize,
    /// Goals.
    pub goals: usize,
    /// Wide of the goal.
    pub wides: usize,
    /// Stopped by friction before the goal line, or timed out.
    pub stopped: usize,
    /// Save rate over shots that reached the goal or the keeper: saves / (saves + goals).
    pub save_rate: f64,
    /// 95 % Wilson score interval of the save rate.
    pub wilson_95: [f64; 2],
    /// Share of threatening shots the oracle saves with knowledge at the kick.
    pub oracle_body_rate: f64,
    /// … and with knowledge only after the sensing delay.
    pub oracle_sensor_rate: f64,
    /// Share the body-shaped, drive-limited oracle saves after the sensing delay.
    #[serde(default)]
    pub oracle_drive_rate: f64,
}

/// The 95 % Wilson score interval for `k` successes in `n` trials.
#[must_use]
pub fn wilson_95(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * ((p * (1.0 - p) + z * z / (4.0 * n)) / n).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

impl Summary {
    /// Summarizes records.
    #[must_use]
    pub fn of(records: &[ShotRecord]) -> Self {
        let count = |o: Outcome| records.iter().filter(|r| r.result.outcome == o).count();
        let saves = count(Outcome::Save);
        let goals = count(Outcome::Goal);
        let wides = count(Outcome::Wide);
        let on_target = saves + goals;
        let rate = |f: fn(&ShotRecord) -> Option<bool>| {
            let threats: Vec<bool> = records.iter().filter_map(f).collect();
            if threats.is_empty() {
                0.0
            } else {
                threats.iter().filter(|s| **s).count() as f64 / threats.len() as f64
            }
        };
        Self {
            shots: records.len(),
            saves,
            goals,
            wides,
            stopped: records.len() - saves - goals - wides,
            save_rate: if on_target == 0 {
                0.0
            } else {
                saves as f64 / on_target as f64
            },
            wilson_95: wilson_95(saves, on_target),
            oracle_body_rate: rate(|r| r.oracle_body),
            oracle_sensor_rate: rate(|r| r.oracle_sensor),
            oracle_drive_rate: rate(|r| r.oracle_drive),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_known_value() {
        // 360 of 625: p = 0.576, Wilson 95 % ≈ [0.537, 0.614].
        let [lo, hi] = wilson_95(360, 625);
        assert!(
            (lo - 0.5369).abs() < 1e-3 && (hi - 0.6141).abs() < 1e-3,
            "{lo} {hi}"
        );
    }
}
