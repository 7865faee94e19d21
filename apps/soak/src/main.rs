//! `soak`: the goalkeeper binary driving the project's Scout emulator for N
//! seconds (default 60) under everything that goes wrong on a field at once,
//! on 127.0.0.1 only:
//!
//! - the serial line carries garbage every 0.5 s, and its cable is pulled
//!   for 0.3 s every 10 s;
//! - the referee box sends garbage among its START and STOP ([`referee`]);
//! - a teammate with the wrong key forges entries at 30 Hz (`teampeer run`
//!   with another key; needs the goalkeeper built with `team-zenoh`).
//!
//! It reports, and exits with 1 when one is missed:
//!
//! - STOPs acted on within 100 ms, of those sent: every wheel command the
//!   robot received from 100 ms after a STOP until the next START is zero
//!   (must be all; STOPs sent while the cable was out, or within 1 s of it
//!   coming back, are not counted: no program reaches a robot without a line);
//! - the loop's pace against the camera's (at least 90 %);
//! - log lines a minute (at most [`MAX_LOG_LINES_PER_MIN`]);
//! - the keeper's resident memory 5 s in and 1 s before the end (growth at
//!   most 10 %).
//!
//! ```sh
//! cargo build -p goalkeeper -p teamnet -p soak --features goalkeeper/team-zenoh,teamnet/zenoh --bins
//! target/debug/soak --seconds 60
//! ```
//!
//! Between a STOP and the next START the robot is put back where it started,
//! so every START sends the keeper driving again and each STOP is tested on
//! turning wheels.

mod referee;

use std::io::{BufRead, BufReader, Read};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Parser;
use kinematics::WheelSpeeds;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use scout::emulator::{Emulator, EmulatorConfig, Fault};

/// Log lines a minute the keeper may write under this soak: a warning per
/// STOP and START (the safe start says why it holds, once per change: about
/// 80 a minute here) and a few per cable pull (lost, retried, back: 6 pulls a
/// minute), with room for the odd one more.
const MAX_LOG_LINES_PER_MIN: f64 = 200.0;
/// The camera's frame rate: the set written here, 30 frames 1/30 s apart.
const CAMERA_HZ: f64 = 30.0;
/// Samples of the robot's wheels.
const SAMPLE: Duration = Duration::from_millis(2);

#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    /// How long the keeper runs, s.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Seed of the referee's script and the line garbage.
    #[arg(long, default_value_t = 21)]
    seed: u64,
    /// The goalkeeper binary (default: beside this one).
    #[arg(long)]
    goalkeeper: Option<PathBuf>,
    /// The `teampeer` binary that forges (default: beside this one).
    #[arg(long)]
    teampeer: Option<PathBuf>,
    /// No forging teammate (for a goalkeeper built without `team-zenoh`).
    #[arg(long)]
    no_teammate: bool,
}

fn main() {
    match run(&Cli::parse()) {
        Ok(true) => {}
        Ok(false) => std::process::exit(1),
        Err(e) => {
            eprintln!("soak: {e:#}");
            std::process::exit(2);
        }
    }
}

fn beside_me(name: &str) -> Result<PathBuf> {
    let me = std::env::current_exe().context("where this binary is")?;
    Ok(me.with_file_name(name))
}

/// A set of 30 copies of one committed frame 1/30 s apart: a 30 Hz camera
/// that sees the keeper standing 1 m in front of its goal.
fn camera_set(dir: &Path) -> Result<PathBuf> {
    let grid = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/grid");
    let set = dir.join("camera");
    std::fs::create_dir(&set)?;
    for f in ["frame_00024.png", "calibration.toml"] {
        std::fs::copy(grid.join(f), set.join(f)).with_context(|| format!("copying {f}"))?;
    }
    let mut manifest = String::from(
        "frame,time_s,file,odom_x_m,odom_y_m,odom_heading_rad,odom_trusted,truth_x_m,truth_y_m,truth_heading_rad,occluders\n",
    );
    for i in 0..30 {
        manifest.push_str(&format!(
            "{i},{},frame_00024.png,,,,,-4.0,0.5,-1.321832853785775,0\n",
            f64::from(i) / CAMERA_HZ
        ));
    }
    std::fs::write(set.join("manifest.csv"), manifest)?;
    Ok(set)
}

