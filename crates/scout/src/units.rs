//! The one place where the robot's units meet SI: 1/10 inch, 1/10 degree,
//! whole-inch sonar bytes, and the order of the wheels in VM.

use kinematics::{DiffDrive, Twist, WheelSpeeds};
use std::f64::consts::PI;

use field::{Odometry, Pose2};
use hardware::{Bumpers, HardwareError, SonarRange};
use serde::{Deserialize, Serialize};

use crate::codec::command::HEADING_TICKS;
use crate::codec::state::SONAR_NO_ECHO;
use crate::codec::{Command, RawState, Sm16};

/// One tenth of an inch, metres (exact by definition of the inch).
pub const TENTH_INCH_M: f64 = 0.00254;
/// One inch, metres.
pub const INCH_M: f64 = 0.0254;
/// One tenth of a degree, radians.
pub const TENTH_DEGREE_RAD: f64 = PI / 1800.0;

/// Nclient.h's `ROTATION_CONSTANT` for the Scout and Super Scout: inches of
/// wheel travel per degree of turn, i.e. half the track width per radian × π/180.
pub const ROTATION_CONSTANT_IN_PER_DEG: f64 = 0.118_597;

/// The track width that `ROTATION_CONSTANT` implies, 2 × 0.118597 in/° ×
/// 180/π × 0.0254 m/in = 0.34519 m, rounded to 0.1 mm.
pub const NCLIENT_TRACK_WIDTH_M: f64 = 0.3452;

/// Which wheel VM's first argument drives, and which of the state packet's
/// two velocity words is which. Nomadic's `Nclient.h` (`scout_vm`, and
/// `STATE_VEL_RIGHT`/`STATE_VEL_LEFT`) says right first; CARMEN's Scout
/// driver sends left first. A per-robot setting, [`WheelOrder::RightLeft`] by
/// default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WheelOrder {
    /// VM(right, left, 0).
    #[default]
    RightLeft,
    /// VM(left, right, 0).
    LeftRight,
}

/// `value / unit` rounded to the nearest integer, if finite and within ±32767.
#[must_use]
pub fn quantize(value: f64, unit: f64) -> Option<Sm16> {
    let ticks = (value / unit).round();
    if ticks.is_finite() && ticks.abs() <= f64::from(Sm16::MAX) {
        // In range and integral: the cast is exact.
        Sm16::new(ticks as i64).ok()
    } else {
        None
    }
}

/// [`quantize`] with a typed error for a command argument.
///
/// # Errors
/// [`HardwareError::NonFinite`] or [`HardwareError::OutOfRange`].
pub fn quantize_arg(quantity: &'static str, value: f64, unit: f64) -> Result<Sm16, HardwareError> {
    HardwareError::check_finite(quantity, value)?;
    quantize(value, unit).ok_or(HardwareError::OutOfRange {
        quantity,
        value,
        min: -f64::from(Sm16::MAX) * unit,
        max: f64::from(Sm16::MAX) * unit,
    })
}

/// A raw value times its unit.
#[must_use]
pub fn si(raw: Sm16, unit: f64) -> f64 {
    f64::from(raw.get()) * unit
}

/// A sonar byte as a range.
#[must_use]
pub fn sonar_range(byte: u8) -> SonarRange {
    if byte == SONAR_NO_ECHO {
        SonarRange::NoEcho
    } else {
        SonarRange::Echo(f64::from(byte) * INCH_M)
    }
}

/// A range as a sonar byte (whole inches, saturating below [`SONAR_NO_ECHO`]).
#[must_use]
pub fn sonar_byte(range: SonarRange) -> u8 {
    match range {
        SonarRange::NoEcho => SONAR_NO_ECHO,
        SonarRange::Echo(m) if m.is_finite() => {
            // Clamped into 0..=254 first, so the cast is exact.
            (m / INCH_M)
                .round()
                .clamp(0.0, f64::from(SONAR_NO_ECHO - 1)) as u8
        }
        SonarRange::Echo(_) => SONAR_NO_ECHO,
    }
}

