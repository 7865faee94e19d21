//! The goalkeeper's loop driving the Scout backend against the emulated robot
//! on a pseudo-terminal: the real serial link, in its own thread, end to end.

mod common;

use std::collections::VecDeque;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use blackboard::InProcess;
use hardware::{DriveBase, MonotonicClock};
use kinematics::{Twist, WheelSpeeds};
use messages::GameEvent;
use perception::Referee;
use runtime::backend;
use runtime::config::Config;
use runtime::recording::{Recorder, Recording};
use runtime::run::{self, RunStats};
use runtime::threaded_base::ThreadedBase;
use scout::codec::{Command, CommandType, Sm16};
use scout::emulator::{Emulator, EmulatorConfig, Fault};
use scout::{ScoutConfig, ScoutLink};

/// Bound for waits that only run out when something is broken.
const WAIT: Duration = Duration::from_secs(5);

struct Rig {
    _dir: tempfile::TempDir,
    emu: Arc<Emulator>,
    config: Config,
}

/// The operator's start pose (the field centre): the safe start lets the
/// keeper drive without a camera.
const AT_CENTRE: [&str; 3] = [
    "start_pose.x_m=0.0",
    "start_pose.y_m=0.0",
    "start_pose.heading_rad=0.0",
];

fn rig(extra: &[&str]) -> Rig {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout");
    let emu = Arc::new(Emulator::start(EmulatorConfig::default(), &path).unwrap());
    let port = format!("port={:?}", path.display().to_string());
    // A loaded CI machine: a lost reply costs 200 ms rather than a failure.
    let mut sets = vec![
        "backend=scout",
        port.as_str(),
        "scout.reply_timeout_ms=200",
        "scout.reconnect_interval_ms=200",
    ];
    sets.extend_from_slice(extra);
    Rig {
        _dir: dir,
        emu,
        config: common::config(&sets),
    }
}

/// A referee handing out `script` events, each after its number of polls
/// that returned nothing (about one per loop iteration); `on_emit` sees each.
struct Scripted {
    script: VecDeque<(u64, GameEvent)>,
    idle_polls: u64,
    on_emit: Box<dyn FnMut(GameEvent) + Send>,
}

impl Referee for Scripted {
    fn poll(&mut self) -> Option<GameEvent> {
        match self.script.front() {
            Some(&(at, ev)) if self.idle_polls >= at => {
                self.script.pop_front();
                (self.on_emit)(ev);
                Some(ev)
            }
            _ => {
                self.idle_polls += 1;
                None
            }
        }
    }
}

/// Log lines written by the loop's thread and the base thread it starts.
#[derive(Clone, Default)]
struct Captured(Arc<Mutex<Vec<u8>>>);

impl Write for Captured {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Captured {
    fn lines_with(&self, needle: &str) -> usize {
        let text = String::from_utf8_lossy(&self.0.lock().unwrap()).into_owned();
        text.lines().filter(|l| l.contains(needle)).count()
    }
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.0.lock().unwrap()).into_owned()
    }
}

/// Runs the loop in its own thread until `stop` is set.
fn spawn_loop(
    c: &Config,
    stop: &Arc<AtomicBool>,
    record: Option<std::path::PathBuf>,
) -> std::thread::JoinHandle<RunStats> {
    spawn_loop_with(c, stop, record, None, None)
}

