//! Time stamps: every message says when it is valid.

use std::time::Duration;

use serde::{Deserialize, Serialize};

/// A point in time: the duration since the epoch of the clock (`hardware::Clock`) that made it.
///
/// Only timestamps from the same clock can be compared. For a real backend the
/// clock is monotonic; for the simulator it is simulated time, so a recorded run
/// replays with identical timestamps.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
pub struct Timestamp(Duration);

impl Timestamp {
    /// The clock's epoch.
    pub const ZERO: Self = Self(Duration::ZERO);

    /// A timestamp `since_epoch` after the epoch.
    #[must_use]
    pub const fn from_duration(since_epoch: Duration) -> Self {
        Self(since_epoch)
    }

    /// Time since the epoch.
    #[must_use]
    pub const fn since_epoch(self) -> Duration {
        self.0
    }

    /// Seconds since the epoch.
    #[must_use]
    pub fn as_secs_f64(self) -> f64 {
        self.0.as_secs_f64()
    }

    /// `self − earlier`, or zero when `earlier` is later.
    #[must_use]
    pub fn saturating_since(self, earlier: Self) -> Duration {
        self.0.saturating_sub(earlier.0)
    }

    /// `self + d`, saturating at the largest representable time.
    #[must_use]
    pub fn saturating_add(self, d: Duration) -> Self {
        Self(self.0.saturating_add(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturating_since_never_goes_negative() {
        let a = Timestamp::from_duration(Duration::from_millis(30));
        let b = a.saturating_add(Duration::from_millis(20));
        assert_eq!(b.saturating_since(a), Duration::from_millis(20));
        assert_eq!(a.saturating_since(b), Duration::ZERO);
        assert!(a < b);
        assert!((b.as_secs_f64() - 0.05).abs() < 1e-12);
    }
}
