//! Frame-to-command latency on the Scout backend against the emulated robot on
//! a pseudo-terminal: the loop at 30 Hz (blind frames, real clock) for a few
//! seconds; prints the medians of frame capture → command handed to the base
//! thread, and of hand-over → the robot's reply to the VM (the serial round trip).
//!
//! `cargo bench -p runtime --bench scout_latency`

use std::sync::Arc;
use std::time::Duration;

use hardware::{Clock, MonotonicClock};
use runtime::config::Config;
use runtime::run::{self, Devices, median_ns};
use runtime::threaded_base::ThreadedBase;
use runtime::{backend, blind::Blind};
use scout::ScoutLink;
use scout::emulator::{Emulator, EmulatorConfig};

fn main() {
    let dir = std::env::temp_dir().join(format!("gk-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scout");
    let _emu = Emulator::start(EmulatorConfig::default(), &path).unwrap();
    let c = Config::load(None, &["backend=scout".into(), "max_time_s=5.0".into()]).unwrap();
    let clock: Arc<dyn Clock> = Arc::new(MonotonicClock::new());
    let link = ScoutLink::serial(
        path.display().to_string(),
        c.robot.scout.clone(),
        Arc::clone(&clock),
    )
    .unwrap();
    let base = ThreadedBase::spawn(
        link,
        Arc::clone(&clock),
        Duration::from_millis(200),
        Duration::from_millis(200),
    )
    .unwrap();
    let monitor = base.monitor();
    let mut dev = Devices {
        base: Box::new(base),
        vision: Box::new(Blind::new(Arc::clone(&clock), 30.0)),
        kicker: None,
        mouse: None,
        referee: None,
        clock,
        start_gate: None,
    };
    let mut core = backend::core(&c, c.robot.scout.track_width_m).unwrap();
    let stats = run::run_alone(&mut dev, &mut core, &backend::loop_config(&c), None).unwrap();
    drop(dev); // joins the base thread
    let ack = monitor.ack_latencies_ns();
    let _ = std::fs::remove_dir_all(&dir);
    let ms = |ns: Option<u64>| ns.unwrap_or(0) as f64 / 1e6;
    println!(
        "{} cycles in 5 s at 30 Hz; frame capture -> command handed to the base thread: median {:.3} ms; hand-over -> robot's VM reply over the pty (no baud-rate delay; a real 38 400 baud line adds about 16 ms for the 60 bytes): median {:.2} ms (max {:.2} ms, {} commands); compute per cycle median {:.1} us",
        stats.cycles,
        ms(median_ns(&stats.frame_to_command_ns)),
        ms(median_ns(&ack)),
        ms(ack.iter().max().copied()),
        ack.len(),
        median_ns(&stats.compute_ns).unwrap_or(0) as f64 / 1e3,
    );
}
