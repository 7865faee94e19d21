//! `calibrate DIR --poses POSES.csv --out FILE [--truth TRUE.toml]`: fits the
//! omni camera's centre, radial table, rotation and mirroring against the
//! field model from 3–5 frames at roughly known spots, then its colour
//! classes, and writes the whole camera calibration (geometry and `[colours]`).

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use omnicalib::Step;
use replay::calibration::{Calibrated, Comparison, calibrate_dir, report};
use replay::dataset::read_camera_file;

/// Calibrate the omni camera from frames at marked spots.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// The frame set; its calibration.toml is the starting guess.
    dir: PathBuf,
    /// `file,x_m,y_m,heading_rad[,ball_x_m,ball_y_m]`: the frames taken at
    /// marked spots (world frame, as the manifest) and where a ball lay.
    #[arg(long)]
    poses: PathBuf,
    /// Where to write the camera calibration.
    #[arg(long)]
    out: PathBuf,
    /// A rendered set's true calibration (`true-calibration.toml`): print how
    /// far the fit is from it.
    #[arg(long)]
    truth: Option<PathBuf>,
}

fn run(args: &Args) -> Result<(), String> {
    let started = Instant::now();
    let mut progress = |step: Step| {
        let what = match step {
            Step::Observing { pass, n, of } => {
                format!("pass {pass}: finding lines, goal and posts in frame {n} of {of}")
            }
            Step::Fitting { pass, mirrored } => format!(
                "pass {pass}: fitting, image {}",
                if mirrored { "mirrored" } else { "not mirrored" }
            ),
            Step::Colours => "fitting the colour classes".to_owned(),
        };
        eprintln!("[{:5.1} s] {what}", started.elapsed().as_secs_f64());
    };
    let Calibrated {
        start,
        geometry,
        camera,
        colours,
    } = calibrate_dir(&args.dir, &args.poses, &mut progress)?;
    let truth = match &args.truth {
        Some(path) => Some(read_camera_file(path).map_err(|e| e.to_string())?),
        None => None,
    };
    let comparison =
        truth.map(|t| Comparison::of(&start.geometry, &geometry.calibration, &t.geometry));
    let mut out = std::io::stdout();
    let _ = write!(
        out,
        "{}",
        report(&start.geometry, &geometry, &colours, comparison.as_ref())
    );
    let text = camera.to_toml_string().map_err(|e| e.to_string())?;
    std::fs::write(&args.out, text).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let _ = writeln!(
        out,
        "wrote {} in {:.1} s",
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn main() -> ExitCode {
    replay::exit_code("calibrate", run(&Args::parse()))
}
