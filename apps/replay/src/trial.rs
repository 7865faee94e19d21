//! A venue trial: a camera whose stated calibration is off under a venue's own
//! shades and light (`Venue::miscalibrated` and `colour_shifted`), calibrated
//! from frames at the marked spots, then measured on fresh scenes against the
//! same scenes rendered with the exact calibration and nominal colours. Every
//! set is rendered by [`crate::testset::generate`], so each figure can be
//! re-made with `render-set`, `calibrate` and `replay`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use omnirender::CameraModel;
use omnivision::ColourTable;
use selfloc::LocalizerConfig;

use crate::calibration::{self, Calibrated};
use crate::classes::{self, Score};
use crate::dataset::{Dataset, read_camera_file};
use crate::report::{self, GroupStats};
use crate::testset::{SetSpec, generate};
use crate::venue::Venue;

/// Added to a venue's seed for the scenes of its evaluation sets (the
/// calibration frames use the venue's seed itself).
pub const SCENE_SEED_OFFSET: u64 = 100_000;

/// One venue's trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialSpec {
    /// Seed of the venue (its miscalibration and shades) and of the
    /// calibration frames' placing.
    pub seed: u64,
    /// Calibration frames (3–5 marked spots).
    pub spots: usize,
    /// Random frames in each evaluation set.
    pub frames: usize,
    /// The camera (mirror profile).
    pub camera: CameraModel,
}

/// What a trial measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// The venue drawn.
    pub venue: Venue,
    /// The start and the fit against the true calibration.
    pub geometry: calibration::Comparison,
    /// Largest distance of a refined calibration pose from the truth, metres.
    pub pose_error_m: f64,
    /// Wall-clock seconds of the calibration (reading the frames included).
    pub seconds: f64,
    /// The venue's scenes replayed with the fitted calibration.
    pub fitted: GroupStats,
    /// The venue's scenes replayed with the stated calibration and the fixed
    /// thresholds (what a team gets without calibrating).
    pub stated: GroupStats,
    /// The same scenes rendered with the exact calibration and nominal colours,
    /// replayed with that calibration and the fixed thresholds.
    pub exact: GroupStats,
    /// The fitted colour table on the venue's scenes.
    pub colours_fitted: Score,
    /// The fixed thresholds on the nominal scenes.
    pub colours_nominal: Score,
}

fn set_spec(t: &TrialSpec, venue: Venue) -> SetSpec {
    SetSpec {
        seed: t.seed.wrapping_add(SCENE_SEED_OFFSET),
        grid: false,
        random: t.frames,
        max_occluders: 3,
        max_noise: 4.0,
        odometry: false,
        camera: t.camera,
        sequence_s: 0.0,
        venue,
        spots: 0,
        ball: true,
        labels: true,
    }
}

fn render(spec: &SetSpec, dir: &Path) -> Result<(), String> {
    generate(spec, dir, |_, _| {})
        .map(|_| ())
        .map_err(|e| e.to_string())
}

fn replayed(dir: &Path, calibration: Option<&Path>) -> Result<(Dataset, GroupStats), String> {
    let set = Dataset::load_with(dir, calibration).map_err(|e| e.to_string())?;
    let rows = report::replay(&set, LocalizerConfig::default(), |_, _| {})?;
    Ok((set, GroupStats::of(rows.iter())))
}

fn scored(set: &Dataset) -> Result<Score, String> {
    classes::score(
        set,
        &ColourTable::new(set.colours).map_err(|e| e.to_string())?,
    )
}

/// Runs one trial in `work` (created; its sets are left there for a look:
/// `spots/`, `venue/`, `exact/`, the fitted `camera.toml`).
///
/// # Errors
/// A set that cannot be rendered or read, or a calibration that fails (its
/// named error).
pub fn run(t: &TrialSpec, work: &Path) -> Result<Trial, String> {
    let venue = Venue::NOMINAL.miscalibrated(t.seed).colour_shifted(t.seed);
    let dir = |name: &str| -> PathBuf { work.join(name) };
    let spots = dir("spots");
    render(
        &SetSpec {
            seed: t.seed,
            random: 0,
            spots: t.spots,
            ball: false,
            labels: false,
            ..set_spec(t, venue)
        },
        &spots,
    )?;
    let started = Instant::now();
    let Calibrated {
        start,
        geometry,
        camera,
        ..
    } = calibration::calibrate_dir(&spots, &spots.join("poses.csv"), &mut |_| {})?;
    let seconds = started.elapsed().as_secs_f64();
    let truth =
        read_camera_file(&spots.join("true-calibration.toml")).map_err(|e| e.to_string())?;
    let truths = Dataset::load(&spots).map_err(|e| e.to_string())?.entries;
    let pose_error_m = geometry
        .frames
        .iter()
        .zip(&truths)
        .filter_map(|(f, e)| e.truth.map(|t| f.pose.position.distance(t.position)))
        .fold(0.0, f64::max);
    let camera_file = dir("camera.toml");
    let text = camera.to_toml_string().map_err(|e| e.to_string())?;
    std::fs::write(&camera_file, text).map_err(|e| format!("{}: {e}", camera_file.display()))?;

    let (at_venue, exact_dir) = (dir("venue"), dir("exact"));
    render(&set_spec(t, venue), &at_venue)?;
    render(&set_spec(t, Venue::NOMINAL), &exact_dir)?;
    let (fitted_set, fitted) = replayed(&at_venue, Some(&camera_file))?;
    let (_, stated) = replayed(&at_venue, None)?;
    let (exact_set, exact) = replayed(&exact_dir, None)?;
    Ok(Trial {
        venue,
        geometry: calibration::Comparison::of(
            &start.geometry,
            &geometry.calibration,
            &truth.geometry,
        ),
        pose_error_m,
        seconds,
        fitted,
        stated,
        exact,
        colours_fitted: scored(&fitted_set)?,
        colours_nominal: scored(&exact_set)?,
    })
}
