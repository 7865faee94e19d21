//! The goalkeeper program of a configuration: its backend (the simulated
//! robot's game of shots, or a Scout), its team blackboard, its recording and
//! its telemetry around one run of the loop. What the `goalkeeper` binary
//! runs; the binary only parses its command line and prints.

use std::net::SocketAddr;
use std::sync::atomic::AtomicBool;

use anyhow::{Context, Result};
use blackboard::Blackboard;
use messages::GameEvent;
use sim::Outcome;
use simrobot::{Script, ShotOutcome, SimRobot};
use telemetry::Score;
use tracing::info;

use crate::config::{BackendKind, Config};
use crate::run::{self, Devices, LoopEvent, RunStats};
use crate::view::{Publisher, ViewStats};
use crate::{backend, team};
use cycle::CycleCore;
use recording::{Recorder, Scene};

/// What the program tells its caller while it runs.
#[derive(Clone, Copy, Debug)]
pub enum Progress<'a> {
    /// Telemetry goes to a viewer at this address.
    Viewing(SocketAddr),
    /// A simulated shot ended; `total` shots are in the game.
    Shot {
        /// The shot and how it ended.
        outcome: &'a ShotOutcome,
        /// Shots in the game.
        total: usize,
    },
}

/// What a finished program leaves.
#[derive(Clone, Debug, PartialEq)]
pub struct Finished {
    /// The loop's counters and timings.
    pub stats: RunStats,
    /// The shots' outcomes (the simulated backend).
    pub score: Option<Score>,
    /// What the team network accepted and rejected (zenoh only).
    pub network: Option<teamnet::Counters>,
    /// The telemetry publisher's counters (with `view`).
    pub view: Option<ViewStats>,
    /// Cycles recorded (with `record`).
    pub recorded: Option<u64>,
}

/// Runs the configured robot until its game ends, a limit, or `stop`.
///
/// # Errors
/// A configuration the backend, the team or the keeper refuses, a device that
/// cannot start, a recording that cannot be written.
pub fn keep_goal(
    config: &Config,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Finished> {
    let mut s = match config.robot.backend {
        BackendKind::Sim => simulated_game(config)?,
        BackendKind::Scout => scout(config)?,
    };
    let mut out = Outputs::open(config, &s.core, progress)?;
    let mut shown = 0;
    let mut score = s.robot.as_ref().map(|_| self::score(&[]));
    let stats = run::run(
        &mut s.devices,
        &mut s.core,
        &backend::loop_config(config),
        out.recorder.as_mut(),
        s.board.as_mut(),
        stop,
        &mut |e| match e {
            LoopEvent::Game(GameEvent::Restart { .. } | GameEvent::End) => {
                if let Some(robot) = &s.robot {
                    let now = show_shots(robot, &mut shown, progress);
                    score = Some(now);
                    if let Some(v) = out.view.as_mut() {
                        v.rescore(now);
                    }
                }
            }
            LoopEvent::Cycle(c) => {
                if let Some(v) = out.view.as_mut() {
                    v.offer(&c, score);
                }
            }
            LoopEvent::Game(GameEvent::Start | GameEvent::Stop(_)) => {}
        },
    )?;
    let score = s
        .robot
        .as_ref()
        .map(|r| show_shots(r, &mut shown, progress));
    out.finish(stats, score, s.network.as_ref())
}

/// The shots' outcomes so far.
#[must_use]
pub fn score(shots: &[ShotOutcome]) -> Score {
    let n = |o: Outcome| {
        u32::try_from(shots.iter().filter(|x| x.result.outcome == o).count()).unwrap_or(u32::MAX)
    };
    Score {
        saves: n(Outcome::Save),
        goals: n(Outcome::Goal),
        wide: n(Outcome::Wide),
        stopped: n(Outcome::Stopped) + n(Outcome::Timeout),
    }
}

/// A robot ready to run: its devices, the keeper's core, its blackboard.
struct Setup {
    devices: Devices,
    core: CycleCore,
    board: Box<dyn Blackboard>,
    network: Option<team::NetworkCounters>,
    /// The simulated robot, whose shots are shown and scored.
    robot: Option<SimRobot>,
}

fn simulated_game(config: &Config) -> Result<Setup> {
    let shots = config.robot.shots.shots().context("shots")?;
    let (robot, devices, core) = backend::simulated_game(config, Script::Shots(shots))?;
    let team::TeamBoard { board, network } = team::sim_board(config, &robot)?;
    Ok(Setup {
        devices,
        core,
        board,
        network,
        robot: Some(robot),
    })
}

fn scout(config: &Config) -> Result<Setup> {
    let (devices, clock, sink) = backend::scout(config)?;
    let team::TeamBoard { board, network } = team::board(config)?;
    let core = backend::core(config, config.robot.scout.track_width_m)?;
    info!(port = %config.robot.port, "driving a Scout");
    Ok(Setup {
        devices,
        core,
        board: backend::team_board(config, board, clock, sink),
        network,
        robot: None,
    })
}

/// Tells `progress` of the shots that ended since the `shown` first; the score.
fn show_shots(
    robot: &SimRobot,
    shown: &mut usize,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Score {
    let results = robot.results();
    let total = robot.shot_count();
    for outcome in results.iter().skip(*shown) {
        progress(Progress::Shot { outcome, total });
    }
    *shown = results.len();
    score(&results)
}

/// The recording and the telemetry publisher the configuration asks for.
struct Outputs {
    recorder: Option<Recorder>,
    view: Option<Publisher>,
}

impl Outputs {
    fn open(
        config: &Config,
        core: &CycleCore,
        progress: &mut dyn FnMut(Progress<'_>),
    ) -> Result<Self> {
        let recorder = config
            .robot
            .record
            .as_deref()
            .map(|p| {
                Recorder::create(p, core).with_context(|| format!("recording to {}", p.display()))
            })
            .transpose()?;
        let view = match config.robot.view {
            None => None,
            Some(dest) => {
                let scene = Scene::new(core.keeper_config()).context("telemetry scene")?;
                let p = Publisher::start(dest, scene)
                    .with_context(|| format!("telemetry to {dest}"))?;
                progress(Progress::Viewing(dest));
                Some(p)
            }
        };
        Ok(Self { recorder, view })
    }

    /// Stops the publisher and closes the recording.
    fn finish(
        self,
        stats: RunStats,
        score: Option<Score>,
        network: Option<&team::NetworkCounters>,
    ) -> Result<Finished> {
        let view = self.view.map(Publisher::finish);
        let recorded = self
            .recorder
            .map(|r| r.finish().context("closing the recording"))
            .transpose()?;
        Ok(Finished {
            stats,
            score,
            network: network.map(|n| n()),
            view,
            recorded,
        })
    }
}
