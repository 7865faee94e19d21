//! The whole robot program on recorded frames: the Scout backend against the
//! emulated robot, the omni camera playing one frame of the committed set
//! rendered by `render-set` (testdata/grid) over and over, and a scripted
//! referee box on 127.0.0.1. Still before START, moving after, still again
//! within about one cycle of STOP — while a control run without STOP is still
//! moving then; the worldstate messages arrive; a referee that goes away
//! stops the keeper after the grace (or not, with `play_on`), and only the
//! next START lets it play again.
//!
//! The timing asserts hold on a loaded machine (two cores, four busy loops,
//! other builds): what the keeper decided is read from the wheel commands
//! the robot received (its VM log), not from the wheel state at a sampled
//! wall time (a loop stalled by the load lets the base thread's watchdog stop
//! the wheels, which is not the keeper's decision). A playing keeper is one
//! whose commands mostly move (under load a late frame makes a cycle hold
//! still: 2 of 10 zero commands were seen); a still one sends none that
//! moves; a stop is the start of a run of zero commands that lasts. Each
//! wall-clock bound has a margin of seconds where the keeper's rule allows.
//!
//! One frame, with the operator's start pose where it was taken: the keeper
//! then sees a scene that agrees with its pose (it moves only centimetres
//! before STOP). The whole still set, a different pose every frame, is a camera
//! that contradicts the odometry: the tracker loses its track and the keeper
//! rightly stops to look instead of playing.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use blackboard::InProcess;
use kinematics::WheelSpeeds;
use runtime::backend;
use runtime::config::Config;
use runtime::run::{self, RunStats};
use scout::codec::CommandType;
use scout::emulator::{Emulator, EmulatorConfig, SimScout};

const WAIT: Duration = Duration::from_secs(5);

fn moving(s: &SimScout) -> bool {
    s.commanded() != WheelSpeeds::ZERO
}

/// The program on the emulated Scout, its camera on one committed frame, its
/// referee box a listener here.
struct Rig {
    emu: Emulator,
    refbox: Option<TcpListener>,
    address: String,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<RunStats>>,
    _dir: tempfile::TempDir,
}

impl Rig {
    fn start(extra: &[&str]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("scout");
        let emu = Emulator::start(EmulatorConfig::default(), &path).unwrap();
        let refbox = TcpListener::bind("127.0.0.1:0").unwrap();
        let address = refbox.local_addr().unwrap().to_string();
        let grid = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/grid");
        // Frame 24 of the grid: 1 m in front of the own goal, nothing in view.
        let set = dir.path().join("still");
        std::fs::create_dir(&set).unwrap();
        for file in ["frame_00024.png", "calibration.toml"] {
            std::fs::copy(grid.join(file), set.join(file)).unwrap();
        }
        std::fs::write(
            set.join("manifest.csv"),
            "frame,time_s,file,odom_x_m,odom_y_m,odom_heading_rad,odom_trusted,truth_x_m,truth_y_m,truth_heading_rad,occluders\n\
             0,0.0,frame_00024.png,,,,,-4.0,0.5,-1.321832853785775,0\n",
        )
        .unwrap();
        let mut sets = vec![
            "backend=scout".to_string(),
            format!("port={:?}", path.display().to_string()),
            "scout.reply_timeout_ms=200".into(),
            format!("camera={:?}", format!("frames:{}", set.display())),
            format!("refbox.address={address:?}"),
            "refbox.reconnect_period_ms=50".into(),
            // The safe start also wants a pose: the operator's, where the frame
            // was taken.
            "start_pose.x_m=-4.0".into(),
            "start_pose.y_m=0.5".into(),
            "start_pose.heading_rad=-1.321832853785775".into(),
        ];
        sets.extend(extra.iter().map(|s| (*s).to_string()));
        let c = Config::load(None, &sets).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let handle = {
            let stop = Arc::clone(&stop);
            std::thread::spawn(move || {
                let (mut dev, clock, sink) = backend::scout(&c).unwrap();
                let mut core = backend::core(&c, c.robot.scout.track_width_m).unwrap();
                let mut board = backend::team_board(&c, InProcess::alone(1), clock, sink);
                run::run(
                    &mut dev,
                    &mut core,
                    &backend::loop_config(&c),
                    None,
                    board.as_mut(),
                    &stop,
                    &mut |_| {},
                )
                .unwrap()
            })
        };
        Self {
            emu,
            refbox: Some(refbox),
            address,
            stop,
            handle: Some(handle),
            _dir: dir,
        }
    }