/// Resident memory of process `pid`, kB.
fn rss_kb(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Reads `r` line by line into `lines` on its own thread.
fn collect(r: impl Read + Send + 'static) -> Arc<Mutex<Vec<String>>> {
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&lines);
    std::thread::spawn(move || {
        for l in BufReader::new(r).lines().map_while(std::io::Result::ok) {
            if let Ok(mut v) = sink.lock() {
                v.push(l);
            }
        }
    });
    lines
}

/// Kills a child process when dropped (the soak ending early, say).
struct Reaped(Child);
impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// When the cable was out: (pulled, plugged again).
type Outages = Arc<Mutex<Vec<(Instant, Instant)>>>;

/// Line garbage every 0.5 s, the cable out for 0.3 s every 10 s, until `stop`.
fn faults(emu: &Emulator, seed: u64, outages: &Outages, stop: &AtomicBool) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5C0);
    let mut last_pull = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(500));
        let g: Vec<u8> = (0..rng.random_range(1..64)).map(|_| rng.random()).collect();
        emu.inject(Fault::Garbage(g));
        if last_pull.elapsed() >= Duration::from_secs(10) {
            let pulled = Instant::now();
            if emu.pull_cable().is_ok() {
                std::thread::sleep(Duration::from_millis(300));
                let _ = emu.plug_cable();
                if let Ok(mut o) = outages.lock() {
                    o.push((pulled, Instant::now()));
                }
            }
            last_pull = Instant::now();
        }
    }
}

