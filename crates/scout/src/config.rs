//! Per-robot settings of the Scout backend.

use kinematics::DiffDrive;
use std::time::Duration;

use hardware::HardwareError;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::WheelOrder;
use crate::codec::Command;
use crate::codec::command::{SONAR_ORDER_END, SONAR_ORDER_SLOTS};
use crate::units::NCLIENT_TRACK_WIDTH_M;

/// How far the robot may drive on at full speed after its host died, before
/// its own command timeout (CONF_TM) stops it: `robot_timeout_s` ×
/// `max_wheel_speed_mps` is at most this (2 s at the default 1 m/s; 255 s
/// was accepted). Two metres keep a keeper whose host died in its own half:
/// it stands within 1 m of its goal line and the half is 5 m deep (the
/// 2003 field, 10 × 5 m). The Scout's braking adds its own distance.
pub const MAX_BLIND_TRAVEL_M: f64 = 2.0;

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
    /// Distance between the wheels' contact points, metres. Default: 0.3452
    /// (what `Nclient.h`'s `ROTATION_CONSTANT` implies).
    pub track_width_m: f64,
    /// Which wheel VM's first argument (and the state's first velocity word) is.
    /// Default: `right_left`.
    pub wheel_order: WheelOrder,
    /// Wheel speed limit; faster commands are scaled down keeping the curvature. Default: 1.0.
    pub max_wheel_speed_mps: f64,
    /// The robot's own command timeout (CONF_TM), whole seconds: with no command
    /// for this long the Scout stops by itself. Default: 1.
    pub robot_timeout_s: u8,
    /// How long to wait for one reply (Ndirect: 1 s). Default: 1000.
    pub reply_timeout_ms: u64,
    /// Resends of a query (GS, GET_*) after a timeout, a garbled reply or a
    /// NAK. Motion and configuration commands are never resent. Default: 0.
    pub query_retries: u32,
    /// Least time between two attempts to open the port and configure the
    /// robot, so a dead or refusing robot is tried a few times a second at most. Default: 500.
    pub reconnect_interval_ms: u64,
    /// With the port open but nothing heard on it (no reply, no NAK, no stray
    /// packet) for this long, ms, the port is closed and reopened (at most one
    /// attempt per `reconnect_interval_ms`): a USB-serial adapter that wedged,
    /// or a robot whose controller restarted, leaves a line that stays silent
    /// while it is open. In [100, 60000]. Default: 3000 (three of Ndirect's
    /// one-second reply waits).
    pub silent_reopen_ms: u64,
    /// A state packet younger than this answers sensor reads without a new GS. Default: 20.
    pub state_max_age_ms: u64,
    /// Sonar firing interval sent with CONF_SN at every connect, in 4 ms units. Default: 15.
    pub sonar_rate_4ms: u8,
    /// Sonar firing order sent with CONF_SN (indices 0–15, each at most once).
    /// Default: `[0,8,4,12,2,10,6,14,1,9,5,13,3,11,7,15]`.
    pub sonar_order: Vec<u8>,
}

/// The default firing order: each sonar is followed by the one opposite, so
/// consecutive pings point away from each other (less cross-talk).
const SONAR_ORDER: [u8; 16] = [0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15];

