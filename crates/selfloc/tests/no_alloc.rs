//! After one warm-up frame, localizing allocates nothing: not on success with two
//! posts, with one post hidden, with both hidden (field lines), nor on failure.

mod common;

use field::{Field, Point2, Pose2};
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::RgbView;

#[test]
fn no_allocation_per_frame_after_warm_up() {
    let camera = CameraModel::default_2002();
    let field = Field::default();
    let g2w = field.goal_to_world();
    let renderer = Renderer::new(camera);
    let frame = |x: f64, y: f64, h: f64, obstacles: &[(f64, f64)]| {
        let scene = Scene {
            field,
            robot: g2w.pose(Pose2::from_xy_heading(x, y, h)),
            obstacles: obstacles
                .iter()
                .map(|&(a, b)| g2w.point(Point2::new(a, b)))
                .collect(),
            ball: None,
        };
        renderer.render(&scene, &Lighting::default(), 0).unwrap()
    };
    let frames = [
        frame(0.3, 1.2, 0.5, &[]),
        frame(1.8, 0.4, 2.0, &[]),
        frame(0.0, 2.0, 1.0, &[(-0.9, 1.2)]),
        frame(2.0, 0.0, 0.3, &[]),
        // Both posts hidden: the field-line fallback.
        frame(0.2, 2.0, 1.0, &[(-0.45, 1.0), (0.55, 1.0)]),
    ];
    let mut localizer = common::localizer(&camera, field);
    let _ = localizer.localize(RgbView::from(&frames[0]), None);
    let mut outcomes = Vec::with_capacity(frames.len());
    let info = allocation_counter::measure(|| {
        for f in &frames {
            outcomes.push(localizer.localize(RgbView::from(f), None).is_ok());
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
    // The counter does see allocations.
    let boxed = allocation_counter::measure(|| drop(std::hint::black_box(Box::new(1u64))));
    assert!(boxed.count_total >= 1);
    assert!(outcomes[0] && outcomes[1] && outcomes[4], "{outcomes:?}");
    assert!(
        !outcomes[3],
        "no goal in view on the goal line beside the goal"
    );
}

#[test]
fn the_tracker_allocates_nothing_per_frame() {
    let camera = CameraModel::default_2002();
    let field = Field::default();
    let g2w = field.goal_to_world();
    let renderer = Renderer::new(camera);
    let frames: Vec<_> = (0..6)
        .map(|i| {
            let x = 0.1 * f64::from(i);
            let scene = Scene {
                field,
                robot: g2w.pose(Pose2::from_xy_heading(x, 1.0, 1.5)),
                obstacles: vec![g2w.point(Point2::new(-0.8, 2.0))],
                ball: None,
            };
            renderer.render(&scene, &Lighting::default(), 0).unwrap()
        })
        .collect();
    let mut tracker = common::tracker(&camera, field);
    let step = selfloc::OdometryStep {
        dx_m: 0.0,
        dy_m: -0.1,
        dheading_rad: 0.0,
        trusted: true,
    };
    // Two frames to initialize (two agreeing single-frame postures).
    tracker.track(RgbView::from(&frames[0]), None, 0.0);
    tracker.track(RgbView::from(&frames[0]), None, 0.03);
    let mut tracked = 0;
    let info = allocation_counter::measure(|| {
        for _ in 0..3 {
            for f in &frames[1..] {
                let e = tracker.track(RgbView::from(f), Some(step), 0.03);
                tracked += usize::from(e.status == messages::PoseTrackStatus::Tracking);
            }
            tracker.reset();
            tracker.track(RgbView::from(&frames[0]), None, 0.0);
            tracker.track(RgbView::from(&frames[0]), None, 0.03);
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
    assert!(tracked >= 12, "{tracked} of 15 tracked");
}
