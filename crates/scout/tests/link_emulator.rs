//! The real serial link against the emulated Scout on a pseudo-terminal.

use kinematics::{AccelerationLimits, Twist};
use std::io::{Read, Write};
use std::sync::Arc;
use std::time::{Duration, Instant};

use field::Pose2;
use hardware::{DriveBase, HardwareError, MonotonicClock, RangeSensors, SonarRange};
use scout::codec::{Command, CommandType, Decoder, Reply, Sm16};
use scout::emulator::{Emulator, EmulatorConfig, Fault};
use scout::{ScoutConfig, ScoutLink, WheelOrder};

/// Generous bound for every wait: only reached when something is broken.
const WAIT: Duration = Duration::from_secs(3);

struct Rig {
    _dir: tempfile::TempDir,
    emu: Emulator,
    link: ScoutLink,
}

fn rig_with(emu_cfg: EmulatorConfig, cfg: ScoutConfig) -> Rig {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout");
    let emu = Emulator::start(emu_cfg, &path).unwrap();
    let link =
        ScoutLink::serial(path.to_string_lossy(), cfg, Arc::new(MonotonicClock::new())).unwrap();
    Rig {
        _dir: dir,
        emu,
        link,
    }
}

fn test_config() -> ScoutConfig {
    ScoutConfig {
        // Loaded CI machines: a lost reply costs 200 ms, not a flaky failure.
        reply_timeout_ms: 200,
        state_max_age_ms: 0,
        ..ScoutConfig::default()
    }
}

fn rig() -> Rig {
    rig_with(EmulatorConfig::default(), test_config())
}

#[test]
fn connect_sets_the_robot_timeout() {
    let mut r = rig();
    r.link.connect().unwrap();
    assert!(r.link.is_connected());
    assert_eq!(
        r.emu.with_robot(|s| s.command_timeout()),
        Some(Duration::from_secs(1))
    );
    assert_eq!(r.link.stats().connects, 1);
}

#[test]
fn wheel_command_in_tenth_inches_matches_u_omega() {
    let mut r = rig();
    r.link.set_velocity(Twist::new(0.254, 0.5)).unwrap();
    // v_r = 0.254 + 0.5·0.34/2 = 0.339 m/s = 133.46 → 133; v_l = 0.169 m/s = 66.54 → 67.
    let vm = r.emu.with_robot(|s| s.last_vm()).unwrap();
    assert_eq!(vm.map(Sm16::get), [133, 67, 0]);
    // Faster than the 1 m/s limit: scaled together, curvature kept.
    r.link.set_velocity(Twist::new(2.0, 0.0)).unwrap();
    let vm = r.emu.with_robot(|s| s.last_vm()).unwrap();
    assert_eq!(vm.map(Sm16::get), [394, 394, 0], "1 m/s = 393.7 → 394");
    // NaN never reaches the wire.
    let e = r.link.set_velocity(Twist::new(f64::NAN, 0.0));
    assert!(matches!(e, Err(HardwareError::NonFinite { .. })));
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::Vm)), 2);
}

#[test]
fn odometry_follows_the_robot_and_can_be_redefined() {
    let mut r = rig();
    r.link.set_velocity(Twist::new(0.3, 0.4)).unwrap();
    assert!(r.emu.wait_until(WAIT, |s| s.pose().position.x > 0.15));
    r.link.stop().unwrap();
    assert!(r.emu.wait_until(WAIT, |s| s.is_stopped()));
    let truth = r.emu.with_robot(|s| s.pose());
    let odo = r.link.odometry().unwrap();
    // Quantization: 1/10 inch and 1/10 degree, rounded.
    assert!((odo.pose.position.x - truth.position.x).abs() <= 0.00128);
    assert!((odo.pose.position.y - truth.position.y).abs() <= 0.00128);
    assert!((odo.pose.heading() - truth.heading()).abs() <= 0.0009);
    assert!(odo.pose.heading() > 0.0, "ω > 0 turns counter-clockwise");
    assert!(odo.pose.position.y > 0.0, "a left turn ends up to the left");
    assert_eq!(odo.wheels.left_mps, 0.0);

    r.link
        .set_odometry(Pose2::from_xy_heading(-1.0, 0.5, 3.0))
        .unwrap();
    let odo = r.link.odometry().unwrap();
    assert!((odo.pose.position.x + 1.0).abs() <= 0.00128);
    assert!((odo.pose.position.y - 0.5).abs() <= 0.00128);
    assert!((odo.pose.heading() - 3.0).abs() <= 0.0009);
    r.link.zero_odometry().unwrap();
    assert!(r.link.odometry().unwrap().pose.position.x.abs() < 1e-12);
}

