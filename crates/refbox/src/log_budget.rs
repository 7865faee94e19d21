//! A log line budget: at most `per_s` lines a second, the rest counted, so a
//! flood of commands costs a bounded number of lines and the next line that
//! is logged says how many were left out.

use std::time::{Duration, Instant};

/// Lines allowed per one-second window.
#[derive(Clone, Debug)]
pub struct LogBudget {
    per_s: u32,
    window: Option<Instant>,
    used: u32,
    skipped: u64,
    skipped_total: u64,
}

impl LogBudget {
    /// A budget of `per_s` lines a second.
    #[must_use]
    pub const fn new(per_s: u32) -> Self {
        Self {
            per_s,
            window: None,
            used: 0,
            skipped: 0,
            skipped_total: 0,
        }
    }

    /// `Some(n)` when a line may be logged at `now`, `n` being the lines left
    /// out since the last one logged; `None` when it must be left out.
    pub fn admit(&mut self, now: Instant) -> Option<u64> {
        if self
            .window
            .is_none_or(|w| now.saturating_duration_since(w) >= Duration::from_secs(1))
        {
            self.window = Some(now);
            self.used = 0;
        }
        if self.used < self.per_s {
            self.used += 1;
            Some(std::mem::take(&mut self.skipped))
        } else {
            self.skipped += 1;
            self.skipped_total += 1;
            None
        }
    }

    /// All lines left out so far.
    #[must_use]
    pub const fn skipped_total(&self) -> u64 {
        self.skipped_total
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flood_costs_per_s_lines_a_second_and_the_next_says_how_many_were_left_out() {
        let mut b = LogBudget::new(3);
        let t0 = Instant::now();
        let logged: Vec<Option<u64>> = (0..10).map(|_| b.admit(t0)).collect();
        assert_eq!(&logged[..3], &[Some(0), Some(0), Some(0)]);
        assert!(logged[3..].iter().all(Option::is_none));
        assert_eq!(b.admit(t0 + Duration::from_millis(999)), None);
        assert_eq!(b.admit(t0 + Duration::from_secs(1)), Some(8));
        assert_eq!(b.admit(t0 + Duration::from_secs(1)), Some(0));
        assert_eq!(b.skipped_total(), 8);
    }
}
