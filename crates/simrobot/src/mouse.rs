//! The simulated floor mouse (the report's Halt micro-agent read one) and what
//! moves the keeper's body without its wheels: a slip, a push, a carry.
//!
//! The mouse counts the true motion of its own point over the floor, in the
//! mouse's axes, at its real resolution — the configured `mouse.cpi` off by
//! [`MouseModel::cpi_error`] — with Gaussian noise while it moves, the fraction
//! of a count kept for the next step, and reports nothing while the robot is
//! carried (no surface under it). Its counts become metres through
//! `evdevmouse`, exactly as a real mouse's do. The noise has its own seeded
//! stream: a run with a mouse draws the odometry and camera noise it drew without.

use evdevmouse::{MouseConfig, Pending, Report};
use field::{Goal, Pose2, Robot, Transform, Vector2, World, angle_difference};
use hardware::{FloorMotion, HardwareError, MotionSensor, Timestamp};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::ShotRun;

use crate::SimRobotError;
use crate::noise::gauss;
use crate::world::{Shared, lock};

/// The simulated mouse's errors (table `[sim.mouse]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MouseModel {
    /// The sensor's real resolution is the configured `mouse.cpi` × (1 + this):
    /// the error a calibration push removes. ASSUMPTION: an uncalibrated
    /// mouse on carpet is off by a few per cent. Default: 0.05.
    pub cpi_error: f64,
    /// Noise per report while the mouse moves, counts (standard deviation per
    /// axis). Default: 1.0.
    pub noise_counts_sd: f64,
    /// Seed of the mouse's own noise stream. Default: 11.
    pub seed: u64,
}

impl Default for MouseModel {
    fn default() -> Self {
        Self {
            cpi_error: 0.05,
            noise_counts_sd: 1.0,
            seed: 11,
        }
    }
}

impl MouseModel {
    /// Checks the CPI error in (−0.5, 0.5) and the noise in [0, 100] counts.
    ///
    /// # Errors
    /// [`SimRobotError::Sim`] ([`sim::SimError::Bound`]) naming the setting.
    pub fn validate(&self) -> Result<(), SimRobotError> {
        bounds::fields!(self, "sim.mouse.", finite_in(bounds::Interval::open(-0.5, 0.5)): cpi_error)?;
        bounds::fields!(self, "sim.mouse.", finite_in(0.0..=100.0): noise_counts_sd)?;
        Ok(())
    }
}

/// Something that moves the keeper's body without its wheels, or its wheels
/// without the body, over a stretch of simulated time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Disturbance {
    /// The wheels lose grip: the body moves only `1 − fraction` of what the
    /// wheels drive (1: the wheels spin in place).
    Slip {
        /// In [0, 1].
        fraction: f64,
    },
    /// Something pushes the body at this velocity (world frame), m/s; the
    /// wheels know nothing of it.
    Push {
        /// Below 5 m/s.
        velocity_mps: Vector2<World>,
    },
    /// Lifted, carried at an even pace and put down at `to` (world frame) at
    /// the end: the mouse has no floor, the wheels turn in the air.
    Carry {
        /// Where the robot is put down.
        to: Pose2<World>,
    },
}

impl Disturbance {
    fn validate(&self) -> Result<(), SimRobotError> {
        match self {
            Self::Slip { fraction } => {
                bounds::probability("slip.fraction", *fraction)?;
            }
            Self::Push { velocity_mps } => {
                let speed = velocity_mps.norm();
                bounds::finite_in("push.velocity_mps", speed, 0.0..5.0)?;
            }
            Self::Carry { to } => {
                if !to.is_finite() {
                    return Err(SimRobotError::config("carry.to", "must be finite"));
                }
            }
        }
        Ok(())
    }
}

/// A disturbance over `[from, until)` of simulated time.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scheduled {
    pub(crate) from: Timestamp,
    pub(crate) until: Timestamp,
    pub(crate) what: Disturbance,
}

impl Scheduled {
    pub(crate) fn new(
        from: Timestamp,
        until: Timestamp,
        what: Disturbance,
    ) -> Result<Self, SimRobotError> {
        what.validate()?;
        if until <= from {
            return Err(SimRobotError::config(
                "disturbance",
                "must end after it starts",
            ));
        }
        Ok(Self { from, until, what })
    }
}

/// The disturbances as they act on the body, step by step.
#[derive(Debug, Default)]
pub(crate) struct Disturbances {
    pub(crate) scheduled: Vec<Scheduled>,
    /// The carry under way: its start time and the body's pose then.
    carrying: Option<(Timestamp, Pose2<Goal>)>,
}

impl Disturbances {
    /// The disturbance acting at `t` (the first scheduled, when several overlap).
    pub(crate) fn at(&self, t: Timestamp) -> Option<Disturbance> {
        self.scheduled
            .iter()
            .find(|s| s.from <= t && t < s.until)
            .map(|s| s.what)
    }