fn run(cli: &Cli) -> Result<bool> {
    if !(cli.seconds.is_finite() && (5.0..=3600.0).contains(&cli.seconds)) {
        bail!("--seconds {} must be in [5, 3600]", cli.seconds);
    }
    let goalkeeper = cli
        .goalkeeper
        .clone()
        .map_or_else(|| beside_me("goalkeeper"), Ok)?;
    let teampeer = cli
        .teampeer
        .clone()
        .map_or_else(|| beside_me("teampeer"), Ok)?;
    for (bin, wanted) in [(&goalkeeper, true), (&teampeer, !cli.no_teammate)] {
        if wanted && !bin.exists() {
            bail!(
                "{} not found: build it first (see `soak --help`), or give its path",
                bin.display()
            );
        }
    }
    let dir = tempfile::tempdir()?;
    let set = camera_set(dir.path())?;
    let port = dir.path().join("scout");
    let refbox = TcpListener::bind("127.0.0.1:0")?;
    let refbox_addr = refbox.local_addr()?.to_string();
    let (keeper_port, forger_port) = (loopback::free_port()?, loopback::free_port()?);
    let mut rng = ChaCha8Rng::seed_from_u64(cli.seed);
    let key = |rng: &mut ChaCha8Rng| -> String {
        (0..32)
            .map(|_| char::from(b'a' + rng.random_range(0..26_u8)))
            .collect()
    };
    let (right_key, wrong_key) = (key(&mut rng), key(&mut rng));

    let mut args: Vec<String> = vec![
        "--backend".into(),
        "scout".into(),
        "--port".into(),
        port.display().to_string(),
        "--camera".into(),
        format!("frames:{}", set.display()),
        "--refbox".into(),
        refbox_addr,
        "--log-format".into(),
        "json".into(),
    ];
    let sets = [
        "scout.reply_timeout_ms=200".to_string(),
        "refbox.reconnect_period_ms=100".into(),
        "start_pose.x_m=-4.0".into(),
        "start_pose.y_m=0.5".into(),
        "start_pose.heading_rad=-1.321832853785775".into(),
        format!("max_time_s={}", cli.seconds),
    ];
    let team = [
        "team.transport=\"zenoh\"".to_string(),
        format!("team.listen=[\"tcp/127.0.0.1:{keeper_port}\"]"),
    ];
    for s in sets.iter().chain(team.iter().filter(|_| !cli.no_teammate)) {
        args.push("--set".into());
        args.push(s.clone());
    }
    let started = Instant::now();
    let mut keeper = Reaped(
        Command::new(&goalkeeper)
            .args(&args)
            .env("SOCROB_TEAM_KEY", &right_key)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("starting {}", goalkeeper.display()))?,
    );
    let pid = keeper.0.id();
    let stdout = collect(keeper.0.stdout.take().context("stdout")?);
    let stderr = collect(keeper.0.stderr.take().context("stderr")?);
    let _forger = if cli.no_teammate {
        None
    } else {
        Some(Reaped(
            Command::new(&teampeer)
                .args(["run", "--id", "2", "--rate-hz", "30"])
                .args(["--listen", &format!("tcp/127.0.0.1:{forger_port}")])
                .args(["--connect", &format!("tcp/127.0.0.1:{keeper_port}")])
                .args(["--seconds", &format!("{}", cli.seconds)])
                .args(["--key-env", "SOAK_WRONG_KEY"])
                .env("SOAK_WRONG_KEY", &wrong_key)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .with_context(|| format!("starting {}", teampeer.display()))?,
        ))
    };

    // The emulator's pty is opened after the children are spawned: a child
    // that inherited its master would keep the pty alive through a pulled
    // cable, and the keeper would see timeouts instead of a hang-up, for ever
    // (the first soak found that). The keeper retries the port meanwhile.
    let emu = Arc::new(Emulator::start(EmulatorConfig::default(), &port)?);
    let stop = Arc::new(AtomicBool::new(false));
    let sent: referee::Log = Arc::default();
    let outages: Outages = Arc::default();
    let threads = [
        {
            let (stop, sent, seed) = (Arc::clone(&stop), Arc::clone(&sent), cli.seed);
            let (emu, home) = (Arc::clone(&emu), emu.with_robot(|r| r.pose()));
            std::thread::spawn(move || {
                let place = || emu.with_robot(|r| r.place(home));
                referee::serve(&refbox, seed, &sent, &stop, &place);
            })
        },
        {
            let (stop, outages, emu, seed) = (
                Arc::clone(&stop),
                Arc::clone(&outages),
                Arc::clone(&emu),
                cli.seed,
            );
            std::thread::spawn(move || faults(&emu, seed, &outages, &stop))
        },
    ];

    // The wheels every 2 ms, and the memory 5 s in and 1 s before the end.
    let mut samples: Vec<(Instant, bool)> = Vec::new();
    let (mut rss_start, mut rss_end) = (None, None);
    let end = Duration::from_secs_f64(cli.seconds);
    let deadline = end + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = keeper.0.try_wait()? {
            break s;
        }
        let t = started.elapsed();
        if t > deadline {
            bail!("the keeper did not end within 30 s of max_time_s");
        }
        if rss_start.is_none() && t >= Duration::from_secs(5) {
            rss_start = rss_kb(pid);
        }
        if t + Duration::from_secs(1) <= end {
            rss_end = rss_kb(pid).or(rss_end);
        }
        let moving = emu.with_robot(|r| r.commanded() != WheelSpeeds::ZERO);
        samples.push((Instant::now(), moving));
        std::thread::sleep(SAMPLE);
    };
    stop.store(true, Ordering::Relaxed);
    for t in threads {
        let _ = t.join();
    }
    let elapsed = started.elapsed().as_secs_f64();
    std::thread::sleep(Duration::from_millis(200));
    let out = stdout.lock().map(|v| v.clone()).unwrap_or_default();
    let err = stderr.lock().map(|v| v.clone()).unwrap_or_default();
    if !status.success() {
        bail!(
            "the keeper failed ({status}):\n{}",
            err.iter()
                .rev()
                .take(10)
                .rev()
                .cloned()
                .collect::<Vec<_>>()
                .join("\n")
        );
    }

    let report = evaluate(
        &sent.lock().map(|v| v.clone()).unwrap_or_default(),
        &outages.lock().map(|v| v.clone()).unwrap_or_default(),
        &samples,
    );
    let cycles: f64 = out
        .iter()
        .find_map(|l| l.split_once(" cycles, ")?.0.trim().parse().ok())
        .context("no cycle count in the keeper's output")?;
    let pace = cycles / (cli.seconds * CAMERA_HZ);
    let per_min = err.len() as f64 / (elapsed / 60.0);
    let growth = match (rss_start, rss_end) {
        (Some(a), Some(b)) if a > 0 => b as f64 / a as f64 - 1.0,
        _ => bail!("no resident memory read from /proc/{pid}/status"),
    };
    println!("soak: {:.0} s, seed {}", cli.seconds, cli.seed);
    println!(
        "STOPs acted on within 100 ms: {} of {} ({} sent while the wheels turned; {} more during or right after a pulled cable, not counted)",
        report.acted, report.counted, report.while_moving, report.excluded
    );
    println!(
        "loop pace: {cycles} cycles in {:.0} s, {:.1} % of the camera's {CAMERA_HZ} Hz",
        cli.seconds,
        100.0 * pace
    );
    println!(
        "log lines: {} in {elapsed:.0} s, {per_min:.0} a minute (bound {MAX_LOG_LINES_PER_MIN})",
        err.len()
    );
    println!(
        "resident memory: {} kB at 5 s, {} kB 1 s before the end, {:+.1} %",
        rss_start.unwrap_or(0),
        rss_end.unwrap_or(0),
        100.0 * growth
    );
    let mut reactions = report.reactions_s.clone();
    reactions.sort_by(f64::total_cmp);
    if let (Some(median), Some(max)) = (reactions.get(reactions.len() / 2), reactions.last()) {
        println!(
            "STOP to the last turning command: median {:.0} ms, max {:.0} ms",
            1e3 * median,
            1e3 * max
        );
    }
    for l in out.iter().filter(|l| l.starts_with("team network:")) {
        println!("keeper's {l}");
    }
    let missed: Vec<&str> = [
        (
            report.acted < report.counted || report.counted == 0,
            "STOPs",
        ),
        (pace < 0.9, "pace"),
        (per_min > MAX_LOG_LINES_PER_MIN, "log lines"),
        (growth > 0.10, "memory"),
    ]
    .iter()
    .filter(|(m, _)| *m)
    .map(|(_, n)| *n)
    .collect();
    if missed.is_empty() {
        println!("soak: every target met");
    } else {
        println!("soak: MISSED {}", missed.join(", "));
    }
    Ok(missed.is_empty())
}

