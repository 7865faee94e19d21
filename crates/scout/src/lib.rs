//! Backend for the Nomadic Super Scout II over its direct serial protocol.
//!
//! - [`codec`]: the protocol as bytes (pure, robot units).
//! - [`units`]: the one SI boundary (1/10 inch, 1/10 degree, wheel order).
//! - [`ScoutConfig`]: per-robot settings.
//!
//! The protocol as implemented, and what is assumed where sources disagree, is
//! written down in `docs/scout-protocol.md`.

pub mod codec;
mod config;
pub mod units;

pub use config::{ConfigError, ScoutConfig};
pub use units::{ScoutState, WheelOrder};
