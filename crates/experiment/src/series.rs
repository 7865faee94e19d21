//! Consecutive shots with the same keeper: in-game, not only blind or warm.
//!
//! A set is played as series of `shots_per_series` shots, one keeper (one
//! control cycle core) per series, never restarted: after a shot ends (goal,
//! save, cleared, stopped) the next ball lies at its kick point for `gap_s`,
//! in view, while the keeper goes on from wherever the last shot left it (off
//! its arc, turned, at a post), and then it is kicked. Only the first shot of a
//! series starts the keeper on its arc (with the experiment's warm-up, if any).
//! With `ghost_rate` > 0 a frame reports an orange ghost anywhere in the own half
//! instead of the ball, seeded — to show that holding for unconfirmed balls
//! cannot freeze a keeper that plays on.
//!
//! The series run on all cores, each on its own seeds, so the records are the
//! same for any number of threads. The keeper's plant is stopped where it is at
//! each kick and at each gap's start (the shot physics starts a body at rest),
//! so the bounds next to each shot (computed for a keeper at rest at its pose at
//! the kick) stay bounds.
//!
//! This runs its own stepping of `sim::ShotRun` (the shot, then the gap with a
//! placed ball); it is to move onto the one shared shot driver (issue 20 item 2)
//! as a script of consecutive shots when that lands.

use kinematics::Twist;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sim::{Brain, Observation, Shot, ShotResult, ShotRun, SimError, SimSetup, shot_seed};

use field::{Goal, Point2, Pose2};

use crate::{CycleBrain, Experiment, ExperimentError, ModelKind, ShotRecord};

/// How a set is played as consecutive shots.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SeriesConfig {
    /// Shots one keeper plays in a row (the set is cut into series of this
    /// many, in order). Default: 25.
    pub shots_per_series: usize,
    /// From one shot's end to the next kick, the next ball lying in view at its
    /// kick point, s. Default: 0.5.
    pub gap_s: f64,
    /// Share of frames that show an orange ghost (uniform over the own half)
    /// instead of the ball. Default: 0.
    pub ghost_rate: f64,
}

impl Default for SeriesConfig {
    fn default() -> Self {
        Self {
            shots_per_series: 25,
            gap_s: 0.5,
            ghost_rate: 0.0,
        }
    }
}

impl SeriesConfig {
    /// Checks every setting, naming the first bad one.
    ///
    /// # Errors
    /// A series of no shot, a gap outside [0, 60] s, a ghost rate outside [0, 1].
    pub fn validate(self) -> Result<Self, SimError> {
        if self.shots_per_series == 0 {
            return Err(SimError::Config {
                name: "series.shots_per_series",
                reason: "must be at least 1",
            });
        }
        if !(self.gap_s.is_finite() && (0.0..=60.0).contains(&self.gap_s)) {
            return Err(SimError::Config {
                name: "series.gap_s",
                reason: "must be in [0, 60] s",
            });
        }
        if !(self.ghost_rate.is_finite() && (0.0..=1.0).contains(&self.ghost_rate)) {
            return Err(SimError::Config {
                name: "series.ghost_rate",
                reason: "must be in [0, 1]",
            });
        }
        Ok(self)
    }
}

/// The experiment's control cycle on one clock over a whole series, its frames
/// replaced by ghosts at the configured rate.
struct InGame {
    brain: CycleBrain,
    /// Time of the current run's start on the series' clock, s.
    offset_s: f64,
    ghost_rate: f64,
    ghosts: ChaCha8Rng,
    /// The own half, goal frame: x within ±half width, y in [0, half length].
    half_width_m: f64,
    half_length_m: f64,
}

impl Brain for InGame {
    fn cycle(&mut self, o: &Observation) -> Twist {
        let mut o = *o;
        o.time_s += self.offset_s;
        if self.ghost_rate > 0.0 && self.ghosts.random_range(0.0..1.0) < self.ghost_rate {
            o.ball.position = Some(Point2::<Goal>::new(
                self.ghosts
                    .random_range(-self.half_width_m..self.half_width_m),
                self.ghosts.random_range(0.0..self.half_length_m),
            ));
            o.ball.velocity = None;
        }
        self.brain.cycle(&o)
    }
}

