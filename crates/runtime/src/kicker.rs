//! The kicker valve from `[kicker]`: the simulated robot's, a GPIO line
//! (`gpiokicker`, build feature `gpio`) or none; and the loop's side of it —
//! the valve is closed on every stop (STOP and the referee's other stops, the
//! watchdog, a caught panic, the loop's end), a failing close retried by the
//! next stop and logged once per outage.

use std::path::PathBuf;
use std::time::Duration;

use field::BlindSector;
use gpiokicker::{ActiveLevel, GpioKickerConfig};
use hardware::Kicker;
use serde::{Deserialize, Serialize};
use tracing::{info, warn};

use crate::config::ConfigError;

/// Which kicker drives the kicks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KickerBackend {
    /// The simulated robot's (`simrobot::SimKicker`; the simulated backend only).
    Sim,
    /// The valve on a GPIO line (`gpiokicker`; needs the `gpio` build feature).
    Gpio,
    /// No kicker: kick commands are dropped.
    None,
}

/// The kicker (table `[kicker]`, docs/robot.md "The kicker valve").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KickerConfig {
    /// Which kicker; absent: the backend's own (the simulated robot's on
    /// `backend = "sim"`, none on a Scout). Default: none.
    pub backend: Option<KickerBackend>,
    /// How long a kick opens the valve, ms, in [1, 1000]. Default: 100.
    pub pulse_ms: u64,
    /// The GPIO valve's wait after a pulse before the next kick (its air
    /// refills the cylinder), s, in [0, 60]. The simulated kicker has its own,
    /// `sim.kicker_recharge_s`. Default: 1.0.
    pub recharge_s: f64,
    /// The GPIO character device of the valve's line. Default: `/dev/gpiochip0`.
    pub chip: PathBuf,
    /// The valve's line on that chip, at most 1023 (a robot computer's GPIO
    /// chip has tens of lines, a Raspberry Pi's 54; four digits is a typo). Default: 0.
    pub line: u32,
    /// The level that opens the valve: `high` or `low`. Default: `high`.
    pub active: ActiveLevel,
    /// What the kicker hides from the omni camera (report §4.3.3: "closer
    /// than 0.7 m and right in front"). Default: `field::BlindSector`'s.
    pub blind_sector: BlindSector,
    /// The omni vision never looks into `blind_sector` (no ball, robot or
    /// post found behind the kicker); absent: on a Scout, and on the simulated
    /// robot when its camera has a kicker (`sim.camera.blind_sector`, masked as
    /// that one). Default: absent.
    pub mask_blind_sector: Option<bool>,
}

impl Default for KickerConfig {
    fn default() -> Self {
        let g = GpioKickerConfig::default();
        Self {
            backend: None,
            pulse_ms: g.pulse_ms,
            recharge_s: Duration::from_millis(g.recharge_ms).as_secs_f64(),
            chip: g.chip,
            line: g.line,
            active: g.active,
            blind_sector: BlindSector::default(),
            mask_blind_sector: None,
        }
    }
}

/// The longest recharge time, s.
const MAX_RECHARGE_S: f64 = 60.0;

/// A bad `kicker.NAME` setting.
/// The highest GPIO line offset taken (see [`KickerConfig::line`]).
const MAX_LINE: u32 = 1023;

fn invalid(name: &str, value: impl ToString, reason: impl ToString) -> ConfigError {
    crate::config::invalid(&format!("kicker.{name}"), value, reason)
}

impl KickerConfig {
    /// The kicker a run on the simulated robot (`simulated`) or a Scout uses.
    #[must_use]
    pub fn resolved(&self, simulated: bool) -> KickerBackend {
        self.backend.unwrap_or(if simulated {
            KickerBackend::Sim
        } else {
            KickerBackend::None
        })
    }

