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
//! A series is a script of the simulated robot's world (`simrobot::Series`),
//! played by [`crate::play`] as a single shot is: the same driver of the
//! physics, so a series of one shot is that shot's experiment, bit for bit
//! (`tests/series.rs`). The series run on all cores, each on its own seeds, so
//! the records are the same for any number of threads. The keeper's plant is
//! stopped where it is at each kick and at each gap's start (the shot physics
//! starts a body at rest), so the bounds next to each shot (computed for a
//! keeper at rest at its pose at the kick) stay bounds; with `carry_motion`
//! it moves on through both, and the bounds start it as it moved
//! ([`crate::BodyStart`]). Its odometry runs on across the series.

use cycle::CycleCore;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sim::{Shot, SimError};
use simrobot::{Script, Series, SimWorld};

use crate::experiment::play_traced;
use crate::{Experiment, ExperimentError, ShotRecord, TracedCycle, play};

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
    /// The next ball is rolled back to its kick point off at this speed, m/s,
    /// in view, from where the last shot's ball ended, decelerating uniformly
    /// to rest there, before it lies there for `gap_s` (a pass to the shooter); `None`: it appears there when the
    /// last shot ends (a teleport, the mode's figures before the option).
    /// Default: none.
    pub ball_return_mps: Option<f64>,
    /// The keeper's body moves on through each gap's start and each kick at
    /// the speeds it had (`simrobot::Series::carry_motion`); `false`: it is
    /// stopped there, the mode's figures before the option. Default: false.
    pub carry_motion: bool,
}

impl Default for SeriesConfig {
    fn default() -> Self {
        Self {
            shots_per_series: 25,
            gap_s: 0.5,
            ghost_rate: 0.0,
            ball_return_mps: None,
            carry_motion: false,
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
        if self
            .ball_return_mps
            .is_some_and(|v| !(v.is_finite() && v > 0.0 && v <= 12.0))
        {
            return Err(SimError::Config {
                name: "series.ball_return_mps",
                reason: "must be in (0, 12] m/s",
            });
        }
        Ok(self)
    }
}

/// A series played cycle by cycle ([`Experiment::trace_series`]).
#[derive(Clone, Debug)]
pub struct SeriesTrace {
    /// Its shots' records, in order.
    pub records: Vec<ShotRecord>,
    /// Every control cycle, with the set index of the shot in play.
    pub cycles: Vec<(usize, TracedCycle)>,
}

impl Experiment {
    /// Plays `shots` as consecutive series ([`SeriesConfig`]) in the simulated
    /// robot's world (`simrobot::Series`), the one driver of the physics
    /// ([`crate::play`]); one record per shot, in order, with the bounds for a
    /// keeper at its pose at the kick (at rest, or moving on with
    /// `carry_motion`). `progress` is called once per
    /// shot, as each series ends.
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
                let records = self.play_series(chunk, n * series.shots_per_series, &series)?;
                records.iter().for_each(|_| progress());
                Ok(records)
            })
            .collect::<Result<_, ExperimentError>>()?;
        Ok(chunks.into_iter().flatten().collect())
    }

    /// The series of `shots` ([`Self::run_series`]'s cut) that holds shot
    /// number `n`, played cycle by cycle: its records, and every control cycle
    /// with the set index of the shot in play (during a gap, the one kicked
    /// next); a cycle's `after_kick_s` counts from the series' first kick.
    ///
    /// # Errors
    /// A bad series setting, `n` outside the set; a keeper the control cycle
    /// refuses.
    pub fn trace_series(
        &self,
        shots: &[Shot],
        series: &SeriesConfig,
        n: usize,
    ) -> Result<SeriesTrace, ExperimentError> {
        let series = series.validate()?;
        if n >= shots.len() {
            return Err(ExperimentError::Core(format!(
                "shot {n} is not in a set of {}",
                shots.len()
            )));
        }
        let first = n - n % series.shots_per_series;
        let end = (first + series.shots_per_series).min(shots.len());
        let mut cycles = Vec::new();
        let records = self.play_series_with(&shots[first..end], first, &series, |world, c| {
            cycles.push((first + world.results().len(), c));
        })?;
        Ok(SeriesTrace { records, cycles })
    }

    /// One series: `shots` are the set's shots from index `first` on.
    fn play_series(
        &self,
        shots: &[Shot],
        first: usize,
        series: &SeriesConfig,
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        self.play_series_by(shots, first, series, |world, core, warm| {
            play(world, core, warm);
        })
    }

    /// [`Self::play_series`] one cycle at a time, each cycle handed to
    /// `traced` with the world after it.
    fn play_series_with(
        &self,
        shots: &[Shot],
        first: usize,
        series: &SeriesConfig,
        traced: impl FnMut(&SimWorld, TracedCycle),
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        self.play_series_by(shots, first, series, |world, core, warm| {
            play_traced(world, core, warm, traced);
        })
    }

    /// A series of `shots` (the set's from index `first` on) prepared and
    /// handed to `drive` (the world, its core, whether a restart keeps the
    /// keeper), then its records.
    fn play_series_by(
        &self,
        shots: &[Shot],
        first: usize,
        series: &SeriesConfig,
        drive: impl FnOnce(&mut SimWorld, &mut CycleCore, bool),
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        let Some(opening) = shots.first() else {
            return Ok(Vec::new());
        };
        let (mut world, mut core, warm) =
            self.prepare(series_script(shots, first, series), opening)?;
        drive(&mut world, &mut core, warm);
        self.series_records(&world, shots.len())
    }

    /// The records of a series of `count` shots played in `world`.
    fn series_records(
        &self,
        world: &SimWorld,
        count: usize,
    ) -> Result<Vec<ShotRecord>, ExperimentError> {
        if world.results().len() != count {
            return Err(ExperimentError::Core(
                "a shot of the series did not end".into(),
            ));
        }
        Ok(world.results().iter().map(|o| self.record(o)).collect())
    }
}

/// The world's script for `shots`, the set's shots from index `first` on.
fn series_script(shots: &[Shot], first: usize, series: &SeriesConfig) -> Script {
    Script::Series(Series {
        shots: shots.to_vec(),
        first_index: first,
        gap_s: series.gap_s,
        ghost_rate: series.ghost_rate,
        ball_return_mps: series.ball_return_mps,
        carry_motion: series.carry_motion,
    })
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
