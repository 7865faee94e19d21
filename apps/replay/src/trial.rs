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
use v4l2camera::servo::{Knobs, Servo, ServoConfig};
use v4l2camera::{Control, ControlRange};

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
    /// Set the camera's exposure with the servo on the lines' white before
    /// the calibration frames (the procedure's first step), and hold it.
    pub servo: bool,
    /// Keep the evaluation sets already in the work directory when they were
    /// rendered from the same spec (`RENDERED_WITH`): a change of the colour
    /// fit or the tables re-measured without re-rendering. The calibration
    /// frames are rendered anew (the servo's included: a few frames).
    pub reuse: bool,
}

/// What a trial measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// The venue drawn (with the exposure the servo set, 1 without).
    pub venue: Venue,
    /// Calibration-frame renders the servo took to settle (0 without).
    pub servo_rounds: usize,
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

/// The file in an evaluation set's directory that records the spec it was
/// rendered from (its `Debug` text: every field, floats exactly).
pub const RENDERED_WITH: &str = "rendered-with.txt";

/// Renders an evaluation set, unless `reuse` and `dir` holds one rendered
/// from the same spec (`RENDERED_WITH`, written last: a set cut short has
/// none). Returns whether it rendered.
fn render_or_reuse(spec: &SetSpec, dir: &Path, reuse: bool) -> Result<bool, String> {
    let stamp = dir.join(RENDERED_WITH);
    let text = format!("{spec:?}\n");
    if reuse && std::fs::read_to_string(&stamp).is_ok_and(|s| s == text) {
        return Ok(false);
    }
    let _ = std::fs::remove_file(&stamp);
    render(spec, dir)?;
    std::fs::write(&stamp, text).map_err(|e| format!("{}: {e}", stamp.display()))?;
    Ok(true)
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

/// The servo's exposure setting for the nominal exposure: 10 ms.
const NOMINAL_EXPOSURE_100US: i64 = 100;
/// Renders of the calibration frames the servo may take to settle (it
/// corrects 60 % of the error in the logarithm per look: four or five do).
const SERVO_ROUNDS: usize = 12;

/// Renders the calibration frames into `spots` as `spec` says, with the
/// camera's exposure set as the servo of `[camera_settings.servo]` (its
/// defaults: the lines' white at 200) sets it while the robot stands on the
/// first spot, re-rendering after every change: the renderer scales the light before it clips, as exposure
/// does. Gain and white balance stay: the trial's camera has no such knobs
/// (the light's tint is drawn anew every frame). Returns the venue with its
/// exposure and the renders taken.
fn settle_exposure(spec: &SetSpec, spots: &Path) -> Result<(Venue, usize), String> {
    render(spec, spots)?;
    let config = ServoConfig {
        every_frames: 1,
        ..ServoConfig::default()
    };
    let knobs = Knobs {
        exposure: Some(ControlRange {
            min: 1,
            max: 100 * NOMINAL_EXPOSURE_100US,
            step: 1,
            value: NOMINAL_EXPOSURE_100US,
        }),
        ..Knobs::default()
    };
    // The whole frame: beyond the rim is black and the own body dark grey,
    // neither among the brightest grey-white pixels the lines are.
    let mut servo = Servo::new(config, None, knobs);
    let mut venue = spec.venue;
    for round in 1..=SERVO_ROUNDS {
        if round > 1 {
            render(&SetSpec { venue, ..*spec }, spots)?;
        }
        let path = spots.join("spot_0.png");
        let frame = image::open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .to_rgb8();
        let set = servo
            .observe(&frame)
            .into_iter()
            .find_map(|(c, v)| (c == Control::ExposureAbsolute).then_some(v));
        match set {
            Some(v) => venue.exposure = v as f64 / NOMINAL_EXPOSURE_100US as f64,
            None => return Ok((venue, round)),
        }
    }
    Err(format!(
        "the exposure servo did not settle in {SERVO_ROUNDS} renders (exposure {:.3})",
        venue.exposure
    ))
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
    let spots_spec = SetSpec {
        seed: t.seed,
        random: 0,
        spots: t.spots,
        ball: false,
        labels: false,
        ..set_spec(t, venue)
    };
    let (venue, servo_rounds) = if t.servo {
        settle_exposure(&spots_spec, &spots)?
    } else {
        render(&spots_spec, &spots)?;
        (venue, 0)
    };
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
    render_or_reuse(&set_spec(t, venue), &at_venue, t.reuse)?;
    render_or_reuse(&set_spec(t, Venue::NOMINAL), &exact_dir, t.reuse)?;
    let (fitted_set, fitted) = replayed(&at_venue, Some(&camera_file))?;
    let (_, stated) = replayed(&at_venue, None)?;
    let (exact_set, exact) = replayed(&exact_dir, None)?;
    Ok(Trial {
        venue,
        servo_rounds,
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

#[cfg(test)]
mod tests {
    use super::*;
    use v4l2camera::servo::{Reference, measure};

    /// The lines' white in `dir`'s first spot frame.
    fn lines(dir: &Path) -> v4l2camera::servo::Measured {
        let frame = image::open(dir.join("spot_0.png")).unwrap().to_rgb8();
        measure(&frame, Reference::Lines, None).unwrap()
    }

    #[test]
    fn the_servo_brings_a_clipping_venue_down_and_a_dim_one_up() {
        let work = std::env::temp_dir().join(format!("trial-servo-{}", std::process::id()));
        let t = TrialSpec {
            seed: 7,
            spots: 3,
            frames: 0,
            camera: CameraModel::default_2002(),
            servo: true,
            reuse: false,
        };
        for (gain, exposure) in [(1.35, 0.55..0.8), (0.6, 1.3..1.8)] {
            let venue = Venue {
                gain: Some(gain),
                ..Venue::NOMINAL.colour_shifted(7)
            };
            let spec = SetSpec {
                random: 0,
                spots: 3,
                ball: false,
                labels: false,
                ..set_spec(&t, venue)
            };
            let dir = work.join(format!("{gain}"));
            // The nominal exposure: a bright venue clips the lines.
            render(&spec, &dir).unwrap();
            let before = lines(&dir);
            let (set, rounds) = settle_exposure(&spec, &dir).unwrap();
            let after = lines(&dir);
            assert!(exposure.contains(&set.exposure), "{gain}: {set:?}");
            assert!((2..=SERVO_ROUNDS).contains(&rounds), "{rounds}");
            assert!(
                (after.level() / 200.0 - 1.0).abs() < 0.1 && after.clipped < 0.05,
                "{gain}: {before:?} → {after:?}"
            );
            if gain > 1.0 {
                assert!(before.clipped > 0.5, "{before:?}");
            }
        }
        let _ = std::fs::remove_dir_all(&work);
    }
}
