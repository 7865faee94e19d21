//! The blackboard the configuration asks for: in-process (default) or the
//! team network (`team.transport = "zenoh"`, feature `team-zenoh`).

use anyhow::Result;
use blackboard::{Blackboard, InProcess};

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
