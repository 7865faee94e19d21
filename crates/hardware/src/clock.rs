//! Time as the robot sees it.

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

/// A point in time: the duration since the epoch of the [`Clock`] that made it.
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

/// A source of [`Timestamp`]s. Shared by every device of one backend so their
/// timestamps are comparable (`Send + Sync`: one clock, many device threads).
pub trait Clock: Send + Sync {
    /// The current time.
    fn now(&self) -> Timestamp;
}

/// The real-time clock shared by all devices of a real backend (serial link,
/// camera threads): std's monotonic clock, with its epoch at construction. It is
/// the only thing in this crate that reads the outside world, and lives here so
/// that every real backend can share one instance; simulated backends implement
/// [`Clock`] over simulated time instead.
#[derive(Clone, Copy, Debug)]
pub struct MonotonicClock {
    epoch: Instant,
}

impl MonotonicClock {
    /// A clock whose epoch is now.
    #[must_use]
    pub fn new() -> Self {
        Self {
            epoch: Instant::now(),
        }
    }
}

impl Default for MonotonicClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for MonotonicClock {
    fn now(&self) -> Timestamp {
        Timestamp(self.epoch.elapsed())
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

    #[test]
    fn monotonic_clock_never_goes_back() {
        let c = MonotonicClock::new();
        let a = c.now();
        let b = c.now();
        assert!(b >= a);
    }
}