/// Steps `run` with `brain` deciding for at most `steps` physics steps; the
/// result when the shot ends.
fn play(
    setup: &SimSetup,
    run: &mut ShotRun,
    brain: &mut dyn Brain,
    steps: usize,
) -> Option<ShotResult> {
    let mut command = Twist::ZERO;
    for _ in 0..steps {
        if let Some(m) = run.poll(setup) {
            command = brain.cycle(&run.observation(setup, m));
        }
        if let Some(result) = run.step(setup, command) {
            return Some(result);
        }
    }
    None
}

/// Distinguishes the gap's and the ghosts' random streams from the shot's.
const GAP_SEED: u64 = 0x6761_7073;
const GHOST_SEED: u64 = 0x6768_6f73;

impl Experiment {
    /// Plays `shots` as consecutive series ([`SeriesConfig`]); one record per
    /// shot, in order, with the bounds for a keeper at rest at its pose at the
    /// kick. `progress` is called once per finished shot.
    ///
    /// # Errors
    /// A bad series setting; a keeper the control cycle refuses.
    pub fn run_series(
        &self,
        shots: &[Shot],
        series: &SeriesConfig,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        let series = series.validate()?;
        let chunks: Vec<Vec<ShotRecord>> = shots
            .par_chunks(series.shots_per_series)
            .enumerate()
            .map(|(n, chunk)| {
                self.play_series(chunk, n * series.shots_per_series, &series, progress)
            })
            .collect::<Result<_, _>>()?;
        Ok(chunks.into_iter().flatten().collect())
    }

    /// One series: `shots` are the set's shots from index `first` on.
    fn play_series(
        &self,
        shots: &[Shot],
        first: usize,
        series: &SeriesConfig,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        let c = self.config();
        let setup = self.setup();
        let mut game = InGame {
            brain: CycleBrain::new(c.keeper, c.dynamics.drive.track_width_m)?,
            offset_s: 0.0,
            ghost_rate: series.ghost_rate,
            ghosts: ChaCha8Rng::seed_from_u64(shot_seed(c.seed ^ GHOST_SEED, first as u64)),
            half_width_m: setup.ball.half_width_m,
            half_length_m: 0.5 * setup.ball.length_m,
        };
        let Some(opening) = shots.first() else {
            return Ok(Vec::new());
        };
        let mut pose: Pose2<Goal> = self.keeper_start(opening);
        if c.pre_kick_s > 0.0 {
            let (period_s, latency_s) = match c.model {
                ModelKind::Seed => (1.0 / c.perfect_rate_hz, 0.0),
                ModelKind::Scout => (1.0 / c.camera.rate_hz, c.camera.latency_s),
            };
            game.brain
                .warm_up(opening.start, pose, c.pre_kick_s, period_s, latency_s);
        }
        let gap_steps = (series.gap_s / setup.dt_s).round() as usize;
        let shot_steps = (setup.max_time_s / setup.dt_s).ceil() as usize;
        let mut records = Vec::with_capacity(shots.len());
        for (k, shot) in shots.iter().enumerate() {
            let index = (first + k) as u64;
            let seed = shot_seed(c.seed, index);
            if k > 0 && gap_steps > 0 {
                let mut gap = ShotRun::placed_ball(setup, shot.start, pose, seed ^ GAP_SEED);
                play(setup, &mut gap, &mut game, gap_steps);
                pose = gap.plant().pose;
                game.offset_s += gap.time_s(setup);
            }
            let mut run = ShotRun::new(setup, shot, pose, seed);
            let result = play(setup, &mut run, &mut game, shot_steps + 1)
                .ok_or_else(|| ExperimentError::Core("a shot of the series did not end".into()))?;
            let (oracle_body, oracle_sensor, oracle_drive) =
                self.bounds().judge(setup, shot, pose, seed);
            records.push(ShotRecord {
                shot: *shot,
                result,
                oracle_body,
                oracle_sensor,
                oracle_drive,
            });
            pose = run.plant().pose;
            game.offset_s += run.time_s(setup);
            progress();
        }
        Ok(records)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_named() {
        for (bad, name) in [
            (
                SeriesConfig {
                    shots_per_series: 0,
                    ..SeriesConfig::default()
                },
                "series.shots_per_series",
            ),
            (
                SeriesConfig {
                    gap_s: f64::NAN,
                    ..SeriesConfig::default()
                },
                "series.gap_s",
            ),
            (
                SeriesConfig {
                    ghost_rate: 1.5,
                    ..SeriesConfig::default()
                },
                "series.ghost_rate",
            ),
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }
}
