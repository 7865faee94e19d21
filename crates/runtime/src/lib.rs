//! The robot program as a library: everything the goalkeeper binary does but
//! parsing its command line and printing, so another role (a defender, an
//! attacker) builds its own binary on the same loop.
//!
//! - [`config`]: defaults → TOML file → command-line overrides, validated;
//! - [`cycle`] (its own crate, re-exported): the pure control cycle (readings →
//!   `behaviour::Goalkeeper::step`), the one the shot experiments drive too;
//! - [`run`]: the loop — one cycle per frame, commands applied in the same
//!   cycle, the motor watchdog, degraded operation on sensor failures;
//! - [`safe_start`]: no wheel moves before a pose and the referee's START;
//! - [`watchdog`], [`threaded_base`] (a blocking base such as the Scout's link
//!   in its own thread), [`blind`] (frames without vision, for a robot without
//!   a camera), [`camera`] (the real robot's omni camera: V4L2 or a set of
//!   frames), [`refbox_board`] (the blackboard feeding the referee box's
//!   worldstate);
//! - [`recording`] (its own crate, re-exported): recording, bit-exact replay,
//!   and the telemetry frames of a cycle; [`view`]: sending them live without
//!   slowing the loop;
//! - [`backend`]: building the devices of the simulated robot or a Scout;
//! - [`team`]: the blackboard, in-process or on the team network, and the
//!   simulated defender; [`team_ball`]: the occluder comparison.
//!
//! Architecture, formats and measured numbers: `docs/robot.md`.

#![warn(clippy::too_many_lines)]

pub mod backend;
pub mod blind;
pub mod camera;
pub mod config;
pub mod refbox_board;
pub mod run;
pub mod safe_start;
pub mod team;
pub mod team_ball;
pub mod threaded_base;
pub mod view;
pub mod watchdog;

/// The control cycle's core (crate `cycle`), shared with the shot experiments.
pub use ::cycle;
/// Recordings, replay and telemetry frames (crate `recording`).
pub use ::recording;
