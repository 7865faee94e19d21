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
        // Shorter than Ndirect's 1 s so fault tests run quickly, long enough for
        // a loaded CI machine (a reply takes ~12 ms at 38 400 baud).
        reply_timeout_ms: 200,
        reconnect_interval_ms: 200,
        state_max_age_ms: 0,
        ..ScoutConfig::default()
    }
}

fn rig() -> Rig {
    rig_with(EmulatorConfig::default(), test_config())
}

#[test]
fn connect_switches_the_sonars_on_and_sets_the_robot_timeout() {
    let mut r = rig();
    r.link.connect().unwrap();
    assert!(r.link.is_connected());
    assert_eq!(
        r.emu.with_robot(|s| s.command_timeout()),
        Some(Duration::from_secs(1))
    );
    assert_eq!(r.emu.with_robot(|s| s.sonars_on()), [true; 16]);
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::ConfSn)), 1);
    assert_eq!(r.emu.with_robot(|s| s.naks_sent()), 0);
    assert_eq!(r.link.stats().connects, 1);
}

#[test]
fn a_refused_connect_is_retried_a_few_times_a_second_at_most() {
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            reconnect_interval_ms: 500,
            ..test_config()
        },
    );
    // The robot refuses everything for a while.
    r.emu.inject(Fault::Nak(1_000_000));
    let started = Instant::now();
    let mut calls = 0u32;
    while started.elapsed() < Duration::from_millis(1200) {
        assert!(r.link.connect().is_err());
        calls += 1;
        std::thread::sleep(Duration::from_millis(1));
    }
    let attempts = r.emu.with_robot(|s| s.received(CommandType::ConfSn));
    // Attempts at 0, 0.5 and 1.0 s (one more on a slow machine is impossible:
    // they are 500 ms apart by construction).
    assert!((2..=3).contains(&attempts), "{attempts} attempts");
    assert_eq!(u64::from(attempts), r.link.stats().connect_attempts);
    assert!(calls > 100, "calls fail fast in between: {calls}");
    assert_eq!(
        r.emu.with_robot(|s| s.received(CommandType::ConfTm)),
        0,
        "CONF_SN refused: no CONF_TM"
    );
}

#[test]
fn the_reply_is_waited_for_up_to_the_reply_timeout() {
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            reply_timeout_ms: 1000,
            ..test_config()
        },
    );
    r.link.connect().unwrap();
    // A slow robot: 300 ms per reply is within Ndirect's one second.
    r.emu.set_reply_delay(Duration::from_millis(300));
    r.link.stop().unwrap();
    assert_eq!(r.link.stats().timeouts, 0);
}

#[test]
fn wheel_command_in_tenth_inches_matches_u_omega() {
    let mut r = rig();
    r.link.set_velocity(Twist::new(0.254, 0.5)).unwrap();
    // Track 0.3452 m: v_r = 0.254 + 0.5·0.1726 = 0.3403 m/s = 133.98 → 134;
    // v_l = 0.1677 m/s = 66.02 → 66 (1/10 inch/s, right wheel first).
    let vm = r.emu.with_robot(|s| s.last_vm()).unwrap();
    assert_eq!(vm.map(Sm16::get), [134, 66, 0]);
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
    // A negative heading goes out as DA in 0–3599 (the emulator NAKs the rest)
    // and comes back normalized.
    r.link
        .set_odometry(Pose2::from_xy_heading(0.0, 0.0, -1.0))
        .unwrap();
    assert_eq!(r.emu.with_robot(|s| s.naks_sent()), 0);
    assert!((r.link.odometry().unwrap().pose.heading() + 1.0).abs() <= 0.0009);
    r.link.zero_odometry().unwrap();
    assert!(r.link.odometry().unwrap().pose.position.x.abs() < 1e-12);
}

#[test]
fn wheel_speeds_are_reported_while_driving() {
    let mut r = rig();
    let v = Twist::new(0.2, -0.5);
    r.link.set_velocity(v).unwrap();
    // Commanded 0.1137 / 0.2863 m/s, sent as 45 / 113 tenths of an inch per second.
    assert!(r.emu.wait_until(WAIT, |s| s.wheels() == s.commanded()));
    let odo = r.link.odometry().unwrap();
    // The state's velocity words are the wheel speeds in 1/10 inch/s: the
    // commanded ticks come back exactly.
    assert!(
        (odo.wheels.right_mps - 45.0 * 0.00254).abs() < 1e-9,
        "{odo:?}"
    );
    assert!(
        (odo.wheels.left_mps - 113.0 * 0.00254).abs() < 1e-9,
        "{odo:?}"
    );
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
fn a_nak_is_an_error_and_only_queries_are_resent() {
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            query_retries: 1,
            ..test_config()
        },
    );
    r.link.connect().unwrap();
    r.emu.inject(Fault::Nak(1));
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
    assert_eq!(r.link.stats().resends, 0, "a stop is never resent");
    // A query may be: the robot state does not change by asking.
    r.emu.inject(Fault::Nak(1));
    r.link.send(&Command::Gs).unwrap();
    assert_eq!((r.link.stats().naks, r.link.stats().resends), (2, 1));
    // The link keeps working afterwards.
    r.link.stop().unwrap();
}

