//! The team-ball comparison: the same shots, the keeper's view of every shot
//! blocked by an occluder for part of its way, with and without the
//! defender's ball (`goalkeeper team-ball`; docs/team.md).

use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result};
use sim::Outcome;
use simrobot::{Script, ShotOutcome};

use crate::config::Config;
use crate::{backend, run, team};

/// One column of the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Played {
    /// What was played.
    pub name: &'static str,
    /// Every shot's outcome, in order.
    pub shots: Vec<ShotOutcome>,
    /// Cycles that used a teammate's ball.
    pub team_ball_cycles: u64,
    /// Cycles run.
    pub cycles: u64,
}

impl Played {
    /// Shots ending in `o`.
    #[must_use]
    pub fn count(&self, o: Outcome) -> usize {
        self.shots.iter().filter(|s| s.result.outcome == o).count()
    }

    /// Saves / (saves + goals).
    #[must_use]
    pub fn save_rate(&self) -> f64 {
        let (s, g) = (self.count(Outcome::Save), self.count(Outcome::Goal));
        s as f64 / (s + g).max(1) as f64
    }
}

/// Plays `c`'s shots on the simulated robot with its blackboard (and defender).
///
/// # Errors
/// A bad configuration or a failing recording.
pub fn play(name: &'static str, c: &Config) -> Result<Played> {
    let shots = c.robot.shots.shots().context("shots")?;
    let (robot, mut devices, mut core) = backend::simulated_game(c, Script::Shots(shots))?;
    let mut board = team::sim_board(c, &robot)?.board;
    let stop = AtomicBool::new(false);
    let stats = run::run(
        &mut devices,
        &mut core,
        &backend::loop_config(c),
        None,
        board.as_mut(),
        &stop,
        &mut |_| {},
    )?;
    Ok(Played {
        name,
        shots: robot.results(),
        team_ball_cycles: stats.team_ball_cycles,
        cycles: stats.cycles,
    })
}

/// The three columns on `base`'s shots: no occluder; the occluder (default
/// placement unless `base` sets one) with the defender but no team ball; the
/// same with the team ball. The defender is the configured one, or the default.
///
/// # Errors
/// As [`play`].
pub fn compare(base: &Config) -> Result<[Played; 3]> {
    let mut clear = base.clone();
    clear.robot.sim.occluder = None;
    clear.keeper.improvements.team_ball = false;
    let mut own = base.clone();
    own.robot.sim.occluder = Some(base.robot.sim.occluder.unwrap_or_default());
    own.robot.defender = Some(base.robot.defender.unwrap_or_default());
    own.keeper.improvements.team_ball = false;
    let mut with_team = own.clone();
    with_team.keeper.improvements.team_ball = true;
    Ok([
        play("no occluder", &clear)?,
        play("occluder, own view", &own)?,
        play("occluder + team ball", &with_team)?,
    ])
}

/// The comparison as a table.
#[must_use]
pub fn table(cols: &[Played; 3]) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| | {} | {} | {} |\n|---|---|---|---|",
        cols[0].name, cols[1].name, cols[2].name
    );
    let row = |t: &mut String, label: &str, f: &dyn Fn(&Played) -> String| {
        let _ = writeln!(
            t,
            "| {label} | {} | {} | {} |",
            f(&cols[0]),
            f(&cols[1]),
            f(&cols[2])
        );
    };
    row(&mut t, "shots", &|p| p.shots.len().to_string());
    for (label, o) in [
        ("saves", Outcome::Save),
        ("goals", Outcome::Goal),
        ("wide", Outcome::Wide),
    ] {
        row(&mut t, label, &|p| p.count(o).to_string());
    }
    row(&mut t, "save rate", &|p| {
        format!("{:.1} %", 100.0 * p.save_rate())
    });
    row(&mut t, "cycles on the team ball", &|p| {
        format!("{} of {}", p.team_ball_cycles, p.cycles)
    });
    let saved = |p: &Played, i: usize| {
        p.shots
            .get(i)
            .is_some_and(|s| s.result.outcome == Outcome::Save)
    };
    let n = cols[1].shots.len().min(cols[2].shots.len());
    let gained = (0..n)
        .filter(|&i| !saved(&cols[1], i) && saved(&cols[2], i))
        .count();
    let lost = (0..n)
        .filter(|&i| saved(&cols[1], i) && !saved(&cols[2], i))
        .count();
    let _ = writeln!(
        t,
        "\nwith the team ball: {gained} shots saved that the own view alone let in, {lost} the other way"
    );
    t
}
