//! Rendered test sets: the report's grid in front of the goal, goal-line and
//! beside-the-post cases, and random frames over the defensive area, all from a
//! seed.

use std::path::Path;

use field::{Field, Goal, Point2, Pose2, World};
use omnicalib::poses::{self, PoseRow, marked_spots};
use omnirender::{
    CameraModel, Lighting, MirrorProfile, Miscalibration, OBSTACLE_RADIUS_M, Renderer, Scene,
    SequenceSpec,
};
use omnivision::Calibration;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::manifest::{self, ManifestRow};
use crate::venue::Venue;

/// The mirror profiles a set can be rendered with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Profile {
    /// ρ = 235·(1 − e^(−D/1.8)) px (the shipped frames).
    Exponential,
    /// ρ = 235·D/(D + 1.5) px.
    Rational,
}

impl Profile {
    /// The camera with this mirror.
    #[must_use]
    pub fn camera(self) -> CameraModel {
        match self {
            Self::Exponential => CameraModel::default_2002(),
            Self::Rational => CameraModel::with_profile(MirrorProfile::Rational {
                half_distance_m: 1.5,
            }),
        }
    }
}

/// What to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SetSpec {
    /// Seed of everything random.
    pub seed: u64,
    /// Include the report's grid (goal-frame x −2.5…2.5, y 0…2.5, 0.5 m steps)
    /// plus goal-line and beside-the-post cases.
    pub grid: bool,
    /// Random frames over goal-frame x ∈ [−2.5, 2.5], y ∈ [0, 3.5].
    pub random: usize,
    /// Most occluding robots per frame (0–3 drawn uniformly, capped here).
    pub max_occluders: usize,
    /// Largest noise standard deviation (grey levels); 0 renders noise-free.
    pub max_noise: f64,
    /// Write a trusted odometry pose (truth a few centimetres and degrees off)
    /// for every frame; without it the localizer is measured alone.
    pub odometry: bool,
    /// The camera.
    pub camera: CameraModel,
    /// Instead of still shots, a driven path at 30 Hz of this many seconds
    /// (`omnirender::sequence`: arc patrol, dashes, a 1.4 m kidnap, moving
    /// robots, slipping odometry); 0: still shots.
    pub sequence_s: f64,
    /// The venue: how the stated calibration departs from the camera, and the
    /// colours and light ([`Venue::NOMINAL`]: the exact calibration, nominal
    /// colours).
    pub venue: Venue,
    /// Instead of random shots, this many calibration frames (3–5) at the
    /// marked spots (`omnicalib::poses::marked_spots`), placed ±5 cm / ±5°
    /// off, with `poses.csv`
    /// listing the spots; 0: none.
    pub spots: usize,
    /// A ball on the carpet in every still frame (from its own random stream:
    /// the same scenes otherwise).
    pub ball: bool,
    /// Write each frame's surfaces (the renderer's own class of every pixel,
    /// `omnirender::Surface` numbers) as a grey PNG under `labels/`.
    pub labels: bool,
}

/// A set that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum TestsetError {
    /// A file could not be written.
    #[error("{0}: {1}")]
    Io(String, String),
    /// The renderer refused a scene.
    #[error("scene {0}: {1}")]
    Scene(usize, omnirender::SceneError),
    /// A set rendered through a given calibration with a miscalibrated venue.
    #[error(
        "a set rendered through a calibration is exact for it: --miscalibrate has no camera to move"
    )]
    MiscalibratedThrough,
}

/// One frame to render, goal frame.
struct Shot {
    robot: Pose2<Goal>,
    obstacles: Vec<Point2<Goal>>,
}

fn robot_fits(p: Point2<Goal>, goal_half_width: f64) -> bool {
    // The robot body (radius 0.25 m) must not cut a post or stand inside the goal.
    let near_post = ((p.x.abs() - goal_half_width).abs() < 0.27) && p.y < 0.27;
    p.y >= 0.0 && !near_post
}

