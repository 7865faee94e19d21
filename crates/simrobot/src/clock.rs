//! Simulated time, readable from any device thread.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use hardware::{Clock, Timestamp};

/// Simulated time: physics steps done × the step. Readable from any thread
/// without locking the world.
#[derive(Debug)]
pub struct SimClock {
    steps: AtomicU64,
    dt_ns: u64,
}

impl SimClock {
    pub(crate) const fn new(dt_ns: u64) -> Self {
        Self {
            steps: AtomicU64::new(0),
            dt_ns,
        }
    }

    pub(crate) fn advance(&self) {
        self.steps.fetch_add(1, Ordering::AcqRel);
    }

    pub(crate) fn now_ts(&self) -> Timestamp {
        let steps = self.steps.load(Ordering::Acquire);
        Timestamp::from_duration(Duration::from_nanos(steps.saturating_mul(self.dt_ns)))
    }
}

impl Clock for SimClock {
    fn now(&self) -> Timestamp {
        self.now_ts()
    }
}
