//! Per-robot settings of the Scout backend.

use kinematics::DiffDrive;
use std::time::Duration;

use hardware::HardwareError;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::WheelOrder;

/// A setting that cannot work; names the field.
#[derive(Debug, Error)]
#[error("scout config: {field} = {value}: {why}")]
pub struct ConfigError {
    /// The offending field.
    pub field: &'static str,
    /// Its value, as text.
    pub value: String,
    /// What is wrong with it.
    pub why: &'static str,
}

/// Settings of one Scout and its link, loadable from TOML.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScoutConfig {
    /// Distance between the wheels' contact points, metres.
    pub track_width_m: f64,
    /// Which wheel VM's first argument drives.
    pub wheel_order: WheelOrder,
    /// Wheel speed limit; faster commands are scaled down keeping the curvature.
    pub max_wheel_speed_mps: f64,
    /// The robot's own command timeout (CONF_TM), whole seconds: with no command
    /// for this long the Scout stops by itself.
    pub robot_timeout_s: u8,
    /// How long to wait for one reply before resending.
    pub reply_timeout_ms: u64,
    /// Resends of an idempotent command after a timeout, a garbled reply or a NAK.
    pub retries: u32,
    /// Reconnection attempts within one call once the link is lost.
    pub reconnect_attempts: u32,
    /// A state packet younger than this answers sensor reads without a new GS.
    pub state_max_age_ms: u64,
}

impl Default for ScoutConfig {
    fn default() -> Self {
        Self {
            track_width_m: 0.34,
            wheel_order: WheelOrder::RightLeft,
            max_wheel_speed_mps: 1.0,
            robot_timeout_s: 1,
            reply_timeout_ms: 60,
            retries: 2,
            reconnect_attempts: 1,
            state_max_age_ms: 20,
        }
    }
}

impl ScoutConfig {
    /// Parses TOML and validates.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the bad field (or `toml` for a syntax error).
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let cfg: Self = toml::from_str(text).map_err(|e| ConfigError {
            field: "toml",
            value: e.to_string(),
            why: "not a valid scout config",
        })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field, value: String, why| Err(ConfigError { field, value, why });
        if DiffDrive::new(self.track_width_m).is_err() {
            return bad(
                "track_width_m",
                self.track_width_m.to_string(),
                "must be in (0, 10] m",
            );
        }
        if !(self.max_wheel_speed_mps.is_finite()
            && self.max_wheel_speed_mps > 0.0
            && self.max_wheel_speed_mps <= 80.0)
        {
            return bad(
                "max_wheel_speed_mps",
                self.max_wheel_speed_mps.to_string(),
                "must be in (0, 80] m/s (the VM range is ±83 m/s)",
            );
        }
        if self.robot_timeout_s == 0 {
            return bad("robot_timeout_s", "0".into(), "must be at least 1 s");
        }
        if !(1..=10_000).contains(&self.reply_timeout_ms) {
            return bad(
                "reply_timeout_ms",
                self.reply_timeout_ms.to_string(),
                "must be in 1..=10000",
            );
        }
        if self.retries > 10 {
            return bad("retries", self.retries.to_string(), "at most 10");
        }
        if self.reconnect_attempts > 10 {
            return bad(
                "reconnect_attempts",
                self.reconnect_attempts.to_string(),
                "at most 10",
            );
        }
        Ok(())
    }

    /// The wheel geometry.
    ///
    /// # Errors
    /// For an invalid track width (as [`Self::validate`]).
    pub fn geometry(&self) -> Result<DiffDrive, HardwareError> {
        Ok(DiffDrive::new(self.track_width_m)?)
    }

    /// [`Self::reply_timeout_ms`] as a duration.
    #[must_use]
    pub const fn reply_timeout(&self) -> Duration {
        Duration::from_millis(self.reply_timeout_ms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_toml_overrides() {
        ScoutConfig::default().validate().unwrap();
        let c =
            ScoutConfig::from_toml("wheel_order = \"left_right\"\ntrack_width_m = 0.36").unwrap();
        assert_eq!(c.wheel_order, WheelOrder::LeftRight);
        assert!((c.track_width_m - 0.36).abs() < 1e-12);
        assert_eq!(c.retries, 2);
    }

    #[test]
    fn bad_values_name_the_field() {
        let e = ScoutConfig::from_toml("track_width_m = -1.0").unwrap_err();
        assert_eq!(e.field, "track_width_m");
        let e = ScoutConfig::from_toml("robot_timeout_s = 0").unwrap_err();
        assert_eq!(e.field, "robot_timeout_s");
        let e = ScoutConfig::from_toml("wheel_base = 0.3").unwrap_err();
        assert_eq!(e.field, "toml");
        assert!(e.value.contains("wheel_base"));
    }
}
