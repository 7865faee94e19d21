//! Input events to motion reports: `REL_X`/`REL_Y` counts summed up to each
//! `SYN_REPORT`; a report cut by `SYN_DROPPED` is thrown away whole (its counts
//! are unknown), as `linux/input.h` asks.

use crate::event::{EV_REL, EV_SYN, InputEvent, REL_X, REL_Y, SYN_DROPPED, SYN_REPORT};

/// One report of the mouse, in its own counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Report {
    /// Counts to the mouse's right.
    pub x: i64,
    /// Counts towards the mouse's back.
    pub y: i64,
    /// Kernel time of the report, µs.
    pub time_us: i64,
}

/// Feeds events, hands out complete reports.
#[derive(Clone, Debug, Default)]
pub struct Decoder {
    x: i64,
    y: i64,
    /// Events are being dropped until the next `SYN_REPORT`.
    dropping: bool,
    /// Reports lost to `SYN_DROPPED` so far.
    dropped: u64,
}

impl Decoder {
    /// A decoder at a report boundary.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes one event; `Some` when it completes a report with motion in it.
    pub fn push(&mut self, e: InputEvent) -> Option<Report> {
        match (e.kind, e.code) {
            (EV_REL, REL_X) => self.x = self.x.saturating_add(i64::from(e.value)),
            (EV_REL, REL_Y) => self.y = self.y.saturating_add(i64::from(e.value)),
            (EV_SYN, SYN_DROPPED) => {
                self.dropping = true;
                self.dropped += 1;
                self.x = 0;
                self.y = 0;
            }
            (EV_SYN, SYN_REPORT) => {
                let r = Report {
                    x: self.x,
                    y: self.y,
                    time_us: e.time_us,
                };
                let keep = !self.dropping && (r.x != 0 || r.y != 0);
                self.x = 0;
                self.y = 0;
                self.dropping = false;
                return keep.then_some(r);
            }
            // Buttons, the wheel, other axes: not motion over the floor.
            _ => {}
        }
        None
    }

    /// Reports thrown away after a `SYN_DROPPED`.
    #[must_use]
    pub const fn dropped(&self) -> u64 {
        self.dropped
    }
}