fn spawn_loop_with(
    c: &Config,
    stop: &Arc<AtomicBool>,
    record: Option<std::path::PathBuf>,
    referee: Option<Box<dyn Referee>>,
    log: Option<Captured>,
) -> std::thread::JoinHandle<RunStats> {
    let c = c.clone();
    let stop = Arc::clone(stop);
    std::thread::spawn(move || {
        let _log = log.map(|w| {
            let subscriber = tracing_subscriber::fmt()
                .with_writer(move || w.clone())
                .with_ansi(false)
                .with_max_level(tracing::Level::INFO)
                .finish();
            tracing::subscriber::set_default(subscriber)
        });
        let (mut dev, _clock, _sink) = backend::scout(&c).unwrap();
        dev.referee = referee;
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

/// Stops the loop started at `started`; its figures and how long it ran,
/// once checked that it kept most of its pace (blind frames at 30 Hz)
/// through whatever the test did to the link.
fn finish_at_pace(
    r: &Rig,
    stop: &AtomicBool,
    handle: std::thread::JoinHandle<RunStats>,
    started: Instant,
) -> (RunStats, f64) {
    stop.store(true, Ordering::Relaxed);
    let stats = handle.join().unwrap();
    let ran = started.elapsed().as_secs_f64();
    let expected = ran * r.config.robot.scout_frame_rate_hz;
    assert!(
        stats.cycles as f64 > 0.6 * expected,
        "{} cycles in {ran:.1} s",
        stats.cycles
    );
    (stats, ran)
}

fn moving(s: &scout::emulator::SimScout) -> bool {
    s.commanded() != WheelSpeeds::ZERO
}

fn vm_of(r: &Rig, twist: Twist) -> [Sm16; 3] {
    let geometry = kinematics::DiffDrive::new(r.config.robot.scout.track_width_m).unwrap();
    let wheels = geometry.wheel_speeds(twist).unwrap();
    let Command::Vm(args) = scout::units::vm_command(
        wheels,
        r.config.robot.scout.wheel_order,
        r.config.robot.scout.max_wheel_speed_mps,
    )
    .unwrap() else {
        panic!("not a VM command");
    };
    args
}

#[test]
fn wheel_commands_are_the_behaviours_u_omega_in_tenth_inches() {
    let mut sets = vec!["max_cycles=15"];
    sets.extend(AT_CENTRE);
    let r = rig(&sets);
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
    // The freshest command wins: the robot got the cycles' commands in their
    // order, none twice, none stale, possibly not all (a newer one replaced an
    // unsent one); the loop's last command or its final stop ends it.
    let sent: Vec<[Sm16; 3]> = rec
        .cycles
        .iter()
        .map(|c| vm_of(&r, c.output.twist))
        .collect();
    let got = r.emu.with_robot(|s| s.vm_log().to_vec());
    assert!(!got.is_empty() && got.len() <= 15, "{} VMs", got.len());
    let mut next = 0;
    for vm in &got {
        let at = sent[next..]
            .iter()
            .position(|s| s == vm)
            .unwrap_or_else(|| panic!("VM {vm:?} is no cycle's command after cycle {next}"));
        next += at + 1;
    }
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.commanded() == WheelSpeeds::ZERO)
    );
}

#[test]
fn safe_start_without_a_pose_every_vm_is_zero_and_says_why_once() {
    let r = rig(&["max_cycles=20"]);
    let log = Captured::default();
    let stop = Arc::new(AtomicBool::new(false));
    let stats = spawn_loop_with(&r.config, &stop, None, None, Some(log.clone()))
        .join()
        .unwrap();
    assert_eq!(stats.cycles, 20);
    assert_eq!(stats.held_cycles, 20);
    let got = r.emu.with_robot(|s| s.vm_log().to_vec());
    assert!(!got.is_empty(), "the keeper holds by commanding zero");
    assert!(got.iter().all(|v| *v == [Sm16::ZERO; 3]), "{got:?}");
    assert_eq!(log.lines_with("holding still"), 1, "{}", log.text());
    assert_eq!(log.lines_with("no pose yet"), 1);
}

#[test]
fn safe_start_with_a_referee_still_before_start_moving_after_still_within_a_cycle_of_stop() {
    let r = rig(&AT_CENTRE);
    let vm_at_start = Arc::new(AtomicUsize::new(usize::MAX));
    let vm_at_stop = Arc::new(AtomicUsize::new(usize::MAX));
    let referee = {
        let (emu, at_start, at_stop) = (
            Arc::clone(&r.emu),
            Arc::clone(&vm_at_start),
            Arc::clone(&vm_at_stop),
        );
        Scripted {
            script: VecDeque::from([
                (15, GameEvent::Start),
                (45, GameEvent::Stop(messages::StopCause::Stop)),
            ]),
            idle_polls: 0,
            on_emit: Box::new(move |ev| {
                let n = emu.with_robot(|s| s.vm_log().len());
                match ev {
                    GameEvent::Start => at_start.store(n, Ordering::SeqCst),
                    _ => at_stop.store(n, Ordering::SeqCst),
                }
            }),
        }
    };
    let stop = Arc::new(AtomicBool::new(false));
    let handle = spawn_loop_with(&r.config, &stop, None, Some(Box::new(referee)), None);
    assert!(
        r.emu.wait_until(WAIT, |s| s.vm_log().len() > 60),
        "the loop stopped commanding"
    );
    stop.store(true, Ordering::Relaxed);
    let stats = handle.join().unwrap();
    let got = r.emu.with_robot(|s| s.vm_log().to_vec());
    let (start, stop_at) = (
        vm_at_start.load(Ordering::SeqCst),
        vm_at_stop.load(Ordering::SeqCst),
    );
    assert!(
        start > 5 && start < stop_at && stop_at < got.len(),
        "{start} {stop_at}"
    );
    let zero = [Sm16::ZERO; 3];
    assert!(
        got[..start].iter().all(|v| *v == zero),
        "moved before START"
    );
    assert!(
        got[start..stop_at].iter().any(|v| *v != zero),
        "never moved between START and STOP"
    );
    // Two commands handed over before STOP may still reach the robot: the one
    // the base thread is sending and the one waiting in its slot (the newest
    // replaces an older one there, so never more); every later one is zero.
    // (One was allowed: on a loaded machine the base thread lags a cycle.)
    assert!(
        got[stop_at + 2..].iter().all(|v| *v == zero),
        "moved after STOP: {:?}",
        &got[stop_at..]
    );
    assert!(stats.held_cycles > 0);
}

#[test]
fn the_freshest_command_wins_against_a_slow_robot() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout");
    let emu = Emulator::start(EmulatorConfig::default(), &path).unwrap();
    let clock = Arc::new(MonotonicClock::new());
    let link = ScoutLink::serial(
        path.display().to_string(),
        ScoutConfig::default(),
        clock.clone(),
    )
    .unwrap();
    let mut base = ThreadedBase::spawn(
        link,
        clock,
        Duration::from_millis(500),
        Duration::from_millis(500),
    )
    .unwrap();
    // 100 ms per reply; commands every 5 ms, each 1/10 inch/s faster.
    emu.set_reply_delay(Duration::from_millis(100));
    let tick = 0.00254;
    let n = 200u32;
    for k in 1..=n {
        let v = f64::from(k) * tick;
        let _ = base.set_wheel_speeds(WheelSpeeds {
            left_mps: v,
            right_mps: v,
        });
        std::thread::sleep(Duration::from_millis(5));
    }
    let last = Sm16::new(i64::from(n)).unwrap();
    assert!(
        emu.wait_until(WAIT, |s| s.last_vm().is_some_and(|v| v[0] == last)),
        "the newest command never arrived"
    );
    let got: Vec<i16> = emu.with_robot(|s| s.vm_log().iter().map(|v| v[0].get()).collect());
    // Never an older command after a newer one, never one twice.
    assert!(got.windows(2).all(|w| w[0] < w[1]), "{got:?}");
    // ~1 s of commands at 100 ms per reply: about ten reach the robot (a
    // queue would have delivered them all, 100 ms apart, for 20 s).
    assert!(got.len() <= 40, "{} VMs: {got:?}", got.len());
    // The thread counts the last one once its (slow) reply is in.
    let deadline = Instant::now() + WAIT;
    let mut st = base.stats();
    while st.superseded + st.commands_sent < u64::from(n) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
        st = base.stats();
    }
    assert_eq!(
        st.superseded + st.commands_sent,
        u64::from(n),
        "every command sent or superseded: {st:?}"
    );
}