    /// After the physics step from `t` (the body at `before`, the wheels having
    /// moved it to where `run` has it now): the body where the disturbance puts
    /// it. True while the robot is off the floor.
    pub(crate) fn apply(
        &mut self,
        run: &mut ShotRun,
        before: Pose2<Goal>,
        t: Timestamp,
        dt_s: f64,
        to_goal: &Transform<World, Goal>,
    ) -> bool {
        let active = self
            .scheduled
            .iter()
            .find(|s| s.from <= t && t < s.until)
            .copied();
        let after = run.plant().pose;
        let lifted = match active.map(|s| (s, s.what)) {
            Some((_, Disturbance::Slip { fraction })) => {
                run.move_keeper(between(before, after, 1.0 - fraction));
                false
            }
            Some((_, Disturbance::Push { velocity_mps })) => {
                let v = to_goal.vector(velocity_mps);
                run.move_keeper(Pose2::new(after.position + v * dt_s, after.heading()));
                false
            }
            Some((s, Disturbance::Carry { to })) => {
                if self.carrying.is_some_and(|(start, _)| start != s.from) {
                    self.carrying = None;
                }
                let (start, from) = *self.carrying.get_or_insert((s.from, before));
                let total = s.until.saturating_since(start).as_secs_f64();
                let done = t.saturating_since(start).as_secs_f64() + dt_s;
                let k = if total > 0.0 {
                    (done / total).min(1.0)
                } else {
                    1.0
                };
                run.move_keeper(between(from, to_goal.pose(to), k));
                true
            }
            None => false,
        };
        if !lifted {
            self.carrying = None;
        }
        lifted
    }
}

/// The pose `k` of the way from `a` to `b` (heading the short way round).
fn between(a: Pose2<Goal>, b: Pose2<Goal>, k: f64) -> Pose2<Goal> {
    let d = b.position - a.position;
    Pose2::new(
        a.position + d * k,
        a.heading() + angle_difference(b.heading(), a.heading()) * k,
    )
}

/// The mouse's state in the game: the counts it owes and its noise.
pub(crate) struct MouseState {
    config: MouseConfig,
    /// The sensor's real counts per inch.
    cpi: f64,
    noise_sd: f64,
    /// Fractions of a count not reported yet (x, y).
    remainder: (f64, f64),
    pending: Pending,
    rng: ChaCha8Rng,
}

impl MouseState {
    pub(crate) fn new(config: MouseConfig, model: MouseModel) -> Self {
        Self {
            cpi: config.cpi * (1.0 + model.cpi_error),
            noise_sd: model.noise_counts_sd,
            remainder: (0.0, 0.0),
            pending: Pending::default(),
            rng: ChaCha8Rng::seed_from_u64(model.seed),
            config,
        }
    }

    /// One physics step: the body went from `before` to `after` (goal frame);
    /// the report, if the mouse counted anything, is made at `at`.
    pub(crate) fn step(
        &mut self,
        before: Pose2<Goal>,
        after: Pose2<Goal>,
        lifted: bool,
        at: Timestamp,
    ) {
        if lifted {
            // No surface: nothing counted, and what was owed is lost.
            self.remainder = (0.0, 0.0);
            return;
        }
        let sensor = field::Point2::<Robot>::new(self.config.x_m, self.config.y_m);
        let from = before.robot_to_frame().point(sensor);
        let to = after.robot_to_frame().point(sensor);
        let moved = before.robot_to_frame().inverse().vector(to - from);
        if moved.norm() < 1e-9 {
            return;
        }
        let (cx, cy) = self.config.to_counts(moved.x, moved.y, self.cpi);
        let x = self.remainder.0 + cx + gauss(&mut self.rng, self.noise_sd);
        let y = self.remainder.1 + cy + gauss(&mut self.rng, self.noise_sd);
        let (rx, ry) = (x.trunc(), y.trunc());
        self.remainder = (x - rx, y - ry);
        if rx == 0.0 && ry == 0.0 {
            return;
        }
        let time_us = i64::try_from(at.since_epoch().as_micros()).unwrap_or(i64::MAX);
        self.pending.add(
            Report {
                x: rx as i64,
                y: ry as i64,
                time_us,
            },
            at,
        );
    }

    fn take(&mut self, now: Timestamp) -> FloorMotion {
        self.pending.take(&self.config, now)
    }
}

/// The floor mouse as a [`MotionSensor`].
pub struct SimMouse {
    world: Shared,
}

impl SimMouse {
    pub(crate) const fn new(world: Shared) -> Self {
        Self { world }
    }
}

impl MotionSensor for SimMouse {
    fn motion(&mut self) -> Result<FloorMotion, HardwareError> {
        let mut w = lock(&self.world);
        let now = w.now();
        Ok(w.mouse.as_mut().map_or(
            FloorMotion {
                dx_m: 0.0,
                dy_m: 0.0,
                reports: 0,
                last_at: now,
            },
            |m| m.take(now),
        ))
    }
}
