//! Other robots in rendered frames: found where they are, nothing else taken
//! for one (boundary poles' black bases, goals, lines, the own body).

use field::{Field, Point2, Pose2, Robot, World};
use messages::VisionMode;
use omnipercept::FrameVision;
use omnirender::{CameraModel, Lighting, MirrorProfile, OBSTACLE_RADIUS_M, Renderer, Scene};
use omnivision::ColourThresholds;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Robots whose centre is farther than this are not required to be found, m.
const REACH_M: f64 = 4.0;

/// Allowed centre error at distance d: `BASE + PER_M·d`, m.
const ERROR_BASE_M: f64 = 0.1;
const ERROR_PER_M: f64 = 0.04;

fn allowed_m(distance_m: f64) -> f64 {
    ERROR_BASE_M + ERROR_PER_M * distance_m
}

fn vision(camera: &CameraModel, field: Field) -> FrameVision {
    FrameVision::with_defaults(
        camera.calibration().unwrap(),
        field,
        ColourThresholds::default(),
    )
    .unwrap()
}

fn lighting(rng: &mut ChaCha8Rng) -> Lighting {
    Lighting {
        gain: rng.random_range(0.6..1.4),
        tint: [
            rng.random_range(0.85..1.15),
            rng.random_range(0.85..1.15),
            rng.random_range(0.85..1.15),
        ],
        vignetting: rng.random_range(0.0..0.3),
        blur_sigma_px: rng.random_range(0.0..1.0),
        noise_sigma: rng.random_range(0.0..8.0),
    }
}

/// Angular half-width of a robot at `p` seen from the origin, rad.
fn half_angle(p: Point2<Robot>) -> f64 {
    (OBSTACLE_RADIUS_M / p.coords().norm()).min(1.0).asin()
}

/// The robots a camera can be asked to find: within reach and not behind
/// (angularly overlapping, farther) another robot.
fn visible(robots: &[Point2<Robot>]) -> Vec<Point2<Robot>> {
    robots
        .iter()
        .copied()
        .filter(|&p| {
            let d = p.coords().norm();
            d <= REACH_M
                && robots.iter().all(|&q| {
                    q == p
                        || q.coords().norm() > d
                        || field::angle_difference(p.y.atan2(p.x), q.y.atan2(q.x)).abs()
                            > half_angle(p) + half_angle(q) + 0.05
                })
        })
        .collect()
}

#[derive(Default, Debug)]
struct Tally {
    frames: usize,
    robots: usize,
    expected: usize,
    found: usize,
    false_ones: usize,
    worst_error_ratio: f64,
    errors_m: Vec<f64>,
}

/// Renders `frames` scenes of 0–3 robots around a keeper in its own half and
/// scores the detections.
fn score(camera: CameraModel, seed: u64, frames: usize) -> Tally {
    let field = Field::default();
    let renderer = Renderer::new(camera);
    let mut vision = vision(&camera, field);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (hl, hw) = (field.config().length_m / 2.0, field.config().width_m / 2.0);
    let mut t = Tally::default();
    while t.frames < frames {
        // Anywhere in the own half, beside the poles and in front of the goal too.
        let keeper = Pose2::<World>::from_xy_heading(
            rng.random_range(-hl + 0.3..0.0),
            rng.random_range(-hw + 0.3..hw - 0.3),
            rng.random_range(-3.1..3.1),
        );
        let n = rng.random_range(0..=3usize);
        let mut robots: Vec<Point2<World>> = Vec::new();
        for _ in 0..40 {
            if robots.len() == n {
                break;
            }
            let d = rng.random_range(0.7..5.0);
            let a = rng.random_range(-3.1..3.1f64);
            let p = Point2::new(
                keeper.position.x + d * a.cos(),
                keeper.position.y + d * a.sin(),
            );
            let on_field = p.x.abs() < hl - 0.3 && p.y.abs() < hw - 0.3;
            let apart = robots
                .iter()
                .all(|q| q.distance(p) > 2.0 * OBSTACLE_RADIUS_M + 0.1);
            if on_field && apart {
                robots.push(p);
            }
        }
        let scene = Scene {
            field,
            robot: keeper,
            obstacles: robots.clone(),
            ball: None,
        };
        let Ok(image) = renderer.render_frame(&scene, &lighting(&mut rng), seed, t.frames as u64)
        else {
            continue;
        };
        t.frames += 1;
        t.robots += robots.len();
        let to_robot = keeper.robot_to_frame().inverse();
        let truth: Vec<Point2<Robot>> = robots.iter().map(|&p| to_robot.point(p)).collect();
        let expected = visible(&truth);
        t.expected += expected.len();
        let seen = vision.process(&image, VisionMode::Up, None, 1.0).opponents;
        for s in seen.as_slice() {
            // A detection is true when it lies near any robot in the scene.
            let best = truth
                .iter()
                .map(|p| (p.distance(*s), p.coords().norm()))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match best {
                Some((e, d)) if e <= allowed_m(d) => {
                    t.worst_error_ratio = t.worst_error_ratio.max(e / allowed_m(d));
                    t.errors_m.push(e);
                }
                _ => {
                    t.false_ones += 1;
                    eprintln!("false: {s:?} truth {truth:?} keeper {keeper:?}");
                }
            }
        }
        for p in &expected {
            if seen
                .as_slice()
                .iter()
                .any(|s| s.distance(*p) <= allowed_m(p.coords().norm()))
            {
                t.found += 1;
            } else {
                eprintln!("missed: {p:?} of {truth:?} keeper {keeper:?}");
            }
        }
    }
    t.errors_m.sort_by(f64::total_cmp);
    t
}

