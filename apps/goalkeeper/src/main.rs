//! `goalkeeper`: the keeper on the simulated robot (default) or a real Scout;
//! `goalkeeper replay FILE` reruns a recording and checks it bit for bit.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use runtime::config::Config;
use runtime::program::{self, Finished, Progress};
use runtime::recording::{Recording, replay};
use runtime::run::median_ns;
use simrobot::Pace;
use tracing::error;

/// The SocRob goalkeeper.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Configuration file (TOML); defaults are built in.
    #[arg(long, short)]
    config: Option<PathBuf>,
    /// Override any setting: `--set sim.camera.rate_hz=10 --set keeper.preset=report`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Hardware backend.
    #[arg(long, value_enum)]
    backend: Option<Backend>,
    /// Serial device of the Scout.
    #[arg(long)]
    port: Option<String>,
    /// The omni camera of a real robot: `v4l:/dev/video0` or `frames:DIR`.
    #[arg(long, value_name = "SPEC")]
    camera: Option<String>,
    /// The front camera of a real robot: `v4l:/dev/video1` or `frames:DIR`.
    #[arg(long, value_name = "SPEC")]
    front_camera: Option<String>,
    /// The referee box's base-station server, `HOST:PORT`.
    #[arg(long, value_name = "HOST:PORT")]
    refbox: Option<String>,
    /// Play only the first N shots (simulated backend).
    #[arg(long)]
    shots: Option<usize>,
    /// Record every cycle to FILE.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Run simulated time at wall-clock pace.
    #[arg(long)]
    real_time: bool,
    /// Send each cycle's telemetry to a viewer (`viewer --live`) at ADDR.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:5140")]
    view: Option<String>,
    /// Log filter (tracing EnvFilter syntax), e.g. `debug`.
    #[arg(long, default_value = "warn")]
    log: String,
    /// Log lines as `text` (coloured only on a terminal) or `json` (one object a line).
    #[arg(long, value_name = "FORMAT", default_value = "text")]
    log_format: runtime::logging::LogFormat,
}

/// The `--backend` choices (the configuration's `backend` key).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Backend {
    /// The simulated robot playing a series of shots.
    Sim,
    /// A Nomadic Scout on a serial port.
    Scout,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Rerun a recording's inputs and check the outputs are bit-for-bit the same.
    Replay {
        /// The recording.
        file: PathBuf,
    },
    /// The same shots with an occluder hiding part of each from the keeper:
    /// without it, with it (own view only), with it and the defender's team ball.
    TeamBall,
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = runtime::logging::init(&cli.log, cli.log_format) {
        eprintln!("goalkeeper: {e}");
        std::process::exit(1);
    }
    let result = match &cli.command {
        Some(Command::Replay { file }) => replay_file(file),
        Some(Command::TeamBall) => config(&cli).and_then(|c| {
            let started = std::time::Instant::now();
            let cols = runtime::team_ball::compare(&c)?;
            print!("{}", runtime::team_ball::table(&cols));
            println!("({:.1} s)", started.elapsed().as_secs_f64());
            Ok(())
        }),
        None => keep_goal(&cli),
    };
    if let Err(e) = result {
        error!("{e:#}");
        eprintln!("goalkeeper: {e:#}");
        std::process::exit(1);
    }
}

fn config(cli: &Cli) -> Result<Config> {
    let mut sets = cli.sets.clone();
    if let Some(b) = cli.backend {
        sets.push(format!(
            "backend={}",
            match b {
                Backend::Sim => "sim",
                Backend::Scout => "scout",
            }
        ));
    }
    if let Some(p) = &cli.port {
        sets.push(format!("port={p:?}"));
    }
    if let Some(c) = &cli.camera {
        sets.push(format!("camera={c:?}"));
    }
    if let Some(c) = &cli.front_camera {
        sets.push(format!("front_camera={c:?}"));
    }
    if let Some(r) = &cli.refbox {
        sets.push(format!("refbox.address={r:?}"));
    }
    if let Some(n) = cli.shots {
        sets.push(format!("shots.limit={n}"));
    }
    if let Some(r) = &cli.record {
        sets.push(format!("record={:?}", r.display().to_string()));
    }
    if cli.real_time {
        sets.push("sim.pace=\"real_time\"".into());
    }
    if let Some(v) = &cli.view {
        sets.push(format!("view={v:?}"));
    }
    Config::load(cli.config.as_deref(), &sets).context("configuration")
}

