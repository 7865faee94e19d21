//! After one warm-up frame, localizing allocates nothing: not on success with two
//! posts, with one post hidden, with both hidden (field lines), nor on failure.

use field::{Field, Point2, Pose2};
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use omnivision::{ColourTable, RgbView};
use selfloc::{Localizer, LocalizerConfig};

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
    let mut localizer = Localizer::new(
        camera.calibration().unwrap(),
        field,
        ColourTable::default(),
        LocalizerConfig::default(),
    )
    .unwrap();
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