impl Default for ScoutConfig {
    fn default() -> Self {
        Self {
            track_width_m: NCLIENT_TRACK_WIDTH_M,
            wheel_order: WheelOrder::RightLeft,
            max_wheel_speed_mps: 1.0,
            robot_timeout_s: 1,
            reply_timeout_ms: 1000,
            query_retries: 0,
            reconnect_interval_ms: 500,
            silent_reopen_ms: 3000,
            state_max_age_ms: 20,
            sonar_rate_4ms: 15,
            sonar_order: SONAR_ORDER.to_vec(),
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
            return bad(
                "robot_timeout_s",
                "0".into(),
                "must be at least 1 s (0 would switch the robot's own stop off)",
            );
        }
        if f64::from(self.robot_timeout_s) * self.max_wheel_speed_mps > MAX_BLIND_TRAVEL_M {
            return bad(
                "robot_timeout_s",
                self.robot_timeout_s.to_string(),
                "times max_wheel_speed_mps must be at most 2 m: how far the robot may drive on after its host died (docs/robot.md)",
            );
        }
        if !(1..=10_000).contains(&self.reply_timeout_ms) {
            return bad(
                "reply_timeout_ms",
                self.reply_timeout_ms.to_string(),
                "must be in 1..=10000",
            );
        }
        if self.query_retries > 10 {
            return bad(
                "query_retries",
                self.query_retries.to_string(),
                "must be in 0..=10",
            );
        }
        if !(200..=60_000).contains(&self.reconnect_interval_ms) {
            return bad(
                "reconnect_interval_ms",
                self.reconnect_interval_ms.to_string(),
                "must be in 200..=60000 (at most 5 attempts a second)",
            );
        }
        if !(100..=60_000).contains(&self.silent_reopen_ms) {
            return bad(
                "silent_reopen_ms",
                self.silent_reopen_ms.to_string(),
                "must be in 100..=60000",
            );
        }
        if self.state_max_age_ms > 10_000 {
            return bad(
                "state_max_age_ms",
                self.state_max_age_ms.to_string(),
                "must be in 0..=10000",
            );
        }
        if self.sonar_rate_4ms == 0 {
            return bad("sonar_rate_4ms", "0".into(), "must be at least 1 (4 ms)");
        }
        let mut seen = [false; SONAR_ORDER_SLOTS];
        for &i in &self.sonar_order {
            match seen.get_mut(usize::from(i)) {
                Some(s) if !*s => *s = true,
                _ => {
                    return bad(
                        "sonar_order",
                        format!("{:?}", self.sonar_order),
                        "sonar indices 0..=15, each at most once",
                    );
                }
            }
        }
        Ok(())
    }

    /// The CONF_SN command for the sonar settings.
    #[must_use]
    pub fn conf_sn(&self) -> Command {
        let mut order = [SONAR_ORDER_END; SONAR_ORDER_SLOTS];
        for (slot, &i) in order.iter_mut().zip(&self.sonar_order) {
            *slot = i;
        }
        Command::ConfSn {
            rate_4ms: self.sonar_rate_4ms,
            order,
        }
    }

    /// [`Self::reconnect_interval_ms`] as a duration.
    #[must_use]
    pub const fn reconnect_interval(&self) -> Duration {
        Duration::from_millis(self.reconnect_interval_ms)
    }

    /// The wheel geometry.
    ///
    /// # Errors
    /// For an invalid track width (as [`Self::validate`]).
    pub fn geometry(&self) -> Result<DiffDrive, HardwareError> {
        Ok(DiffDrive::new(self.track_width_m)?)
    }

    /// [`Self::silent_reopen_ms`] as a duration.
    #[must_use]
    pub const fn silent_reopen(&self) -> Duration {
        Duration::from_millis(self.silent_reopen_ms)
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
        assert_eq!(c.query_retries, 0);
        assert_eq!(c.reply_timeout_ms, 1000, "Ndirect's NORMAL_TIMEOUT");
    }

    #[test]
    fn conf_sn_ends_the_order_list() {
        let c = ScoutConfig {
            sonar_order: vec![3, 4],
            ..ScoutConfig::default()
        };
        let Command::ConfSn { rate_4ms, order } = c.conf_sn() else {
            panic!("not CONF_SN")
        };
        assert_eq!(rate_4ms, 15);
        assert_eq!(order[..3], [3, 4, SONAR_ORDER_END]);
    }

    #[test]
    fn bad_values_name_the_field() {
        let e = ScoutConfig::from_toml("track_width_m = -1.0").unwrap_err();
        assert_eq!(e.field, "track_width_m");
        let e = ScoutConfig::from_toml("robot_timeout_s = 0").unwrap_err();
        assert_eq!(e.field, "robot_timeout_s");
        // 255 s was accepted: that long driving on after the host died.
        for text in [
            "robot_timeout_s = 3",
            "robot_timeout_s = 255",
            "robot_timeout_s = 1\nmax_wheel_speed_mps = 2.5",
        ] {
            let e = ScoutConfig::from_toml(text).unwrap_err();
            assert_eq!(e.field, "robot_timeout_s", "{text}");
        }
        assert!(ScoutConfig::from_toml("robot_timeout_s = 2").is_ok());
        let e = ScoutConfig::from_toml("sonar_order = [1, 1]").unwrap_err();
        assert_eq!(e.field, "sonar_order");
        let e = ScoutConfig::from_toml("sonar_order = [16]").unwrap_err();
        assert_eq!(e.field, "sonar_order");
        let e = ScoutConfig::from_toml("reconnect_interval_ms = 10").unwrap_err();
        assert_eq!(e.field, "reconnect_interval_ms");
        let e = ScoutConfig::from_toml("wheel_base = 0.3").unwrap_err();
        assert_eq!(e.field, "toml");
        assert!(e.value.contains("wheel_base"));
    }
}