fn keep_goal(cli: &Cli) -> Result<()> {
    let config = config(cli)?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
    }
    let started = std::time::Instant::now();
    let done = program::keep_goal(&config, &stop, &mut |p| match p {
        Progress::Viewing(dest) => {
            println!("telemetry to udp://{dest} (watch with `viewer --live {dest}`)");
        }
        Progress::Shot { outcome: r, total } => {
            let s = r.shot;
            println!(
                "shot {:>4}/{total}: from ({:+.2}, {:.2}) m at {:.1} m/s to x = {:+.2} m: {:?} at {:.2} s",
                r.index + 1,
                s.start.x,
                s.start.y,
                s.speed_mps,
                s.aim_x_m,
                r.result.outcome,
                r.result.time_s
            );
        }
    })?;
    if let Some(s) = done.score {
        println!(
            "{} shots: {} saves, {} goals, {} wide, {} stopped: save rate {:.1} % (saves / (saves + goals)) in {:.1} s{}",
            s.saves + s.goals + s.wide + s.stopped,
            s.saves,
            s.goals,
            s.wide,
            s.stopped,
            100.0 * f64::from(s.saves) / f64::from((s.saves + s.goals).max(1)),
            started.elapsed().as_secs_f64(),
            if config.robot.sim.pace == Pace::RealTime {
                " (real time)"
            } else {
                ""
            },
        );
    }
    report(&done);
    Ok(())
}

fn report(done: &Finished) {
    let stats = &done.stats;
    println!(
        "{} cycles, {} frames dropped, {} watchdog stops, {} kicks, {} cycles on a teammate's ball; compute per cycle median {:.1} µs; frame capture to command median {:.1} ms (backend clock)",
        stats.cycles,
        stats.dropped_frames,
        stats.watchdog_stops,
        stats.kicks,
        stats.team_ball_cycles,
        median_ns(&stats.compute_ns).unwrap_or(0) as f64 / 1e3,
        median_ns(&stats.frame_to_command_ns).unwrap_or(0) as f64 / 1e6,
    );
    let t = stats.track_frames;
    println!(
        "SelfLocalize entered {} times; tracked pose on {} frames, doubtful {}, lost {}",
        stats.self_localize_entries, t.tracking, t.doubtful, t.lost
    );
    if let Some(n) = done.network {
        println!("team network: {n}");
    }
    if let Some(s) = done.view {
        println!(
            "telemetry: {} snapshots offered, {} sent, {} not delivered, {} replaced before sending, {} dropped while the sender held the slot",
            s.offered, s.sent, s.send_failures, s.replaced, s.busy
        );
    }
    if let Some(n) = done.recorded {
        println!("recorded {n} cycles");
    }
}

fn replay_file(file: &std::path::Path) -> Result<()> {
    let rec = Recording::read(file).with_context(|| format!("reading {}", file.display()))?;
    if rec.trailing_bytes > 0 {
        println!(
            "note: {} bytes after the last complete cycle (a run cut short) are ignored",
            rec.trailing_bytes
        );
    }
    match replay(&rec)? {
        None => {
            println!(
                "replayed {} cycles: every output bit-for-bit equal to the recording",
                rec.cycles.len()
            );
            Ok(())
        }
        Some(m) => bail!(
            "cycle {} differs: recorded {:?}, replayed {:?}",
            m.cycle,
            m.recorded.twist,
            m.replayed.twist
        ),
    }
}
