//! Helpers shared by the workspace's tests and test tools: a free port, a
//! captured child process, a share assertion. Dev-only: no library depends on it (teamnet's `teampeer`,
//! the multi-process tests' peer, is the one tool that does, behind the
//! `zenoh` feature that builds it).
//!
//! Tests talk only to 127.0.0.1: every address handed out here is on it.

use std::net::{Ipv4Addr, TcpListener};
use std::process::{Child, Command, Stdio};

/// A TCP port on 127.0.0.1 that was free a moment ago: the system's pick for a
/// listener bound to port 0, released again. Hand it to a process that listens
/// on it; another process may take it in between (rare: the system hands out
/// ports in turn), which a test sees as a failed bind.
///
/// # Errors
/// No port can be bound on 127.0.0.1.
pub fn try_free_port() -> std::io::Result<u16> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))?;
    Ok(listener.local_addr()?.port())
}

/// [`try_free_port`] for a test, which fails outright without one.
///
/// # Panics
/// No port can be bound on 127.0.0.1.
#[must_use]
pub fn free_port() -> u16 {
    try_free_port().expect("a free TCP port on 127.0.0.1")
}

/// Starts `command` with its stdout and stderr captured (read them with
/// `wait_with_output`).
///
/// # Panics
/// The program cannot be started.
pub fn spawn_captured(command: &mut Command) -> Child {
    command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the program under test")
}

/// Fails the test unless `count` is at least `share` of `total`, saying what
/// was counted (`"frames tracked within 20 cm"`).
///
/// # Panics
/// `count` < `share` × `total`.
pub fn assert_share_at_least(count: usize, total: usize, share: f64, what: &str) {
    assert!(
        count as f64 >= share * total as f64,
        "{count} of {total} {what}: fewer than {:.0} %",
        share * 100.0
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_port_can_be_bound_on_loopback() {
        let port = free_port();
        assert_ne!(port, 0);
        // Free again: a listener gets it (unless another process raced for it).
        let l = TcpListener::bind((Ipv4Addr::LOCALHOST, port)).expect("bind the free port");
        assert!(l.local_addr().expect("address").ip().is_loopback());
    }
}
