//! `venue-trial [--seeds A..B] [--spots N] [--frames N] [--profile P] [--work DIR] [--keep] [--servo] [--reuse]`:
//! for each venue seed, a miscalibrated, colour-shifted camera calibrated from
//! N frames at the marked spots, then the targets measured on fresh
//! scenes: the geometry against the truth, the colour classes against the
//! renderer's, replay against the same scenes rendered exactly, the time.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use omnivision::ColourClass;
use replay::classes::{ClassCounts, Score};
use replay::report::GroupStats;
use replay::testset::Profile;
use replay::trial::{Trial, TrialSpec, run};

/// Calibrate rendered venues and measure the calibrations.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Venue seeds, `A..B` (B excluded).
    #[arg(long, default_value = "1..4", value_parser = parse_range)]
    seeds: std::ops::Range<u64>,
    /// Calibration frames per venue (3–5 marked spots).
    #[arg(long, default_value_t = 3)]
    spots: usize,
    /// Random frames in each evaluation set.
    #[arg(long, default_value_t = 200)]
    frames: usize,
    /// Mirror profile.
    #[arg(long, value_enum, default_value_t = Profile::Exponential)]
    profile: Profile,
    /// Where the sets are rendered (one directory per venue, removed after it
    /// unless `--keep`); default: the system's temporary directory.
    #[arg(long)]
    work: Option<PathBuf>,
    /// Keep each venue's sets.
    #[arg(long)]
    keep: bool,
    /// Set the camera's exposure with the servo of `[camera_settings.servo]`
    /// (the lines' white at 200) before the calibration frames, and hold it
    /// for the evaluation frames: the procedure's first step. Without it the
    /// camera keeps the nominal exposure, and a bright venue clips.
    #[arg(long)]
    servo: bool,
    /// With `--keep --work DIR`: the evaluation sets a run with the same
    /// seeds, frames, profile and servo left in DIR are scored again instead
    /// of rendered (the calibration frames are rendered anew): a change of
    /// the colour fit re-measured in a fraction of the time.
    #[arg(long, requires = "work")]
    reuse: bool,
}

fn parse_range(s: &str) -> Result<std::ops::Range<u64>, String> {
    let (a, b) = s.split_once("..").ok_or("expected A..B")?;
    let (a, b): (u64, u64) = (
        a.parse().map_err(|e| format!("{a}: {e}"))?,
        b.parse().map_err(|e| format!("{b}: {e}"))?,
    );
    if a >= b || b - a > 1000 {
        return Err(format!("{s}: want A < B, at most 1000 venues"));
    }
    Ok(a..b)
}

fn pct(a: usize, b: usize) -> f64 {
    100.0 * a as f64 / b.max(1) as f64
}

fn add(total: &mut Score, s: &Score) {
    for (t, c) in total.classes.iter_mut().zip(&s.classes) {
        t.truth += c.truth;
        t.given += c.given;
        t.both += c.both;
    }
    total.frames += s.frames;
}

