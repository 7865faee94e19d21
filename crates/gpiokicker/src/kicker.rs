//! The kicker as a [`hardware::Kicker`]: a thread owns the [`Valve`] and closes
//! it at the end of each pulse, so `fire` returns at once and the pulse's
//! length does not depend on the control loop's pace.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use hardware::{HardwareError, Kicker};
use tracing::{info, warn};

use crate::config::{ConfigError, GpioKickerConfig, MAX_PULSE_MS};
use crate::valve::{FireError, LineError, Valve, ValveLine};

/// Why the kicker could not be set up. Each names the chip and line.
#[derive(Debug, thiserror::Error)]
pub enum KickerError {
    /// A setting is out of range.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// Nothing at the chip's path.
    #[error("{chip}: no such GPIO chip")]
    ChipMissing {
        /// The chip's path.
        chip: String,
    },
    /// The path is not a GPIO character device.
    #[error("{chip}: not a GPIO chip ({why})")]
    NotAGpioChip {
        /// The chip's path.
        chip: String,
        /// What it is instead.
        why: String,
    },
    /// The chip has no such line.
    #[error("{chip}: no line {line} (the chip has {lines} lines)")]
    LineMissing {
        /// The chip's path.
        chip: String,
        /// The line asked for.
        line: u32,
        /// How many lines the chip has.
        lines: u32,
    },
    /// Another program (or a kernel driver) holds the line.
    #[error("{chip}: line {line} is busy (held by another consumer)")]
    LineBusy {
        /// The chip's path.
        chip: String,
        /// The line.
        line: u32,
    },
    /// Not allowed to open the chip.
    #[error("{chip}: permission denied (add the user to the chip's group, often `gpio`)")]
    PermissionDenied {
        /// The chip's path.
        chip: String,
    },
    /// The line was requested but cannot be driven.
    #[error("{chip}: line {line}: {why}")]
    Line {
        /// The chip's path.
        chip: String,
        /// The line.
        line: u32,
        /// The OS error.
        why: String,
    },
    /// The valve thread could not be started.
    #[error("kicker thread: {0}")]
    Thread(String),
}

/// Opens the line (again, after a failure).
pub type LineOpener = Box<dyn FnMut() -> Result<Box<dyn ValveLine>, KickerError> + Send>;

/// A failed close is retried this often.
const RETRY: Duration = Duration::from_millis(100);
/// A failed line is reopened at most this often.
const REOPEN: Duration = Duration::from_secs(1);
/// `fire` and `close` wait this long for the thread to say the line was
/// driven (a GPIO write takes microseconds; the bound is for a starved thread).
const ACK: Duration = Duration::from_millis(200);

enum Command {
    Fire(Duration, Sender<Result<(), FireError>>),
    /// Answered once the line was driven closed (or failed to be).
    Close(Sender<Result<(), LineError>>),
}

/// The kicker valve on a line, driven by its own thread.
pub struct GpioKicker {
    config: GpioKickerConfig,
    commands: Option<Sender<Command>>,
    worker: Option<JoinHandle<()>>,
    /// False while the line fails (the thread retries).
    healthy: Arc<AtomicBool>,
    /// The next kick is allowed from then on.
    ready_at: Option<Instant>,
}

impl GpioKicker {
    /// The kicker on the configured GPIO line (feature `gpio`).
    ///
    /// # Errors
    /// A bad setting; the chip missing or no GPIO chip; the line missing or busy;
    /// no permission.
    #[cfg(feature = "gpio")]
    pub fn open(config: GpioKickerConfig) -> Result<Self, KickerError> {
        let c = config.clone();
        Self::with_opener(
            config,
            Box::new(move || crate::device::GpioLine::open(&c).map(|l| Box::new(l) as _)),
        )
    }

    /// The kicker on any line `open` gives (a fake one in tests): the line is
    /// opened and driven closed before this returns.
    ///
    /// # Errors
    /// A bad setting, or the first `open` failing.
    pub fn with_opener(
        config: GpioKickerConfig,
        mut open: LineOpener,
    ) -> Result<Self, KickerError> {
        let config = config.validate()?;
        let line = open()?;
        let name = format!("{} line {}", config.chip.display(), config.line);
        let valve = Valve::new(line, config.recharge()).map_err(|e| KickerError::Line {
            chip: config.chip.display().to_string(),
            line: config.line,
            why: e.0,
        })?;
        let (tx, rx) = mpsc::channel();
        let healthy = Arc::new(AtomicBool::new(true));
        let flag = Arc::clone(&healthy);
        let worker = std::thread::Builder::new()
            .name("kicker-valve".into())
            .spawn(move || run(valve, open, &rx, &flag, &name))
            .map_err(|e| KickerError::Thread(e.to_string()))?;
        Ok(Self {
            config,
            commands: Some(tx),
            worker: Some(worker),
            healthy,
            ready_at: None,
        })
    }

    /// The settings.
    #[must_use]
    pub const fn config(&self) -> &GpioKickerConfig {
        &self.config
    }

