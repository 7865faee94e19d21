//! The valve's timing as a state machine on explicit instants, over any line
//! that can be driven open or closed: testable to the microsecond without a
//! thread, and closed whenever it is dropped.

use std::time::{Duration, Instant};

/// What a line failure was (the OS error as text).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct LineError(pub String);

/// An output that drives the valve: active opens it, inactive closes it (the
/// line's active level is the backend's business).
pub trait ValveLine: Send {
    /// Drives the valve open (`true`) or closed (`false`).
    ///
    /// # Errors
    /// The line could not be driven (device gone, request revoked).
    fn set_open(&mut self, open: bool) -> Result<(), LineError>;
}

impl<L: ValveLine + ?Sized> ValveLine for Box<L> {
    fn set_open(&mut self, open: bool) -> Result<(), LineError> {
        (**self).set_open(open)
    }
}

/// Why a kick was not fired.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FireError {
    /// The last kick's pulse and recharge time have not passed yet.
    #[error("recharging")]
    Recharging,
    /// The line could not be driven open.
    #[error("valve line: {0}")]
    Line(LineError),
}

/// The valve: closed at start, opened for one pulse at a time, closed again
/// when its pulse is over ([`Self::poll`]), on [`Self::close`] and on drop.
#[derive(Debug)]
pub struct Valve<L: ValveLine> {
    line: L,
    recharge: Duration,
    /// While open: when it closes.
    open_until: Option<Instant>,
    /// The next kick is allowed from then on.
    ready_at: Option<Instant>,
    /// The last attempt to close failed: [`Self::poll`] tries again.
    close_pending: bool,
}

impl<L: ValveLine> Valve<L> {
    /// Takes `line` and closes it at once (a valve left open by a crashed run
    /// closes before anything else happens).
    ///
    /// # Errors
    /// The line could not be driven closed.
    pub fn new(mut line: L, recharge: Duration) -> Result<Self, LineError> {
        line.set_open(false)?;
        Ok(Self {
            line,
            recharge,
            open_until: None,
            ready_at: None,
            close_pending: false,
        })
    }

    /// True when a kick may be fired at `now`: closed and recharged.
    #[must_use]
    pub fn ready(&self, now: Instant) -> bool {
        self.open_until.is_none() && !self.close_pending && self.ready_at.is_none_or(|t| now >= t)
    }

    /// True while the valve was driven open and its pulse is not over.
    #[must_use]
    pub const fn is_open(&self) -> bool {
        self.open_until.is_some()
    }

    /// When [`Self::poll`] next has something to do: the end of the pulse.
    #[must_use]
    pub const fn deadline(&self) -> Option<Instant> {
        self.open_until
    }

    /// True when the last close failed and is being retried.
    #[must_use]
    pub const fn close_pending(&self) -> bool {
        self.close_pending
    }

    /// Opens the valve at `now` for `pulse`.
    ///
    /// # Errors
    /// [`FireError::Recharging`] before the last kick's recharge is over (nothing
    /// is driven); [`FireError::Line`] when the line could not be driven open
    /// (the valve is then driven closed, as far as the line lets it).
    pub fn fire(&mut self, now: Instant, pulse: Duration) -> Result<(), FireError> {
        if !self.ready(now) {
            return Err(FireError::Recharging);
        }
        let end = now + pulse;
        self.ready_at = Some(end + self.recharge);
        match self.line.set_open(true) {
            Ok(()) => {
                self.open_until = Some(end);
                Ok(())
            }
            Err(e) => {
                let _ = self.close();
                Err(FireError::Line(e))
            }
        }
    }

    /// Closes the valve when its pulse is over at `now`, or retries a failed close.
    ///
    /// # Errors
    /// The line could not be driven closed (retried at the next poll).
    pub fn poll(&mut self, now: Instant) -> Result<(), LineError> {
        let due = self.open_until.is_some_and(|t| now >= t);
        if due || self.close_pending {
            self.close()
        } else {
            Ok(())
        }
    }

    /// Closes the valve now, pulse over or not (STOP, the watchdog, exit).
    ///
    /// # Errors
    /// The line could not be driven closed (retried at the next poll).
    pub fn close(&mut self) -> Result<(), LineError> {
        self.open_until = None;
        let r = self.line.set_open(false);
        self.close_pending = r.is_err();
        r
    }

    /// Replaces a failed line with a fresh one, driven closed first.
    ///
    /// # Errors
    /// The new line could not be driven closed (the old one is kept).
    pub fn replace_line(&mut self, mut line: L) -> Result<(), LineError> {
        line.set_open(false)?;
        self.line = line;
        self.open_until = None;
        self.close_pending = false;
        Ok(())
    }
}

impl<L: ValveLine> Drop for Valve<L> {
    /// The drop guard: whatever ends the valve's life (exit, an error, a panic
    /// unwinding through its owner) drives it closed.
    fn drop(&mut self) {
        let _ = self.line.set_open(false);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    /// Records every value driven; fails while `fail` holds.
    #[derive(Clone, Default)]
    struct Probe {
        values: Arc<Mutex<Vec<bool>>>,
        fail: Arc<Mutex<bool>>,
    }

    impl ValveLine for Probe {
        fn set_open(&mut self, open: bool) -> Result<(), LineError> {
            if *self.fail.lock().unwrap() {
                return Err(LineError("gone".into()));
            }
            self.values.lock().unwrap().push(open);
            Ok(())
        }
    }

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn one_pulse_then_closed_then_recharged() {
        let probe = Probe::default();
        let t0 = Instant::now();
        let mut v = Valve::new(probe.clone(), 500 * MS).unwrap();
        assert_eq!(*probe.values.lock().unwrap(), [false], "closed at start");
        v.fire(t0, 80 * MS).unwrap();
        assert!(v.is_open() && v.deadline() == Some(t0 + 80 * MS));
        v.poll(t0 + 79 * MS).unwrap();
        assert!(v.is_open(), "not before the pulse is over");
        v.poll(t0 + 80 * MS).unwrap();
        assert!(!v.is_open());
        assert_eq!(*probe.values.lock().unwrap(), [false, true, false]);
        assert_eq!(v.fire(t0 + 579 * MS, 80 * MS), Err(FireError::Recharging));
        assert!(!v.ready(t0 + 579 * MS) && v.ready(t0 + 580 * MS));
        v.fire(t0 + 580 * MS, 10 * MS).unwrap();
        v.close().unwrap();
        assert!(!v.is_open());
        drop(v);
        assert_eq!(
            *probe.values.lock().unwrap(),
            [false, true, false, true, false, false],
            "closed on close and on drop"
        );
    }

    #[test]
    fn a_failed_close_is_retried_and_blocks_kicks() {
        let probe = Probe::default();
        let t0 = Instant::now();
        let mut v = Valve::new(probe.clone(), Duration::ZERO).unwrap();
        v.fire(t0, 10 * MS).unwrap();
        *probe.fail.lock().unwrap() = true;
        assert!(v.poll(t0 + 10 * MS).is_err());
        assert!(v.close_pending() && !v.ready(t0 + 20 * MS));
        assert!(v.poll(t0 + 20 * MS).is_err());
        *probe.fail.lock().unwrap() = false;
        v.poll(t0 + 30 * MS).unwrap();
        assert!(!v.close_pending() && v.ready(t0 + 30 * MS));
        assert_eq!(probe.values.lock().unwrap().last(), Some(&false));
    }
}
