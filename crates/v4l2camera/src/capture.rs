//! The capture thread: one per device, the newest frame wins.
//!
//! The thread dequeues a buffer, converts it to RGB and puts it in a one-frame
//! slot, replacing a frame nobody took (the control loop never sees a queue of
//! stale frames; the sequence number shows what it missed). When the device
//! fails or disappears the thread closes it and opens it again every
//! `reconnect`, logging the outage once when it starts and once when it ends.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use hardware::{Camera, CameraFrame, CameraId, Clock, HardwareError, Timestamp};
use image::RgbImage;
use tracing::{info, warn};

use crate::controls::{CameraSettings, Control, ControlRange};
use crate::convert::{ConvertError, PixelFormat, to_rgb};
use crate::servo::{Annulus, Knobs, Servo};

/// What a device failure was.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeviceError {
    /// Nothing at that path.
    #[error("{path}: no such device")]
    NoSuchDevice {
        /// The device path.
        path: String,
    },
    /// The path is no V4L2 video-capture device.
    #[error("{path}: not a video capture device ({why})")]
    NotACaptureDevice {
        /// The device path.
        path: String,
        /// What it is instead, or the OS error.
        why: String,
    },
    /// The device does not offer the pixel format.
    #[error("{path}: pixel format {wanted} not supported (the driver chose {got})")]
    FormatUnsupported {
        /// The device path.
        path: String,
        /// The format asked for (FourCC).
        wanted: String,
        /// The format the driver picked instead.
        got: String,
    },
    /// The device does not offer the frame size.
    #[error("{path}: size {wanted_w}x{wanted_h} not supported (the driver chose {got_w}x{got_h})")]
    SizeUnsupported {
        /// The device path.
        path: String,
        /// Width asked for.
        wanted_w: u32,
        /// Height asked for.
        wanted_h: u32,
        /// Width the driver picked.
        got_w: u32,
        /// Height the driver picked.
        got_h: u32,
    },
    /// No buffer within the device's timeout (the device may still be there).
    #[error("{path}: no frame within {after:?}")]
    Timeout {
        /// The device path.
        path: String,
        /// How long it waited.
        after: Duration,
    },
    /// The device has no such control (or this backend sets none).
    #[error("{path}: no control {control}")]
    ControlUnsupported {
        /// The device path.
        path: String,
        /// The control's name.
        control: &'static str,
    },
    /// The device refused a control's value.
    #[error("{path}: {control} refused: {why}")]
    ControlRefused {
        /// The device path.
        path: String,
        /// The control's name.
        control: &'static str,
        /// The OS error.
        why: String,
    },
    /// The device went away or failed while streaming.
    #[error("{path}: device gone: {why}")]
    Gone {
        /// The device path.
        path: String,
        /// The OS error.
        why: String,
    },
}

/// One dequeued buffer.
#[derive(Debug)]
pub struct RawFrame<'a> {
    /// The bytes the driver filled.
    pub data: &'a [u8],
    /// How long ago the driver stamped the buffer (its timestamp against the
    /// same monotonic clock, now), when it stamps buffers.
    pub age: Option<Duration>,
}

/// What an open stream delivers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StreamFormat {
    /// Pixel format.
    pub format: PixelFormat,
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
}