/// The VM command for `wheels`, scaled down together (same curvature) if either
/// exceeds `max_wheel_speed_mps`.
///
/// # Errors
/// [`HardwareError::NonFinite`] for NaN/infinite speeds.
pub fn vm_command(
    wheels: WheelSpeeds,
    order: WheelOrder,
    max_wheel_speed_mps: f64,
) -> Result<Command, HardwareError> {
    let w = wheels.validate()?;
    let peak = w.left_mps.abs().max(w.right_mps.abs());
    let scale = if peak > max_wheel_speed_mps {
        max_wheel_speed_mps / peak
    } else {
        1.0
    };
    let left = quantize_arg("left wheel speed (m/s)", w.left_mps * scale, TENTH_INCH_M)?;
    let right = quantize_arg("right wheel speed (m/s)", w.right_mps * scale, TENTH_INCH_M)?;
    Ok(Command::Vm(match order {
        WheelOrder::RightLeft => [right, left, Sm16::ZERO],
        WheelOrder::LeftRight => [left, right, Sm16::ZERO],
    }))
}

/// A heading as DA's steering argument: 1/10 degree in `0..3600`, the range
/// the Scout reports and the Scout programs send.
///
/// # Errors
/// [`HardwareError::NonFinite`] for a NaN or infinite heading.
pub fn heading_ticks(heading_rad: f64) -> Result<Sm16, HardwareError> {
    HardwareError::check_finite("odometry heading (rad)", heading_rad)?;
    let ticks = heading_rad.rem_euclid(2.0 * PI) / TENTH_DEGREE_RAD;
    // In [0, 3600] after rem_euclid; 3600 (a rounding up) is 0.
    let t = (ticks.round() as i64).rem_euclid(i64::from(HEADING_TICKS));
    Sm16::new(t).map_err(|_| HardwareError::OutOfRange {
        quantity: "odometry heading (rad)",
        value: heading_rad,
        min: 0.0,
        max: 2.0 * PI,
    })
}

/// Two wheel-ordered words (VM's first two arguments, or the state packet's
/// velocity words) as wheel speeds.
#[must_use]
pub fn vm_wheels(args: [Sm16; 3], order: WheelOrder) -> WheelSpeeds {
    let (a, b) = (si(args[0], TENTH_INCH_M), si(args[1], TENTH_INCH_M));
    match order {
        WheelOrder::RightLeft => WheelSpeeds {
            right_mps: a,
            left_mps: b,
        },
        WheelOrder::LeftRight => WheelSpeeds {
            left_mps: a,
            right_mps: b,
        },
    }
}

/// A state packet in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScoutState {
    /// Odometry pose (see [`hardware::OdometrySample`] for the frame).
    pub pose: Pose2<Odometry>,
    /// Body velocity (u, ω) derived from the wheel speeds and the geometry.
    pub velocity: Twist,
    /// Wheel speeds, as the robot reports them.
    pub wheels: WheelSpeeds,
    /// Sonar ranges, sonar 0 first.
    pub sonars: [SonarRange; 16],
    /// Bumper switches.
    pub bumpers: Bumpers,
    /// Compass heading, radians.
    pub compass_rad: f64,
    /// Motor status bits, as sent.
    pub motor_status: u8,
    /// Controller clock, its own ticks.
    pub controller_clock: u32,
    /// Raw CPU and motor battery voltages.
    pub voltages_raw: [u8; 2],
}

