//! Time as the robot sees it.

use std::time::Instant;

use messages::Timestamp;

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
        Timestamp::from_duration(self.epoch.elapsed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_clock_never_goes_back() {
        let c = MonotonicClock::new();
        let a = c.now();
        let b = c.now();
        assert!(b >= a);
    }
}
