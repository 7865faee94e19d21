//! The one place where the robot's units meet SI: 1/10 inch, 1/10 degree,
//! whole-inch sonar bytes, and the order of the wheels in VM.

use kinematics::{DiffDrive, Twist, WheelSpeeds};
use std::f64::consts::PI;

use field::{Pose2, World};
use hardware::{Bumpers, HardwareError, SonarRange};
use serde::{Deserialize, Serialize};

use crate::codec::state::SONAR_NO_ECHO;
use crate::codec::{Command, RawState, Sm16};

/// One tenth of an inch, metres (exact by definition of the inch).
pub const TENTH_INCH_M: f64 = 0.00254;
/// One inch, metres.
pub const INCH_M: f64 = 0.0254;
/// One tenth of a degree, radians.
pub const TENTH_DEGREE_RAD: f64 = PI / 1800.0;

/// Which wheel VM's first argument drives. Sources disagree, so it is a
/// per-robot setting; [`WheelOrder::RightLeft`] is the documented default.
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

/// The wheel speeds VM arguments ask for (the robot's reading of them).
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
    pub pose: Pose2<World>,
    /// Body velocity (u, ω).
    pub velocity: Twist,
    /// Wheel speeds derived from (u, ω) and the geometry.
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
    /// Converts a state packet.
    #[must_use]
    pub fn from_raw(raw: &RawState, geometry: DiffDrive) -> Self {
        let velocity = Twist::new(
            si(raw.translational_velocity, TENTH_INCH_M),
            si(raw.steering_velocity, TENTH_DEGREE_RAD),
        );
        Self {
            pose: Pose2::from_xy_heading(
                si(raw.x, TENTH_INCH_M),
                si(raw.y, TENTH_INCH_M),
                si(raw.steering, TENTH_DEGREE_RAD),
            ),
            velocity,
            wheels: geometry.wheel_speeds(velocity).unwrap_or(WheelSpeeds::ZERO),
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
            translational_velocity: Sm16::new(100).unwrap(),
            steering_velocity: Sm16::new(-900).unwrap(),
            bumpers: [0, 1, 0],
            ..RawState::default()
        };
        let s = ScoutState::from_raw(&raw, DiffDrive::new(0.34).unwrap());
        assert_abs_diff_eq!(s.pose.position.x, 2.54, epsilon = 1e-12);
        assert_abs_diff_eq!(s.pose.position.y, -1.27, epsilon = 1e-12);
        assert_abs_diff_eq!(s.pose.heading(), -PI / 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(s.velocity.angular_radps, -PI / 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(s.wheels.right_mps, 0.254 - 0.17 * PI / 2.0, epsilon = 1e-12);
        assert!(s.bumpers.is_pressed(8));
    }
}
