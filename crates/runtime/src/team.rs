//! The blackboard the configuration asks for: in-process (default) or the
//! team network (`team.transport = "zenoh"`, feature `team-zenoh`); and the
//! simulated defender publishing to it.

use std::sync::Arc;
use std::time::Duration;

use anyhow::Result;
use blackboard::{Blackboard, Team};
use defender::Defender;
use field::{Point2, Vector2, World};
use hardware::{Clock, Timestamp};
use simrobot::{Pace, SimRobot, Spectator};

use crate::config::{Config, TransportKind};

/// Reads what the team network has accepted and rejected so far.
pub type NetworkCounters = Box<dyn Fn() -> teamnet::Counters + Send + Sync>;

/// A robot's blackboard and, on the team network, its counters.
pub struct TeamBoard {
    /// The blackboard the loop runs with.
    pub board: Box<dyn Blackboard>,
    /// The network's counters (none in-process).
    pub network: Option<NetworkCounters>,
}

/// The robot's blackboard.
///
/// # Errors
/// The zenoh transport asked for but not built in, no readable key, or zenoh
/// refusing the endpoints.
pub fn board(c: &Config) -> Result<TeamBoard> {
    let id = c.robot.robot_id;
    match c.robot.team.transport {
        TransportKind::InProcess => Ok(TeamBoard {
            board: Box::new(blackboard::InProcess::alone(id)),
            network: None,
        }),
        TransportKind::Zenoh => zenoh_board(c, c.robot.team.settings(id)),
    }
}

/// The keeper's blackboard on the simulated robot, with the configured
/// defender publishing to it: in-process on the simulator's clock (ages and
/// staleness in simulated time); or the team network, the defender on a
/// session of its own that connects to the keeper's `team.listen` endpoints,
/// so its entries travel the real transport.
///
/// # Errors
/// As [`board`]; a bad defender; with zenoh, a defender without real-time
/// pace (envelope ages are wall-clock time, the defender's in simulated time:
/// they agree only at wall-clock pace) or without a listen endpoint to reach.
pub fn sim_board(c: &Config, robot: &SimRobot) -> Result<TeamBoard> {
    let defender = match c.robot.defender {
        Some(d) => Some((
            d.robot_id,
            Defender::new(d, c.keeper.field.world_to_goal())?,
        )),
        None => None,
    };
    let keeper = match c.robot.team.transport {
        TransportKind::InProcess => {
            let clock: Arc<dyn Clock> = robot.clock();
            let team = Team::with_clock(clock, Duration::from_millis(c.robot.team.stale_ms));
            if let Some((id, d)) = defender {
                watch(robot, d, Box::new(team.join(id)));
            }
            TeamBoard {
                board: Box::new(team.join(c.robot.robot_id)),
                network: None,
            }
        }
        TransportKind::Zenoh => {
            let defender = match defender {
                Some((id, d)) => {
                    anyhow::ensure!(
                        c.robot.sim.pace == Pace::RealTime,
                        "the simulated defender over zenoh needs sim.pace = \"real_time\" (--real-time): \
                         the network ages entries in wall-clock time"
                    );
                    let settings = c
                        .robot
                        .team
                        .settings(c.robot.robot_id)
                        .local_teammate(id)
                        .map_err(|e| anyhow::anyhow!("the simulated defender: team.listen: {e}"))?;
                    Some((d, settings))
                }
                None => None,
            };
            let keeper = board(c)?;
            if let Some((d, settings)) = defender {
                watch(robot, d, zenoh_board(c, settings)?.board);
            }
            keeper
        }
    };
    Ok(keeper)
}

fn watch(robot: &SimRobot, defender: Defender, board: Box<dyn Blackboard>) {
    robot.add_spectator(Box::new(SimDefender {
        defender,
        board,
        shot: None,
    }));
}

/// The defender in the simulated world: it watches the true ball every
/// physics step and publishes what its camera gives it.
struct SimDefender {
    defender: Defender,
    board: Box<dyn Blackboard>,
    shot: Option<usize>,
}

impl Spectator for SimDefender {
    fn watch(
        &mut self,
        now: Timestamp,
        shot: Option<usize>,
        ball: Option<(Point2<World>, Vector2<World>)>,
    ) {
        if shot != self.shot {
            self.defender.reset();
            self.shot = shot;
        }
        let Some((p, v)) = ball else { return };
        if let Some(e) = self.defender.step(now.as_secs_f64(), now, p, v) {
            self.board.publish(e);
        }
    }
}

/// Robot `settings.robot` on the team network, with the configured key.
#[cfg(feature = "team-zenoh")]
fn zenoh_board(c: &Config, settings: teamnet::TeamSettings) -> Result<TeamBoard> {
    use anyhow::Context;
    let t = &c.robot.team;
    let key = match &t.key_file {
        Some(f) => teamnet::TeamKey::from_file(f),
        None => teamnet::TeamKey::from_env(&t.key_env),
    }
    .context("team key")?;
    let robot = settings.robot;
    let board = teamnet::ZenohBoard::open(settings, key).context("joining the team network")?;
    tracing::info!(robot, team = %t.name, settings = ?board.settings(), "on the team network");
    Ok(TeamBoard {
        network: Some(Box::new(board.counters_probe())),
        board: Box::new(board),
    })
}

#[cfg(not(feature = "team-zenoh"))]
fn zenoh_board(_: &Config, _: teamnet::TeamSettings) -> Result<TeamBoard> {
    anyhow::bail!(
        "team.transport = \"zenoh\" needs the goalkeeper built with `--features team-zenoh` (docs/team.md)"
    )
}
