//! Linux V4L2 cameras as [`hardware::Camera`]s.
//!
//! - [`convert`]: YUYV and MJPEG buffers to RGB (always built, tested on
//!   committed sample buffers).
//! - [`CaptureCamera`]: a capture thread per device: frames stamped at capture
//!   (the driver's monotonic timestamp when it gives one), the newest frame
//!   wins, named device errors, reopened when the device comes back. It runs
//!   over any [`Device`]; tests use a scripted one.
//! - `V4l2Device` (feature `v4l2`): the real device through the `v4l` crate.
//!   That crate generates its kernel bindings with bindgen at build time, so
//!   the feature needs libclang; without it the workspace builds on a bare
//!   toolchain. Why this crate: docs/robot.md, "Cameras".
//! - [`controls`]: exposure, gain and white balance from the configuration
//!   ([`CameraSettings`]), set whenever the device opens;
//!   [`servo`]: holding a white reference (the robot's marking or the field
//!   lines) at a level, every few frames.

mod capture;
pub mod controls;
pub mod convert;
#[cfg(feature = "v4l2")]
mod device;
pub mod servo;

pub use capture::{CaptureCamera, Device, DeviceError, RawFrame, StreamFormat};
pub use controls::{CameraSettings, Control, ControlRange, SettingsError};
pub use convert::{ConvertError, PixelFormat};
#[cfg(feature = "v4l2")]
pub use device::V4l2Device;

/// Whether this build has the real V4L2 device (the `v4l2` feature).
pub const HAS_V4L2: bool = cfg!(feature = "v4l2");
