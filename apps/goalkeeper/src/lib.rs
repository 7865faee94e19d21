//! The goalkeeper program's library core (the binary is a thin `main`):
//!
//! - [`config`]: defaults → TOML file → command-line overrides, validated;
//! - [`cycle`] (its own crate, re-exported): the pure control cycle (readings →
//!   `behaviour::Goalkeeper::step`), the one the shot experiments drive too;
//! - [`run`]: the loop — one cycle per frame, commands applied in the same
//!   cycle, the motor watchdog, degraded operation on sensor failures;
//! - [`safe_start`]: no wheel moves before a pose and the referee's START;
//! - [`watchdog`], [`scout_base`] (the Scout's link in its own thread),
//!   [`blind`] (frames without vision, for a robot without a camera),
//!   [`camera`] (the real robot's omni camera: V4L2 or a set of frames),
//!   [`refbox_board`] (the blackboard feeding the referee box's worldstate);
//! - [`record`]: recording and bit-exact replay;
//! - [`telemetry`]: per-cycle frames for a viewer, live or from a recording;
//!   [`view`]: sending them live without slowing the loop;
//! - [`backend`]: building the devices of the simulated robot or a Scout.
//!
//! Architecture, formats and measured numbers: `docs/robot.md`.

pub mod backend;
pub mod blind;
pub mod camera;
pub mod config;
pub mod record;
pub mod refbox_board;
pub mod run;
pub mod safe_start;
pub mod scout_base;
pub mod telemetry;
pub mod view;
pub mod watchdog;

/// The control cycle's core (crate `cycle`), shared with the shot experiments.
pub use ::cycle;