    /// The sector the robot's omni vision masks: on a Scout `blind_sector`
    /// unless `mask_blind_sector = false`; on the simulated robot (`simulated`)
    /// the simulated kicker's (`sim_kicker`) unless masking is turned off, or
    /// `blind_sector` when it is turned on without a simulated kicker.
    #[must_use]
    pub fn masked_sector(
        &self,
        simulated: bool,
        sim_kicker: Option<BlindSector>,
    ) -> Option<BlindSector> {
        match (self.mask_blind_sector, simulated) {
            (Some(false), _) => None,
            (None, true) => sim_kicker,
            (Some(true), true) => Some(sim_kicker.unwrap_or(self.blind_sector)),
            (_, false) => Some(self.blind_sector),
        }
    }

    /// The pulse.
    #[must_use]
    pub const fn pulse(&self) -> Duration {
        Duration::from_millis(self.pulse_ms)
    }

    /// Checks the settings for a run on the simulated robot (`simulated`) or a Scout.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad setting.
    pub fn validate(&self, simulated: bool) -> Result<(), ConfigError> {
        if !(1..=gpiokicker::MAX_PULSE_MS).contains(&self.pulse_ms) {
            return Err(invalid(
                "pulse_ms",
                self.pulse_ms,
                "must be in [1, 1000] ms",
            ));
        }
        if !(self.recharge_s.is_finite() && (0.0..=MAX_RECHARGE_S).contains(&self.recharge_s)) {
            return Err(invalid(
                "recharge_s",
                self.recharge_s,
                "must be in [0, 60] s",
            ));
        }
        if self.resolved(simulated) == KickerBackend::Sim && !simulated {
            return Err(invalid(
                "backend",
                "sim",
                "a Scout has no simulated kicker: use \"gpio\" or \"none\"",
            ));
        }
        if self.line > MAX_LINE {
            return Err(invalid("line", self.line, "must be in [0, 1023]"));
        }
        if self.chip.as_os_str().is_empty() {
            return Err(invalid("chip", "\"\"", "must name a GPIO chip"));
        }
        self.blind_sector
            .validate()
            .map_err(|e| invalid(&format!("blind_sector.{}", e.name), e.value, e.reason))?;
        Ok(())
    }

    /// The GPIO valve's settings.
    #[must_use]
    pub fn gpio(&self) -> GpioKickerConfig {
        GpioKickerConfig {
            chip: self.chip.clone(),
            line: self.line,
            active: self.active,
            pulse_ms: self.pulse_ms,
            // Validated to [0, 60] s.
            recharge_ms: (self.recharge_s * 1000.0).round() as u64,
        }
    }
}

/// The valve on the configured GPIO line.
///
/// # Errors
/// The line's named error (chip or line missing, busy, no permission), or a
/// build without the `gpio` feature.
#[cfg(feature = "gpio")]
pub fn gpio_kicker(c: &KickerConfig) -> anyhow::Result<Box<dyn Kicker>> {
    let k = gpiokicker::GpioKicker::open(c.gpio())?;
    Ok(Box::new(k))
}

/// The valve on the configured GPIO line: not in this build.
///
/// # Errors
/// Always: this build has no GPIO support.
#[cfg(not(feature = "gpio"))]
pub fn gpio_kicker(c: &KickerConfig) -> anyhow::Result<Box<dyn Kicker>> {
    anyhow::bail!(
        "kicker.backend = \"gpio\" ({} line {}): this build has no GPIO support; build with `cargo build --release -p goalkeeper --features gpio`",
        c.chip.display(),
        c.line
    )
}

/// Why the loop closes the valve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloseReason {
    /// The referee stopped play (STOP, a restart, the end).
    Referee,
    /// The motor watchdog stopped the motors.
    Watchdog,
    /// A panic was caught.
    Panic,
    /// The loop ends.
    Exit,
}

/// The loop's closing of the valve: every stop closes it; a failing close is
/// logged when it starts failing and when it closes again, with the count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ValveGuard {
    /// Closes that failed since the last one that worked.
    failing: u64,
}

