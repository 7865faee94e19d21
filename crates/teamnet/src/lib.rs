//! The team's global blackboard across robots (report §2.2, the Proxy agent).
//!
//! Each robot puts its [`blackboard::GlobalEntry`] on `<team>/robot/<id>/global`
//! sealed in an [`envelope`] (sender, the run's random epoch, sequence number,
//! wall-clock time, HMAC-SHA256 with the team's key) and keeps its teammates' newest entries in
//! an [`inbox::Inbox`] that rejects and counts forged, replayed, late, stale,
//! oversized and undecodable messages.
//!
//! - [`envelope`], [`inbox`], [`settings`]: pure, always built;
//! - `zenoh` (feature `zenoh`): [`ZenohBoard`], the [`blackboard::Blackboard`]
//!   over a zenoh peer-mode session (TCP/UDP, explicit endpoints).
//!
//! Format, key handling and measured figures: `docs/team.md`.

pub mod envelope;
pub mod inbox;
pub mod settings;
#[cfg(test)]
mod test_support;
#[cfg(feature = "zenoh")]
mod zenoh_board;

pub use envelope::{KeyError, Rejection, TeamKey};
pub use inbox::{Checker, Counters, Inbox, Verified};
pub use settings::{SettingsError, TeamSettings};
#[cfg(feature = "zenoh")]
pub use zenoh_board::{TeamNetError, ZenohBoard};

/// Nanoseconds since the UNIX epoch on this machine's wall clock (0 before it).
#[must_use]
pub fn unix_now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}