#[test]
fn wheel_speeds_are_reported_while_driving() {
    let mut r = rig();
    let v = Twist::new(0.2, -0.5);
    r.link.set_velocity(v).unwrap();
    // Commanded 0.115 / 0.285 m/s, sent as 45 / 112 tenths of an inch per second.
    assert!(r.emu.wait_until(WAIT, |s| s.wheels() == s.commanded()));
    let odo = r.link.odometry().unwrap();
    // (u, ω) travel in 1/10 inch/s and 1/10 °/s, so a few mm/s of rounding.
    assert!((odo.wheels.right_mps - 0.115).abs() < 0.003, "{odo:?}");
    assert!((odo.wheels.left_mps - 0.285).abs() < 0.003, "{odo:?}");
}

#[test]
fn swapped_wheel_order_setting_decides_the_turn_direction() {
    let left_turn = Twist::new(0.0, 1.0);
    let both_swapped = EmulatorConfig {
        wheel_order: WheelOrder::LeftRight,
        ..EmulatorConfig::default()
    };
    let cfg = ScoutConfig {
        wheel_order: WheelOrder::LeftRight,
        ..test_config()
    };
    let mut r = rig_with(both_swapped, cfg);
    r.link.set_velocity(left_turn).unwrap();
    assert!(r.emu.wait_until(WAIT, |s| s.pose().heading() > 0.2));

    // A link configured for the other order turns this robot the wrong way.
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            wheel_order: WheelOrder::LeftRight,
            ..test_config()
        },
    );
    r.link.set_velocity(left_turn).unwrap();
    assert!(r.emu.wait_until(WAIT, |s| s.pose().heading() < -0.2));
}

#[test]
fn sonars_and_bumpers() {
    let mut r = rig();
    r.emu.with_robot(|s| {
        s.place(Pose2::from_xy_heading(0.5, 0.0, 0.0));
        s.set_bumpers(0b101);
    });
    let sample = r.link.ranges().unwrap();
    let echo = |i: usize| match sample.sonars[i] {
        SonarRange::Echo(m) => m,
        SonarRange::NoEcho => panic!("sonar {i}: no echo"),
    };
    // Arena ±2.0 × ±1.5 m, sonar faces 0.2 m from the centre, whole inches (±12.7 mm).
    assert!((echo(0) - 1.3).abs() <= 0.0128, "front {}", echo(0));
    assert!((echo(4) - 1.3).abs() <= 0.0128, "left {}", echo(4));
    assert!((echo(8) - 2.3).abs() <= 0.0128, "back {}", echo(8));
    assert!((echo(12) - 1.3).abs() <= 0.0128, "right {}", echo(12));
    assert!(sample.bumpers.is_pressed(0) && sample.bumpers.is_pressed(2));
    assert!(!sample.bumpers.is_pressed(1));
}

#[test]
fn a_nak_is_resent_and_a_persistent_nak_is_an_error() {
    let mut r = rig();
    r.link.connect().unwrap();
    r.emu.inject(Fault::Nak(1));
    r.link.stop().unwrap();
    assert_eq!(r.link.stats().naks, 1);
    assert_eq!(r.link.stats().resends, 1);

    r.emu.inject(Fault::Nak(3));
    let e = r.link.stop().unwrap_err();
    assert!(
        matches!(
            e,
            HardwareError::Rejected {
                operation: "ST",
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(r.link.stats().naks, 4);
    // The link keeps working afterwards.
    r.link.stop().unwrap();
}

#[test]
fn acceleration_limit_reaches_the_robot() {
    let mut r = rig();
    r.link
        .set_acceleration_limits(AccelerationLimits {
            linear_mps2: 0.508,
            angular_radps2: 100.0,
        })
        .unwrap();
    assert!((r.emu.with_robot(|s| s.wheel_accel_mps2()) - 0.508).abs() < 1e-12);
    assert!(
        r.link
            .set_acceleration_limits(AccelerationLimits {
                linear_mps2: 0.0,
                angular_radps2: 100.0,
            })
            .is_err()
    );
    assert!(
        r.link
            .set_acceleration_limits(AccelerationLimits {
                linear_mps2: f64::INFINITY,
                angular_radps2: f64::INFINITY,
            })
            .is_err()
    );
}

#[test]
fn garbage_on_the_line_is_skipped() {
    let mut r = rig();
    r.link.connect().unwrap();
    // Starts, stray trailers and a start with a plausible length.
    let garbage = vec![0x01, 0x5C, 0xFF, 0x01, 0x30, 0x00, 0x07, 0x5C, 0x00, 0x01];
    r.emu.inject(Fault::Garbage(garbage.clone()));
    let odo = r.link.odometry().unwrap();
    assert!(odo.pose.position.x.abs() < 1e-12);
    assert!(r.link.stats().skipped_bytes >= garbage.len() as u64);
    assert_eq!(r.link.stats().resends, 0, "no resend needed");
}

#[test]
fn a_lost_reply_is_resent() {
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            reply_timeout_ms: 50,
            ..test_config()
        },
    );
    r.link.connect().unwrap();
    r.emu.inject(Fault::DropReply(1));
    r.link.stop().unwrap();
    let st = r.link.stats();
    assert_eq!((st.timeouts, st.resends), (1, 1));
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::St)), 2);
}