fn occluders(
    rng: &mut ChaCha8Rng,
    robot: Point2<Goal>,
    count: usize,
    half_width: f64,
) -> Vec<Point2<Goal>> {
    let mut out: Vec<Point2<Goal>> = Vec::new();
    for _ in 0..50 {
        if out.len() == count {
            break;
        }
        // Somewhere between the robot and the goal mouth, or beside the robot.
        let target =
            Point2::<Goal>::new(rng.random_range(-half_width - 0.5..half_width + 0.5), 0.0);
        let t: f64 = rng.random_range(0.25..0.9);
        let lateral: f64 = rng.random_range(-0.6..0.6);
        let p = Point2::new(
            robot.x + t * (target.x - robot.x) + lateral,
            robot.y + t * (target.y - robot.y) + rng.random_range(-0.2..0.4),
        );
        let clear_of_robot = p.distance(robot) > 2.0 * OBSTACLE_RADIUS_M + 0.1;
        let clear_of_others = out
            .iter()
            .all(|o| o.distance(p) > 2.0 * OBSTACLE_RADIUS_M + 0.05);
        if p.y > OBSTACLE_RADIUS_M + 0.05 && clear_of_robot && clear_of_others {
            out.push(p);
        }
    }
    out
}

fn shots(spec: &SetSpec, rng: &mut ChaCha8Rng, half_width: f64) -> Vec<Shot> {
    let mut shots = Vec::new();
    let heading =
        |rng: &mut ChaCha8Rng| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    if spec.grid {
        for yi in 0..=5 {
            for xi in -5..=5 {
                let p = Point2::new(f64::from(xi) * 0.5, f64::from(yi) * 0.5);
                if !robot_fits(p, half_width) {
                    continue;
                }
                // Every fourth frame clear, the rest with 1–3 robots (capped).
                let n = (shots.len() % 4).min(spec.max_occluders);
                let obstacles = occluders(rng, p, n, half_width);
                shots.push(Shot {
                    robot: Pose2::new(p, heading(rng)),
                    obstacles,
                });
            }
        }
        // On the goal line facing the field and facing the goal (the 0/180° case).
        for x in [-0.6, 0.0, 0.6] {
            for h in [0.0, std::f64::consts::PI] {
                shots.push(Shot {
                    robot: Pose2::from_xy_heading(x, 0.05, h + rng.random_range(-0.2..0.2)),
                    obstacles: vec![],
                });
            }
        }
        // Beside the posts, where the report took the back corner for the post.
        for (x, y) in [
            (1.4, 0.3),
            (1.8, 0.5),
            (-1.5, 0.35),
            (-2.1, 0.6),
            (2.4, 0.8),
            (-2.4, 0.25),
        ] {
            shots.push(Shot {
                robot: Pose2::new(Point2::new(x, y), heading(rng)),
                obstacles: vec![],
            });
        }
    }
    let target = shots.len() + spec.random;
    while shots.len() < target {
        let p = Point2::new(rng.random_range(-2.5..2.5), rng.random_range(0.0..3.5));
        if !robot_fits(p, half_width) {
            continue;
        }
        let n = rng.random_range(0..=3usize).min(spec.max_occluders);
        let obstacles = occluders(rng, p, n, half_width);
        shots.push(Shot {
            robot: Pose2::new(p, heading(rng)),
            obstacles,
        });
    }
    shots
}

fn lighting(rng: &mut ChaCha8Rng, max_noise: f64) -> Lighting {
    Lighting {
        gain: rng.random_range(0.7..1.3),
        tint: [
            rng.random_range(0.9..1.1),
            rng.random_range(0.9..1.1),
            rng.random_range(0.9..1.1),
        ],
        vignetting: rng.random_range(0.0..0.3),
        blur_sigma_px: rng.random_range(0.0..0.8),
        noise_sigma: if max_noise > 0.0 {
            rng.random_range(0.0..max_noise)
        } else {
            0.0
        },
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> TestsetError {
    TestsetError::Io(path.display().to_string(), e.to_string())
}

/// Writes a PNG, with the strongest compression when `best` (the committed sets
/// are size-bound; sequences are long and rendered on the fly).
fn save_png(img: &image::RgbImage, path: &Path, best: bool) -> Result<(), TestsetError> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let file = std::fs::File::create(path).map_err(|e| io(path, e))?;
    PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        if best {
            CompressionType::Best
        } else {
            CompressionType::Fast
        },
        FilterType::Adaptive,
    )
    .write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|e| io(path, e))
}

