//! The floor mouse from `[mouse]` (the report's Halt micro-agent): the
//! simulated robot's, a Linux input device (`evdevmouse`, build feature
//! `evdev`) or none; and Halt's comparison with the odometry that the loop runs
//! on every cycle (`gk_still` from the floor; slip, push and lift doubt the
//! odometry, lift tells the tracker a kidnap may be under way).

use std::path::PathBuf;

use evdevmouse::MouseConfig;
use field::{Point2, Robot};
use halt::{Halt, HaltConfig};
use hardware::MotionSensor;
use serde::{Deserialize, Serialize};

use crate::config::ConfigError;

/// Which mouse reads the floor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MouseBackend {
    /// The simulated robot's (`simrobot::SimMouse`; the simulated backend only).
    Sim,
    /// A Linux input device (`evdevmouse::EvdevMouse`; needs the `evdev` build feature).
    Evdev,
    /// No mouse: `gk_still` from the wheels, nothing doubts the odometry.
    None,
}

/// The floor mouse (table `[mouse]`, docs/robot.md "Halt: the floor mouse").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MouseSettings {
    /// Which mouse. Default: `none` (a mouse must be mounted and its CPI
    /// calibrated before the keeper believes it).
    pub backend: MouseBackend,
    /// The input device of `evdev`. Default: `/dev/input/event0`.
    pub device: PathBuf,
    /// Counts per inch over this floor, in [50, 50000]. Default: 800.
    pub cpi: f64,
    /// Direction of the mouse's front in the robot frame, rad. Default: 0.
    pub mount_rad: f64,
    /// Where the sensor sits, robot frame x, m, in [−0.5, 0.5]. Default: 0.
    pub x_m: f64,
    /// The same, y, m. Default: 0.
    pub y_m: f64,
    /// Halt's thresholds (`[mouse.halt]`).
    pub halt: HaltConfig,
}

impl Default for MouseSettings {
    fn default() -> Self {
        let m = MouseConfig::default();
        Self {
            backend: MouseBackend::None,
            device: m.device,
            cpi: m.cpi,
            mount_rad: m.mount_rad,
            x_m: m.x_m,
            y_m: m.y_m,
            halt: HaltConfig::default(),
        }
    }
}

/// A bad `mouse.NAME` setting.
fn invalid(name: &str, value: impl ToString, reason: impl ToString) -> ConfigError {
    crate::config::invalid(&format!("mouse.{name}"), value, reason)
}

impl MouseSettings {
    /// The mouse's own settings.
    #[must_use]
    pub fn sensor(&self) -> MouseConfig {
        MouseConfig {
            device: self.device.clone(),
            cpi: self.cpi,
            mount_rad: self.mount_rad,
            x_m: self.x_m,
            y_m: self.y_m,
        }
    }

    /// Checks the settings for a run on the simulated robot (`simulated`) or a Scout.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad setting.
    pub fn validate(&self, simulated: bool) -> Result<(), ConfigError> {
        self.sensor()
            .validate()
            .map_err(|e| invalid(e.name, e.value, e.reason))?;
        self.halt
            .validate()
            .map_err(|e| invalid(&format!("halt.{}", e.name), e.value, e.reason))?;
        if self.backend == MouseBackend::Sim && !simulated {
            return Err(invalid(
                "backend",
                "sim",
                "a Scout has no simulated mouse: use \"evdev\" or \"none\"",
            ));
        }
        if self.backend == MouseBackend::Evdev && self.device.as_os_str().is_empty() {
            return Err(invalid("device", "\"\"", "must name an input device"));
        }
        Ok(())
    }

    /// Halt's comparison for this mouse.
    ///
    /// # Errors
    /// A bad threshold or mounting (checked by [`Self::validate`] already).
    pub fn halt(&self) -> anyhow::Result<Halt> {
        Ok(Halt::new(
            self.halt,
            Point2::<Robot>::new(self.x_m, self.y_m),
        )?)
    }
}

/// The mouse and Halt's comparison, as the loop holds them.
pub struct FloorMouse {
    /// The sensor.
    pub sensor: Box<dyn MotionSensor>,
    /// The comparison with the odometry.
    pub halt: Halt,
}

/// The mouse of `[mouse]` on the simulated robot `sim` (a Scout has none).
///
/// # Errors
/// A mouse the backend cannot have, a device that cannot be opened, a build
/// without the `evdev` feature for `backend = "evdev"`.
pub fn floor_mouse(
    c: &MouseSettings,
    sim: Option<&simrobot::SimRobot>,
    clock: std::sync::Arc<dyn hardware::Clock>,
) -> anyhow::Result<Option<FloorMouse>> {
    let sensor: Box<dyn MotionSensor> = match (c.backend, sim) {
        (MouseBackend::None, _) => return Ok(None),
        (MouseBackend::Sim, Some(robot)) => Box::new(robot.mouse(c.sensor())?),
        (MouseBackend::Sim, None) => {
            anyhow::bail!("mouse.backend = \"sim\" needs the simulated robot")
        }
        (MouseBackend::Evdev, _) => evdev_mouse(c, clock)?,
    };
    Ok(Some(FloorMouse {
        sensor,
        halt: c.halt()?,
    }))
}

#[cfg(feature = "evdev")]
fn evdev_mouse(
    c: &MouseSettings,
    clock: std::sync::Arc<dyn hardware::Clock>,
) -> anyhow::Result<Box<dyn MotionSensor>> {
    Ok(Box::new(evdevmouse::EvdevMouse::open(c.sensor(), clock)?))
}

#[cfg(not(feature = "evdev"))]
fn evdev_mouse(
    c: &MouseSettings,
    _clock: std::sync::Arc<dyn hardware::Clock>,
) -> anyhow::Result<Box<dyn MotionSensor>> {
    anyhow::bail!(
        "mouse.backend = \"evdev\" ({}): this build has no evdev support; build with `cargo build --release -p goalkeeper --features evdev`",
        c.device.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_named_errors() {
        let c = MouseSettings::default();
        assert!(c.validate(true).is_ok() && c.validate(false).is_ok());
        assert_eq!(c.sensor(), MouseConfig::default());
        let err = |c: MouseSettings, sim| c.validate(sim).unwrap_err().to_string();
        let bad = |f: fn(&mut MouseSettings)| {
            let mut c = MouseSettings::default();
            f(&mut c);
            c
        };
        assert!(err(bad(|c| c.cpi = 1e300), true).contains("mouse.cpi"));
        assert!(err(bad(|c| c.x_m = 0.9), true).contains("mouse.x_m"));
        assert!(err(bad(|c| c.halt.window_s = f64::NAN), true).contains("mouse.halt.window_s"));
        let sim_on_scout = bad(|c| c.backend = MouseBackend::Sim);
        assert!(err(sim_on_scout, false).contains("mouse.backend"));
    }

    #[cfg(not(feature = "evdev"))]
    #[test]
    fn an_evdev_mouse_without_the_feature_says_how_to_build_it() {
        let c = MouseSettings {
            backend: MouseBackend::Evdev,
            ..MouseSettings::default()
        };
        let clock: std::sync::Arc<dyn hardware::Clock> =
            std::sync::Arc::new(hardware::MonotonicClock::new());
        let e = floor_mouse(&c, None, clock).err().unwrap();
        assert!(e.to_string().contains("--features evdev"), "{e}");
    }
}
