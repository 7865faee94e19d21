//! The motor watchdog: stop the motors when no valid command has reached the
//! base for the timeout; and the bookkeeping of an outage, so a stop that
//! fails is retried at a bounded rate and logged once per outage. Pure (times
//! are handed in), so the single-threaded simulated loop checks it in
//! simulated time and the Scout's base thread in real time.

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
    /// A watchdog armed by the first valid command: before one reached the
    /// base, nothing moves that it could stop (a slow connect is no starvation;
    /// the safe start holds the wheels meanwhile).
    #[must_use]
    pub const fn new(timeout: Duration) -> Self {
        Self {
            timeout,
            last_valid: Timestamp::ZERO,
            stopped: true,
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

/// Least time between two attempts to stop the motors while they fail.
pub const STOP_RETRY: Duration = Duration::from_millis(100);

/// A run of failures of one device operation, from the first failure to the
/// next success: tells the caller when to log (the first failure; the end,
/// with the count) and when it may try again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outage {
    since: Option<Timestamp>,
    failures: u64,
    next_try: Option<Timestamp>,
}

impl Outage {
    /// A failure at `now`; the next attempt is allowed `retry` later. True for
    /// the first failure of an outage: the one to log.
    pub fn failed(&mut self, now: Timestamp, retry: Duration) -> bool {
        let first = self.since.is_none();
        if first {
            self.since = Some(now);
        }
        self.failures += 1;
        self.next_try = Some(now.saturating_add(retry));
        first
    }

    /// A success at `now`. For an outage that just ended: its failure count
    /// and length (to log once).
    pub fn recovered(&mut self, now: Timestamp) -> Option<(u64, Duration)> {
        let ended = self
            .since
            .take()
            .map(|since| (self.failures, now.saturating_since(since)));
        self.failures = 0;
        self.next_try = None;
        ended
    }

    /// True while an outage lasts.
    #[must_use]
    pub const fn is_on(&self) -> bool {
        self.since.is_some()
    }

    /// Whether another attempt is allowed at `now`.
    #[must_use]
    pub fn may_try(&self, now: Timestamp) -> bool {
        self.next_try.is_none_or(|t| now >= t)
    }

    /// Time until the next attempt is allowed (zero when it is).
    #[must_use]
    pub fn until_next_try(&self, now: Timestamp) -> Duration {
        self.next_try
            .map_or(Duration::ZERO, |t| t.saturating_since(now))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_outage_logs_once_and_retries_at_a_bounded_rate() {
        let mut o = Outage::default();
        assert!(o.may_try(ms(0)));
        assert!(o.failed(ms(0), STOP_RETRY), "first failure is logged");
        assert!(!o.may_try(ms(50)));
        assert_eq!(o.until_next_try(ms(50)), Duration::from_millis(50));
        assert!(o.may_try(ms(100)));
        assert!(!o.failed(ms(100), STOP_RETRY), "later failures are counted");
        assert!(!o.failed(ms(200), STOP_RETRY));
        assert!(o.is_on());
        assert_eq!(o.recovered(ms(450)), Some((3, Duration::from_millis(450))));
        assert!(!o.is_on());
        assert_eq!(o.recovered(ms(500)), None, "no outage, nothing to log");
        assert!(
            o.failed(ms(600), STOP_RETRY),
            "a new outage is logged again"
        );
    }

    fn ms(m: u64) -> Timestamp {
        Timestamp::from_duration(Duration::from_millis(m))
    }

    #[test]
    fn fires_once_per_starvation_at_the_timeout() {
        let mut w = Watchdog::new(Duration::from_millis(200));
        assert!(!w.due(ms(5000)), "nothing to stop before the first command");
        w.fed(ms(0));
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