/// Writes `img`'s surfaces as a grey PNG (`omnirender::Surface` numbers).
fn save_labels(
    renderer: &Renderer,
    scene: &Scene,
    dir: &Path,
    file: &str,
    index: usize,
) -> Result<(), TestsetError> {
    let labels = dir.join("labels");
    std::fs::create_dir_all(&labels).map_err(|e| io(&labels, e))?;
    let surfaces = renderer
        .surfaces(scene)
        .map_err(|e| TestsetError::Scene(index, e))?;
    let (w, h) = (renderer.width_px(), renderer.height_px());
    let bytes: Vec<u8> = surfaces.iter().map(|s| *s as u8).collect();
    let img = image::GrayImage::from_raw(w, h, bytes)
        .ok_or_else(|| io(&labels, "label image of the wrong size"))?;
    let path = labels.join(file);
    img.save(&path).map_err(|e| io(&path, e))
}

/// Where a ball lies in a random frame: on the carpet 0.5–3 m from the robot,
/// clear of the robot and the other robots, from its own stream of `rng`.
fn ball_for(
    rng: &mut ChaCha8Rng,
    robot: Pose2<World>,
    obstacles: &[Point2<World>],
) -> Option<Point2<World>> {
    for _ in 0..20 {
        let d: f64 = rng.random_range(0.5..3.0);
        let a: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let p = Point2::new(
            robot.position.x + d * a.cos(),
            robot.position.y + d * a.sin(),
        );
        if obstacles
            .iter()
            .all(|o| o.distance(p) > OBSTACLE_RADIUS_M + 0.15)
        {
            return Some(p);
        }
    }
    None
}

/// Renders the set into `dir` (created if needed): frames, `manifest.csv`,
/// `calibration.toml` (as stated: with the venue's miscalibration), and with a
/// venue other than nominal `venue.toml` and `true-calibration.toml` (the
/// camera's exact geometry); with spots, `poses.csv`. `progress` is called
/// after each frame with (done, total).
pub fn generate(
    spec: &SetSpec,
    dir: &Path,
    progress: impl FnMut(usize, usize),
) -> Result<usize, TestsetError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let venue = spec.venue;
    let camera = spec
        .camera
        .with_centre_moved(venue.miscalibration.centre_offset_px);
    let calibration = camera
        .stated_calibration(&venue.miscalibration)
        .map_err(|e| io(dir, e))?;
    write_calibration(dir, "calibration.toml", &calibration)?;
    if venue != Venue::NOMINAL {
        let truth = camera.calibration().map_err(|e| io(dir, e))?;
        write_calibration(dir, "true-calibration.toml", &truth)?;
        write_venue(dir, &venue)?;
    }
    let renderer = Renderer::with_palette(camera, venue.palette);
    SetWriter::new(spec, dir, renderer).write(progress)
}

/// [`generate`] through the camera `calibration` describes (its centre,
/// rotation, mirroring, radial table, body and rim: a camera calibrated at a
/// venue) instead of `spec.camera`'s mirror profile; `calibration.toml` is
/// that geometry, exact for the set. The venue's colours and light apply; a
/// miscalibrated venue is refused (the calibration is the camera's truth).
///
/// # Errors
/// A venue with a miscalibration; what [`generate`] returns.
pub fn generate_through(
    spec: &SetSpec,
    calibration: &Calibration,
    dir: &Path,
    progress: impl FnMut(usize, usize),
) -> Result<usize, TestsetError> {
    if spec.venue.miscalibration != Miscalibration::EXACT {
        return Err(TestsetError::MiscalibratedThrough);
    }
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    write_calibration(dir, "calibration.toml", calibration)?;
    if spec.venue != Venue::NOMINAL {
        write_venue(dir, &spec.venue)?;
    }
    let renderer = Renderer::through_calibration(calibration, spec.venue.palette);
    SetWriter::new(spec, dir, renderer).write(progress)
}

