//! The motor watchdog: stop the motors when no valid command has reached the
//! base for the timeout. Pure (times are handed in), so the single-threaded
//! simulated loop checks it in simulated time and the Scout's base thread in
//! real time.

use std::time::Duration;

use hardware::Timestamp;

/// Watchdog state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Watchdog {
    timeout: Duration,
    last_valid: Timestamp,
    stopped: bool,
}

impl Watchdog {
    /// A watchdog armed at `now`: the motors must get a valid command by
    /// `now + timeout`.
    #[must_use]
    pub const fn new(timeout: Duration, now: Timestamp) -> Self {
        Self {
            timeout,
            last_valid: now,
            stopped: false,
        }
    }

    /// A valid command reached the base at `now`.
    pub fn fed(&mut self, now: Timestamp) {
        self.last_valid = now;
        self.stopped = false;
    }

    /// True once per starvation: the timeout has passed since the last valid
    /// command and the motors have not been stopped for it yet. The caller
    /// stops them and calls [`Self::stopped`].
    #[must_use]
    pub fn due(&self, now: Timestamp) -> bool {
        !self.stopped && now.saturating_since(self.last_valid) >= self.timeout
    }

    /// The motors were stopped for the current starvation.
    pub fn stopped(&mut self) {
        self.stopped = true;
    }

    /// Time left before [`Self::due`]: zero once due; the full timeout after a
    /// stop, when nothing is pending.
    #[must_use]
    pub fn remaining(&self, now: Timestamp) -> Duration {
        if self.stopped {
            self.timeout
        } else {
            self.timeout
                .saturating_sub(now.saturating_since(self.last_valid))
        }
    }

    /// Time of the last valid command.
    #[must_use]
    pub const fn last_valid(&self) -> Timestamp {
        self.last_valid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(m: u64) -> Timestamp {
        Timestamp::from_duration(Duration::from_millis(m))
    }

    #[test]
    fn fires_once_per_starvation_at_the_timeout() {
        let mut w = Watchdog::new(Duration::from_millis(200), ms(0));
        assert!(!w.due(ms(199)));
        assert_eq!(w.remaining(ms(150)), Duration::from_millis(50));
        assert!(w.due(ms(200)));
        w.stopped();
        assert!(!w.due(ms(500)));
        w.fed(ms(600));
        assert!(!w.due(ms(799)));
        assert!(w.due(ms(800)));
    }
}
