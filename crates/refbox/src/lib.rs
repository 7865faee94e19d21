//! Client of the RoboCup MSL referee box (RefBox) for one team's base station.
//!
//! - [`protocol`]: what the RefBox's commands are — one ASCII character per
//!   command (upper case for the cyan team, lower case for magenta), or, in
//!   the newer RefBox, a JSON object naming the command — and what each means
//!   for our colour as a [`perception::GameEvent`].
//! - [`decoder`]: the byte stream decoded so that no byte hides a command
//!   (bounded JSON frames, accepted only if they parse; a broken frame's bytes
//!   read again as single characters).
//! - [`worldstate`]: what the team sends back — a NUL-terminated JSON
//!   `worldstate` message (`type`, `ageMs`, `teamName`, `intention`, `robots`,
//!   `balls`, `obstacles`).
//! - [`client`]: a thread that keeps a TCP connection to the RefBox (reconnecting
//!   at a bounded rate, noticing a lost link), hands decoded events to the
//!   control loop through [`RefboxReferee`] (a [`perception::Referee`]) and
//!   sends the newest worldstate every period.
//!
//! Where each protocol assumption comes from is written in docs/robot.md
//! ("The referee box").

pub mod client;
pub mod decoder;
mod log_budget;
pub mod protocol;
pub mod worldstate;

pub use client::{RefboxConfig, RefboxError, RefboxReferee, RefboxStats, WorldstateSink, connect};
pub use decoder::{DecodeCounts, Decoder};
pub use protocol::{Command, Half, TeamColour, TeamCommand};
pub use worldstate::{BallState, ObstacleState, RobotState, Worldstate};
