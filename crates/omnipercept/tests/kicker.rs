//! The kicker's blind sector on rendered frames: the renderer draws the kicker
//! over the ball close in front of it, and the vision masks the kicker's pixels
//! so that nothing is found behind them even where the renderer drew none.

use field::{BlindSector, Field, Point2, Pose2, Robot, World};
use image::RgbImage;
use messages::VisionMode;
use omnipercept::FrameVision;
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::ColourThresholds;

/// The keeper in front of its goal, its kicker (on its left) facing the field.
const KEEPER: (f64, f64, f64) = (-4.0, 0.3, -std::f64::consts::FRAC_PI_2);

/// A frame of the keeper with the ball at robot-frame `ball`, the kicker drawn or not.
fn frame(ball: Point2<Robot>, kicker: bool) -> RgbImage {
    let field = Field::default();
    let robot = Pose2::<World>::from_xy_heading(KEEPER.0, KEEPER.1, KEEPER.2);
    let scene = Scene {
        field,
        robot,
        obstacles: Vec::new(),
        ball: Some(robot.robot_to_frame().point(ball)),
    };
    let mut r = Renderer::new(CameraModel::default_2002());
    if kicker {
        r = r.with_kicker(BlindSector::default(), field.config().ball_radius_m);
    }
    r.render(&scene, &Lighting::default(), 1).unwrap()
}

/// The ball the vision finds, with the kicker masked or not.
fn seen(image: &RgbImage, masked: bool) -> Option<Point2<Robot>> {
    let calibration = CameraModel::default_2002().calibration().unwrap();
    let mut vision =
        FrameVision::with_defaults(calibration, Field::default(), ColourThresholds::default())
            .unwrap();
    if masked {
        vision = vision.with_blind_sector(BlindSector::default());
    }
    let r = vision.process(image, VisionMode::Up, None, 1.0);
    assert!(r.opponents.is_empty(), "the kicker is no robot");
    r.ball.map(|b| b.position)
}

#[test]
fn the_kicker_hides_a_ball_close_in_front_of_it() {
    let close = Point2::new(0.0, 0.5);
    // Without the kicker the camera sees it …
    let bare = frame(close, false);
    assert!(seen(&bare, false).is_some_and(|p| p.distance(close) < 0.05));
    // … the drawn kicker hides it …
    assert_eq!(seen(&frame(close, true), false), None);
    // … and the mask finds nothing behind the kicker even where none was drawn.
    assert_eq!(seen(&bare, true), None);
}

#[test]
fn a_ball_beyond_or_beside_the_kicker_is_seen_through_the_mask() {
    for ball in [
        Point2::new(0.0, 0.95),
        Point2::new(0.45, 0.4),
        Point2::new(0.0, -0.5),
    ] {
        let p = seen(&frame(ball, true), true);
        assert!(
            p.is_some_and(|p| p.distance(ball) < 0.06),
            "{ball:?}: {p:?}"
        );
    }
}
