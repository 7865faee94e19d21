//! `render-set OUT_DIR [--seed N] [--grid] [--random N] [--sequence [S]] [--spots N]
//! [--max-noise S] [--profile P | --calibration FILE] [--miscalibrate SEED]
//! [--colour-shift SEED] [--ball] [--labels]`: renders a test set (frames, manifest.csv, calibration.toml)
//! reproducibly from a seed.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use replay::testset::{Profile, SetSpec, generate, generate_through};
use replay::venue::Venue;

/// Render a test set for the self-localizer.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Output directory.
    out: PathBuf,
    /// Seed of every random choice (poses, occluders, lighting, noise).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Include the report's grid plus goal-line and beside-the-post cases.
    #[arg(long)]
    grid: bool,
    /// Random frames over the defensive area.
    #[arg(long, default_value_t = 0)]
    random: usize,
    /// Most occluding robots per frame.
    #[arg(long, default_value_t = 3)]
    max_occluders: usize,
    /// Largest Gaussian noise standard deviation, grey levels.
    #[arg(long, default_value_t = 4.0)]
    max_noise: f64,
    /// Write trusted odometry (truth ± 5 cm, ± 1.7°) for every frame.
    #[arg(long)]
    odometry: bool,
    /// Render a driven path at 30 Hz of this many seconds instead of still shots
    /// (arc patrol, dashes, a 1.4 m kidnap, moving robots, slipping odometry).
    #[arg(long, num_args = 0..=1, default_missing_value = "20")]
    sequence: Option<f64>,
    /// Mirror profile.
    #[arg(long, value_enum, default_value_t = Profile::Exponential)]
    profile: Profile,
    /// Instead of random shots, calibration frames at the first N (3–5) marked
    /// spots, placed ±5 cm / ±5° off, a ball beside the robot; writes poses.csv.
    #[arg(long, value_name = "N")]
    spots: Option<usize>,
    /// A miscalibrated camera drawn from SEED: the true mirror centre 3–6 px
    /// from calibration.toml's, its radial table 3–7 % too long (the truth in
    /// true-calibration.toml, what was drawn in venue.toml).
    #[arg(long, value_name = "SEED")]
    miscalibrate: Option<u64>,
    /// Another shade of carpet and goals and a light gain of 0.5–1.4 drawn from
    /// SEED (in venue.toml).
    #[arg(long, value_name = "SEED")]
    colour_shift: Option<u64>,
    /// Render through the camera this file describes (a `calibration.toml`
    /// or a `calibrate --out` file: its centre, rotation, mirroring, radial
    /// table, body and rim; a `[colours]` table is not used) instead of
    /// --profile's; the set's calibration.toml is that geometry.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["profile", "miscalibrate"])]
    calibration: Option<PathBuf>,
    /// A ball on the carpet in every still frame.
    #[arg(long)]
    ball: bool,
    /// Write each frame's surfaces (the renderer's own class of each pixel) to
    /// labels/ (`replay --score-classes` reads them).
    #[arg(long)]
    labels: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let camera = args.profile.camera();
    let spec = SetSpec {
        seed: args.seed,
        grid: args.grid,
        random: args.random,
        max_noise: args.max_noise,
        max_occluders: args.max_occluders,
        odometry: args.odometry,
        camera,
        sequence_s: args.sequence.unwrap_or(0.0),
        venue: {
            let v = Venue::NOMINAL;
            let v = args.miscalibrate.map_or(v, |seed| v.miscalibrated(seed));
            args.colour_shift.map_or(v, |seed| v.colour_shifted(seed))
        },
        spots: args.spots.unwrap_or(0),
        ball: args.ball,
        labels: args.labels,
    };
    if args.spots.is_some_and(|n| !(3..=5).contains(&n)) {
        eprintln!("render-set: --spots must be 3–5");
        return ExitCode::from(2);
    }
    if !(spec.sequence_s.is_finite() && (0.0..=600.0).contains(&spec.sequence_s)) {
        eprintln!("render-set: --sequence must be 0–600 s");
        return ExitCode::from(2);
    }
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let result = match &args.calibration {
        None => generate(&spec, &args.out, progress),
        Some(path) => match frameset::read_camera_file(path) {
            Ok(camera) => generate_through(&spec, &camera.geometry, &args.out, progress),
            Err(e) => {
                eprintln!("render-set: {e}");
                return ExitCode::from(2);
            }
        },
    };
    bar.finish_and_clear();
    match result {
        Ok(n) => {
            let _ = writeln!(
                std::io::stdout(),
                "{n} frames written to {}",
                args.out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("render-set: {e}");
            ExitCode::from(2)
        }
    }
}