    /// The keeper's connection, within WAIT, or the test fails saying why (a
    /// loop that ended at setup would otherwise leave a blocking accept
    /// waiting forever).
    fn accept(&mut self) -> TcpStream {
        let refbox = self
            .refbox
            .get_or_insert_with(|| TcpListener::bind(&self.address).unwrap());
        refbox.set_nonblocking(true).unwrap();
        let until = Instant::now() + WAIT;
        let stream = loop {
            match refbox.accept() {
                Ok((stream, _)) => break stream,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    let h = self.handle.as_ref().unwrap();
                    assert!(!h.is_finished(), "the loop ended before connecting");
                    assert!(Instant::now() < until, "no connection to the referee box");
                    std::thread::sleep(Duration::from_millis(10));
                }
                Err(e) => panic!("accept: {e}"),
            }
        };
        stream.set_nonblocking(false).unwrap();
        stream.set_nodelay(true).unwrap();
        stream
    }

    /// The referee box goes away: its connection and its listener closed.
    fn vanish(&mut self, to_keeper: TcpStream) {
        drop(to_keeper);
        self.refbox = None;
    }

    fn vms(&self) -> usize {
        self.emu.with_robot(|s| s.vm_log().len())
    }

    /// The VM commands from index `from` on that move the wheels, of how many.
    fn moving_vms_since(&self, from: usize) -> (usize, usize) {
        self.emu.with_robot(|s| {
            let log = &s.vm_log()[from..];
            let zero = scout::codec::Sm16::ZERO;
            let moving = log.iter().filter(|vm| vm[..2] != [zero, zero]).count();
            (moving, log.len())
        })
    }

    /// The VM commands the robot receives over the next `d` that move the
    /// wheels, of how many.
    fn moving_vms_over(&self, d: Duration) -> (usize, usize) {
        let from = self.vms();
        std::thread::sleep(d);
        self.moving_vms_since(from)
    }

    /// Waits (at most `within`) until the VMs from index `from` on end in
    /// [`STILL_RUN`] zero ones: the index where that run starts, and how many
    /// moving ones came before it.
    fn stopped_since(&self, from: usize, within: Duration) -> Option<(usize, usize)> {
        let until = Instant::now() + within;
        let zero = scout::codec::Sm16::ZERO;
        while Instant::now() < until {
            let found = self.emu.with_robot(|s| {
                let log = &s.vm_log()[from..];
                let still = log
                    .iter()
                    .rev()
                    .take_while(|vm| vm[..2] == [zero, zero])
                    .count();
                let start = log.len() - still;
                let moving = log[..start].iter().filter(|vm| vm[..2] != [zero, zero]);
                (still >= STILL_RUN).then(|| (from + start, moving.count()))
            });
            if found.is_some() {
                return found;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        None
    }

    fn finish(mut self) -> RunStats {
        self.stop.store(true, Ordering::Relaxed);
        self.handle.take().unwrap().join().unwrap()
    }
}

/// Collects the worldstate messages the keeper sends on `stream`.
fn collect_worldstates(stream: &TcpStream) -> Arc<Mutex<Vec<serde_json::Value>>> {
    let messages = Arc::new(Mutex::new(Vec::<serde_json::Value>::new()));
    let mut from_keeper = stream.try_clone().unwrap();
    let sink = Arc::clone(&messages);
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        let mut chunk = [0_u8; 4096];
        while let Ok(n) = from_keeper.read(&mut chunk) {
            if n == 0 {
                break;
            }
            buf.extend_from_slice(&chunk[..n]);
            while let Some(i) = buf.iter().position(|&b| b == 0) {
                let m: Vec<u8> = buf.drain(..=i).collect();
                if let Ok(v) = serde_json::from_slice(&m[..m.len() - 1]) {
                    sink.lock().unwrap().push(v);
                }
            }
        }
    });
    messages
}

