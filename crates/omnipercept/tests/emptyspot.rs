//! The emptyspot mode on rendered frames with robots placed by the test: the
//! widest free sector, its width, the nearest obstacle in it.

use field::{BlindSector, Field, Point2, Pose2, World};
use messages::VisionMode;
use omnipercept::FrameVision;
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::{ColourThresholds, EmptySpot};

/// The keeper at the field centre facing +x, robots at (bearing°, distance m)
/// around it; the empty spot the vision finds.
fn empty_spot(robots: &[(f64, f64)], masked: bool) -> EmptySpot {
    let field = Field::default();
    let keeper = Pose2::<World>::from_xy_heading(0.0, 0.0, 0.0);
    let obstacles = robots
        .iter()
        .map(|&(deg, d)| {
            let a = deg.to_radians();
            Point2::new(d * a.cos(), d * a.sin())
        })
        .collect();
    let scene = Scene {
        field,
        robot: keeper,
        obstacles,
        ball: None,
    };
    let camera = CameraModel::default_2002();
    let image = Renderer::new(camera)
        .render(&scene, &Lighting::default(), 2)
        .unwrap();
    let mut vision = FrameVision::with_defaults(
        camera.calibration().unwrap(),
        field,
        ColourThresholds::default(),
    )
    .unwrap();
    if masked {
        vision = vision.with_blind_sector(BlindSector::default());
    }
    let _ = vision.process(&image, VisionMode::Up, None, 1.0);
    vision.empty_spot().expect("a spot")
}

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

#[test]
fn the_widest_gap_between_the_robots_is_the_empty_spot() {
    // Robots 1 m out at 0°, 90°, 180° and 200°: the gaps are 90°, 90° and
    // 160° wide between the centres (each robot 29° wide at 1 m): the empty
    // spot is the last one, from 214.5° to 345.5°, its middle at −80°.
    let spot = empty_spot(
        &[(0.0, 1.0), (90.0, 1.0), (180.0, 1.0), (200.0, 1.0)],
        false,
    );
    assert!((deg(spot.bearing_rad) + 80.0).abs() < 8.0, "{spot:?}");
    assert!((110.0..150.0).contains(&deg(spot.width_rad)), "{spot:?}");
    assert_eq!(spot.free_m, 2.0);
    // Its nearest obstacle is the side line's carpet edge, past the radius.
    assert!(spot.nearest_obstacle_m.is_none_or(|d| d > 2.0), "{spot:?}");
    // Move the widest gap: robots at −80° and 100° leave two halves; one more at
    // 10° makes the left half (100° → 280°) the wider.
    let spot = empty_spot(&[(-80.0, 1.0), (100.0, 1.0), (10.0, 1.0)], false);
    assert!(
        (deg(spot.bearing_rad).rem_euclid(360.0) - 190.0).abs() < 8.0,
        "{spot:?}"
    );
}

#[test]
fn a_robot_beyond_the_radius_leaves_the_sector_free_and_is_its_nearest_obstacle() {
    // Crowded all round except towards −90° (the right), where one robot stands 2.4 m out.
    let mut robots: Vec<(f64, f64)> = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0]
        .iter()
        .map(|&a| (a, 0.9))
        .collect();
    robots.push((-90.0, 2.4));
    let spot = empty_spot(&robots, false);
    assert!((deg(spot.bearing_rad) + 67.5).abs() < 12.0, "{spot:?}");
    let d = spot.nearest_obstacle_m.expect("the far robot");
    // Its near face is 2.4 − 0.25 m out (samples every 5 cm).
    assert!((d - 2.15).abs() < 0.1, "{d}");
}

#[test]
fn nothing_free_gives_the_bearing_free_the_farthest_and_the_kicker_mask_is_skipped() {
    // Ringed at 0.8 m every 30°, the one at 90° standing back at 1.2 m: no
    // bearing is free to 2 m; the farthest free is towards 90°, to its face.
    let mut robots: Vec<(f64, f64)> = (0..12).map(|k| (f64::from(k) * 30.0, 0.8)).collect();
    robots[3] = (90.0, 1.2);
    let spot = empty_spot(&robots, false);
    assert!(spot.free_m > 0.8 && spot.free_m < 1.1, "{spot:?}");
    assert!((deg(spot.bearing_rad) - 90.0).abs() < 12.0, "{spot:?}");
    // The kicker (towards +90°, the robot's left) hides 0.7 m in front: the
    // samples behind it are skipped, not taken for an obstacle.
    let spot = empty_spot(&[(0.0, 1.0), (180.0, 1.0)], true);
    assert_eq!(spot.free_m, 2.0);
    assert!(deg(spot.width_rad) > 120.0, "{spot:?}");
}