fn sum(stats: impl Iterator<Item = GroupStats>) -> (usize, usize, usize, usize) {
    stats.fold((0, 0, 0, 0), |(f, p, w, x), g| {
        (f + g.frames, p + g.posed, w + g.within_spec, x + g.wrong)
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn print_summary(out: &mut impl std::io::Write, trials: &[Trial]) {
    let n = trials.len();
    let centre: Vec<f64> = trials.iter().map(|t| t.geometry.fitted.centre_px).collect();
    let dist: Vec<f64> = trials.iter().map(|t| t.geometry.fitted.distance).collect();
    let geometry_ok = trials
        .iter()
        .filter(|t| t.geometry.fitted.centre_px < 0.5 && t.geometry.fitted.distance < 0.02)
        .count();
    let _ = writeln!(
        out,
        "geometry: centre within 0.5 px and distances within 2 % on {geometry_ok} of {n} venues; centre off median {:.3} max {:.3} px; distances median {:.2} max {:.2} %",
        median(centre.clone()),
        centre.iter().copied().fold(0.0, f64::max),
        100.0 * median(dist.clone()),
        100.0 * dist.iter().copied().fold(0.0, f64::max),
    );
    let mut fitted = Score::default();
    let mut nominal = Score::default();
    for t in trials {
        add(&mut fitted, &t.colours_fitted);
        add(&mut nominal, &t.colours_nominal);
    }
    let _ = writeln!(
        out,
        "colours: recall / precision %, fitted table at the venues vs the fixed thresholds on the nominal scenes (the pixels missed and wrongly given; F1 %, both at once):"
    );
    let (mut scored, mut below) = (0, Vec::new());
    for (k, c) in ColourClass::KNOWN.iter().enumerate() {
        let (a, b) = (fitted.classes[k], nominal.classes[k]);
        if a.truth + b.truth == 0 {
            continue;
        }
        let f1 = |x: &ClassCounts| 100.0 * x.f1().unwrap_or(0.0);
        scored += 1;
        if !a.at_least_as_well_as(&b) {
            below.push(format!("{c:?} ({:.3} vs {:.3} %)", f1(&a), f1(&b)));
        }
        // The pixels behind the rounded figures: a class of a million
        // pixels moves its recall by 0.01 with a hundred of them.
        let _ = writeln!(
            out,
            "  {:<7} {:6.2} / {:6.2}   vs {:6.2} / {:6.2}   missed / wrong px {} / {} of {} vs {} / {} of {}   F1 {:.3} vs {:.3}",
            format!("{c:?}"),
            100.0 * a.recall(),
            100.0 * a.precision(),
            100.0 * b.recall(),
            100.0 * b.precision(),
            a.truth.saturating_sub(a.both),
            a.given.saturating_sub(a.both),
            a.truth,
            b.truth.saturating_sub(b.both),
            b.given.saturating_sub(b.both),
            b.truth,
            f1(&a),
            f1(&b),
        );
    }
    let _ = writeln!(
        out,
        "colours by F1: the fitted table at least the fixed thresholds' on {} of {scored} classes{}",
        scored - below.len(),
        if below.is_empty() {
            String::new()
        } else {
            format!("; below: {}", below.join(", "))
        }
    );
    for (name, stats) in [
        ("fitted", sum(trials.iter().map(|t| t.fitted.clone()))),
        ("exact", sum(trials.iter().map(|t| t.exact.clone()))),
        ("stated", sum(trials.iter().map(|t| t.stated.clone()))),
    ] {
        let (frames, posed, within, wrong) = stats;
        let _ = writeln!(
            out,
            "end to end, {name:<6}: {within} of {frames} frames posed in spec ({:.1} %), posed {posed}, wrong {wrong}",
            pct(within, frames)
        );
    }
    let secs: Vec<f64> = trials.iter().map(|t| t.seconds).collect();
    let _ = writeln!(
        out,
        "speed: calibration median {:.2} s, max {:.2} s",
        median(secs.clone()),
        secs.iter().copied().fold(0.0, f64::max)
    );
}

fn main() -> ExitCode {
    let args = Args::parse();
    if !(3..=5).contains(&args.spots) {
        eprintln!("venue-trial: --spots must be 3–5");
        return ExitCode::from(2);
    }
    if !(1..=5000).contains(&args.frames) {
        eprintln!("venue-trial: --frames must be 1–5000");
        return ExitCode::from(2);
    }
    let work = args.work.clone().unwrap_or_else(std::env::temp_dir);
    let mut out = std::io::stdout();
    let _ = writeln!(
        out,
        "seed  centre px start→fit  distances % start→fit  pose m  calib s  in spec % fitted / exact / stated  wrong f/e/s"
    );
    let mut trials = Vec::new();
    let mut failed = 0;
    for seed in args.seeds.clone() {
        let dir = work.join(format!("venue-trial-{seed}"));
        let spec = TrialSpec {
            seed,
            spots: args.spots,
            frames: args.frames,
            camera: args.profile.camera(),
            servo: args.servo,
            reuse: args.reuse,
        };
        let result = run(&spec, &dir);
        if !args.keep {
            let _ = std::fs::remove_dir_all(&dir);
        }
        match result {
            Ok(t) => {
                let g = &t.geometry;
                let _ = writeln!(
                    out,
                    "{seed:<5} {:5.2} → {:5.3}          {:5.2} → {:5.2}          {:.3}   {:6.2}   {:5.1} / {:5.1} / {:5.1}              {}/{}/{}",
                    g.start.centre_px,
                    g.fitted.centre_px,
                    100.0 * g.start.distance,
                    100.0 * g.fitted.distance,
                    t.pose_error_m,
                    t.seconds,
                    pct(t.fitted.within_spec, t.fitted.frames),
                    pct(t.exact.within_spec, t.exact.frames),
                    pct(t.stated.within_spec, t.stated.frames),
                    t.fitted.wrong,
                    t.exact.wrong,
                    t.stated.wrong
                );
                if args.servo {
                    let _ = writeln!(
                        out,
                        "      exposure {:.2} (light gain {:.2}), settled in {} renders",
                        t.venue.exposure,
                        t.venue.gain.unwrap_or(1.0),
                        t.servo_rounds
                    );
                }
                trials.push(t);
            }
            Err(e) => {
                failed += 1;
                let _ = writeln!(out, "{seed:<5} calibration failed: {e}");
            }
        }
    }
    let _ = writeln!(
        out,
        "{} venues, {failed} failed to calibrate",
        trials.len() + failed
    );
    print_summary(&mut out, &trials);
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