#[test]
fn when_the_robot_stops_answering_the_loop_keeps_its_pace_and_logs_once_per_outage() {
    let r = rig(&AT_CENTRE);
    let log = Captured::default();
    let stop = Arc::new(AtomicBool::new(false));
    let started = Instant::now();
    let handle = spawn_loop_with(&r.config, &stop, None, None, Some(log.clone()));
    assert!(r.emu.wait_until(WAIT, moving), "never drove");
    r.emu.set_answering(false);
    std::thread::sleep(Duration::from_secs(3));
    // Its own CONF_TM (1 s) has stopped the silent robot.
    assert!(r.emu.with_robot(|s| s.is_stopped()));
    r.emu.set_answering(true);
    let vm = r.emu.with_robot(|s| s.received(CommandType::Vm));
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.received(CommandType::Vm) > vm + 5 && moving(s)),
        "did not resume"
    );
    let (stats, ran) = finish_at_pace(&r, &stop, handle, started);
    // The failed stops were retried at a bounded rate, and logged once.
    assert!(stats.stop_failures >= 5, "{stats:?}");
    assert!(
        (stats.stop_failures as f64) < 12.0 * ran,
        "{} stop attempts in {ran:.1} s",
        stats.stop_failures
    );
    let text = log.text();
    assert_eq!(log.lines_with("could not stop the motors"), 1, "{text}");
    assert_eq!(log.lines_with("scout base: "), 1, "{text}");
    assert_eq!(log.lines_with("answering again"), 1, "{text}");
    assert_eq!(
        log.lines_with("answers again after failed stops"),
        1,
        "{text}"
    );
    assert!(text.lines().count() < 20, "{text}");
}

