//! `replay DIR [--calibration FILE] [--out FILE.csv|.json] [--debug-images DIR] [--odometry-gate M] [--track]`:
//! runs the self-localizer (or with `--track` the pose tracker) over a set of
//! frames and prints a line per frame and a summary by region.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use replay::dataset::Dataset;
use replay::report::{self, FrameRow, Status};
use selfloc::{LocalizerConfig, PoseTrackerConfig};

/// Replay the goal-post self-localizer over a directory of frames.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Directory with calibration.toml, manifest.csv and the PNG frames.
    dir: PathBuf,
    /// A camera file (`calibrate --out`) to use instead of the set's
    /// calibration.toml: its geometry, and its [colours] when it has them.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Write every row to this file (.csv or .json).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the stage images of every frame into this directory.
    #[arg(long)]
    debug_images: Option<PathBuf>,
    /// Reject a posture this far (metres) from trusted odometry.
    #[arg(long)]
    odometry_gate: Option<f64>,
    /// Run the pose tracker through the set in manifest order (odometry columns
    /// predict) instead of the single-frame localizer on each frame.
    #[arg(long)]
    track: bool,
    /// Do not print a line per frame.
    #[arg(long)]
    quiet: bool,
    /// Instead of localizing: score the colour table against the renderer's
    /// class of every pixel (a set rendered with `render-set --labels`).
    #[arg(long)]
    score_classes: bool,
}

fn write_rows(path: &PathBuf, rows: &[FrameRow]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    if json {
        serde_json::to_writer_pretty(file, rows).map_err(|e| err(&e))
    } else {
        let mut w = csv::Writer::from_writer(file);
        for r in rows {
            // Flatten the region enum to its name for CSV.
            w.serialize(CsvRow::from(r)).map_err(|e| err(&e))?;
        }
        w.flush().map_err(|e| err(&e))
    }
}

#[derive(serde::Serialize)]
struct CsvRow<'a> {
    frame: u64,
    file: &'a str,
    status: Status,
    stage: Option<&'a str>,
    message: Option<&'a str>,
    region: Option<&'static str>,
    occluders: Option<u32>,
    x_m: Option<f64>,
    y_m: Option<f64>,
    heading_rad: Option<f64>,
    sigma_x_m: Option<f64>,
    sigma_y_m: Option<f64>,
    sigma_heading_rad: Option<f64>,
    foot_points: Option<u16>,
    post_bearings: Option<u8>,
    line_points: Option<u16>,
    error_m: Option<f64>,
    heading_error_rad: Option<f64>,
    time_us: Option<f64>,
}

impl<'a> From<&'a FrameRow> for CsvRow<'a> {
    fn from(r: &'a FrameRow) -> Self {
        Self {
            frame: r.frame,
            file: &r.file,
            status: r.status,
            stage: r.stage.as_deref(),
            message: r.message.as_deref(),
            region: r.region.map(replay::region::Region::name),
            occluders: r.occluders,
            x_m: r.x_m,
            y_m: r.y_m,
            heading_rad: r.heading_rad,
            sigma_x_m: r.sigma_x_m,
            sigma_y_m: r.sigma_y_m,
            sigma_heading_rad: r.sigma_heading_rad,
            foot_points: r.foot_points,
            post_bearings: r.post_bearings,
            line_points: r.line_points,
            error_m: r.error_m,
            heading_error_rad: r.heading_error_rad,
            time_us: r.time_us,
        }
    }
}

fn run(args: &Args) -> Result<(), String> {
    let set =
        Dataset::load_with(&args.dir, args.calibration.as_deref()).map_err(|e| e.to_string())?;
    if args.score_classes {
        let table = omnivision::ColourTable::new(set.colours).map_err(|e| e.to_string())?;
        let score = replay::classes::score(&set, &table)?;
        let _ = write!(std::io::stdout(), "{}", replay::classes::table(&score));
        return Ok(());
    }
    let mut config = LocalizerConfig::default();
    if let Some(gate) = args.odometry_gate {
        config.odometry_gate_m = gate;
    }
    if let Some(dir) = &args.debug_images {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let bar = ProgressBar::new(set.entries.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut debug_error = None;
    let print = |row: &FrameRow| {
        if !args.quiet {
            // A hidden bar (output not a terminal) drops println; print directly.
            if bar.is_hidden() {
                // A closed pipe (e.g. `| head`) is not an error worth a panic.
                let _ = writeln!(std::io::stdout(), "{}", row.line());
            } else {
                bar.println(row.line());
            }
        }
        bar.inc(1);
    };
    let mut debug = |row: &FrameRow, frame: Option<(&image::RgbImage, &selfloc::Localizer)>| {
        if let (Some(dir), Some((img, loc))) = (&args.debug_images, frame) {
            let pose = match (row.x_m, row.y_m, row.heading_rad) {
                (Some(x), Some(y), Some(h)) => Some(field::Pose2::from_xy_heading(x, y, h)),
                _ => None,
            };
            if let Err(e) = replay::debug::write_stages(dir, row.frame, img, loc, &set.field, pose)
            {
                debug_error.get_or_insert(e.to_string());
            }
        }
    };
    let rows = if args.track {
        report::track(&set, config, PoseTrackerConfig::default(), |row, frame| {
            print(row);
            debug(row, frame.map(|(img, t)| (img, t.localizer())));
        })?
    } else {
        report::replay(&set, config, |row, frame| {
            print(row);
            debug(row, frame);
        })?
    };
    bar.finish_and_clear();
    if let Some(e) = debug_error {
        eprintln!("warning: some debug images were not written: {e}");
    }
    let _ = write!(std::io::stdout(), "{}", report::summary(&rows));
    if args.track {
        let _ = write!(std::io::stdout(), "{}", report::track_summary(&set, &rows));
    }
    if let Some(out) = &args.out {
        write_rows(out, &rows)?;
    }
    Ok(())
}

fn main() -> ExitCode {
    replay::exit_code("replay", run(&Args::parse()))
}
