//! Ball detection (omnivision) on rendered frames: the orange sphere's blob
//! centroid, corrected for the ball centre's height, lands near the true ball.

use field::{Field, Point2, Pose2, Robot};
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::{BallDetector, ClassMap, ColourTable, RgbView};

#[test]
fn ball_floor_position_from_the_blob_centroid() {
    let camera = CameraModel::default_2002();
    let field = Field::default();
    let renderer = Renderer::new(camera);
    let calibration = camera.calibration().unwrap();
    let mut detector = BallDetector::new(calibration.clone(), field.config().ball_radius_m, 10);
    let (table, mut classes) = (ColourTable::default(), ClassMap::new(&calibration));
    let robot = Pose2::from_xy_heading(-3.0, 0.5, 0.4);
    let lighting = Lighting {
        gain: 0.9,
        noise_sigma: 2.0,
        blur_sigma_px: 0.5,
        ..Lighting::default()
    };
    let mut worst: f64 = 0.0;
    for (d, bearing) in [(0.6, 0.0), (1.0, 1.0), (2.0, -2.0), (3.0, -0.8)] {
        let rel = Point2::<Robot>::new(d * f64::cos(bearing), d * f64::sin(bearing));
        let ball = robot.robot_to_frame().point(rel);
        let scene = Scene {
            field,
            robot,
            obstacles: vec![],
            ball: Some(ball),
        };
        let img = renderer.render(&scene, &lighting, 3).unwrap();
        classes.classify(RgbView::from(&img), &table);
        let seen = detector.detect(&classes).expect("ball in view");
        let err = seen.position.distance(rel);
        eprintln!("ball at {d} m: error {err:.3} m");
        worst = worst.max(err / d);
    }
    // Within 5 % of the distance (measured: see docs/vision.md).
    assert!(worst < 0.05, "worst relative error {worst}");
    let empty = Scene {
        field,
        robot,
        obstacles: vec![],
        ball: None,
    };
    let img = renderer.render(&empty, &lighting, 3).unwrap();
    classes.classify(RgbView::from(&img), &table);
    assert!(detector.detect(&classes).is_none());
}
