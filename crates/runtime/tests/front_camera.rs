//! The front camera in the robot program: the simulated robot's second
//! camera (`sim.camera.front` with `sim_vision = "rendered"`) and the real
//! robot's `front_camera` (a set of front frames here; no device exists),
//! both serving `VisionMode::Front` through `frontvision`; bad settings named.

mod common;

use std::sync::Arc;
use std::time::Duration;

use field::{Point2, Pose2, Robot, World};
use hardware::{Clock, HardwareError, Timestamp};
use messages::{VisionFrame, VisionMode};
use omnirender::{FrontRenderer, Lighting, Scene};
use perception::Vision;
use pinhole::{Pinhole, PinholeConfig};
use runtime::config::{CameraSpec, Config};

/// The keeper in front of its goal, its kicker (on its left) facing the field.
fn keeper() -> Pose2<World> {
    Pose2::from_xy_heading(-4.0, 0.3, -std::f64::consts::FRAC_PI_2)
}

/// Half a metre ahead of the kicker: inside the blind sector, in the front view.
const CLOSE: Point2<Robot> = Point2::new(0.0, 0.5);

/// What the simulated robot's first frame in `mode` finds of a ball lying
/// `CLOSE` in front of the kicker, its camera drawing the kicker.
fn simulated(sets: &[&str], mode: VisionMode) -> Option<Point2<Robot>> {
    let mut all = vec!["sim_vision=rendered", "sim.camera.blind_sector.range_m=0.7"];
    all.extend_from_slice(sets);
    common::first_ball_seen(&common::config(&all), keeper(), CLOSE, mode)
}

#[test]
fn the_simulated_robots_front_camera_sees_what_the_kicker_hides() {
    let front = ["sim.camera.front.centroid_sd_px=1.0"];
    // The kicker hides the ball from the omni camera in every mode...
    assert_eq!(simulated(&front, VisionMode::Up), None);
    // ...and without a front camera `front` is served by the omni camera.
    assert_eq!(simulated(&[], VisionMode::Front), None);
    // With one, its rendered frame finds the ball.
    let seen = simulated(&front, VisionMode::Front);
    assert!(seen.is_some_and(|p| p.distance(CLOSE) < 0.03), "{seen:?}");
}

/// A clock that stands still: the set's first frame is due at once, at the
/// omni frame's capture.
struct Still;

impl Clock for Still {
    fn now(&self) -> Timestamp {
        Timestamp::from_duration(Duration::from_secs(5))
    }
}

/// Omni frames without a ball, captured "now" on the still clock.
struct NoBall;

impl Vision for NoBall {
    fn next_frame(
        &mut self,
        mode: VisionMode,
        _timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        Ok(VisionFrame::nothing_seen(1, Still.now(), mode))
    }
}

/// A set of one front frame of the ball `CLOSE` in front of the kicker,
/// rendered through `truth`, with `front.toml` when `own_calibration`.
fn front_set(dir: &std::path::Path, truth: Pinhole, own_calibration: bool) {
    let robot = keeper();
    let scene = Scene {
        field: field::Field::default(),
        robot,
        obstacles: Vec::new(),
        ball: Some(robot.robot_to_frame().point(CLOSE)),
    };
    FrontRenderer::new(truth)
        .render(&scene, &Lighting::default(), 1)
        .unwrap()
        .save(dir.join("f0.png"))
        .unwrap();
    let row = frameset::manifest::ManifestRow::rendered(0, 0.0, "f0.png".into(), robot, None, 0);
    let file = std::fs::File::create(dir.join("manifest.csv")).unwrap();
    frameset::manifest::write(file, &[row]).unwrap();
    if own_calibration {
        std::fs::write(dir.join("front.toml"), truth.to_toml_string().unwrap()).unwrap();
    }
}

fn front_ball(c: &Config, dir: &std::path::Path) -> Option<Point2<Robot>> {
    let spec = CameraSpec::Frames(dir.to_owned());
    let mut vision =
        runtime::front::front_vision(c, &spec, Box::new(NoBall), Arc::new(Still)).unwrap();
    let f = vision
        .next_frame(VisionMode::Front, Duration::from_millis(100))
        .unwrap();
    f.ball.map(|b| b.position)
}

