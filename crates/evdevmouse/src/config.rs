//! The mouse's settings: which device, its resolution, how it is mounted.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// Metres per inch.
const INCH_M: f64 = 0.0254;

/// Settings of the floor mouse (table `[mouse]`, docs/robot.md "Halt: the floor mouse").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MouseConfig {
    /// The input device (`/dev/input/by-id/*-event-mouse` names it stably).
    /// Default: `/dev/input/event0`.
    pub device: PathBuf,
    /// Counts per inch over this floor (calibrate with a measured push:
    /// [`calibrate_cpi`]; ASSUMPTION until then: 800, a common optical mouse).
    /// Default: 800.
    pub cpi: f64,
    /// Direction of the mouse's front (away from its cable end) in the robot
    /// frame, rad, in [−2π, 2π] (one turn either way: an angle in degrees is
    /// refused). Default: 0 (along the driving direction).
    pub mount_rad: f64,
    /// Where the sensor sits under the robot, robot frame x, m. Default: 0.
    pub x_m: f64,
    /// The same, y, m. Default: 0.
    pub y_m: f64,
}

impl Default for MouseConfig {
    fn default() -> Self {
        Self {
            device: PathBuf::from("/dev/input/event0"),
            cpi: 800.0,
            mount_rad: 0.0,
            x_m: 0.0,
            y_m: 0.0,
        }
    }
}

/// A setting out of range, or a push that cannot calibrate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mouse.{name} = {value}: {reason}")]
pub struct MouseConfigError {
    /// The setting.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong.
    pub reason: &'static str,
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), MouseConfigError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(MouseConfigError {
            name,
            value,
            reason,
        })
    }
}

impl MouseConfig {
    /// Checks: CPI in [50, 50 000], a mount angle within one turn either way, the sensor within
    /// 0.5 m of the robot centre.
    ///
    /// # Errors
    /// The first setting out of range.
    pub fn validate(self) -> Result<Self, MouseConfigError> {
        check(
            "cpi",
            self.cpi,
            (50.0..=50_000.0).contains(&self.cpi),
            "must be in [50, 50000]",
        )?;
        check(
            "mount_rad",
            self.mount_rad,
            self.mount_rad.abs() <= std::f64::consts::TAU,
            "must be in [-2π, 2π] rad (one turn either way; degrees are refused)",
        )?;
        check(
            "x_m",
            self.x_m,
            self.x_m.abs() <= 0.5,
            "must be in [-0.5, 0.5] m",
        )?;
        check(
            "y_m",
            self.y_m,
            self.y_m.abs() <= 0.5,
            "must be in [-0.5, 0.5] m",
        )?;
        Ok(self)
    }

    /// The robot's motion over the floor, robot frame (dx, dy) in metres, for
    /// `x` counts to the mouse's right and `y` towards its back: the mouse moves
    /// with the robot, so its front is −y and its left is −x.
    #[must_use]
    pub fn to_robot_m(&self, x: i64, y: i64) -> (f64, f64) {
        let m = INCH_M / self.cpi;
        let (front, left) = (-(y as f64) * m, -(x as f64) * m);
        let (s, c) = self.mount_rad.sin_cos();
        (front * c - left * s, front * s + left * c)
    }

    /// The inverse of [`Self::to_robot_m`], not rounded: the counts (x, y) a
    /// mouse of `cpi` counts per inch makes when the robot moves (dx, dy)
    /// metres over the floor, robot frame (the simulated robot's mouse).
    #[must_use]
    pub fn to_counts(&self, dx_m: f64, dy_m: f64, cpi: f64) -> (f64, f64) {
        let counts_per_m = cpi / INCH_M;
        let (s, c) = self.mount_rad.sin_cos();
        let (front, left) = (dx_m * c + dy_m * s, -dx_m * s + dy_m * c);
        (-left * counts_per_m, -front * counts_per_m)
    }
}

/// The CPI from a measured push: the robot pushed `pushed_m` along a straight
/// line (a tape measure, the field lines) while the mouse counted (`x`, `y`).
///
/// # Errors
/// A push shorter than 0.2 m (too short to measure to 1 %), or a count that
/// gives a CPI outside [50, 50 000].
pub fn calibrate_cpi(x: i64, y: i64, pushed_m: f64) -> Result<f64, MouseConfigError> {
    check(
        "pushed_m",
        pushed_m,
        (0.2..=100.0).contains(&pushed_m),
        "push at least 0.2 m, at most 100 m",
    )?;
    let counts = (x as f64).hypot(y as f64);
    let cpi = counts / (pushed_m / INCH_M);
    check(
        "cpi",
        cpi,
        (50.0..=50_000.0).contains(&cpi),
        "the push gives a CPI outside [50, 50000]: is the mouse on the floor?",
    )?;
    Ok(cpi)
}
