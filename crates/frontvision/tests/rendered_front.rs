//! The front detector on frames rendered through the same pinhole
//! (`omnirender::FrontRenderer`): errors over distances and bearings, under
//! the nominal picture and a degraded one. Prints its table with
//! `cargo test --release -p frontvision --test rendered_front -- --nocapture --test-threads=1`
//! (docs/robot.md "The front camera's frames").

use field::{Field, Point2, Pose2, Robot, World};
use frontvision::{BallFit, FrontBallDetector};
use omnirender::{FrontRenderer, Lighting, Scene};
use omnivision::{ColourThresholds, RgbView};
use pinhole::{Pinhole, PinholeConfig};

const BALL_RADIUS_M: f64 = 0.11;

fn camera() -> Pinhole {
    Pinhole::new(PinholeConfig::philips_740k()).unwrap()
}

/// The keeper in front of its goal, turned a little: the camera sees carpet
/// and lines around the ball.
fn robot() -> Pose2<World> {
    Pose2::from_xy_heading(-3.8, 0.4, 0.25)
}

/// A ball `d` from the robot centre, `bearing` off the camera's axis (robot
/// +y; positive towards robot −x, the image's left), robot frame.
fn ball_at(d: f64, bearing_deg: f64) -> Point2<Robot> {
    let a = std::f64::consts::FRAC_PI_2 + bearing_deg.to_radians();
    Point2::new(d * a.cos(), d * a.sin())
}

fn degraded() -> Lighting {
    // Another camera's picture: darker, warmer, vignetted, soft and noisy.
    Lighting {
        gain: 0.8,
        tint: [1.08, 1.0, 0.9],
        vignetting: 0.35,
        blur_sigma_px: 0.8,
        noise_sigma: 5.0,
    }
}

struct Row {
    d: f64,
    bearing: f64,
    error_m: Option<f64>,
    fit: Option<BallFit>,
    centre_in_view: bool,
}

fn sweep(lighting: &Lighting, seed: u64) -> Vec<Row> {
    sweep_through(camera(), lighting, seed)
}

/// The sweep on frames rendered through `truth` while the detector assumes
/// the nominal calibration.
fn sweep_through(truth: Pinhole, lighting: &Lighting, seed: u64) -> Vec<Row> {
    let renderer = FrontRenderer::new(truth);
    let mut detector =
        FrontBallDetector::new(camera(), ColourThresholds::default(), BALL_RADIUS_M).unwrap();
    let robot = robot();
    let mut rows = Vec::new();
    let mut index = 0;
    for d in [0.35, 0.5, 0.7, 0.9, 1.05] {
        for bearing in [-30.0, -15.0, 0.0, 15.0, 30.0] {
            let truth = ball_at(d, bearing);
            let scene = Scene {
                field: Field::default(),
                robot,
                obstacles: vec![],
                ball: Some(robot.robot_to_frame().point(truth)),
            };
            index += 1;
            let img = renderer
                .render_frame(&scene, lighting, seed, index)
                .unwrap();
            let seen = detector.detect(RgbView::from(&img));
            rows.push(Row {
                d,
                bearing,
                error_m: seen.map(|b| b.position.distance(truth)),
                fit: seen.map(|b| b.fit),
                centre_in_view: detector.camera().project(truth, BALL_RADIUS_M).is_some(),
            });
        }
    }
    rows
}

