//! Backend for the Nomadic Super Scout II over its direct serial protocol.
//!
//! - [`codec`]: the protocol as bytes (pure, robot units).
//! - [`units`]: the one SI boundary (1/10 inch, 1/10 degree, wheel order).
//! - [`ScoutConfig`]: per-robot settings.
//! - [`ScoutLink`]: the serial link, implementing [`hardware::DriveBase`] and
//!   [`hardware::RangeSensors`].
//! - [`emulator`]: a simulated Scout on a pseudo-terminal, for end-to-end tests.
//!
//! The protocol as implemented, and what is assumed where sources disagree, is
//! written down in `docs/scout-protocol.md`.

pub mod codec;
mod config;
pub mod emulator;
mod link;
pub mod units;

pub use config::{ConfigError, MAX_BLIND_TRAVEL_M, ScoutConfig};
pub use link::{BAUD_RATE, Connector, LinkStats, ScoutLink, SerialConnector};
pub use units::{ScoutState, WheelOrder};