    fn send(&self, c: Command) -> Result<(), HardwareError> {
        self.commands
            .as_ref()
            .and_then(|tx| tx.send(c).ok())
            .ok_or_else(|| HardwareError::Disconnected {
                reason: "kicker valve thread ended".into(),
            })
    }
}

impl Kicker for GpioKicker {
    fn fire(&mut self, duration: Duration) -> Result<(), HardwareError> {
        let ms = duration.as_secs_f64() * 1000.0;
        if !(duration >= Duration::from_millis(1)
            && duration <= Duration::from_millis(MAX_PULSE_MS))
        {
            return Err(HardwareError::OutOfRange {
                quantity: "kick pulse (ms)",
                value: ms,
                min: 1.0,
                max: MAX_PULSE_MS as f64,
            });
        }
        if !self.ready() {
            return Err(HardwareError::Rejected {
                operation: "kick",
                reason: if self.healthy.load(Ordering::Relaxed) {
                    "recharging".into()
                } else {
                    "the valve line is failing".into()
                },
            });
        }
        let (ack, answer) = mpsc::channel();
        self.send(Command::Fire(duration, ack))?;
        match answer.recv_timeout(ACK) {
            Ok(Ok(())) => {
                self.ready_at = Some(Instant::now() + duration + self.config.recharge());
                Ok(())
            }
            Ok(Err(FireError::Recharging)) => Err(HardwareError::Rejected {
                operation: "kick",
                reason: "recharging".into(),
            }),
            Ok(Err(FireError::Line(e))) => Err(HardwareError::Disconnected { reason: e.0 }),
            Err(_) => Err(HardwareError::Timeout {
                operation: "kick",
                after: ACK,
            }),
        }
    }

    fn ready(&self) -> bool {
        self.healthy.load(Ordering::Relaxed) && self.ready_at.is_none_or(|t| Instant::now() >= t)
    }

    /// Returns once the thread drove the line closed, so a caller that stops
    /// play knows the valve is shut, not only that it was asked to be.
    fn close(&mut self) -> Result<(), HardwareError> {
        let (ack, answer) = mpsc::channel();
        self.send(Command::Close(ack))?;
        match answer.recv_timeout(ACK) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(e)) => Err(HardwareError::Disconnected { reason: e.0 }),
            Err(_) => Err(HardwareError::Timeout {
                operation: "close the valve",
                after: ACK,
            }),
        }
    }
}

impl Drop for GpioKicker {
    /// Ends the thread, whose valve closes as it is dropped (at exit, and when a
    /// panic unwinds through the kicker's owner).
    fn drop(&mut self) {
        drop(self.commands.take());
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// A line outage: when it started, how many operations failed.
struct Outage {
    failures: u64,
    last_reopen: Instant,
}

/// The valve thread: closes at each pulse's end, retries a failed close every
/// [`RETRY`], reopens a failed line every [`REOPEN`], logs an outage once when
/// it starts and once when it ends (with the count).
fn run(
    mut valve: Valve<Box<dyn ValveLine>>,
    mut open: LineOpener,
    commands: &Receiver<Command>,
    healthy: &AtomicBool,
    name: &str,
) {
    let mut outage: Option<Outage> = None;
    loop {
        let now = Instant::now();
        let wait = match (valve.deadline(), &outage) {
            (Some(t), _) => t.saturating_duration_since(now),
            (None, Some(_)) => RETRY,
            (None, None) => Duration::from_secs(3600),
        };
        let result: Result<(), LineError> = match commands.recv_timeout(wait) {
            Ok(Command::Fire(pulse, ack)) => {
                let r = valve.fire(Instant::now(), pulse);
                let line = match &r {
                    Err(FireError::Line(e)) => Err(e.clone()),
                    _ => Ok(()),
                };
                let _ = ack.send(r);
                line
            }
            Ok(Command::Close(ack)) => {
                let r = valve.close();
                let _ = ack.send(r.clone());
                r
            }
            Err(RecvTimeoutError::Timeout) => Ok(()),
            // The kicker was dropped: the valve closes as it goes.
            Err(RecvTimeoutError::Disconnected) => return,
        };
        let result = result.and_then(|()| valve.poll(Instant::now()));
        match (result, &mut outage) {
            (Err(e), None) => {
                warn!(
                    "kicker valve {name}: {e}; closing it again every {} ms, reopening the line every {} s",
                    RETRY.as_millis(),
                    REOPEN.as_secs()
                );
                outage = Some(Outage {
                    failures: 1,
                    last_reopen: Instant::now(),
                });
            }
            (Err(_), Some(o)) => o.failures += 1,
            (Ok(()), Some(o)) if !valve.close_pending() => {
                info!(
                    "kicker valve {name}: line back after {} failed operations",
                    o.failures
                );
                outage = None;
            }
            _ => {}
        }
        if let Some(o) = &mut outage
            && o.last_reopen.elapsed() >= REOPEN
        {
            o.last_reopen = Instant::now();
            if let Ok(line) = open()
                && valve.replace_line(line).is_ok()
            {
                info!(
                    "kicker valve {name}: line reopened after {} failed operations",
                    o.failures
                );
                outage = None;
            }
        }
        healthy.store(outage.is_none(), Ordering::Relaxed);
    }
}