#[test]
fn robot_side_naks_malformed_commands_and_survives_host_garbage() {
    let r = rig();
    let mut port = serialport::new(r.emu.link_path().to_string_lossy(), 38_400)
        .timeout(Duration::from_millis(50))
        .open()
        .unwrap();
    let mut wire = vec![0x5C, 0x01, 0x01, 0x00, 0x99];
    // VM with a 5-byte payload: well framed, malformed.
    wire.extend(
        scout::codec::Packet::new(5, vec![1, 2, 3, 4, 5])
            .encode()
            .unwrap(),
    );
    wire.extend(Command::Gs.to_packet().encode().unwrap());
    port.write_all(&wire).unwrap();
    let mut d = Decoder::new();
    let mut replies = Vec::new();
    let deadline = Instant::now() + WAIT;
    let mut buf = [0u8; 128];
    while replies.len() < 2 && Instant::now() < deadline {
        if let Ok(n) = port.read(&mut buf) {
            d.push(&buf[..n]);
        }
        while let Some(p) = d.next_packet() {
            replies.push(Reply::from_packet(&p).unwrap());
        }
    }
    assert_eq!(replies.len(), 2, "{replies:?}");
    assert_eq!(replies[0], Reply::Nak { rejected: 5 });
    assert!(matches!(
        replies[1],
        Reply::State {
            answers: CommandType::Gs,
            ..
        }
    ));
}

#[test]
fn cable_pulled_mid_packet_stops_the_robot_and_the_link_recovers() {
    let mut r = rig();
    r.link.set_velocity(Twist::new(0.2, 0.0)).unwrap();
    assert!(r.emu.wait_until(WAIT, |s| s.wheels().left_mps > 0.19));

    r.emu.inject(Fault::PullCableMidReply);
    let pulled = Instant::now();
    let e = r.link.odometry().unwrap_err();
    assert!(matches!(e, HardwareError::Disconnected { .. }), "{e}");
    assert!(e.is_transient());
    assert!(!r.emu.is_plugged());
    // While unplugged every call fails fast, and the robot is not commanded.
    assert!(r.link.stop().is_err());

    // The Scout's own CONF_TM watchdog (1 s) stops the wheels.
    assert!(r.emu.wait_until(WAIT, |s| s.is_stopped()));
    let stopped_after = pulled.elapsed();
    assert!(
        stopped_after >= Duration::from_millis(800),
        "{stopped_after:?}"
    );
    assert_eq!(r.emu.with_robot(|s| s.watchdog_stops()), 1);

    r.emu.plug_cable().unwrap();
    r.link.set_velocity(Twist::new(0.2, 0.0)).unwrap();
    assert!(r.emu.wait_until(WAIT, |s| s.wheels().left_mps > 0.19));
    let st = r.link.stats();
    assert_eq!(st.connects, 2, "{st:?}");
    assert!(st.disconnects >= 1);
    assert_eq!(
        r.emu.with_robot(|s| s.received(CommandType::ConfTm)),
        2,
        "CONF_TM again on reconnect"
    );
}

#[test]
fn limp_powers_the_motors_down() {
    let mut r = rig();
    r.link.limp().unwrap();
    assert!(r.emu.with_robot(|s| s.is_limp()));
    let st = r.link.send(&Command::Gs).unwrap();
    assert_eq!(st.motor_status & scout::emulator::MOTORS_ON, 0);
}
