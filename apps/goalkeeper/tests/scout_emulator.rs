//! The goalkeeper's loop driving the Scout backend against the emulated robot
//! on a pseudo-terminal: the real serial link, in its own thread, end to end.

mod common;

use kinematics::{Twist, WheelSpeeds};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use blackboard::InProcess;
use goalkeeper::backend;
use goalkeeper::config::Config;
use goalkeeper::record::{Recorder, Recording};
use goalkeeper::run::{self, RunStats};
use goalkeeper::scout_base::ThreadedBase;
use hardware::{DriveBase, MonotonicClock};
use scout::codec::{Command, CommandType};
use scout::emulator::{Emulator, EmulatorConfig, Fault};
use scout::{ScoutConfig, ScoutLink};

/// Bound for waits that only run out when something is broken.
const WAIT: Duration = Duration::from_secs(5);

struct Rig {
    _dir: tempfile::TempDir,
    emu: Emulator,
    config: Config,
}

fn rig(extra: &[&str]) -> Rig {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout");
    let emu = Emulator::start(EmulatorConfig::default(), &path).unwrap();
    let port = format!("port={:?}", path.display().to_string());
    // A loaded CI machine: a lost reply costs 200 ms rather than a failure.
    let mut sets = vec!["backend=scout", port.as_str(), "scout.reply_timeout_ms=200"];
    sets.extend_from_slice(extra);
    Rig {
        _dir: dir,
        emu,
        config: common::config(&sets),
    }
}

/// Runs the loop in its own thread until `stop` is set.
fn spawn_loop(
    c: &Config,
    stop: &Arc<AtomicBool>,
    record: Option<std::path::PathBuf>,
) -> std::thread::JoinHandle<RunStats> {
    let c = c.clone();
    let stop = Arc::clone(stop);
    std::thread::spawn(move || {
        let (mut dev, _clock, _sink) = backend::scout(&c).unwrap();
        let mut core = backend::core(&c, c.robot.scout.track_width_m).unwrap();
        let mut rec = record.map(|p| Recorder::create(&p, &core).unwrap());
        let mut board = InProcess::alone(1);
        let stats = run::run(
            &mut dev,
            &mut core,
            &backend::loop_config(&c),
            rec.as_mut(),
            &mut board,
            &stop,
            &mut |_| {},
        )
        .unwrap();
        drop(dev); // joins the base thread: every queued command is sent
        if let Some(r) = rec {
            r.finish().unwrap();
        }
        stats
    })
}

fn moving(s: &scout::emulator::SimScout) -> bool {
    s.commanded() != WheelSpeeds::ZERO
}

#[test]
fn wheel_commands_are_the_behaviours_u_omega_in_tenth_inches() {
    let r = rig(&["max_cycles=15"]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout.gkrec");
    let stop = Arc::new(AtomicBool::new(false));
    let stats = spawn_loop(&r.config, &stop, Some(path.clone()))
        .join()
        .unwrap();
    assert_eq!(stats.cycles, 15);
    let rec = Recording::read(&path).unwrap();
    let last = rec.cycles.last().unwrap().output.twist;
    // The keeper starts at the field centre: it drives towards its goal.
    assert!(
        last.linear_mps.abs() + last.angular_radps.abs() > 0.01,
        "{last:?}"
    );
    let geometry = kinematics::DiffDrive::new(r.config.robot.scout.track_width_m).unwrap();
    let wheels = geometry.wheel_speeds(last).unwrap();
    let Command::Vm(expected) = scout::units::vm_command(
        wheels,
        r.config.robot.scout.wheel_order,
        r.config.robot.scout.max_wheel_speed_mps,
    )
    .unwrap() else {
        panic!("not a VM command");
    };
    assert_eq!(r.emu.with_robot(|s| s.last_vm()), Some(expected));
    // One VM per cycle, then the loop's final stop.
    assert_eq!(r.emu.with_robot(|s| s.received(CommandType::Vm)), 15);
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.commanded() == WheelSpeeds::ZERO)
    );
}

#[test]
fn link_loss_stops_the_robot_within_its_timeout_then_the_loop_reconnects_and_resumes() {
    let r = rig(&[]);
    let stop = Arc::new(AtomicBool::new(false));
    let handle = spawn_loop(&r.config, &stop, None);
    assert!(r.emu.wait_until(WAIT, moving), "never drove");
    r.emu.pull_cable().unwrap();
    let pulled = Instant::now();
    // The Scout's own CONF_TM timeout (1 s) stops it: nothing reaches it now.
    assert!(r.emu.wait_until(WAIT, |s| s.is_stopped()));
    let stopped_after = pulled.elapsed();
    assert!(
        stopped_after < Duration::from_millis(2500),
        "{stopped_after:?}"
    );
    assert!(r.emu.with_robot(|s| s.watchdog_stops()) >= 1);
    let vm_before = r.emu.with_robot(|s| s.received(CommandType::Vm));
    r.emu.plug_cable().unwrap();
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.received(CommandType::Vm) > vm_before + 5
                && moving(s)),
        "did not resume"
    );
    stop.store(true, Ordering::Relaxed);
    let stats = handle.join().unwrap();
    assert!(stats.command_failures > 0, "{stats:?}");
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.commanded() == WheelSpeeds::ZERO)
    );
}

#[test]
fn garbage_on_the_line_does_not_stop_the_keeper() {
    let r = rig(&[]);
    let stop = Arc::new(AtomicBool::new(false));
    let handle = spawn_loop(&r.config, &stop, None);
    assert!(r.emu.wait_until(WAIT, moving));
    for _ in 0..5 {
        r.emu.inject(Fault::Garbage(vec![
            0x01, 0xFF, 0x00, 0x5C, 0x01, 0x07, 0x13,
        ]));
    }
    let vm = r.emu.with_robot(|s| s.received(CommandType::Vm));
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.received(CommandType::Vm) > vm + 10 && moving(s))
    );
    stop.store(true, Ordering::Relaxed);
    let stats = handle.join().unwrap();
    assert_eq!(stats.watchdog_stops, 0, "{stats:?}");
}

#[test]
fn the_base_threads_watchdog_stops_the_motors_when_commands_cease() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout");
    let emu = Emulator::start(EmulatorConfig::default(), &path).unwrap();
    let clock = Arc::new(MonotonicClock::new());
    let config = ScoutConfig {
        reply_timeout_ms: 200,
        ..ScoutConfig::default()
    };
    let link = ScoutLink::serial(path.display().to_string(), config, clock.clone()).unwrap();
    let mut base = ThreadedBase::spawn(
        link,
        clock,
        Duration::from_millis(200),
        Duration::from_millis(200),
    )
    .unwrap();
    base.set_velocity(Twist::new(0.3, 0.0)).unwrap();
    assert!(emu.wait_until(WAIT, moving));
    let started = Instant::now();
    // No further command: the host's watchdog sends ST. The robot's own 1 s
    // timeout would not fire, since the thread keeps reading its state.
    assert!(emu.wait_until(WAIT, |s| s.commanded() == WheelSpeeds::ZERO));
    let after = started.elapsed();
    assert!(after < Duration::from_millis(800), "{after:?}");
    assert!(emu.with_robot(|s| s.received(CommandType::St)) >= 1);
    assert_eq!(emu.with_robot(|s| s.watchdog_stops()), 0);
    // The thread counts the stop once the robot's reply to ST is in.
    let deadline = Instant::now() + WAIT;
    while base.stats().watchdog_stops == 0 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(base.stats().watchdog_stops, 1);
}
