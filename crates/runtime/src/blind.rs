//! Vision for a robot without the camera pipeline yet: frames at the camera
//! rate on the real clock, never a ball, never a fix. Lets the Scout backend
//! run the whole loop (and its safety) until the vision crate lands.

use std::sync::Arc;
use std::time::Duration;

use hardware::{Clock, HardwareError, Timestamp};
use messages::VisionFrame;
use messages::VisionMode;
use perception::Vision;

/// Empty frames at a fixed rate.
pub struct Blind {
    clock: Arc<dyn Clock>,
    period: Duration,
    next: Option<Timestamp>,
    sequence: u64,
}

impl Blind {
    /// Frames every `1/rate_hz` seconds on `clock` (a real-time clock).
    #[must_use]
    pub fn new(clock: Arc<dyn Clock>, rate_hz: f64) -> Self {
        Self {
            clock,
            period: Duration::from_secs_f64(1.0 / rate_hz.max(0.1)),
            next: None,
            sequence: 0,
        }
    }
}

impl Vision for Blind {
    fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        let now = self.clock.now();
        let due = self.next.unwrap_or(now);
        let wait = due.saturating_since(now);
        if wait > timeout {
            std::thread::sleep(timeout);
            return Err(HardwareError::Timeout {
                operation: "blind frame",
                after: timeout,
            });
        }
        std::thread::sleep(wait);
        self.next = Some(due.saturating_add(self.period));
        self.sequence += 1;
        Ok(VisionFrame::nothing_seen(
            self.sequence,
            self.clock.now(),
            mode,
        ))
    }
}