/// The STOPs' verdicts.
#[derive(Debug, Default)]
struct StopReport {
    counted: usize,
    acted: usize,
    while_moving: usize,
    excluded: usize,
    /// For each counted STOP, how long after it the wheels were last
    /// commanded to turn before the next START (0: never), s.
    reactions_s: Vec<f64>,
}

/// Every STOP is acted on when no sample from 100 ms after it until the next
/// START shows the wheels commanded.
fn evaluate(
    sent: &[referee::Sent],
    outages: &[(Instant, Instant)],
    samples: &[(Instant, bool)],
) -> StopReport {
    let mut r = StopReport::default();
    let second = Duration::from_secs(1);
    for (i, s) in sent.iter().enumerate().filter(|(_, s)| !s.start) {
        let until = sent.get(i + 1).map(|n| n.at);
        if outages
            .iter()
            .any(|(a, b)| s.at + second >= *a && s.at <= *b + second)
        {
            r.excluded += 1;
            continue;
        }
        let window: Vec<&(Instant, bool)> = samples
            .iter()
            .filter(|(t, _)| *t >= s.at && until.is_none_or(|u| *t < u))
            .collect();
        if window
            .last()
            .is_none_or(|(t, _)| *t < s.at + Duration::from_millis(100))
        {
            continue;
        }
        let reaction = window
            .iter()
            .filter(|(_, m)| *m)
            .map(|(t, _)| t.duration_since(s.at).as_secs_f64())
            .fold(0.0, f64::max);
        r.counted += 1;
        r.acted += usize::from(reaction < 0.1);
        if reaction >= 0.1 {
            let g = &s.garbage;
            println!(
                "STOP not acted on in 100 ms: the wheels turned {:.0} ms after it; {} bytes of garbage before it, starting {:?}",
                1e3 * reaction,
                g.len(),
                String::from_utf8_lossy(&g[..g.len().min(40)])
            );
        }
        r.reactions_s.push(reaction);
        r.while_moving += usize::from(
            samples
                .iter()
                .rev()
                .find(|(t, _)| *t <= s.at)
                .is_some_and(|(_, m)| *m),
        );
    }
    r
}
