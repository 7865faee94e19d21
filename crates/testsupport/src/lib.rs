//! Helpers shared by the workspace's tests: a free port, a captured child
//! process and its end, a share assertion. Dev-only: nothing depends on it but
//! tests (a binary that needs a port takes it from `loopback`, as
//! [`free_port`] does). Its helpers fail the test outright: they panic.
//!
//! Tests talk only to 127.0.0.1: every address handed out here is on it.

use std::process::{Child, Command, Output, Stdio};

/// [`loopback::free_port`] for a test, which fails outright without one.
///
/// # Panics
/// No port can be bound on 127.0.0.1.
#[must_use]
pub fn free_port() -> u16 {
    loopback::free_port().expect("a free TCP port on 127.0.0.1")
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

/// Fails the test unless the program that gave `out` exited with 0, showing
/// its exit status, stdout and stderr.
///
/// # Panics
/// The program failed.
pub fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "{}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Waits for `child` (started with [`spawn_captured`]), fails the test unless
/// it exited with 0 ([`assert_success`]), and returns its stdout.
///
/// # Panics
/// The program cannot be waited for, or failed.
pub fn wait_success(child: Child) -> String {
    let out = child
        .wait_with_output()
        .expect("wait for the program under test");
    assert_success(&out);
    String::from_utf8_lossy(&out.stdout).into_owned()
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

    /// `sh -c SCRIPT`, captured.
    fn sh(script: &str) -> Child {
        spawn_captured(Command::new("sh").args(["-c", script]))
    }

    #[test]
    fn a_program_that_ends_well_gives_its_stdout() {
        assert_eq!(wait_success(sh("echo out; echo err >&2")), "out\n");
    }

    #[test]
    fn a_failing_program_fails_the_test_with_what_it_said() {
        let failed =
            std::panic::catch_unwind(|| wait_success(sh("echo said; echo why >&2; exit 3")))
                .expect_err("exit 3 is a failure");
        let message = failed
            .downcast_ref::<String>()
            .expect("the assertion's message");
        assert!(
            message.contains("3") && message.contains("said") && message.contains("why"),
            "{message}"
        );
    }
}
