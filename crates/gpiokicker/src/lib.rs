//! The kicker's electro-pneumatic valve on a Linux GPIO line (the report's
//! `Kicker` micro-agent: "sends open and close signals to the electronics of
//! the kicker electro-pneumatic valve").
//!
//! - [`Valve`]: the pulse's timing on explicit instants over any [`ValveLine`];
//!   closed at start, at the end of each pulse, on [`Valve::close`] and when
//!   dropped (the drop guard: exit, an error or a panic unwinding through its
//!   owner all close it).
//! - [`GpioKicker`]: a [`hardware::Kicker`] whose thread owns the valve, so a
//!   pulse lasts its length whatever the control loop's pace; a failing line
//!   is closed again every 100 ms and reopened every second, the outage logged
//!   once when it starts and once when it ends.
//! - The line on the GPIO character device (`gpiocdev`) behind the `gpio`
//!   feature ([`GpioKicker::open`]); without it the crate builds and is tested
//!   over fake lines ([`GpioKicker::with_opener`]).
//!
//! Wiring, and what to change for another drive (parallel port, serial relay):
//! docs/robot.md "The kicker valve".

mod config;
#[cfg(feature = "gpio")]
mod device;
mod kicker;
mod valve;

pub use config::{ActiveLevel, ConfigError, GpioKickerConfig, MAX_PULSE_MS, MAX_RECHARGE_MS};
#[cfg(feature = "gpio")]
pub use device::GpioLine;
pub use kicker::{GpioKicker, KickerError, LineOpener};
pub use valve::{FireError, LineError, Valve, ValveLine};