fn check(t: &Tally) {
    let median = t.errors_m.get(t.errors_m.len() / 2).copied().unwrap_or(0.0);
    eprintln!(
        "{} frames, {} robots, {} expected, {} found, {} false, median error {median:.3} m, worst/allowed {:.2}",
        t.frames, t.robots, t.expected, t.found, t.false_ones, t.worst_error_ratio
    );
    assert_eq!(t.false_ones, 0, "no false robots");
    testsupport::assert_share_at_least(t.found, t.expected, 0.95, "visible robots found");
    assert!(t.expected > 50, "the scenes must hold robots to find");
}

#[test]
fn robots_are_found_and_nothing_else_default_mirror() {
    check(&score(CameraModel::default_2002(), 11, 120));
}

#[test]
fn robots_are_found_and_nothing_else_other_mirror() {
    let camera = CameraModel::with_profile(MirrorProfile::Rational {
        half_distance_m: 1.2,
    });
    check(&score(camera, 12, 120));
}

/// The committed sets (rendered by `render-set`, each frame with the number of
/// robots in its scene): never more robots than the scene holds, none in an
/// empty scene (their keepers stand beside posts, on the goal line, facing
/// the goal and the poles).
#[test]
fn committed_sets_show_no_robot_that_is_not_there() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata");
    let (mut empty_frames, mut seen_total, mut there_total) = (0, 0, 0);
    for set in ["grid", "noisy"] {
        let data = frameset::Dataset::load(&root.join(set)).unwrap();
        let mut vision =
            FrameVision::with_defaults(data.calibration.clone(), data.field, data.colours).unwrap();
        for e in &data.entries {
            let image = data.load_frame(e).unwrap();
            let seen = vision
                .process(&image, VisionMode::Up, None, 1.0)
                .opponents
                .len();
            let there = e.occluders.unwrap() as usize;
            assert!(
                seen <= there,
                "{set} frame {}: {seen} robots, {there} there",
                e.frame
            );
            empty_frames += usize::from(there == 0);
            (seen_total, there_total) = (seen_total + seen, there_total + there);
        }
    }
    eprintln!("committed sets: {seen_total} robots seen of {there_total} in the scenes");
    assert!(empty_frames >= 20, "{empty_frames} empty scenes checked");
}

/// Another renderer may shade what ours draws in colour: the goals' insides
/// and the field lines' shadows black. Renders frames near the own goal without
/// robots, paints every goal pixel black (`dark_goal`) and a black shadow strip
/// 3 px beside every line pixel, and counts the frames where robots are seen.
fn false_robots_in_shaded_frames(dark_goal: bool) -> (usize, usize) {
    let field = Field::default();
    let camera = CameraModel::default_2002();
    let renderer = Renderer::new(camera);
    let mut vision = vision(&camera, field);
    let classes = omnivision::ColourTable::new(ColourThresholds::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (hl, hw) = (field.config().length_m / 2.0, field.config().width_m / 2.0);
    let (mut frames, mut with_false) = (0, 0);
    while frames < 60 {
        // Near the own goal, facing anywhere: the goal fills much of the frame.
        let keeper = Pose2::<World>::from_xy_heading(
            rng.random_range(-hl + 0.4..-hl + 3.0),
            rng.random_range(-hw + 0.4..hw - 0.4),
            rng.random_range(-3.1..3.1),
        );
        let scene = Scene {
            field,
            robot: keeper,
            obstacles: Vec::new(),
            ball: None,
        };
        let Ok(mut image) = renderer.render_frame(&scene, &lighting(&mut rng), 0, frames as u64)
        else {
            continue;
        };
        frames += 1;
        let original = image.clone();
        let class = |u: u32, v: u32| {
            let [r, g, b] = original.get_pixel(u, v).0;
            classes.class(r, g, b)
        };
        for (u, v) in
            (0..original.height()).flat_map(|v| (0..original.width()).map(move |u| (u, v)))
        {
            match class(u, v) {
                omnivision::ColourClass::Blue | omnivision::ColourClass::Yellow if dark_goal => {
                    image.put_pixel(u, v, image::Rgb([15, 15, 15]));
                }
                omnivision::ColourClass::White
                    if u + 3 < original.width()
                        && class(u + 3, v) == omnivision::ColourClass::Green =>
                {
                    image.put_pixel(u + 3, v, image::Rgb([15, 15, 15]));
                }
                _ => {}
            }
        }
        let seen = vision.process(&image, VisionMode::Up, None, 1.0).opponents;
        if !seen.is_empty() {
            with_false += 1;
            eprintln!("keeper {keeper:?}: {:?} taken for robots", seen.as_slice());
        }
    }
    eprintln!("{with_false} of {frames} shaded frames (dark goal: {dark_goal}) show robots");
    (with_false, frames)
}

#[test]
fn line_shadows_are_no_robots() {
    assert_eq!(false_robots_in_shaded_frames(false).0, 0);
}

#[test]
#[ignore = "known weakness (docs/vision.md): a goal painted black splits at its walls' feet into robot-sized parts"]
fn dark_goals_are_no_robots() {
    assert_eq!(false_robots_in_shaded_frames(true).0, 0);
}
