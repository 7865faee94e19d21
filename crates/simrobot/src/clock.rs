//! Simulated time, readable from any device thread.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use hardware::{Clock, Timestamp};

/// Simulated time: an origin plus physics steps done × the step. Readable
/// from any thread without locking the world.
#[derive(Debug)]
pub struct SimClock {
    steps: AtomicU64,
    dt_ns: u64,
    origin: Timestamp,
}

impl SimClock {
    pub(crate) const fn new(dt_ns: u64) -> Self {
        Self::starting_at(Timestamp::ZERO, dt_ns)
    }

    pub(crate) const fn starting_at(origin: Timestamp, dt_ns: u64) -> Self {
        Self {
            steps: AtomicU64::new(0),
            dt_ns,
            origin,
        }
    }

    pub(crate) const fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    pub(crate) fn advance(&self) {
        self.steps.fetch_add(1, Ordering::AcqRel);
    }

    pub(crate) fn now_ts(&self) -> Timestamp {
        let steps = self.steps.load(Ordering::Acquire);
        self.origin
            .saturating_add(Duration::from_nanos(steps.saturating_mul(self.dt_ns)))
    }
}

impl Clock for SimClock {
    fn now(&self) -> Timestamp {
        self.now_ts()
    }
}
