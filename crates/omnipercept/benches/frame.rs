//! One omni frame through the cycle's vision: ball, robots and tracked pose
//! (`up` mode), and those plus single-frame self-localization (`self` mode), on
//! a rendered 640 × 480 frame with two other robots, the keeper standing still
//! (tracked).
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use field::{Field, Point2, Pose2};
use messages::VisionMode;
use omnipercept::FrameVision;
use omnirender::{CameraModel, Lighting, Palette, Renderer, Scene};
use omnivision::{
    BallDetector, ClassMap, ClassModel, ColourModels, ColourTable, ColourThresholds, RgbView,
    RobotDetector, RobotDetectorConfig,
};
use selfloc::OdometryStep;

fn frame(c: &mut Criterion) {
    let field = Field::default();
    let camera = CameraModel::default_2002();
    let calibration = camera.calibration().expect("default camera calibrates");
    let renderer = Renderer::new(camera);
    // Keeper 1 m in front of its goal, ball 2.5 m out.
    let scene = Scene {
        field,
        robot: Pose2::from_xy_heading(-4.0, 0.2, 1.2),
        obstacles: vec![Point2::new(-2.0, 1.0), Point2::new(-1.5, -1.5)],
        ball: Some(Point2::new(-2.5, -0.5)),
    };
    let image = renderer
        .render(&scene, &Lighting::default(), 1)
        .expect("scene renders");
    let mut vision =
        FrameVision::with_defaults(calibration.clone(), field, ColourThresholds::default())
            .expect("defaults are valid");
    let still = Some(OdometryStep {
        dx_m: 0.0,
        dy_m: 0.0,
        dheading_rad: 0.0,
        trusted: true,
    });
    let dt_s = 1.0 / 30.0;
    vision.place(scene.robot);
    let r = vision.process(&image, VisionMode::SelfLocalization, still, dt_s);
    assert!(
        r.ball.is_some()
            && r.opponents.len() == 2
            && matches!(r.localization, Some(messages::LocalizationReport::Pose(_)))
            && r.tracked.status == messages::PoseTrackStatus::Tracking,
        "the bench frame must exercise every stage"
    );
    // The shared classification and each detector alone, for the split of the
    // `up` figure.
    let table = ColourTable::new(ColourThresholds::default()).expect("defaults are valid");
    let mut classes = ClassMap::new(&calibration);
    let mut fitted_classes = ClassMap::new(&calibration);
    let mut ball = BallDetector::new(calibration.clone(), 0.11, 6);
    let mut robots = RobotDetector::new(calibration, RobotDetectorConfig::default())
        .expect("defaults are valid");
    // The detectors' benches read the bench frame's classes whatever runs first.
    classes.classify(RgbView::from(&image), &table);
    c.bench_function("classify_annulus_640x480", |b| {
        b.iter(|| classes.classify(RgbView::from(black_box(&image)), &table))
    });
    // The same through a fitted table (models of the nominal palette): its
    // blend pixels are checked against their neighbours.
    let fitted = ColourTable::new(ColourThresholds {
        fitted: Some(nominal_models()),
        ..ColourThresholds::default()
    })
    .expect("nominal models are valid");
    c.bench_function("classify_annulus_fitted_640x480", |b| {
        b.iter(|| fitted_classes.classify(RgbView::from(black_box(&image)), &fitted))
    });
    // Building that table (once per camera file): every colour cell's
    // eight sub-cells explained by the models.
    let mut slow = c.benchmark_group("colour_table");
    slow.sample_size(10);
    slow.bench_function("fitted_build", |b| {
        b.iter(|| {
            ColourTable::new(ColourThresholds {
                fitted: Some(nominal_models()),
                ..ColourThresholds::default()
            })
        })
    });
    slow.finish();
    c.bench_function("ball_detector_on_classes_640x480", |b| {
        b.iter(|| ball.detect(black_box(&classes)).is_some())
    });
    c.bench_function("robot_detector_on_classes_640x480", |b| {
        b.iter(|| robots.detect(black_box(&classes)).len())
    });
    c.bench_function("vision_up_ball_robots_and_track_640x480", |b| {
        b.iter(|| vision.process(black_box(&image), VisionMode::Up, still, dt_s))
    });
    c.bench_function(
        "vision_self_ball_robots_track_and_localization_640x480",
        |b| b.iter(|| vision.process(black_box(&image), VisionMode::SelfLocalization, still, dt_s)),
    );
}

/// Colour models of the renderer's nominal palette, as a calibration on
/// nominal frames would fit them.
fn nominal_models() -> ColourModels {
    let p = Palette::NOMINAL;
    let model = |rgb: [u8; 3]| {
        Some(ClassModel {
            rgb: rgb.map(f64::from),
            spread: 0.05,
            brightness: [0.6, 1.4],
        })
    };
    ColourModels {
        green: model(p.carpet),
        white: model(p.white),
        blue: model(p.blue),
        yellow: model(p.yellow),
        orange: model(p.orange),
        black: model(p.black),
        other: model(p.grey_floor),
    }
}

criterion_group!(benches, frame);
criterion_main!(benches);
