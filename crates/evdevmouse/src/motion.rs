//! Reports summed into the [`FloorMotion`] one read hands out.

use hardware::{FloorMotion, Timestamp};

use crate::config::MouseConfig;
use crate::decoder::Report;

/// Counts summed since the last read, with the time of the newest report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Pending {
    x: i64,
    y: i64,
    reports: u32,
    last_at: Option<Timestamp>,
}

impl Pending {
    /// Adds a report made at `at`.
    pub fn add(&mut self, r: Report, at: Timestamp) {
        self.x = self.x.saturating_add(r.x);
        self.y = self.y.saturating_add(r.y);
        self.reports = self.reports.saturating_add(1);
        self.last_at = Some(at);
    }

    /// The sum in metres (robot frame), emptied; stamped `now` when empty.
    pub fn take(&mut self, config: &MouseConfig, now: Timestamp) -> FloorMotion {
        let (dx_m, dy_m) = config.to_robot_m(self.x, self.y);
        let out = FloorMotion {
            dx_m,
            dy_m,
            reports: self.reports,
            last_at: self.last_at.unwrap_or(now),
        };
        *self = Self::default();
        out
    }
}
