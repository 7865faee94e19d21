//! The report's Halt micro-agent's sensor: an optical mouse looking at the floor
//! ("used to read the device psaux, where an optical mouse was connected. The
//! mouse used to detect whether the robot was in motion or not"), as a
//! [`hardware::MotionSensor`].
//!
//! - [`InputEvent`]: the kernel's `struct input_event`, 24 bytes on 64-bit
//!   Linux — what `/dev/input/eventN` reads and what a recording holds.
//! - [`Decoder`]: `REL_X`/`REL_Y` counts per `SYN_REPORT`; a report cut by
//!   `SYN_DROPPED` is dropped whole.
//! - [`MouseConfig`]: device, CPI ([`calibrate_cpi`] from a measured push),
//!   mounting; counts → metres in the robot frame.
//! - [`ReplayMouse`]: a recording played on a clock.
//! - `EvdevMouse` (feature `evdev`): the live device, read by a thread, each
//!   report on the backend's clock by the kernel's time stamp.
//!
//! The fusion with odometry (still, slip, push, lift) is crate `halt`.

mod config;
mod decoder;
#[cfg(feature = "evdev")]
mod device;
mod event;
mod motion;
mod replay;

pub use config::{MouseConfig, MouseConfigError, calibrate_cpi};
pub use decoder::{Decoder, Report};
#[cfg(feature = "evdev")]
pub use device::{EvdevMouse, MouseError};
pub use event::{
    EV_KEY, EV_REL, EV_SYN, EVENT_BYTES, InputEvent, REL_X, REL_Y, SYN_DROPPED, SYN_REPORT,
    decode_all,
};
pub use motion::Pending;
pub use replay::ReplayMouse;
