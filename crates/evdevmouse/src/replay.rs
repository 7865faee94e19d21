//! A recorded stream of input events played as a motion sensor on a clock.

use std::sync::Arc;
use std::time::Duration;

use hardware::{Clock, FloorMotion, HardwareError, MotionSensor, Timestamp};

use crate::config::MouseConfig;
use crate::decoder::{Decoder, Report};
use crate::event::decode_all;
use crate::motion::Pending;

/// A recording (the kernel's 24-byte events, as read from `/dev/input/eventN`)
/// played back: a report is handed out once `clock` has passed its time, the
/// first event's time mapped to `start`.
pub struct ReplayMouse {
    config: MouseConfig,
    clock: Arc<dyn Clock>,
    reports: Vec<(Timestamp, Report)>,
    next: usize,
    pending: Pending,
    dropped: u64,
}

impl ReplayMouse {
    /// The recording `bytes` on `clock`, its first event at `start`.
    #[must_use]
    pub fn new(bytes: &[u8], config: MouseConfig, clock: Arc<dyn Clock>, start: Timestamp) -> Self {
        let mut decoder = Decoder::new();
        let mut first: Option<i64> = None;
        let mut reports = Vec::new();
        for e in decode_all(bytes) {
            let t0 = *first.get_or_insert(e.time_us);
            if let Some(r) = decoder.push(e) {
                let after = Duration::from_micros(u64::try_from(r.time_us - t0).unwrap_or(0));
                reports.push((start.saturating_add(after), r));
            }
        }
        Self {
            config,
            clock,
            reports,
            next: 0,
            pending: Pending::default(),
            dropped: decoder.dropped(),
        }
    }

    /// Reports in the recording (with motion, not dropped).
    #[must_use]
    pub fn len(&self) -> usize {
        self.reports.len()
    }

    /// The recording holds no report.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.reports.is_empty()
    }

    /// Reports thrown away after a `SYN_DROPPED`.
    #[must_use]
    pub const fn dropped(&self) -> u64 {
        self.dropped
    }
}

impl MotionSensor for ReplayMouse {
    fn motion(&mut self) -> Result<FloorMotion, HardwareError> {
        let now = self.clock.now();
        while let Some(&(at, r)) = self.reports.get(self.next).filter(|(at, _)| *at <= now) {
            self.pending.add(r, at);
            self.next += 1;
        }
        Ok(self.pending.take(&self.config, now))
    }
}