/// A capture device as the thread uses it (the V4L2 device, or a test double).
pub trait Device: Send + 'static {
    /// Opens the device and starts streaming.
    ///
    /// # Errors
    /// Why it cannot be opened.
    fn open(&mut self) -> Result<StreamFormat, DeviceError>;
    /// Waits for the next buffer (at most the device's own timeout) and hands
    /// it to `frame`.
    ///
    /// # Errors
    /// A timeout, or the device failed ([`DeviceError::Gone`]: it is closed and
    /// will be opened again).
    fn capture(&mut self, frame: &mut dyn FnMut(RawFrame<'_>)) -> Result<(), DeviceError>;
    /// Stops streaming and closes the device.
    fn close(&mut self);
    /// A control's range and value now (the device must be open).
    ///
    /// # Errors
    /// [`DeviceError::ControlUnsupported`] when the device has no such
    /// control (the default: a device without controls).
    fn control(&mut self, control: Control) -> Result<ControlRange, DeviceError> {
        Err(DeviceError::ControlUnsupported {
            path: String::new(),
            control: control.name(),
        })
    }
    /// Sets a control (the device must be open).
    ///
    /// # Errors
    /// No such control, or the device refused the value.
    fn set_control(&mut self, control: Control, value: i64) -> Result<(), DeviceError> {
        let _ = value;
        Err(DeviceError::ControlUnsupported {
            path: String::new(),
            control: control.name(),
        })
    }
}

struct Slot {
    frame: Option<CameraFrame>,
    /// The device's state when no frame is waiting: why it is down.
    down: Option<DeviceError>,
}

struct Shared {
    slot: Mutex<Slot>,
    ready: Condvar,
    stop: AtomicBool,
}

fn lock(m: &Mutex<Slot>) -> MutexGuard<'_, Slot> {
    // Only plain data behind the lock: a panic elsewhere leaves it usable.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A camera whose frames come from a capture thread over a [`Device`].
pub struct CaptureCamera {
    id: CameraId,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl CaptureCamera {
    /// Starts the capture thread for `device`, stamping frames on `clock`;
    /// a failed device is opened again every `reconnect`.
    ///
    /// # Errors
    /// The thread cannot start.
    pub fn spawn(
        device: impl Device,
        id: CameraId,
        clock: Arc<dyn Clock>,
        reconnect: Duration,
    ) -> std::io::Result<Self> {
        Self::spawn_with(
            device,
            id,
            clock,
            reconnect,
            CameraSettings::default(),
            None,
        )
    }

    /// As [`Self::spawn`], setting `settings`' controls every time the device
    /// opens and, with a servo, holding its white reference (the field lines
    /// are sought in `annulus`).
    ///
    /// # Errors
    /// The thread cannot start.
    pub fn spawn_with(
        device: impl Device,
        id: CameraId,
        clock: Arc<dyn Clock>,
        reconnect: Duration,
        settings: CameraSettings,
        annulus: Option<Annulus>,
    ) -> std::io::Result<Self> {
        let shared = Arc::new(Shared {
            slot: Mutex::new(Slot {
                frame: None,
                down: None,
            }),
            ready: Condvar::new(),
            stop: AtomicBool::new(false),
        });
        let thread = {
            let shared = Arc::clone(&shared);
            std::thread::Builder::new()
                .name(format!("camera-{id:?}").to_lowercase())
                .spawn(move || {
                    let setup = Setup { settings, annulus };
                    capture_loop(device, id, &*clock, reconnect, &setup, &shared);
                })?
        };
        Ok(Self {
            id,
            shared,
            thread: Some(thread),
        })
    }
}

impl Drop for CaptureCamera {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Camera for CaptureCamera {
    fn id(&self) -> CameraId {
        self.id
    }

    /// Waits up to `timeout` for a frame newer than the last one; while the
    /// device is down, the wait ends with [`HardwareError::Disconnected`] naming
    /// why (after the whole timeout: a caller retrying at once does not spin).
    fn next_frame(&mut self, timeout: Duration) -> Result<CameraFrame, HardwareError> {
        let slot = lock(&self.shared.slot);
        let (mut slot, _) = self
            .shared
            .ready
            .wait_timeout_while(slot, timeout, |s| s.frame.is_none())
            .unwrap_or_else(PoisonError::into_inner);
        if let Some(f) = slot.frame.take() {
            return Ok(f);
        }
        Err(match &slot.down {
            Some(e) => HardwareError::Disconnected {
                reason: e.to_string(),
            },
            None => HardwareError::Timeout {
                operation: "camera frame",
                after: timeout,
            },
        })
    }
}

fn sleep_unless_stopped(shared: &Shared, d: Duration) {
    let step = Duration::from_millis(20);
    let mut left = d;
    while !left.is_zero() && !shared.stop.load(Ordering::Relaxed) {
        let s = left.min(step);
        std::thread::sleep(s);
        left = left.saturating_sub(s);
    }
}

/// Longest driver age trusted: an older (or future) timestamp is taken as a
/// clock the driver does not share with us, and the frame is stamped on arrival.
const MAX_DRIVER_AGE: Duration = Duration::from_millis(500);

/// What to set when the device opens.
struct Setup {
    settings: CameraSettings,
    annulus: Option<Annulus>,
}

/// Sets `setup`'s controls on the opened `device` (a control it does not have,
/// or a value out of its range, is logged and left or clamped, never fatal)
/// and returns the servo over the controls it has.
fn apply(device: &mut impl Device, id: CameraId, setup: &Setup) -> Option<Servo> {
    for (control, value) in setup.settings.controls() {
        let result = device.control(control).and_then(|range| {
            let v = range.clamp(value);
            if v != value {
                warn!(camera = ?id, "{} = {value} is outside {}–{}: set to {v}", control.name(), range.min, range.max);
            }
            device.set_control(control, v)
        });
        if let Err(e) = result {
            warn!(camera = ?id, "cannot set {} = {value}: {e}", control.name());
        }
    }
    let config = setup.settings.servo?;
    // The servo owns exposure and white balance: the device's automatic modes off.
    let _ = device.set_control(Control::AutoExposure, 1);
    if config.white_balance {
        let _ = device.set_control(Control::AutoWhiteBalance, 0);
    }
    let mut knob = |c: Control| device.control(c).ok();
    let knobs = Knobs {
        exposure: knob(Control::ExposureAbsolute),
        gain: knob(Control::Gain),
        red: knob(Control::RedBalance),
        blue: knob(Control::BlueBalance),
    };
    if knobs.exposure.is_none() && knobs.gain.is_none() {
        warn!(camera = ?id, "the servo has neither exposure nor gain to move: it only balances");
    }
    Some(Servo::new(config, setup.annulus, knobs))
}

fn capture_loop(
    mut device: impl Device,
    id: CameraId,
    clock: &dyn Clock,
    reconnect: Duration,
    setup: &Setup,
    shared: &Shared,
) {
    let mut sequence = 0_u64;
    // Failed opens in the current outage (`None` while streaming).
    let mut outage: Option<u64> = None;
    while !shared.stop.load(Ordering::Relaxed) {
        let format = match device.open() {
            Ok(f) => {
                if let Some(n) = outage.take() {
                    info!(camera = ?id, failed_opens = n, "camera back");
                }
                lock(&shared.slot).down = None;
                f
            }
            Err(e) => {
                let n = outage.get_or_insert(0);
                if *n == 0 {
                    warn!(camera = ?id, "camera down: {e}; retrying every {reconnect:?}");
                }
                *n += 1;
                lock(&shared.slot).down = Some(e);
                sleep_unless_stopped(shared, reconnect);
                continue;
            }
        };
        let mut servo = apply(&mut device, id, setup);
        let mut refused = 0_u64;
        let mut bad_frames = 0_u64;
        while !shared.stop.load(Ordering::Relaxed) {
            let mut converted: Option<Result<(Timestamp, RgbImage), ConvertError>> = None;
            let result = device.capture(&mut |raw| {
                let now = clock.now();
                let stamp = match raw.age {
                    Some(a) if a <= MAX_DRIVER_AGE => {
                        Timestamp::from_duration(now.since_epoch().saturating_sub(a))
                    }
                    _ => now,
                };
                // A fresh image per frame: the previous one may still be in the
                // control loop's hands (frames are shared, never copied).
                let mut rgb = RgbImage::new(format.width, format.height);
                converted = Some(
                    to_rgb(
                        format.format,
                        raw.data,
                        format.width,
                        format.height,
                        &mut rgb,
                    )
                    .map(|()| (stamp, rgb)),
                );
            });
            match (result, converted) {
                (Ok(()), Some(Ok((captured_at, rgb)))) => {
                    for (control, value) in
                        servo.as_mut().map(|s| s.observe(&rgb)).unwrap_or_default()
                    {
                        if let Err(e) = device.set_control(control, value) {
                            if refused == 0 {
                                warn!(camera = ?id, "servo: cannot set {}: {e}", control.name());
                            }
                            refused += 1;
                        }
                    }
                    sequence += 1;
                    let frame = CameraFrame {
                        camera: id,
                        image: Arc::new(rgb),
                        captured_at,
                        sequence,
                    };
                    lock(&shared.slot).frame = Some(frame);
                    shared.ready.notify_all();
                }
                (Ok(()), Some(Err(e))) => {
                    // A corrupt buffer (a torn MJPEG frame): counted as dropped.
                    sequence += 1;
                    if bad_frames == 0 {
                        warn!(camera = ?id, "frame not converted: {e}");
                    }
                    bad_frames += 1;
                }
                (Ok(()), None) | (Err(DeviceError::Timeout { .. }), _) => {}
                (Err(e), _) => {
                    warn!(camera = ?id, "camera failed: {e}; reopening every {reconnect:?}");
                    device.close();
                    lock(&shared.slot).down = Some(e);
                    outage = Some(0);
                    sleep_unless_stopped(shared, reconnect);
                    break;
                }
            }
        }
    }
    device.close();
}
