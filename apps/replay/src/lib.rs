//! Replay of the self-localizer over a recorded or rendered set of frames, and
//! the generator of rendered test sets.
//!
//! The set format (calibration, manifest, frames) and its loading live in
//! `frameset`, re-exported here as [`dataset`] and [`manifest`].

pub use frameset::{dataset, manifest};
pub mod calibration;
pub mod classes;
pub mod debug;
pub mod region;
pub mod report;
pub mod testset;
pub mod trial;
pub mod venue;

/// How a replay tool ends: success, or the error on stderr after the tool's
/// name and exit code 2 (what every tool here exits with when it cannot run).
#[must_use]
pub fn exit_code(tool: &str, outcome: Result<(), String>) -> std::process::ExitCode {
    match outcome {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{tool}: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