impl ValveGuard {
    /// Closes `kicker`'s valve for `why`; false when there is no kicker.
    pub fn close(&mut self, kicker: Option<&mut Box<dyn Kicker>>, why: CloseReason) -> bool {
        let Some(k) = kicker else {
            return false;
        };
        match k.close() {
            Ok(()) => {
                if self.failing > 0 {
                    info!(
                        failures = self.failing,
                        ?why,
                        "kicker: the valve closes again after failed closes"
                    );
                }
                self.failing = 0;
            }
            Err(e) => {
                if self.failing == 0 {
                    warn!(
                        ?why,
                        "kicker: closing the valve failed: {e} (tried again at every stop; logged once per outage)"
                    );
                }
                self.failing += 1;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_named_errors() {
        let c = KickerConfig::default();
        assert!(c.validate(true).is_ok() && c.validate(false).is_ok());
        assert_eq!(c.resolved(true), KickerBackend::Sim);
        assert_eq!(c.resolved(false), KickerBackend::None);
        assert_eq!(c.gpio(), GpioKickerConfig::default());
        let err = |c: KickerConfig, sim| c.validate(sim).unwrap_err().to_string();
        let bad = |f: fn(&mut KickerConfig)| {
            let mut c = KickerConfig::default();
            f(&mut c);
            c
        };
        assert!(err(bad(|c| c.pulse_ms = 0), true).contains("kicker.pulse_ms"));
        assert!(err(bad(|c| c.pulse_ms = 5000), true).contains("kicker.pulse_ms"));
        assert!(err(bad(|c| c.recharge_s = 1e300), true).contains("kicker.recharge_s"));
        assert!(err(bad(|c| c.recharge_s = f64::NAN), true).contains("kicker.recharge_s"));
        assert!(err(bad(|c| c.recharge_s = -1.0), true).contains("kicker.recharge_s"));
        let sim_on_scout = bad(|c| c.backend = Some(KickerBackend::Sim));
        assert!(err(sim_on_scout, false).contains("kicker.backend"));
        assert!(err(bad(|c| c.chip = PathBuf::new()), true).contains("kicker.chip"));
        let g = bad(|c| c.recharge_s = 0.25).gpio();
        assert_eq!(g.recharge_ms, 250);
        let narrow = bad(|c| c.blind_sector.range_m = -1.0);
        assert!(err(narrow, true).contains("kicker.blind_sector.range_m"));
        // The Scout masks the kicker by default; the simulated robot only the
        // kicker its camera has.
        let sector = BlindSector::default();
        assert_eq!(c.masked_sector(false, None), Some(sector));
        assert_eq!(c.masked_sector(true, None), None);
        let drawn = BlindSector {
            range_m: 0.6,
            ..sector
        };
        assert_eq!(c.masked_sector(true, Some(drawn)), Some(drawn));
        let off = bad(|c| c.mask_blind_sector = Some(false));
        assert_eq!(off.masked_sector(false, None), None);
        assert_eq!(off.masked_sector(true, Some(drawn)), None);
        let on = bad(|c| c.mask_blind_sector = Some(true));
        assert_eq!(on.masked_sector(true, None), Some(sector));
    }

    #[cfg(feature = "gpio")]
    #[test]
    fn a_missing_gpio_chip_is_named() {
        let c = KickerConfig {
            chip: "/nonexistent/gpiochip9".into(),
            ..KickerConfig::default()
        };
        let e = gpio_kicker(&c).err().unwrap().to_string();
        assert!(e.contains("/nonexistent/gpiochip9"), "{e}");
    }

    #[cfg(not(feature = "gpio"))]
    #[test]
    fn a_gpio_kicker_without_the_feature_says_how_to_build_it() {
        let e = gpio_kicker(&KickerConfig::default()).err().unwrap();
        assert!(e.to_string().contains("--features gpio"), "{e}");
    }
}
