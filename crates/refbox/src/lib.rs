//! Client of the RoboCup MSL referee box (RefBox) for one team's base station.
//!
//! - [`protocol`]: what the RefBox sends — one ASCII character per command
//!   (upper case for the cyan team, lower case for magenta), or, in the newer
//!   RefBox, a NUL-terminated JSON object naming the command — decoded into
//!   [`Command`]s and mapped to [`perception::GameEvent`]s for our colour.
//! - [`worldstate`]: what the team sends back — a NUL-terminated JSON
//!   `worldstate` message (`type`, `ageMs`, `teamName`, `intention`, `robots`,
//!   `balls`, `obstacles`).
//! - [`client`]: a thread that keeps a TCP connection to the RefBox (reconnecting
//!   at a bounded rate), hands decoded events to the control loop through
//!   [`RefboxReferee`] (a [`perception::Referee`]) and sends the newest
//!   worldstate every period.
//!
//! Where each protocol assumption comes from is written in docs/robot.md
//! ("The referee box").

pub mod client;
pub mod protocol;
pub mod worldstate;

pub use client::{RefboxConfig, RefboxError, RefboxReferee, RefboxStats, WorldstateSink, connect};
pub use protocol::{Command, Decoder, Half, TeamColour, TeamCommand};
pub use worldstate::{BallState, ObstacleState, RobotState, Worldstate};
