//! The GPIO kicker's settings.

use std::path::PathBuf;
use std::time::Duration;

use serde::{Deserialize, Serialize};

/// Which level opens the valve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActiveLevel {
    /// A high line opens the valve (a driver transistor's base on the line).
    #[default]
    High,
    /// A low line opens the valve (an opto-coupler or relay board that pulls in on low).
    Low,
}

/// Settings of a kicker valve on a GPIO line (table `[kicker]`, docs/robot.md
/// "The kicker valve").
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpioKickerConfig {
    /// The GPIO character device. Default: `/dev/gpiochip0`.
    pub chip: PathBuf,
    /// The line's offset on that chip. Default: 0.
    pub line: u32,
    /// Which level opens the valve. Default: `high`.
    pub active: ActiveLevel,
    /// How long a kick opens the valve, ms (the kick's strength). Default: 100.
    pub pulse_ms: u64,
    /// After a pulse, the next kick waits this long (the air bottle refills the
    /// cylinder), ms. Default: 1000.
    pub recharge_ms: u64,
}

impl Default for GpioKickerConfig {
    fn default() -> Self {
        Self {
            chip: PathBuf::from("/dev/gpiochip0"),
            line: 0,
            active: ActiveLevel::High,
            pulse_ms: 100,
            recharge_ms: 1000,
        }
    }
}

/// The longest pulse the valve may be opened for, ms: a Festo valve held open
/// longer only empties the bottle.
pub const MAX_PULSE_MS: u64 = 1000;

/// The longest recharge time, ms.
pub const MAX_RECHARGE_MS: u64 = 60_000;

/// A setting out of range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("kicker.{name} = {value}: {reason}")]
pub struct ConfigError {
    /// The setting.
    pub name: &'static str,
    /// Its value.
    pub value: u64,
    /// What is wrong.
    pub reason: &'static str,
}

impl GpioKickerConfig {
    /// Checks the pulse (1 ms to [`MAX_PULSE_MS`]) and the recharge time (at most [`MAX_RECHARGE_MS`]).
    ///
    /// # Errors
    /// The first setting out of range.
    pub fn validate(self) -> Result<Self, ConfigError> {
        if !(1..=MAX_PULSE_MS).contains(&self.pulse_ms) {
            return Err(ConfigError {
                name: "pulse_ms",
                value: self.pulse_ms,
                reason: "must be in [1, 1000] ms",
            });
        }
        if self.recharge_ms > MAX_RECHARGE_MS {
            return Err(ConfigError {
                name: "recharge_ms",
                value: self.recharge_ms,
                reason: "must be at most 60000 ms",
            });
        }
        Ok(self)
    }

    /// The kick's pulse.
    #[must_use]
    pub const fn pulse(&self) -> Duration {
        Duration::from_millis(self.pulse_ms)
    }

    /// The recharge time.
    #[must_use]
    pub const fn recharge(&self) -> Duration {
        Duration::from_millis(self.recharge_ms)
    }
}