/// Prints the sweep's table and its summary line (`TAG: …`, quoted by
/// docs/robot.md); the worst error and how many were found, of the balls
/// whose centre is in view.
fn report(tag: &str, name: &str, rows: &[Row]) -> (f64, usize) {
    println!(
        "{name}: ball error, cm (-: not found), by distance from the robot centre and bearing off the axis"
    );
    println!("  d \\ bearing   -30°    -15°     0°     15°     30°");
    for chunk in rows.chunks(5) {
        let cells: Vec<String> = chunk
            .iter()
            .map(|r| match (r.error_m, r.fit) {
                (Some(e), Some(BallFit::Centroid)) => format!("{:>6.1}c", e * 100.0),
                (Some(e), _) => format!(
                    "{:>6.1}{}",
                    e * 100.0,
                    if r.centre_in_view { ' ' } else { '*' }
                ),
                (None, _) => format!("{:>6} ", "-"),
            })
            .collect();
        println!("  {:>4.2} m   {}", chunk[0].d, cells.join(""));
    }
    let summary = |in_view: bool| {
        let part: Vec<&Row> = rows
            .iter()
            .filter(|r| r.centre_in_view == in_view)
            .collect();
        let found: Vec<f64> = part.iter().filter_map(|r| r.error_m).collect();
        let worst = found.iter().copied().fold(0.0, f64::max);
        (part.len(), found.len(), worst)
    };
    let ((n, found, worst), (edge_n, edge_found, edge_worst)) = (summary(true), summary(false));
    println!(
        "{tag}: centre in view {found} of {n} found, worst {:.1} cm; cut by the edge {edge_found} of {edge_n} found, worst {:.1} cm",
        worst * 100.0,
        edge_worst * 100.0
    );
    println!("  (*: centre outside the image, c: centroid fit)");
    (worst, found)
}

#[test]
fn the_ball_is_found_within_a_centimetre_wherever_its_centre_is_in_view() {
    let rows = sweep(&Lighting::default(), 1);
    let (worst, found) = report("nominal", "nominal picture", &rows);
    let in_view = rows.iter().filter(|r| r.centre_in_view).count();
    assert!(
        in_view >= 15,
        "the sweep puts most balls in view ({in_view})"
    );
    assert_eq!(
        found, in_view,
        "every ball whose centre is in view is found"
    );
    assert!(worst < 0.01, "worst error {worst} m");
    // A ball cut by the image's edge, its centre outside, is still placed
    // (the silhouette's cone needs no centre in view).
    for r in rows.iter().filter(|r| !r.centre_in_view) {
        if let Some(e) = r.error_m {
            assert!(e < 0.05, "d {} bearing {}: {e} m", r.d, r.bearing);
        }
    }
}

#[test]
fn a_degraded_picture_costs_little() {
    let rows = sweep(&degraded(), 2);
    let (worst, found) = report(
        "degraded",
        "degraded picture (gain 0.8, tint, vignetting 0.35, blur 0.8 px, noise 5)",
        &rows,
    );
    let in_view = rows.iter().filter(|r| r.centre_in_view).count();
    assert_eq!(found, in_view);
    assert!(worst < 0.02, "worst error {worst} m");
}

#[test]
fn a_miscalibrated_camera_errs_by_centimetres() {
    // The camera as mounted differs from its calibration: tilted 1° more,
    // 1 cm higher, a barrel lens (k1 = −0.05) the calibration does not know.
    let mut c = PinholeConfig::philips_740k();
    c.mounting.tilt_rad += 1f64.to_radians();
    c.mounting.height_m += 0.01;
    c.k1 = -0.05;
    let rows = sweep_through(Pinhole::new(c).unwrap(), &degraded(), 3);
    let (worst, found) = report(
        "miscalibrated",
        "degraded picture through a miscalibrated camera (tilt +1°, height +1 cm, k1 -0.05 unknown)",
        &rows,
    );
    let in_view = rows.iter().filter(|r| r.centre_in_view).count();
    assert_eq!(found, in_view);
    assert!(worst < 0.06, "worst error {worst} m");
    assert!(worst > 0.005, "the calibration error shows ({worst} m)");
}

#[test]
fn nothing_orange_nothing_found_and_a_lying_ball_beside_a_robot_is_the_ball() {
    let renderer = FrontRenderer::new(camera());
    let mut detector =
        FrontBallDetector::new(camera(), ColourThresholds::default(), BALL_RADIUS_M).unwrap();
    let robot = robot();
    let to_world = robot.robot_to_frame();
    let mut scene = Scene {
        field: Field::default(),
        robot,
        obstacles: vec![to_world.point(Point2::new(-0.3, 1.2))],
        ball: None,
    };
    let img = renderer.render(&scene, &degraded(), 3).unwrap();
    assert!(detector.detect(RgbView::from(&img)).is_none());
    let truth = Point2::new(0.2, 0.6);
    scene.ball = Some(to_world.point(truth));
    let img = renderer.render(&scene, &degraded(), 4).unwrap();
    let seen = detector.detect(RgbView::from(&img)).unwrap();
    assert!(seen.position.distance(truth) < 0.02, "{seen:?}");
}