#[test]
fn query_replies_have_their_short_layouts_end_to_end() {
    let mut r = rig();
    r.emu.with_robot(|s| {
        s.place(Pose2::from_xy_heading(
            0.254,
            -0.127,
            -std::f64::consts::FRAC_PI_2,
        ));
        s.set_bumpers(0b10);
    });
    let rc = r.link.send(&Command::GetRc).unwrap();
    assert_eq!(
        rc,
        Reply::Configuration {
            x: Sm16::new(100).unwrap(),
            y: Sm16::new(-50).unwrap(),
            steering: Sm16::new(2700).unwrap(),
            turret: Sm16::ZERO,
        }
    );
    assert!(matches!(
        r.link.send(&Command::GetBp).unwrap(),
        Reply::Bumpers {
            bumpers: [2, 0, 0],
            ..
        }
    ));
    assert!(matches!(
        r.link.send(&Command::GetRv).unwrap(),
        Reply::Velocities(_)
    ));
    let Reply::Sonars { sonars_in, .. } = r.link.send(&Command::GetSn).unwrap() else {
        panic!("not a sonar reply")
    };
    assert!(sonars_in.iter().all(|&b| b < 255), "{sonars_in:?}");
    assert_eq!(r.emu.with_robot(|s| s.naks_sent()), 0);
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
fn a_motion_command_whose_reply_is_lost_is_not_resent() {
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            reply_timeout_ms: 50,
            query_retries: 1,
            ..test_config()
        },
    );
    r.link.connect().unwrap();
    r.emu.inject(Fault::DropReply(1));
    let e = r.link.set_velocity(Twist::new(0.1, 0.0)).unwrap_err();
    assert!(matches!(e, HardwareError::Timeout { .. }), "{e}");
    let st = r.link.stats();
    assert_eq!((st.timeouts, st.resends), (1, 0));
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::Vm)), 1);
    // A lost query reply is asked again.
    r.emu.inject(Fault::DropReply(1));
    r.link.send(&Command::Gs).unwrap();
    assert_eq!(r.link.stats().resends, 1);
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::Gs)), 2);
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
    assert_eq!(replies[0], Reply::Nak { rejected: Some(5) });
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
    let Reply::State { state, .. } = r.link.send(&Command::Gs).unwrap() else {
        panic!("GS answered without a state")
    };
    assert_eq!(state.motor_status & scout::emulator::MOTORS_ON, 0);
}

/// Calls `stop` until one is answered or `within` has passed; the failures.
fn stop_until_answered(link: &mut ScoutLink, within: Duration) -> Option<u32> {
    let started = Instant::now();
    let mut failures = 0;
    while started.elapsed() < within {
        if link.stop().is_ok() {
            return Some(failures);
        }
        failures += 1;
        // A caller at the loop's pace (the base thread polls every 20 ms).
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

#[test]
fn a_line_gone_silent_is_closed_and_reopened_and_the_robot_answers_again() {
    let cfg = ScoutConfig {
        silent_reopen_ms: 500,
        ..test_config()
    };
    let mut r = rig_with(EmulatorConfig::default(), cfg.clone());
    r.link.stop().unwrap();
    r.emu.wedge_line().unwrap();
    let wedged = Instant::now();
    let failures = stop_until_answered(&mut r.link, WAIT).expect("never answered again");
    let took = wedged.elapsed();
    let st = r.link.stats();
    // Timeouts of 200 ms until 500 ms of silence, then one close and a reopen
    // onto the line that answers.
    assert_eq!(st.silent_closes, 1, "{st:?}");
    assert_eq!(st.connects, 2, "{st:?}");
    assert!(failures >= 3, "{failures} failures");
    assert!(took >= Duration::from_millis(500), "{took:?}");
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::ConfTm)), 2);

    // The same wedge with the longest silence allowed: the open line is kept
    // and nothing reaches the robot again within the wait.
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            silent_reopen_ms: 60_000,
            ..cfg
        },
    );
    r.link.stop().unwrap();
    r.emu.wedge_line().unwrap();
    assert_eq!(
        stop_until_answered(&mut r.link, Duration::from_secs(2)),
        None
    );
    assert_eq!(r.link.stats().silent_closes, 0);
}

#[test]
fn a_robot_silent_on_every_line_is_reopened_at_a_bounded_rate() {
    let mut r = rig_with(
        EmulatorConfig::default(),
        ScoutConfig {
            silent_reopen_ms: 300,
            ..test_config()
        },
    );
    r.link.stop().unwrap();
    r.emu.set_answering(false);
    r.emu.wedge_line().unwrap();
    let started = Instant::now();
    while started.elapsed() < Duration::from_millis(2000) {
        assert!(r.link.stop().is_err());
        std::thread::sleep(Duration::from_millis(1));
    }
    let ran = started.elapsed();
    let st = r.link.stats();
    // One silent close; then reopens no more often than every 200 ms
    // (reconnect_interval_ms), each failing on its CONF_SN's 200 ms wait.
    assert_eq!(st.silent_closes, 1, "{st:?}");
    let most = ran.as_millis() / 200 + 2;
    assert!(
        (2..=most as u64).contains(&st.connect_attempts),
        "{} connect attempts in {ran:?}",
        st.connect_attempts
    );
}
