//! The cycle's vision on rendered frames with known truth.

use field::{Field, Point2, Pose2, Robot, World};
use image::RgbImage;
use messages::{LocalizationReport, PoseTrackStatus, VisionMode};
use omnipercept::FrameVision;
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::ColourThresholds;
use selfloc::OdometryStep;

/// The robot standing still between two frames, odometry trusted.
const STILL: Option<OdometryStep> = Some(OdometryStep {
    dx_m: 0.0,
    dy_m: 0.0,
    dheading_rad: 0.0,
    trusted: true,
});

/// The default pipeline and one rendered frame of the keeper at `robot` with a ball.
fn setup(robot: Pose2<World>, ball: Point2<World>) -> (FrameVision, RgbImage) {
    let field = Field::default();
    let camera = CameraModel::default_2002();
    let vision = FrameVision::with_defaults(
        camera.calibration().unwrap(),
        field,
        ColourThresholds::default(),
    )
    .unwrap();
    let scene = Scene {
        field,
        robot,
        obstacles: Vec::new(),
        ball: Some(ball),
    };
    let image = Renderer::new(camera)
        .render(&scene, &Lighting::default(), 3)
        .unwrap();
    (vision, image)
}

fn near(p: Pose2<World>, q: Pose2<World>, m: f64, rad: f64) -> bool {
    p.position.distance(q.position) < m
        && field::angle_difference(p.heading(), q.heading()).abs() < rad
}

#[test]
fn ball_and_pose_from_one_rendered_frame() {
    let robot = Pose2::<World>::from_xy_heading(-4.0, 0.2, 1.2);
    let ball = Point2::<World>::new(-2.5, -0.5);
    let (mut vision, image) = setup(robot, ball);
    let truth: Point2<Robot> = robot.robot_to_frame().inverse().point(ball);
    let r = vision.process(&image, VisionMode::Up, None, 1.0);
    let seen = r.ball.expect("ball found");
    assert!(
        seen.position.distance(truth) < 0.05,
        "{:?} vs {truth:?}",
        seen.position
    );
    assert!(r.localization.is_none(), "no localization unless asked");
    let r = vision.process(&image, VisionMode::SelfLocalization, STILL, 1.0 / 30.0);
    match r.localization {
        Some(LocalizationReport::Pose(p)) => assert!(near(p, robot, 0.1, 0.1), "{p:?}"),
        other => panic!("no pose: {other:?}"),
    }
    // A frame of the wrong size gives no ball and a failed localization, not a panic.
    let small = RgbImage::new(64, 48);
    let r = vision.process(&small, VisionMode::SelfLocalization, STILL, 1.0 / 30.0);
    assert!(r.ball.is_none() && r.opponents.is_empty());
    assert_eq!(r.localization, Some(LocalizationReport::Failed));
}

#[test]
fn every_frame_carries_a_tracked_pose_once_two_postures_agree() {
    let robot = Pose2::<World>::from_xy_heading(-4.0, 0.2, 1.2);
    let (mut vision, image) = setup(robot, Point2::new(-2.5, -0.5));
    // A fresh tracker has no pose: lost until two single-frame postures agree.
    let first = vision.process(&image, VisionMode::Up, None, 1.0);
    assert_eq!(first.tracked.status, PoseTrackStatus::Lost);
    let mut tracked = 0;
    for _ in 0..10 {
        let r = vision.process(&image, VisionMode::Up, STILL, 1.0 / 30.0);
        if r.tracked.status == PoseTrackStatus::Tracking {
            tracked += 1;
            assert!(near(r.tracked.pose, robot, 0.05, 0.03), "{:?}", r.tracked);
            assert!(r.tracked.position_sigma_m() < 0.1, "{:?}", r.tracked);
        }
    }
    assert!(tracked >= 9, "tracked on {tracked} of 10 frames");
}

#[test]
fn a_wrong_placement_is_dropped_and_the_gate_refuses_postures_far_from_it() {
    let robot = Pose2::<World>::from_xy_heading(-4.0, 0.2, 1.2);
    let (mut vision, image) = setup(robot, Point2::new(-2.5, -0.5));
    // Told it stands 1.4 m away (a kidnap the odometry did not see).
    let told = Pose2::from_xy_heading(-3.0, 1.2, 0.6);
    vision.place(told);
    let mut back_at = None;
    for k in 0..30 {
        let r = vision.process(&image, VisionMode::Up, STILL, 1.0 / 30.0);
        assert!(
            r.tracked.status != PoseTrackStatus::Tracking || !near(r.tracked.pose, told, 0.3, 0.3),
            "frame {k}: still vouching for the wrong placement: {:?}",
            r.tracked
        );
        if r.tracked.status == PoseTrackStatus::Tracking && near(r.tracked.pose, robot, 0.05, 0.03)
        {
            back_at = Some(k);
            break;
        }
    }
    // Contradicted frames let the single-frame localizer re-initialize it.
    assert!(back_at.is_some_and(|k| k < 10), "back at frame {back_at:?}");
    // Placed wrong again: in `self` mode the single-frame posture (true, 1.4 m
    // from the dead-reckoned pose) is refused by the odometry gate …
    vision.place(told);
    let r = vision.process(&image, VisionMode::SelfLocalization, STILL, 1.0 / 30.0);
    assert_eq!(r.localization, Some(LocalizationReport::Failed));
    // … and given when the odometry is not trusted.
    let untrusted = STILL.map(|s| OdometryStep {
        trusted: false,
        ..s
    });
    let r = vision.process(&image, VisionMode::SelfLocalization, untrusted, 1.0 / 30.0);
    match r.localization {
        Some(LocalizationReport::Pose(p)) => assert!(near(p, robot, 0.1, 0.1), "{p:?}"),
        other => panic!("no pose: {other:?}"),
    }
}