impl ScoutState {
    /// Converts a state packet; its velocity words are the wheel speeds in
    /// `order`.
    #[must_use]
    pub fn from_raw(raw: &RawState, geometry: DiffDrive, order: WheelOrder) -> Self {
        let wheels = vm_wheels([raw.vel_right, raw.vel_left, Sm16::ZERO], order);
        Self {
            pose: Pose2::from_xy_heading(
                si(raw.x, TENTH_INCH_M),
                si(raw.y, TENTH_INCH_M),
                si(raw.steering, TENTH_DEGREE_RAD),
            ),
            velocity: geometry.twist(wheels).unwrap_or(Twist::ZERO),
            wheels,
            sonars: raw.sonars_in.map(sonar_range),
            bumpers: Bumpers {
                pressed: u32::from_le_bytes([raw.bumpers[0], raw.bumpers[1], raw.bumpers[2], 0]),
            },
            compass_rad: si(raw.compass, TENTH_DEGREE_RAD),
            motor_status: raw.motor_status,
            controller_clock: raw.clock,
            voltages_raw: [raw.voltage_cpu, raw.voltage_motors],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn vm_order_and_units() {
        let w = WheelSpeeds {
            left_mps: 0.254,
            right_mps: -0.0254,
        };
        let Command::Vm(rl) = vm_command(w, WheelOrder::RightLeft, 1.0).unwrap() else {
            panic!("not VM")
        };
        assert_eq!(rl.map(Sm16::get), [-10, 100, 0]);
        let Command::Vm(lr) = vm_command(w, WheelOrder::LeftRight, 1.0).unwrap() else {
            panic!("not VM")
        };
        assert_eq!(lr.map(Sm16::get), [100, -10, 0]);
        let back = vm_wheels(lr, WheelOrder::LeftRight);
        assert_abs_diff_eq!(back.left_mps, 0.254, epsilon = 1e-12);
        assert_abs_diff_eq!(back.right_mps, -0.0254, epsilon = 1e-12);
    }

    #[test]
    fn over_speed_keeps_the_curvature_and_nan_is_refused() {
        let w = WheelSpeeds {
            left_mps: 1.0,
            right_mps: 2.0,
        };
        let Command::Vm(a) = vm_command(w, WheelOrder::RightLeft, 0.508).unwrap() else {
            panic!("not VM")
        };
        assert_eq!(a.map(Sm16::get), [200, 100, 0]);
        let nan = WheelSpeeds {
            left_mps: f64::NAN,
            right_mps: 0.0,
        };
        assert!(matches!(
            vm_command(nan, WheelOrder::RightLeft, 1.0),
            Err(HardwareError::NonFinite { .. })
        ));
        assert!(
            quantize_arg("x (m)", 100.0, TENTH_INCH_M).is_err(),
            "±83 m range"
        );
    }

    #[test]
    fn sonar_bytes() {
        assert_eq!(sonar_range(255), SonarRange::NoEcho);
        assert_eq!(sonar_range(10), SonarRange::Echo(0.254));
        assert_eq!(sonar_byte(SonarRange::Echo(0.254)), 10);
        assert_eq!(sonar_byte(SonarRange::Echo(100.0)), 254);
        assert_eq!(sonar_byte(SonarRange::Echo(-1.0)), 0);
        assert_eq!(sonar_byte(SonarRange::Echo(f64::NAN)), 255);
    }

    #[test]
    fn state_to_si() {
        let raw = RawState {
            x: Sm16::new(1000).unwrap(),
            y: Sm16::new(-500).unwrap(),
            steering: Sm16::new(2700).unwrap(),
            vel_right: Sm16::new(100).unwrap(),
            vel_left: Sm16::new(-50).unwrap(),
            bumpers: [0, 1, 0],
            ..RawState::default()
        };
        let g = DiffDrive::new(0.34).unwrap();
        let s = ScoutState::from_raw(&raw, g, WheelOrder::RightLeft);
        assert_abs_diff_eq!(s.pose.position.x, 2.54, epsilon = 1e-12);
        assert_abs_diff_eq!(s.pose.position.y, -1.27, epsilon = 1e-12);
        assert_abs_diff_eq!(s.pose.heading(), -PI / 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(s.wheels.right_mps, 0.254, epsilon = 1e-12);
        assert_abs_diff_eq!(s.wheels.left_mps, -0.127, epsilon = 1e-12);
        assert_abs_diff_eq!(s.velocity.linear_mps, 0.0635, epsilon = 1e-12);
        assert_abs_diff_eq!(s.velocity.angular_radps, 0.381 / 0.34, epsilon = 1e-12);
        assert!(s.bumpers.is_pressed(8));
        let swapped = ScoutState::from_raw(&raw, g, WheelOrder::LeftRight);
        assert_abs_diff_eq!(swapped.wheels.left_mps, 0.254, epsilon = 1e-12);
    }

    #[test]
    fn track_width_is_nclients_rotation_constant() {
        let derived = 2.0 * ROTATION_CONSTANT_IN_PER_DEG * (180.0 / PI) * INCH_M;
        assert_abs_diff_eq!(derived, NCLIENT_TRACK_WIDTH_M, epsilon = 5e-5);
    }

    #[test]
    fn da_headings_are_in_0_to_3599() {
        assert_eq!(heading_ticks(0.0).unwrap().get(), 0);
        assert_eq!(heading_ticks(-PI / 2.0).unwrap().get(), 2700);
        assert_eq!(heading_ticks(PI).unwrap().get(), 1800);
        assert_eq!(heading_ticks(-1e-9).unwrap().get(), 0, "rounds to 3600 = 0");
        assert_eq!(heading_ticks(7.0 * PI).unwrap().get(), 1800);
        assert!(heading_ticks(f64::NAN).is_err());
        for i in -2000..2000 {
            let t = heading_ticks(f64::from(i) * 0.01).unwrap().get();
            assert!((0..3600).contains(&t), "{i}: {t}");
        }
    }
}
