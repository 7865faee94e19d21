//! The cycle's vision on a rendered frame with known truth.

use field::{Field, Point2, Pose2, Robot, World};
use messages::{LocalizationReport, VisionMode};
use omnipercept::FrameVision;
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::ColourThresholds;
use selfloc::LocalizerConfig;

#[test]
fn ball_and_pose_from_one_rendered_frame() {
    let field = Field::default();
    let camera = CameraModel::default_2002();
    let mut vision = FrameVision::new(
        camera.calibration().unwrap(),
        field,
        ColourThresholds::default(),
        LocalizerConfig::default(),
    )
    .unwrap();
    let renderer = Renderer::new(camera);
    let robot = Pose2::<World>::from_xy_heading(-4.0, 0.2, 1.2);
    let ball = Point2::<World>::new(-2.5, -0.5);
    let scene = Scene {
        field,
        robot,
        obstacles: Vec::new(),
        ball: Some(ball),
    };
    let image = renderer.render(&scene, &Lighting::default(), 3).unwrap();
    let truth: Point2<Robot> = robot.robot_to_frame().inverse().point(ball);
    let r = vision.process(&image, VisionMode::Up);
    let (seen, fix) = (r.ball, r.localization);
    let seen = seen.expect("ball found");
    assert!(
        seen.position.distance(truth) < 0.05,
        "{:?} vs {truth:?}",
        seen.position
    );
    assert!(fix.is_none(), "no localization unless asked");
    let fix = vision
        .process(&image, VisionMode::SelfLocalization)
        .localization;
    match fix {
        Some(LocalizationReport::Pose(p)) => {
            assert!(p.position.distance(robot.position) < 0.1, "{p:?}");
            assert!(field::angle_difference(p.heading(), robot.heading()).abs() < 0.1);
        }
        other => panic!("no pose: {other:?}"),
    }
    // A frame of the wrong size gives no ball and a failed localization, not a panic.
    let small = image::RgbImage::new(64, 48);
    let r = vision.process(&small, VisionMode::SelfLocalization);
    assert!(r.ball.is_none() && r.opponents.is_empty());
    assert_eq!(r.localization, Some(LocalizationReport::Failed));
}