/// Writes what was drawn for `venue` to `dir/venue.toml`.
fn write_venue(dir: &Path, venue: &Venue) -> Result<(), TestsetError> {
    let path = dir.join("venue.toml");
    let text = toml::to_string(venue).map_err(|e| io(&path, e))?;
    std::fs::write(&path, text).map_err(|e| io(&path, e))
}

/// Writes `calibration` to `dir/name`.
fn write_calibration(
    dir: &Path,
    name: &str,
    calibration: &Calibration,
) -> Result<(), TestsetError> {
    let path = dir.join(name);
    let text = calibration.to_toml_string().map_err(|e| io(&path, e))?;
    std::fs::write(&path, text).map_err(|e| io(&path, e))
}

/// What every kind of set is written with: the spec, the directory, the
/// renderer of the set's camera and venue, and the field.
struct SetWriter<'a> {
    spec: &'a SetSpec,
    dir: &'a Path,
    renderer: Renderer,
    field: Field,
}

impl<'a> SetWriter<'a> {
    fn new(spec: &'a SetSpec, dir: &'a Path, renderer: Renderer) -> Self {
        Self {
            spec,
            dir,
            renderer,
            field: Field::default(),
        }
    }

    /// Every frame of the set, of the kind `spec` asks for.
    fn write(&self, progress: impl FnMut(usize, usize)) -> Result<usize, TestsetError> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.spec.seed);
        if self.spec.sequence_s > 0.0 {
            self.sequence(&mut rng, progress)
        } else if self.spec.spots > 0 {
            self.spots(&mut rng, progress)
        } else {
            self.stills(&mut rng, progress)
        }
    }

    /// Still shots: the grid and random frames of `spec`, each with its own
    /// lighting, robots and (with `spec.ball`) a ball.
    fn stills(
        &self,
        rng: &mut ChaCha8Rng,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<usize, TestsetError> {
        let (spec, dir, field) = (self.spec, self.dir, self.field);
        let g2w = field.goal_to_world();
        let shots = shots(spec, rng, field.config().goal.width_m / 2.0);
        let mut ball_rng = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x6261_6c6c);
        let mut rows = Vec::with_capacity(shots.len());
        for (i, shot) in shots.iter().enumerate() {
            let truth: Pose2<World> = g2w.pose(shot.robot);
            let obstacles: Vec<Point2<World>> =
                shot.obstacles.iter().map(|&p| g2w.point(p)).collect();
            let ball = if spec.ball {
                ball_for(&mut ball_rng, truth, &obstacles)
            } else {
                None
            };
            let scene = Scene {
                field,
                robot: truth,
                obstacles,
                ball,
            };
            let light = spec.venue.lighting(lighting(rng, spec.max_noise));
            let img = self
                .renderer
                .render_frame(&scene, &light, spec.seed, i as u64)
                .map_err(|e| TestsetError::Scene(i, e))?;
            let file = format!("frame_{i:05}.png");
            save_png(&img, &dir.join(&file), true)?;
            if spec.labels {
                save_labels(&self.renderer, &scene, dir, &file, i)?;
            }
            // Odometry a few centimetres and degrees off, trusted.
            let odom = spec.odometry.then(|| {
                let p = Pose2::<World>::from_xy_heading(
                    truth.position.x + rng.random_range(-0.05..0.05),
                    truth.position.y + rng.random_range(-0.05..0.05),
                    truth.heading() + rng.random_range(-0.03..0.03),
                );
                (p, true)
            });
            let occluders = shot.obstacles.len() as u32;
            rows.push(ManifestRow::rendered(
                i as u64,
                i as f64 * 0.04,
                file,
                truth,
                odom,
                occluders,
            ));
            progress(i + 1, shots.len());
        }
        write_manifest(dir, &rows)
    }

    /// The calibration frames: the robot placed on each of the first `spec.spots`
    /// marked spots, off by up to ±5 cm and ±5°, a ball placed beside it (off by up
    /// to ±5 cm), no other robot. `poses.csv` lists where they were meant to be
    /// (the spots), the manifest where they are.
    fn spots(
        &self,
        rng: &mut ChaCha8Rng,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<usize, TestsetError> {
        let (spec, dir, field, renderer) = (self.spec, self.dir, self.field, &self.renderer);
        let spots = marked_spots(&field);
        let count = spec.spots.min(spots.len());
        let mut rows = Vec::with_capacity(count);
        let mut placed = Vec::with_capacity(count);
        for (i, spot) in spots.iter().take(count).enumerate() {
            let (x, y, heading) = (
                spot.pose.position.x,
                spot.pose.position.y,
                spot.pose.heading(),
            );
            let truth = Pose2::<World>::from_xy_heading(
                x + rng.random_range(-0.05..0.05),
                y + rng.random_range(-0.05..0.05),
                heading + rng.random_range(-5.0f64..5.0).to_radians(),
            );
            let meant = spot.ball;
            let ball = Point2::new(
                meant.x + rng.random_range(-0.05..0.05),
                meant.y + rng.random_range(-0.05..0.05),
            );
            let scene = Scene {
                field,
                robot: truth,
                obstacles: vec![],
                ball: Some(ball),
            };
            let light = spec.venue.lighting(lighting(rng, spec.max_noise));
            let img = renderer
                .render(&scene, &light, spec.seed.wrapping_add(i as u64))
                .map_err(|e| TestsetError::Scene(i, e))?;
            let file = format!("spot_{i}.png");
            save_png(&img, &dir.join(&file), true)?;
            if spec.labels {
                save_labels(renderer, &scene, dir, &file, i)?;
            }
            rows.push(ManifestRow::rendered(
                i as u64,
                i as f64,
                file.clone(),
                truth,
                None,
                0,
            ));
            placed.push(PoseRow {
                file,
                x_m: x,
                y_m: y,
                heading_rad: heading,
                ball_x_m: Some(meant.x),
                ball_y_m: Some(meant.y),
            });
            progress(i + 1, count);
        }
        let path = dir.join("poses.csv");
        let file = std::fs::File::create(&path).map_err(|e| io(&path, e))?;
        poses::write(std::io::BufWriter::new(file), &placed).map_err(|e| io(&path, e))?;
        write_manifest(dir, &rows)
    }

    /// A driven path: one lighting for the run (drawn like a still shot's), noise
    /// seeded per frame; the odometry columns carry the slipping odometry.
    fn sequence(
        &self,
        rng: &mut ChaCha8Rng,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<usize, TestsetError> {
        let spec = self.spec;
        let frames = omnirender::sequence(
            &self.field,
            &SequenceSpec {
                seed: spec.seed,
                duration_s: spec.sequence_s,
                max_occluders: spec.max_occluders,
                ..SequenceSpec::default()
            },
        );
        let light = spec.venue.lighting(lighting(rng, spec.max_noise));
        let mut rows = Vec::with_capacity(frames.len());
        let images =
            omnirender::render_sequence(&self.renderer, self.field, &frames, &light, spec.seed);
        for (i, (f, img)) in frames.iter().zip(images).enumerate() {
            let img = img.map_err(|e| TestsetError::Scene(i, e))?;
            let file = format!("frame_{i:05}.png");
            save_png(&img, &self.dir.join(&file), false)?;
            rows.push(ManifestRow::rendered(
                i as u64,
                f.time_s,
                file,
                f.truth,
                Some((f.odometry, f.odometry_trusted)),
                f.obstacles.len() as u32,
            ));
            progress(i + 1, frames.len());
        }
        write_manifest(self.dir, &rows)
    }
}

fn write_manifest(dir: &Path, rows: &[ManifestRow]) -> Result<usize, TestsetError> {
    let manifest_path = dir.join("manifest.csv");
    let file = std::fs::File::create(&manifest_path).map_err(|e| io(&manifest_path, e))?;
    manifest::write(std::io::BufWriter::new(file), rows).map_err(|e| io(&manifest_path, e))?;
    Ok(rows.len())
}
