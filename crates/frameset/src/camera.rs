//! A set played back as a camera, at the pace it was recorded.

use std::sync::Arc;
use std::time::Duration;

use hardware::{Camera, CameraFrame, CameraId, Clock, HardwareError, Timestamp};

use crate::dataset::FrameSource;

/// What happens after the last frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// Start again from the first frame (the sequence keeps counting).
    Loop,
    /// No more frames: every later call times out.
    Stop,
}

/// Plays a set of frames (an omni [`Dataset`](crate::Dataset), a
/// [`FrontSet`](crate::FrontSet)) as a [`Camera`]: frame `i` is due `time_s[i] − time_s[0]`
/// after the first call, on the backend's clock, and is stamped with that
/// time. A caller that falls behind gets the newest due frame; the older ones
/// are skipped (a gap in the sequence), never queued.
pub struct SetCamera<S: FrameSource = crate::Dataset> {
    set: S,
    id: CameraId,
    clock: Arc<dyn Clock>,
    ending: Ending,
    /// Backend time of the set's `time_s = 0` in the current pass.
    epoch: Option<Timestamp>,
    /// Index of the next frame, counted over all passes.
    next: u64,
}

impl<S: FrameSource> SetCamera<S> {
    /// Plays `set` as camera `id` on `clock`.
    ///
    /// # Errors
    /// [`HardwareError::Rejected`] for a set without frames, or whose times
    /// go back.
    pub fn new(
        set: S,
        id: CameraId,
        clock: Arc<dyn Clock>,
        ending: Ending,
    ) -> Result<Self, HardwareError> {
        let reject = |reason: String| HardwareError::Rejected {
            operation: "playing a frame set",
            reason,
        };
        if set.entries().is_empty() {
            return Err(reject(format!("{}: no frames", set.dir().display())));
        }
        if let Some(w) = set.entries().windows(2).find(|w| w[1].time_s < w[0].time_s) {
            return Err(reject(format!(
                "{}: manifest line {}: time_s goes back",
                set.dir().display(),
                w[1].line
            )));
        }
        Ok(Self {
            set,
            id,
            clock,
            ending,
            epoch: None,
            next: 0,
        })
    }

    /// The set being played.
    #[must_use]
    pub const fn set(&self) -> &S {
        &self.set
    }

    fn len(&self) -> u64 {
        self.set.entries().len() as u64
    }

    /// Length of one pass: the last frame's time plus one frame period.
    fn pass(&self) -> Duration {
        let e = self.set.entries();
        let first = e[0].time_s;
        let last = e[e.len() - 1].time_s;
        let period = if e.len() > 1 {
            (last - first) / (e.len() - 1) as f64
        } else {
            0.04
        };
        secs(last - first + period)
    }

    /// When frame number `n` (over all passes) is due.
    fn due(&self, epoch: Timestamp, n: u64) -> Timestamp {
        let len = self.len();
        let pass = u32::try_from(n / len).unwrap_or(u32::MAX);
        let idx = (n % len) as usize;
        let e = self.set.entries();
        epoch
            .saturating_add(self.pass().saturating_mul(pass))
            .saturating_add(secs(e[idx].time_s - e[0].time_s))
    }
}

/// Seconds to a duration; a negative or non-finite span is zero (times were
/// checked to be finite and non-decreasing).
fn secs(s: f64) -> Duration {
    Duration::try_from_secs_f64(s).unwrap_or(Duration::ZERO)
}

impl<S: FrameSource> Camera for SetCamera<S> {
    fn id(&self) -> CameraId {
        self.id
    }

    fn next_frame(&mut self, timeout: Duration) -> Result<CameraFrame, HardwareError> {
        let now = self.clock.now();
        let epoch = *self.epoch.get_or_insert(now);
        if self.ending == Ending::Stop && self.next >= self.len() {
            std::thread::sleep(timeout);
            return Err(HardwareError::Timeout {
                operation: "frame set ended",
                after: timeout,
            });
        }
        // Newest frame wins: skip every frame whose successor is already due.
        while self.ending == Ending::Loop || self.next + 1 < self.len() {
            if self.due(epoch, self.next + 1) > now {
                break;
            }
            self.next += 1;
        }
        let due = self.due(epoch, self.next);
        let wait = due.saturating_since(now);
        if wait > timeout {
            std::thread::sleep(timeout);
            return Err(HardwareError::Timeout {
                operation: "next frame of the set",
                after: timeout,
            });
        }
        std::thread::sleep(wait);
        let n = self.next;
        self.next += 1;
        let entry = &self.set.entries()[(n % self.len()) as usize];
        let image = self
            .set
            .load_frame(entry)
            .map_err(|e| HardwareError::Backend(Box::new(e)))?;
        Ok(CameraFrame {
            camera: self.id,
            image: Arc::new(image),
            captured_at: due,
            sequence: n + 1,
        })
    }
}