/// A line that stays open but goes silent (a wedged USB-serial adapter): the
/// base thread's link closes it after `scout.silent_reopen_ms` and reopens it
/// at a bounded rate; meanwhile the loop keeps its pace with its commands
/// failing (the motors count as stopped), and the outage is logged once when
/// the port is closed and once, with the count of reopens, when it ends.
#[test]
fn a_line_gone_silent_is_reopened_while_the_loop_keeps_its_pace() {
    let mut sets = AT_CENTRE.to_vec();
    sets.push("scout.silent_reopen_ms=600");
    let r = rig(&sets);
    let log = Captured::default();
    let stop = Arc::new(AtomicBool::new(false));
    let started = Instant::now();
    let handle = spawn_loop_with(&r.config, &stop, None, None, Some(log.clone()));
    assert!(r.emu.wait_until(WAIT, moving), "never drove");
    let conf_tm = r.emu.with_robot(|s| s.received(CommandType::ConfTm));
    r.emu.wedge_line().unwrap();
    let vm = r.emu.with_robot(|s| s.received(CommandType::Vm));
    // Nothing of the wedged line reaches the robot: the commands it gets
    // again come through a reopened port (CONF_TM is sent at every connect).
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.received(CommandType::ConfTm) > conf_tm
                && s.received(CommandType::Vm) > vm + 5
                && moving(s)),
        "did not resume"
    );
    let (stats, _) = finish_at_pace(&r, &stop, handle, started);
    assert!(stats.command_failures > 0, "{stats:?}");
    // The link's own lines: one when it closes the silent port, one with
    // the count of reopens when it hears the robot again.
    let text = log.text();
    assert_eq!(log.lines_with("scout link: nothing heard"), 1, "{text}");
    assert_eq!(
        log.lines_with("heard again after a silent line"),
        1,
        "{text}"
    );
    assert!(text.contains("reopens=1"), "{text}");
    assert!(text.lines().count() < 20, "{text}");
}

#[test]
fn link_loss_stops_the_robot_within_its_timeout_then_the_loop_reconnects_and_resumes() {
    let r = rig(&AT_CENTRE);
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

/// A robot that answers only after a while (a slow connect, as on a loaded
/// machine): until a command was delivered there is nothing for the loop's
/// watchdog to stop, so it neither stops nor tries to.
#[test]
fn a_slow_connect_is_no_watchdog_stop() {
    let r = rig(&AT_CENTRE);
    r.emu.set_answering(false);
    let stop = Arc::new(AtomicBool::new(false));
    let handle = spawn_loop(&r.config, &stop, None);
    std::thread::sleep(Duration::from_millis(700));
    r.emu.set_answering(true);
    assert!(r.emu.wait_until(WAIT, moving), "never drove");
    let vm = r.emu.with_robot(|s| s.received(CommandType::Vm));
    assert!(
        r.emu
            .wait_until(WAIT, |s| s.received(CommandType::Vm) > vm + 10)
    );
    stop.store(true, Ordering::Relaxed);
    let stats = handle.join().unwrap();
    assert_eq!(stats.watchdog_stops, 0, "{stats:?}");
    assert_eq!(stats.stop_failures, 0, "{stats:?}");
}

#[test]
fn garbage_on_the_line_does_not_stop_the_keeper() {
    let r = rig(&AT_CENTRE);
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
    // Not yet answered when it returns: `Ok` would need a reply already.
    let _ = base.set_velocity(Twist::new(0.3, 0.0));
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
