//! The pose tracker on a rendered driven path (`omnirender::sequence`): arc
//! patrol, dashes, a 1.4 m kidnap its odometry misses, robots crossing, slipping
//! odometry; on both mirror profiles. And no allocation per frame.

mod common;

use field::{Field, angle_difference};
use omnirender::{CameraModel, Lighting, MirrorProfile, Renderer, Scene, SequenceSpec, sequence};
use omnivision::RgbView;
use selfloc::{OdometryStep, TrackEvent, TrackStatus};

struct Run {
    frames: usize,
    tracked_within_spec: usize,
    tracked_off: usize,
    recovery_s: Option<f64>,
    /// Per frame: the single-frame localizer checked the track.
    localizer_ran: Vec<bool>,
}

fn drive(camera: CameraModel, seed: u64) -> Run {
    drive_told(camera, seed, 0..0)
}

/// The same path; over the frames `told` the tracker is told, before each,
/// that a kidnap may be under way (the floor mouse finds no floor while the
/// robot is carried: `Tracker::suspect_kidnap`).
fn drive_told(camera: CameraModel, seed: u64, told: std::ops::Range<usize>) -> Run {
    let field = Field::default();
    let path = sequence(
        &field,
        &SequenceSpec {
            seed,
            duration_s: 7.0,
            ..SequenceSpec::default()
        },
    );
    let renderer = Renderer::new(camera);
    let mut tracker = common::tracker(&camera, field);
    let lighting = Lighting {
        gain: 0.9,
        tint: [1.04, 1.0, 0.96],
        vignetting: 0.15,
        blur_sigma_px: 0.4,
        noise_sigma: 3.0,
    };
    let mut run = Run {
        frames: path.len(),
        tracked_within_spec: 0,
        tracked_off: 0,
        recovery_s: None,
        localizer_ran: Vec::new(),
    };
    let mut kidnap_at = None;
    for (i, f) in path.iter().enumerate() {
        let scene = Scene {
            field,
            robot: f.truth,
            obstacles: f.obstacles.clone(),
            ball: None,
        };
        let img = renderer.render(&scene, &lighting, seed + i as u64).unwrap();
        let (step, dt) = match i.checked_sub(1).map(|j| &path[j]) {
            Some(p) => (
                Some(OdometryStep::between(
                    p.odometry,
                    f.odometry,
                    p.odometry_trusted && f.odometry_trusted,
                )),
                f.time_s - p.time_s,
            ),
            None => (None, 0.0),
        };
        if told.contains(&i) {
            tracker.suspect_kidnap();
        }
        let e = tracker.track(RgbView::from(&img), step, dt);
        run.localizer_ran.push(e.localizer_ran);
        if f.kidnapped {
            kidnap_at = Some(f.time_s);
        }
        if e.status != TrackStatus::Tracking {
            continue;
        }
        let err = e.pose.position.distance(f.truth.position);
        let herr = angle_difference(e.pose.heading(), f.truth.heading()).abs();
        run.tracked_off += usize::from(err > 0.5 || herr > 30f64.to_radians());
        run.tracked_within_spec += usize::from(err <= 0.2 && herr <= 10f64.to_radians());
        if let (Some(k), None) = (kidnap_at, run.recovery_s)
            && err <= 0.2
        {
            run.recovery_s = Some(f.time_s - k);
        }
    }
    assert!(kidnap_at.is_some(), "the path has a kidnap");
    run
}

fn check(run: &Run) {
    assert_eq!(run.tracked_off, 0, "no tracked pose > 0.5 m or > 30° off");
    assert!(
        run.tracked_within_spec as f64 >= 0.95 * run.frames as f64,
        "{} of {} frames tracked within 20 cm / 10°",
        run.tracked_within_spec,
        run.frames
    );
    let back = run.recovery_s.expect("back within 20 cm after the kidnap");
    assert!(back <= 1.0, "back within 20 cm after {back} s");
}

#[test]
fn tracks_a_driven_path_and_recovers_from_a_kidnap() {
    check(&drive(CameraModel::default_2002(), 7));
}

#[test]
fn tracks_with_the_other_mirror_profile() {
    check(&drive(
        CameraModel::with_profile(MirrorProfile::Rational {
            half_distance_m: 1.5,
        }),
        8,
    ));
}

#[test]
fn bad_numbers_at_the_boundary_do_not_break_the_track() {
    let camera = CameraModel::default_2002();
    let field = Field::default();
    let renderer = Renderer::new(camera);
    let truth = field
        .goal_to_world()
        .pose(field::Pose2::from_xy_heading(0.3, 1.2, 1.4));
    let scene = Scene {
        field,
        robot: truth,
        obstacles: vec![],
        ball: None,
    };
    let img = renderer.render(&scene, &Lighting::default(), 0).unwrap();
    let mut tracker = common::tracker(&camera, field);
    for _ in 0..3 {
        tracker.track(RgbView::from(&img), None, 1.0 / 30.0);
    }
    let bad = OdometryStep {
        dx_m: f64::NAN,
        dy_m: 1e300,
        dheading_rad: 0.0,
        trusted: true,
    };
    for dt in [f64::NAN, -1.0, 1e300, 1.0 / 30.0] {
        let e = tracker.track(RgbView::from(&img), Some(bad), dt);
        assert!(e.pose.is_finite());
        assert_eq!(e.status, TrackStatus::Tracking, "{:?}", e.event);
        assert!(e.pose.position.distance(truth.position) < 0.05);
    }
    // A frame of the wrong size is a frame without features, not a panic.
    let small = image::RgbImage::new(10, 10);
    let e = tracker.track(RgbView::from(&small), None, 1.0 / 30.0);
    assert_eq!(e.event, TrackEvent::Predicted);
}

#[test]
fn told_a_kidnap_may_be_under_way_the_tracker_checks_every_frame() {
    let camera = CameraModel::default_2002();
    let told = 30..45;
    let (plain, warned) = (drive(camera, 7), drive_told(camera, 7, told.clone()));
    // Told, it still tracks the path and recovers from the kidnap as before …
    check(&warned);
    let checks = |r: &Run| r.localizer_ran[told.clone()].iter().filter(|&&x| x).count();
    // … and checks the track on every frame it was told (ungated), not every few.
    assert_eq!(checks(&warned), told.len());
    assert!(checks(&plain) < told.len() / 2, "{}", checks(&plain));
}
