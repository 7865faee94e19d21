//! The kicker's blind sector in the robot program: the Scout's omni vision
//! masks it by default (`kicker.blind_sector`, `kicker.mask_blind_sector`),
//! and the simulated robot's rendered camera draws its kicker and is masked
//! by it when `sim.camera.blind_sector` is set.

mod common;

use std::sync::Arc;
use std::time::Duration;

use field::{BlindSector, Point2, Pose2, Robot, World};
use hardware::{Camera, CameraFrame, CameraId, HardwareError, Timestamp};
use messages::VisionMode;
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::ColourThresholds;
use runtime::camera::vision_over;
use runtime::config::Config;

/// The keeper in front of its goal, its kicker (on its left) facing the field.
fn keeper() -> Pose2<World> {
    Pose2::from_xy_heading(-4.0, 0.3, -std::f64::consts::FRAC_PI_2)
}

/// Half a metre ahead of the kicker: inside the sector.
const CLOSE: Point2<Robot> = Point2::new(0.0, 0.5);

/// One rendered frame (no kicker drawn), then nothing.
struct OneFrame(Option<CameraFrame>);

impl Camera for OneFrame {
    fn id(&self) -> CameraId {
        CameraId::Omni
    }

    fn next_frame(&mut self, timeout: Duration) -> Result<CameraFrame, HardwareError> {
        self.0.take().ok_or(HardwareError::Timeout {
            operation: "the test's one frame",
            after: timeout,
        })
    }
}

fn ball_seen_by_the_scout(c: &Config) -> Option<Point2<Robot>> {
    let robot = keeper();
    let scene = Scene {
        field: c.keeper.field,
        robot,
        obstacles: Vec::new(),
        ball: Some(robot.robot_to_frame().point(CLOSE)),
    };
    let image = Renderer::new(CameraModel::default_2002())
        .render(&scene, &Lighting::default(), 1)
        .unwrap();
    let camera = OneFrame(Some(CameraFrame {
        camera: CameraId::Omni,
        image: Arc::new(image),
        captured_at: Timestamp::ZERO,
        sequence: 1,
    }));
    let calibration = CameraModel::default_2002().calibration().unwrap();
    let mut vision = vision_over(c, camera, calibration, ColourThresholds::default()).unwrap();
    let f = vision
        .next_frame(VisionMode::Up, Duration::from_millis(10))
        .unwrap();
    f.ball.map(|b| b.position)
}

#[test]
fn the_scouts_omni_vision_masks_the_kicker_by_default() {
    let scout = common::config(&["backend=scout"]);
    assert_eq!(ball_seen_by_the_scout(&scout), None);
    let unmasked = common::config(&["backend=scout", "kicker.mask_blind_sector=false"]);
    let seen = ball_seen_by_the_scout(&unmasked);
    assert!(seen.is_some_and(|p| p.distance(CLOSE) < 0.05), "{seen:?}");
}

/// What the simulated robot's first rendered frame finds of a ball lying
/// `CLOSE` in front of the kicker.
fn ball_seen_in_simulation(sets: &[&str]) -> Option<Point2<Robot>> {
    let mut all = vec!["sim_vision=rendered"];
    all.extend_from_slice(sets);
    common::first_ball_seen(&common::config(&all), keeper(), CLOSE, VisionMode::Up)
}

#[test]
fn the_simulated_camera_draws_its_kicker_when_it_has_one() {
    let seen = ball_seen_in_simulation(&[]);
    assert!(seen.is_some_and(|p| p.distance(CLOSE) < 0.1), "{seen:?}");
    let s = BlindSector::default();
    let range = format!("sim.camera.blind_sector.range_m={}", s.range_m);
    assert_eq!(ball_seen_in_simulation(&[range.as_str()]), None);
    // Drawn but not masked: the kicker itself hides the ball.
    let unmasked = [range.as_str(), "kicker.mask_blind_sector=false"];
    assert_eq!(ball_seen_in_simulation(&unmasked), None);
}
