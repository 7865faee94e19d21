//! The robot program as a library: everything the goalkeeper binary does but
//! parsing its command line and printing, so another role (a defender, an
//! attacker) builds its own binary on the same loop.
//!
//! - [`program`]: the keeper program of a configuration (backend, team,
//!   recording, telemetry around one run) — what the `goalkeeper` binary runs;
//! - [`config`]: defaults → TOML file → command-line overrides, validated;
//! - [`cycle`] (its own crate, re-exported): the pure control cycle (readings →
//!   `behaviour::Goalkeeper::step`), the one the shot experiments drive too;
//! - [`run`]: the loop — one cycle per frame, commands applied in the same
//!   cycle, the motor watchdog, degraded operation on sensor failures;
//! - [`safe_start`]: no wheel moves before a pose and the referee's START;
//! - [`logging`]: the log on stderr, text (colour on a terminal only) or JSON;
//! - [`watchdog`], [`threaded_base`] (a blocking base such as the Scout's link
//!   in its own thread), [`blind`] (frames without vision, for a robot without
//!   a camera), [`camera`] (the real robot's omni camera: V4L2 or a set of
//!   frames), [`refbox_board`] (the blackboard feeding the referee box's
//!   worldstate);
//! - [`recording`] (its own crate, re-exported): recording, bit-exact replay,
//!   and a cycle's telemetry view; [`view`]: sending them live without
//!   slowing the loop;
//! - [`backend`]: building the devices of the simulated robot or a Scout;
//! - [`team`]: the blackboard, in-process or on the team network, and the
//!   simulated defender; [`team_ball`]: the occluder comparison.
//!
//! Architecture, formats and measured numbers: `docs/robot.md`.
//!
//! # A new role on the runtime
//!
//! A role brings its brain: a [`cycle::RoleBrain`] (pure: one cycle's
//! [`cycle::Sensed`] readings in, a [`messages::CycleOutput`] out, and what it
//! tells the team). The runtime brings the rest: the devices of a backend
//! ([`backend`]), the loop with its watchdog and safe start ([`run::run`]),
//! recording, the blackboard. The keeper's brain is [`cycle::CycleCore`] (its
//! whole program is [`program::keep_goal`]); `defender::DefenderBrain` is a
//! second role's. A role that holds its place and tells the team where it is,
//! run for 2 s on the simulated robot:
//!
//! ```
//! use blackboard::{GlobalEntry, Role, RobotId};
//! use cycle::{RoleBrain, Sensed};
//! use hardware::Timestamp;
//! use messages::{CycleOutput, KickCommand, PoseEstimate, PoseSource, Trace, VisionMode};
//! use runtime::{backend, config::Config, run};
//!
//! /// Stands still; its pose is its odometry (defined on the world frame
//! /// where it was placed, never corrected).
//! struct Statue(Option<PoseEstimate>);
//!
//! impl RoleBrain for Statue {
//!     fn step(&mut self, s: &Sensed) -> CycleOutput {
//!         self.0 = s.odometry.map(|o| PoseEstimate {
//!             pose: field::Transform::aligned().pose(o.pose),
//!             source: PoseSource::Odometry,
//!             age_s: 0.0,
//!             suspect: false,
//!         });
//!         CycleOutput {
//!             twist: kinematics::Twist::ZERO,
//!             kick: KickCommand::Hold,
//!             vision: VisionMode::Up,
//!             pose_correction: None,
//!             trace: Trace {
//!                 time_s: s.now.as_secs_f64(),
//!                 behaviour: Default::default(),
//!                 task: Default::default(),
//!                 predicates: Default::default(),
//!                 last_switch: None,
//!                 switches_this_cycle: 0,
//!                 switch_pending: None,
//!                 ball: Default::default(),
//!                 target: None,
//!                 fault: None,
//!                 ball_source: Default::default(),
//!             },
//!         }
//!     }
//!     fn reset(&mut self, _now: Timestamp) {}
//!     fn pose_estimate(&self) -> Option<PoseEstimate> {
//!         self.0
//!     }
//!     fn team_entry(&self, robot: RobotId, s: &Sensed, out: &CycleOutput) -> GlobalEntry {
//!         GlobalEntry {
//!             role: Role::Attacker,
//!             ..cycle::team_entry(robot, s, self.0, &out.trace.ball)
//!         }
//!     }
//! }
//!
//! let config = Config::load(None, &["shots.limit=1".into(), "max_time_s=2".into()])?;
//! let shots = config.robot.shots.shots()?;
//! let (robot, mut devices) = backend::simulated(&config, simrobot::Script::Shots(shots))?;
//! let stats = run::run_alone(
//!     &mut devices,
//!     &mut Statue(None),
//!     &backend::loop_config(&config),
//!     None,
//! )?;
//! // 30 frames a second until the shot ended (or the 2 s limit).
//! assert!(stats.cycles > 10);
//! assert_eq!(stats.watchdog_stops, 0);
//! assert_eq!(robot.command(), kinematics::Twist::ZERO);
//! # Ok::<(), anyhow::Error>(())
//! ```

#![warn(clippy::too_many_lines)]

pub mod backend;
pub mod blind;
pub mod camera;
pub mod config;
pub mod front;
pub mod kicker;
pub mod logging;
pub mod mouse;
pub mod program;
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
/// Recordings, replay and telemetry views (crate `recording`).
pub use ::recording;