#[test]
fn a_set_of_front_frames_serves_front_mode_with_its_own_calibration() {
    let dir = tempfile::tempdir().unwrap();
    let scout = common::config(&["backend=scout"]);
    // A camera mounted 10 cm higher than the 740K's default, its set saying so.
    let mut high = PinholeConfig::philips_740k();
    high.mounting.height_m = 0.4;
    let truth = Pinhole::new(high).unwrap();
    front_set(dir.path(), truth, true);
    let seen = front_ball(&scout, dir.path());
    assert!(seen.is_some_and(|p| p.distance(CLOSE) < 0.02), "{seen:?}");
    // Read through the default calibration instead, it is off by far more.
    std::fs::remove_file(dir.path().join("front.toml")).unwrap();
    let wrong = front_ball(&scout, dir.path());
    assert!(wrong.is_some_and(|p| p.distance(CLOSE) > 0.1), "{wrong:?}");
    // `front_camera_calibration` gives it back.
    let cal = dir.path().join("high.toml");
    std::fs::write(&cal, truth.to_toml_string().unwrap()).unwrap();
    let given = common::config(&[
        "backend=scout",
        "front_camera=\"frames:unused\"",
        &format!("front_camera_calibration={:?}", cal.display().to_string()),
    ]);
    let seen = front_ball(&given, dir.path());
    assert!(seen.is_some_and(|p| p.distance(CLOSE) < 0.02), "{seen:?}");
}

fn refused(sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| (*s).to_string()).collect();
    Config::load(None, &sets).unwrap_err().to_string()
}

#[test]
fn bad_front_camera_settings_are_named() {
    let e = refused(&["backend=scout", "front_camera=\"usb:1\""]);
    assert!(
        e.contains("front_camera") && e.contains("v4l:DEVICE or frames:DIR"),
        "{e}"
    );
    let e = refused(&["front_camera=\"v4l:/dev/video1\""]);
    assert!(
        e.contains("front_camera") && e.contains("sim.camera.front"),
        "{e}"
    );
    let e = refused(&["backend=scout", "front_camera_calibration=\"front.toml\""]);
    assert!(e.contains("front_camera_calibration"), "{e}");
    // A set that is not there, a calibration that does not parse: named at start.
    let scout = common::config(&["backend=scout"]);
    let missing = CameraSpec::Frames("/nonexistent/front".into());
    let e = runtime::front::front_vision(&scout, &missing, Box::new(NoBall), Arc::new(Still))
        .err()
        .unwrap();
    assert!(
        format!("{e:#}").contains("front_camera frames:/nonexistent/front"),
        "{e:#}"
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "width_px = 0\n").unwrap();
    let c = common::config(&[
        "backend=scout",
        "front_camera=\"frames:unused\"",
        &format!("front_camera_calibration={:?}", bad.display().to_string()),
    ]);
    let e = runtime::front::front_vision(&c, &missing, Box::new(NoBall), Arc::new(Still))
        .err()
        .unwrap();
    assert!(
        format!("{e:#}").contains("front_camera_calibration"),
        "{e:#}"
    );
    #[cfg(not(feature = "v4l2"))]
    {
        let device = CameraSpec::V4l2("/dev/video1".into());
        let e = runtime::front::front_vision(&scout, &device, Box::new(NoBall), Arc::new(Still))
            .err()
            .unwrap();
        assert!(
            e.to_string()
                .contains("front_camera v4l:/dev/video1: this build has no V4L2"),
            "{e}"
        );
    }
}

/// Whether the keeper program, on the simulated robot with rendered frames
/// (its camera drawing the kicker when `blind`, its front camera when
/// `front`), kicks a ball lying 0.4 m in front of its kicker within 2 s.
fn kicks_the_lying_ball(blind: bool, front: bool) -> bool {
    let mut sets = vec![
        "sim_vision=rendered",
        "sim.camera.rate_hz=30",
        "max_time_s=2",
        "keeper.tasks.front_camera=true",
    ];
    if blind {
        sets.push("sim.camera.blind_sector.range_m=0.7");
    }
    if front {
        sets.push("sim.camera.front.centroid_sd_px=1.0");
    }
    let c = common::config(&sets);
    let robot = keeper();
    let script = simrobot::Script::PlacedBall {
        ball: robot.robot_to_frame().point(Point2::new(0.0, 0.4)),
        keeper: robot,
    };
    let (sim, mut dev, mut core) = common::sim(&c, script);
    common::run(&c, &mut dev, &mut core, None);
    sim.kicks() > 0
}

#[test]
fn on_rendered_frames_the_front_camera_finds_the_ball_the_kicker_hides_and_it_is_kicked() {
    assert!(kicks_the_lying_ball(false, false), "seen all around");
    assert!(!kicks_the_lying_ball(true, false), "hidden by the kicker");
    assert!(kicks_the_lying_ball(true, true), "seen by the front camera");
}
