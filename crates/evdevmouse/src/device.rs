//! The live mouse: `/dev/input/eventN` through the `evdev` crate, read by a
//! thread (non-blocking reads every 4 ms; the kernel stamps each event, so
//! the polling does not blur the report times).

use std::io::ErrorKind;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, SystemTime};

use evdev::{Device, RelativeAxisCode};
use hardware::{Clock, FloorMotion, HardwareError, MotionSensor, Timestamp};
use tracing::{info, warn};

use crate::config::MouseConfig;
use crate::decoder::Decoder;
use crate::event::InputEvent;
use crate::motion::Pending;

/// Why the mouse could not be opened.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MouseError {
    /// Nothing at the path.
    #[error("{path}: no such input device")]
    NoSuchDevice {
        /// The device path.
        path: String,
    },
    /// Not allowed to read it.
    #[error("{path}: permission denied (add the user to the `input` group)")]
    PermissionDenied {
        /// The device path.
        path: String,
    },
    /// An input device without relative X and Y axes (a keyboard, a touchpad).
    #[error("{path}: not a mouse ({name} has no relative X and Y axes)")]
    NotAMouse {
        /// The device path.
        path: String,
        /// The device's name.
        name: String,
    },
    /// Any other failure.
    #[error("{path}: {why}")]
    Other {
        /// The device path.
        path: String,
        /// The OS error.
        why: String,
    },
}

/// How often the thread reads the device.
const POLL: Duration = Duration::from_millis(4);
/// A gone device is reopened this often.
const REOPEN: Duration = Duration::from_secs(1);

/// The shared slot between the reader thread and the loop.
#[derive(Default)]
struct Slot {
    pending: Pending,
    /// The device is gone (the thread reopens it).
    down: bool,
}

/// The floor mouse on a Linux input device.
pub struct EvdevMouse {
    config: MouseConfig,
    clock: Arc<dyn Clock>,
    slot: Arc<Mutex<Slot>>,
    stop: Arc<AtomicBool>,
    reader: Option<JoinHandle<()>>,
}

fn open(path: &Path) -> Result<Device, MouseError> {
    let name = path.display().to_string();
    let dev = Device::open(path).map_err(|e| match e.kind() {
        ErrorKind::NotFound => MouseError::NoSuchDevice { path: name.clone() },
        ErrorKind::PermissionDenied => MouseError::PermissionDenied { path: name.clone() },
        _ => MouseError::Other {
            path: name.clone(),
            why: e.to_string(),
        },
    })?;
    let axes = dev.supported_relative_axes();
    let is_mouse = axes.is_some_and(|a| {
        a.contains(RelativeAxisCode::REL_X) && a.contains(RelativeAxisCode::REL_Y)
    });
    if !is_mouse {
        return Err(MouseError::NotAMouse {
            path: name,
            name: dev.name().unwrap_or("the device").to_string(),
        });
    }
    dev.set_nonblocking(true).map_err(|e| MouseError::Other {
        path: name,
        why: e.to_string(),
    })?;
    Ok(dev)
}

impl EvdevMouse {
    /// Opens the configured device and starts its reader thread; report times
    /// are put on `clock` by their age against the kernel's real-time stamps.
    ///
    /// # Errors
    /// A bad setting; no such device, no permission, not a mouse.
    pub fn open(config: MouseConfig, clock: Arc<dyn Clock>) -> Result<Self, MouseError> {
        let config = config.validate().map_err(|e| MouseError::Other {
            path: String::new(),
            why: e.to_string(),
        })?;
        let dev = open(&config.device)?;
        let slot = Arc::new(Mutex::new(Slot::default()));
        let stop = Arc::new(AtomicBool::new(false));
        let reader = {
            let (slot, stop, clock, path) = (
                Arc::clone(&slot),
                Arc::clone(&stop),
                Arc::clone(&clock),
                config.device.clone(),
            );
            std::thread::Builder::new()
                .name("floor-mouse".into())
                .spawn(move || read(dev, &path, &slot, &stop, clock.as_ref()))
                .map_err(|e| MouseError::Other {
                    path: config.device.display().to_string(),
                    why: e.to_string(),
                })?
        };
        Ok(Self {
            config,
            clock,
            slot,
            stop,
            reader: Some(reader),
        })
    }
}

impl MotionSensor for EvdevMouse {
    fn motion(&mut self) -> Result<FloorMotion, HardwareError> {
        let mut s = self.slot.lock().unwrap_or_else(PoisonError::into_inner);
        if s.down {
            return Err(HardwareError::Disconnected {
                reason: format!("{}: input device gone", self.config.device.display()),
            });
        }
        Ok(s.pending.take(&self.config, self.clock.now()))
    }
}

impl Drop for EvdevMouse {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(r) = self.reader.take() {
            let _ = r.join();
        }
    }
}

/// `event`'s kernel time on `clock`: now less its age.
fn on_clock(event: &evdev::InputEvent, clock: &dyn Clock) -> Timestamp {
    let age = SystemTime::now()
        .duration_since(event.timestamp())
        .unwrap_or(Duration::ZERO);
    Timestamp::from_duration(clock.now().since_epoch().saturating_sub(age))
}

/// The reader thread: decode, sum, and on a failure close the device, reopen it
/// every [`REOPEN`], logging the outage once when it starts and once when it ends.
fn read(dev: Device, path: &Path, slot: &Mutex<Slot>, stop: &AtomicBool, clock: &dyn Clock) {
    let mut device = Some(dev);
    let mut decoder = Decoder::new();
    let mut failures = 0u64;
    while !stop.load(Ordering::Relaxed) {
        let Some(dev) = device.as_mut() else {
            std::thread::sleep(REOPEN);
            failures += 1;
            if let Ok(d) = open(path) {
                info!(
                    "floor mouse {}: back after {failures} failed reads",
                    path.display()
                );
                device = Some(d);
                failures = 0;
                decoder = Decoder::new();
                slot.lock().unwrap_or_else(PoisonError::into_inner).down = false;
            }
            continue;
        };
        let failed = match dev.fetch_events() {
            Ok(events) => {
                let mut s = slot.lock().unwrap_or_else(PoisonError::into_inner);
                for e in events {
                    let at = on_clock(&e, clock);
                    let raw = InputEvent {
                        time_us: 0,
                        kind: e.event_type().0,
                        code: e.code(),
                        value: e.value(),
                    };
                    if let Some(r) = decoder.push(raw) {
                        s.pending.add(r, at);
                    }
                }
                None
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                std::thread::sleep(POLL);
                None
            }
            Err(e) => Some(e),
        };
        if let Some(e) = failed {
            warn!(
                "floor mouse {}: {e}; reopening every {} s",
                path.display(),
                REOPEN.as_secs()
            );
            device = None;
            failures = 1;
            slot.lock().unwrap_or_else(PoisonError::into_inner).down = true;
        }
    }
}