/// Zero wheel commands in a row that make a stop: 0.4 s at the 25 Hz frame
/// rate, longer than the holds a loaded machine's late frames cause.
const STILL_RUN: usize = 10;

/// `moving` of `vms` commands are those of a playing keeper: enough of them,
/// two thirds moving (a still one has none).
fn playing(moving: usize, vms: usize) -> bool {
    vms >= 3 && moving * 3 >= vms * 2
}

/// START, and still playing 500 ms later (the keeper, seeing no ball, drives
/// to its safe spot); returns when START was sent.
fn start_and_move(rig: &Rig, to_keeper: &mut TcpStream) -> Instant {
    to_keeper.write_all(b"s").unwrap();
    let started = Instant::now();
    assert!(rig.emu.wait_until(WAIT, moving), "did not move after START");
    let from = rig.vms();
    std::thread::sleep(Duration::from_millis(500).saturating_sub(started.elapsed()));
    let (moving_vms, vms) = rig.moving_vms_since(from);
    assert!(
        playing(moving_vms, vms),
        "stopped by itself: {moving_vms} of {vms} commands moved"
    );
    started
}

/// The most moving wheel commands the robot may still get after a STOP was
/// sent: the cycle that was running, and one or two more while the RefBox
/// thread (reading every 20 ms) and the loop share a loaded machine. A keeper
/// deaf to STOP sends dozens (the issue's: 43 of 48).
const LATE_AFTER_STOP: usize = 5;

#[test]
fn the_keeper_waits_for_start_plays_and_holds_still_on_stop_with_worldstates_sent() {
    let mut rig = Rig::start(&[]);
    let mut to_keeper = rig.accept();
    let messages = collect_worldstates(&to_keeper);
    to_keeper.write_all(b"W1").unwrap();

    // Before START: the loop runs (motion commands reach the robot) and every
    // one of them is zero.
    assert!(
        rig.emu
            .wait_until(WAIT, |s| s.received(CommandType::Vm) >= 10),
        "no commands"
    );
    let (moving_vms, vms) = rig.moving_vms_over(Duration::from_millis(800));
    assert!(vms >= 5, "{vms} commands in 0.8 s");
    assert_eq!(moving_vms, 0, "moved before START ({vms} commands)");

    let started = start_and_move(&rig, &mut to_keeper);

    // STOP: wheels at zero within about one cycle (a frame is 40 ms; the
    // RefBox thread reads every 20 ms; the serial link adds its round trip):
    // counted in the robot's commands, at most LATE_AFTER_STOP still moving.
    let before_stop = rig.vms();
    to_keeper.write_all(b"S").unwrap();
    let sent = Instant::now();
    let stop_at = sent - started;
    let (still, late) = rig.stopped_since(before_stop, WAIT).expect("did not stop");
    eprintln!(
        "STOP to zero wheel speed: {:?}, {late} moving commands after it",
        sent.elapsed()
    );
    assert!(late <= LATE_AFTER_STOP, "{late} moving commands after STOP");
    let still_from = sent.elapsed();
    std::thread::sleep(Duration::from_millis(500));
    let (moving_vms, vms) = rig.moving_vms_since(still);
    assert!(vms >= 5, "{vms} commands in 0.5 s");
    assert_eq!(moving_vms, 0, "moved after STOP ({vms} commands)");
    let stats = rig.finish();
    assert!(stats.cycles > 40, "{stats:?}");
    let got = messages.lock().unwrap().clone();
    // About 2.5 s connected at 10 Hz.
    assert!(got.len() >= 15, "{} worldstates", got.len());
    for m in &got {
        assert_eq!(m["type"], "worldstate", "{m}");
        assert_eq!(m["teamName"], "SocRob", "{m}");
    }
    let last = got.last().unwrap();
    assert_eq!(last["robots"][0]["id"], 1, "{last}");
    assert!(last["robots"][0]["pose"][0].is_number(), "{last}");

    // The control: the same run without STOP is still moving over the same
    // stretch after START, so the STOP (not the keeper reaching its spot)
    // stopped it.
    let mut control = Rig::start(&[]);
    let mut to_keeper = control.accept();
    to_keeper.write_all(b"W1").unwrap();
    let started = start_and_move(&control, &mut to_keeper);
    std::thread::sleep((stop_at + still_from).saturating_sub(started.elapsed()));
    let (moving_vms, vms) = control.moving_vms_over(Duration::from_millis(500));
    assert!(
        playing(moving_vms, vms),
        "the control run moved in {moving_vms} of {vms} commands"
    );
    control.finish();
}

