//! Camera controls: exposure, gain and white balance, as V4L2 names them, set
//! from the configuration when the device opens ([`CameraSettings`]).

use serde::{Deserialize, Serialize};

use crate::servo::ServoConfig;

/// A control the settings or the servo set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Control {
    /// Automatic exposure: V4L2's menu, 1 = manual, 3 = aperture priority
    /// (the usual automatic mode of UVC cameras).
    AutoExposure,
    /// Exposure time, in 100 µs.
    ExposureAbsolute,
    /// Analogue gain, device units.
    Gain,
    /// Automatic white balance, 0 or 1.
    AutoWhiteBalance,
    /// White balance as a colour temperature, kelvin.
    WhiteBalanceTemperature,
    /// Red channel balance, device units.
    RedBalance,
    /// Blue channel balance, device units.
    BlueBalance,
}

impl Control {
    /// The V4L2 control id (`linux/v4l2-controls.h`: user class base
    /// 0x00980900, camera class base 0x009a0900).
    #[must_use]
    pub const fn v4l2_id(self) -> u32 {
        match self {
            Self::AutoExposure => 0x009a_0901,
            Self::ExposureAbsolute => 0x009a_0902,
            Self::Gain => 0x0098_0913,
            Self::AutoWhiteBalance => 0x0098_090c,
            Self::WhiteBalanceTemperature => 0x0098_091a,
            Self::RedBalance => 0x0098_090e,
            Self::BlueBalance => 0x0098_090f,
        }
    }

    /// The name in logs.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::AutoExposure => "exposure_auto",
            Self::ExposureAbsolute => "exposure_absolute",
            Self::Gain => "gain",
            Self::AutoWhiteBalance => "white_balance_temperature_auto",
            Self::WhiteBalanceTemperature => "white_balance_temperature",
            Self::RedBalance => "red_balance",
            Self::BlueBalance => "blue_balance",
        }
    }
}

/// What a device says of one of its controls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ControlRange {
    /// Least value.
    pub min: i64,
    /// Greatest value.
    pub max: i64,
    /// Step between values (at least 1).
    pub step: i64,
    /// The value now.
    pub value: i64,
}

impl ControlRange {
    /// `v` clamped into the range and onto its steps.
    #[must_use]
    pub fn clamp(&self, v: i64) -> i64 {
        let step = self.step.max(1);
        let v = v.clamp(self.min, self.max);
        (self.min + (v - self.min) / step * step).clamp(self.min, self.max)
    }
}

/// Exposure, gain and white balance from the configuration (any left out is
/// left as the device has it), and the optional servo.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSettings {
    /// Exposure time, in 100 µs (the device's automatic exposure is turned
    /// off); none: the device's. Default: none.
    pub exposure_100us: Option<i64>,
    /// Gain, device units; none: the device's. Default: none.
    pub gain: Option<i64>,
    /// White balance as a colour temperature, kelvin (automatic white balance
    /// is turned off); none: the device's. Default: none.
    pub white_balance_k: Option<i64>,
    /// Red balance, device units (automatic white balance off); none: the
    /// device's. Default: none.
    pub red_balance: Option<i64>,
    /// Blue balance, device units; none: the device's. Default: none.
    pub blue_balance: Option<i64>,
    /// Hold a white reference at a level by exposure, gain and the red and
    /// blue balance; none: controls stay as set. Default: none.
    pub servo: Option<ServoConfig>,
}

/// A setting out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("camera setting {name} = {value}: {reason}")]
pub struct SettingsError {
    /// The setting.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong.
    pub reason: &'static str,
}

impl CameraSettings {
    /// Checks every value.
    ///
    /// # Errors
    /// The first setting out of range, by name.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let check = |name, v: Option<i64>, lo: i64, hi: i64, reason| match v {
            Some(v) if !(lo..=hi).contains(&v) => Err(SettingsError {
                name,
                value: v as f64,
                reason,
            }),
            _ => Ok(()),
        };
        check(
            "exposure_100us",
            self.exposure_100us,
            1,
            100_000,
            "must be 1–100000 (100 µs to 10 s)",
        )?;
        check("gain", self.gain, 0, 1_000_000, "must not be negative")?;
        check(
            "white_balance_k",
            self.white_balance_k,
            1000,
            20_000,
            "must be 1000–20000 K",
        )?;
        check(
            "red_balance",
            self.red_balance,
            0,
            1_000_000,
            "must not be negative",
        )?;
        check(
            "blue_balance",
            self.blue_balance,
            0,
            1_000_000,
            "must not be negative",
        )?;
        match &self.servo {
            Some(s) => s.validate(),
            None => Ok(()),
        }
    }

    /// The controls to set at open, in order (automatic modes off first).
    #[must_use]
    pub fn controls(&self) -> Vec<(Control, i64)> {
        let mut out = Vec::new();
        if let Some(e) = self.exposure_100us {
            out.push((Control::AutoExposure, 1));
            out.push((Control::ExposureAbsolute, e));
        }
        if let Some(g) = self.gain {
            out.push((Control::Gain, g));
        }
        if self.white_balance_k.is_some()
            || self.red_balance.is_some()
            || self.blue_balance.is_some()
        {
            out.push((Control::AutoWhiteBalance, 0));
        }
        if let Some(k) = self.white_balance_k {
            out.push((Control::WhiteBalanceTemperature, k));
        }
        if let Some(r) = self.red_balance {
            out.push((Control::RedBalance, r));
        }
        if let Some(b) = self.blue_balance {
            out.push((Control::BlueBalance, b));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_give_their_controls_automatic_modes_first_and_reject_bad_values() {
        let s = CameraSettings {
            exposure_100us: Some(80),
            red_balance: Some(130),
            ..CameraSettings::default()
        };
        assert_eq!(
            s.controls(),
            vec![
                (Control::AutoExposure, 1),
                (Control::ExposureAbsolute, 80),
                (Control::AutoWhiteBalance, 0),
                (Control::RedBalance, 130)
            ]
        );
        assert!(s.validate().is_ok());
        let bad = CameraSettings {
            exposure_100us: Some(0),
            ..CameraSettings::default()
        };
        assert_eq!(bad.validate().unwrap_err().name, "exposure_100us");
        let r = ControlRange {
            min: 3,
            max: 2047,
            step: 2,
            value: 100,
        };
        assert_eq!(r.clamp(10), 9);
        assert_eq!(r.clamp(1), 3);
        assert_eq!(r.clamp(1 << 40), 2047);
        let text = "exposure_100us = 80\n[servo]\nreference = \"lines\"\n";
        let parsed: CameraSettings = toml::from_str(text).unwrap();
        assert!(parsed.servo.is_some());
        assert!(toml::from_str::<CameraSettings>("exposure = 3").is_err());
    }
}
