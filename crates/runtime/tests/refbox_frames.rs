//! The whole robot program on recorded frames: the Scout backend against the
//! emulated robot, the omni camera playing one frame of the committed set
//! rendered by `render-set` (testdata/grid) over and over, and a scripted
//! referee box on 127.0.0.1. Still before START, moving after, still again
//! within about one cycle of STOP; the worldstate messages arrive.
//!
//! One frame, with the operator's start pose where it was taken: the keeper
//! then sees a scene that agrees with its pose (it moves only centimetres
//! before STOP). The whole still set, a different pose every frame, is a camera
//! that contradicts the odometry: the tracker loses its track and the keeper
//! rightly stops to look instead of playing.

use std::io::{Read, Write};
use std::net::TcpListener;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use blackboard::InProcess;
use kinematics::WheelSpeeds;
use runtime::backend;
use runtime::config::Config;
use runtime::run;
use scout::codec::CommandType;
use scout::emulator::{Emulator, EmulatorConfig, SimScout};

const WAIT: Duration = Duration::from_secs(5);

fn moving(s: &SimScout) -> bool {
    s.commanded() != WheelSpeeds::ZERO
}

#[test]
fn the_keeper_waits_for_start_plays_and_holds_still_on_stop_with_worldstates_sent() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scout");
    let emu = Emulator::start(EmulatorConfig::default(), &path).unwrap();
    let refbox = TcpListener::bind("127.0.0.1:0").unwrap();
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
    let sets = [
        "backend=scout".to_string(),
        format!("port={:?}", path.display().to_string()),
        "scout.reply_timeout_ms=200".into(),
        format!("camera={:?}", format!("frames:{}", set.display())),
        format!(
            "refbox.address={:?}",
            refbox.local_addr().unwrap().to_string()
        ),
        "refbox.reconnect_period_ms=50".into(),
        // The safe start also wants a pose: the operator's, where the frame
        // was taken.
        "start_pose.x_m=-4.0".into(),
        "start_pose.y_m=0.5".into(),
        "start_pose.heading_rad=-1.321832853785775".into(),
    ];
    let c = Config::load(None, &sets).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let handle = {
        let (c, stop) = (c.clone(), Arc::clone(&stop));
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
    // The keeper connects within WAIT, or the test fails saying why (a loop that
    // ended at setup would otherwise leave a blocking accept waiting forever).
    refbox.set_nonblocking(true).unwrap();
    let until = Instant::now() + WAIT;
    let mut to_keeper = loop {
        match refbox.accept() {
            Ok((stream, _)) => break stream,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                if handle.is_finished() {
                    panic!("the loop ended before connecting: {:?}", handle.join());
                }
                assert!(Instant::now() < until, "no connection to the referee box");
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => panic!("accept: {e}"),
        }
    };
    to_keeper.set_nonblocking(false).unwrap();
    let messages = Arc::new(Mutex::new(Vec::<serde_json::Value>::new()));
    {
        let mut from_keeper = to_keeper.try_clone().unwrap();
        let messages = Arc::clone(&messages);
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
                        messages.lock().unwrap().push(v);
                    }
                }
            }
        });
    }
    to_keeper.write_all(b"W1").unwrap();

    // Before START: the loop runs (motion commands reach the robot) and every
    // one of them is zero.
    assert!(
        emu.wait_until(WAIT, |s| s.received(CommandType::Vm) >= 10),
        "no commands"
    );
    let until = Instant::now() + Duration::from_millis(800);
    while Instant::now() < until {
        assert!(!emu.with_robot(|s| moving(s)), "moved before START");
        std::thread::sleep(Duration::from_millis(10));
    }

    // START: the keeper, seeing no ball, drives to its safe spot.
    to_keeper.write_all(b"s").unwrap();
    assert!(emu.wait_until(WAIT, moving), "did not move after START");
    std::thread::sleep(Duration::from_millis(500));
    assert!(emu.with_robot(|s| moving(s)), "stopped by itself");

    // STOP: wheels at zero within about one cycle (a frame is 40 ms; the
    // RefBox thread reads every 20 ms; the serial link adds its round trip).
    to_keeper.write_all(b"S").unwrap();
    let sent = Instant::now();
    assert!(emu.wait_until(WAIT, |s| !moving(s)), "did not stop");
    let stopped_after = sent.elapsed();
    eprintln!("STOP to zero wheel speed: {stopped_after:?}");
    assert!(
        stopped_after < Duration::from_millis(300),
        "{stopped_after:?}"
    );
    let until = Instant::now() + Duration::from_millis(500);
    while Instant::now() < until {
        assert!(!emu.with_robot(|s| moving(s)), "moved after STOP");
        std::thread::sleep(Duration::from_millis(10));
    }

    stop.store(true, Ordering::Relaxed);
    let stats = handle.join().unwrap();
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
}
