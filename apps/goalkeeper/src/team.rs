//! The blackboard the configuration asks for: in-process (default) or the
//! team network (`team.transport = "zenoh"`, feature `team-zenoh`); and the
//! simulated defender publishing to it.

use std::sync::Arc;
use std::time::Duration;

use anyhow::Result;
use blackboard::{Blackboard, InProcess, Team};
use defender::Defender;
use field::{Point2, Vector2, World};
use hardware::{Clock, Timestamp};
use simrobot::{SimRobot, Spectator};

use crate::config::{Config, TransportKind};

/// The robot's blackboard.
///
/// # Errors
/// The zenoh transport asked for but not built in, no readable key, or zenoh
/// refusing the endpoints.
pub fn board(c: &Config) -> Result<Box<dyn Blackboard>> {
    let id = c.robot.robot_id;
    match c.robot.team.transport {
        TransportKind::InProcess => Ok(Box::new(InProcess::alone(id))),
        TransportKind::Zenoh => zenoh_board(c),
    }
}

/// The keeper's blackboard on the simulated robot: in-process on the
/// simulator's clock (ages and staleness in simulated time), with the
/// configured defender publishing to it; or the team network.
///
/// # Errors
/// As [`board`]; a defender with the zenoh transport (not built yet).
pub fn sim_board(c: &Config, robot: &SimRobot) -> Result<Box<dyn Blackboard>> {
    if c.robot.team.transport == TransportKind::Zenoh {
        anyhow::ensure!(
            c.robot.defender.is_none(),
            "the simulated defender publishes in-process only (team.transport = \"in_process\")"
        );
        return board(c);
    }
    let clock: Arc<dyn Clock> = robot.clock();
    let team = Team::with_clock(clock, Duration::from_millis(c.robot.team.stale_ms));
    if let Some(d) = c.robot.defender {
        let defender = Defender::new(d, c.keeper.field.world_to_goal())?;
        robot.add_spectator(Box::new(SimDefender {
            defender,
            board: Box::new(team.join(d.robot_id)),
            shot: None,
        }));
    }
    Ok(Box::new(team.join(c.robot.robot_id)))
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

#[cfg(feature = "team-zenoh")]
fn zenoh_board(c: &Config) -> Result<Box<dyn Blackboard>> {
    use anyhow::Context;
    let t = &c.robot.team;
    let key = match &t.key_file {
        Some(f) => teamnet::TeamKey::from_file(f),
        None => teamnet::TeamKey::from_env(&t.key_env),
    }
    .context("team key")?;
    let board = teamnet::ZenohBoard::open(t.settings(c.robot.robot_id), key)
        .context("joining the team network")?;
    tracing::info!(team = %t.name, connect = ?t.connect, listen = ?t.listen, "on the team network");
    Ok(Box::new(board))
}

#[cfg(not(feature = "team-zenoh"))]
fn zenoh_board(_: &Config) -> Result<Box<dyn Blackboard>> {
    anyhow::bail!(
        "team.transport = \"zenoh\" needs the goalkeeper built with `--features team-zenoh` (docs/team.md)"
    )
}
