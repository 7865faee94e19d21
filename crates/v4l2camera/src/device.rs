//! The V4L2 device, through the `v4l` crate (memory-mapped streaming).

use std::io::ErrorKind;
use std::time::Duration;

use rustix::time::{ClockId, clock_gettime};
use v4l::buffer::{Flags, Type};
use v4l::capability::Flags as Caps;
use v4l::control::Value;
use v4l::io::mmap::Stream;
use v4l::io::traits::CaptureStream;
use v4l::video::Capture;
use v4l::{Device as V4lDevice, Format, FourCC};

use crate::capture::{Device, DeviceError, RawFrame, StreamFormat};
use crate::controls::{Control, ControlRange};

/// Buffers the driver fills in turn: enough to never wait on us, few enough
/// that the newest frame is at most this many frames old.
const BUFFERS: u32 = 3;

/// A V4L2 capture device at `path`, streaming `format` at `width` × `height`.
pub struct V4l2Device {
    path: String,
    want: StreamFormat,
    timeout: Duration,
    stream: Option<Stream<'static>>,
    /// The open device, for its controls.
    device: Option<V4lDevice>,
}

impl V4l2Device {
    /// The device at `path`; `timeout` bounds each wait for a buffer.
    #[must_use]
    pub fn new(path: impl Into<String>, want: StreamFormat, timeout: Duration) -> Self {
        Self {
            path: path.into(),
            want,
            timeout,
            stream: None,
            device: None,
        }
    }

    fn gone(&self, e: &std::io::Error) -> DeviceError {
        DeviceError::Gone {
            path: self.path.clone(),
            why: e.to_string(),
        }
    }
}

fn fourcc_text(f: FourCC) -> String {
    f.str()
        .map_or_else(|_| format!("{:?}", f.repr), str::to_owned)
}

impl Device for V4l2Device {
    fn open(&mut self) -> Result<StreamFormat, DeviceError> {
        self.stream = None;
        self.device = None;
        let path = self.path.clone();
        let dev = V4lDevice::with_path(&path).map_err(|e| match e.kind() {
            ErrorKind::NotFound => DeviceError::NoSuchDevice { path: path.clone() },
            _ => DeviceError::NotACaptureDevice {
                path: path.clone(),
                why: e.to_string(),
            },
        })?;
        let caps = dev
            .query_caps()
            .map_err(|e| DeviceError::NotACaptureDevice {
                path: path.clone(),
                why: format!("not a V4L2 device: {e}"),
            })?;
        if !caps.capabilities.contains(Caps::VIDEO_CAPTURE) {
            return Err(DeviceError::NotACaptureDevice {
                path,
                why: format!("{} ({}) has no video capture", caps.card, caps.driver),
            });
        }
        let wanted = FourCC::new(&self.want.format.fourcc());
        let got: Format = dev
            .set_format(&Format::new(self.want.width, self.want.height, wanted))
            .map_err(|e| self.gone(&e))?;
        if got.fourcc != wanted {
            return Err(DeviceError::FormatUnsupported {
                path,
                wanted: fourcc_text(wanted),
                got: fourcc_text(got.fourcc),
            });
        }
        if (got.width, got.height) != (self.want.width, self.want.height) {
            return Err(DeviceError::SizeUnsupported {
                path,
                wanted_w: self.want.width,
                wanted_h: self.want.height,
                got_w: got.width,
                got_h: got.height,
            });
        }
        let mut stream =
            Stream::with_buffers(&dev, Type::VideoCapture, BUFFERS).map_err(|e| self.gone(&e))?;
        stream.set_timeout(self.timeout);
        self.stream = Some(stream);
        self.device = Some(dev);
        Ok(self.want)
    }

    fn capture(&mut self, frame: &mut dyn FnMut(RawFrame<'_>)) -> Result<(), DeviceError> {
        let path = self.path.clone();
        let timeout = self.timeout;
        let Some(stream) = self.stream.as_mut() else {
            return Err(DeviceError::Gone {
                path,
                why: "not open".into(),
            });
        };
        match CaptureStream::next(stream) {
            Ok((data, meta)) => {
                let used = (meta.bytesused as usize).min(data.len());
                let age = meta
                    .flags
                    .contains(Flags::TIMESTAMP_MONOTONIC)
                    .then(|| driver_age(meta.timestamp.sec, meta.timestamp.usec))
                    .flatten();
                frame(RawFrame {
                    data: &data[..used],
                    age,
                });
                Ok(())
            }
            Err(e) if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock => {
                Err(DeviceError::Timeout {
                    path,
                    after: timeout,
                })
            }
            Err(e) => Err(DeviceError::Gone {
                path,
                why: e.to_string(),
            }),
        }
    }

    fn close(&mut self) {
        self.stream = None;
        self.device = None;
    }

    fn control(&mut self, control: Control) -> Result<ControlRange, DeviceError> {
        let unsupported = || DeviceError::ControlUnsupported {
            path: self.path.clone(),
            control: control.name(),
        };
        let dev = self.device.as_ref().ok_or_else(unsupported)?;
        let id = control.v4l2_id();
        let described = dev
            .query_controls()
            .map_err(|_| unsupported())?
            .into_iter()
            .find(|d| d.id == id)
            .ok_or_else(unsupported)?;
        let value = match dev.control(id).map_err(|_| unsupported())?.value {
            Value::Integer(v) => v,
            Value::Boolean(b) => i64::from(b),
            _ => return Err(unsupported()),
        };
        Ok(ControlRange {
            min: described.minimum,
            max: described.maximum,
            step: i64::try_from(described.step).unwrap_or(1).max(1),
            value,
        })
    }

    fn set_control(&mut self, control: Control, value: i64) -> Result<(), DeviceError> {
        let path = self.path.clone();
        let dev = self
            .device
            .as_ref()
            .ok_or_else(|| DeviceError::ControlUnsupported {
                path: path.clone(),
                control: control.name(),
            })?;
        let id = control.v4l2_id();
        // A boolean control takes a boolean; the rest (integers, menus) an integer.
        let boolean = matches!(control, Control::AutoWhiteBalance);
        let value = if boolean {
            Value::Boolean(value != 0)
        } else {
            Value::Integer(value)
        };
        dev.set_control(v4l::control::Control { id, value })
            .map_err(|e| DeviceError::ControlRefused {
                path,
                control: control.name(),
                why: e.to_string(),
            })
    }
}

/// How long ago a `CLOCK_MONOTONIC` stamp of `sec` s + `usec` µs was, or `None`
/// when it is in the future or not a valid time.
fn driver_age(sec: i64, usec: i64) -> Option<Duration> {
    let now = clock_gettime(ClockId::Monotonic);
    let now_us = i128::from(now.tv_sec) * 1_000_000 + i128::from(now.tv_nsec) / 1000;
    let then_us = i128::from(sec) * 1_000_000 + i128::from(usec);
    let age_us = u64::try_from(now_us - then_us).ok()?;
    Some(Duration::from_micros(age_us))
}