/// START, then the referee box goes away 1.5 s later: the keeper plays on for
/// the grace and then holds still (the keeper went on driving: 81 of
/// 85 wheel commands more than 0.5 s after the loss moved); back, the referee
/// must say START again.
#[test]
fn a_lost_referee_stops_the_keeper_after_the_grace_until_the_next_start() {
    let grace = Duration::from_secs(1);
    let mut rig = Rig::start(&["referee.loss_grace_s=1.0"]);
    let mut to_keeper = rig.accept();
    to_keeper.write_all(b"W1").unwrap();
    let started = start_and_move(&rig, &mut to_keeper);
    std::thread::sleep(Duration::from_millis(1500).saturating_sub(started.elapsed()));
    let at_loss = rig.vms();
    rig.vanish(to_keeper);
    let lost = Instant::now();
    // Within the grace it plays on: the commands the robot got in the first
    // 600 ms after the loss are a playing keeper's. (Decided before the grace
    // ran out, unless this sleep overran by 400 ms: then the check cannot be
    // made, and says so.)
    std::thread::sleep(Duration::from_millis(600));
    let (moving_vms, vms) = rig.moving_vms_since(at_loss);
    let checked = lost.elapsed();
    assert!(
        checked < grace,
        "the machine overran a 600 ms sleep: {checked:?}"
    );
    assert!(
        playing(moving_vms, vms),
        "stopped within the grace: {moving_vms} of {vms} commands moved"
    );
    // After the grace (1 s, then a cycle and the link's round trip; seconds of
    // margin for a loaded machine) it stops, and stays still.
    let (still, _) = rig
        .stopped_since(at_loss, grace + Duration::from_secs(3))
        .expect("still playing 4 s after the referee was lost");
    std::thread::sleep(Duration::from_millis(1000));
    let (moving_vms, vms) = rig.moving_vms_since(still);
    assert!(vms >= 10, "{vms} commands in 1 s");
    assert_eq!(moving_vms, 0, "of {vms} commands after the grace");
    // The referee box comes back: still held until it says START.
    let mut to_keeper = rig.accept();
    to_keeper.write_all(b"W").unwrap();
    let (moving_vms, vms) = rig.moving_vms_over(Duration::from_millis(500));
    assert!(vms >= 5, "{vms} commands in 0.5 s");
    assert_eq!(moving_vms, 0, "played without START ({vms} commands)");
    start_and_move(&rig, &mut to_keeper);
    rig.finish();
}

#[test]
fn with_play_on_a_lost_referee_changes_nothing() {
    let mut rig = Rig::start(&["referee.on_loss=\"play_on\"", "referee.loss_grace_s=0.5"]);
    let mut to_keeper = rig.accept();
    to_keeper.write_all(b"W1").unwrap();
    let started = start_and_move(&rig, &mut to_keeper);
    std::thread::sleep(Duration::from_millis(1500).saturating_sub(started.elapsed()));
    rig.vanish(to_keeper);
    std::thread::sleep(Duration::from_millis(700));
    let (moving_vms, vms) = rig.moving_vms_over(Duration::from_millis(500));
    assert!(
        playing(moving_vms, vms),
        "moved in {moving_vms} of {vms} commands after the loss"
    );
    rig.finish();
}
