//! The whole localizer (all stages, from a decoded RGB frame) on 640 × 480 frames
//! rendered in front of, beside and far from the goal and with both posts hidden
//! (the field-line fallback), and the centre-constrained
//! Hough accumulator against imageproc's general Hough on the same contour.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use field::{Field, Point2, Pose2};
use image::{GrayImage, Luma};
use imageproc::hough::{LineDetectionOptions, detect_lines};
use omnirender::{CameraModel, Renderer, Scene};
use omnivision::{ColourClass, ColourTable, RgbView};

fn frame(goal_x: f64, goal_y: f64, heading: f64) -> image::RgbImage {
    frame_with(goal_x, goal_y, heading, &[(goal_x + 1.0, goal_y + 0.8)])
}

fn frame_with(goal_x: f64, goal_y: f64, heading: f64, robots: &[(f64, f64)]) -> image::RgbImage {
    let field = Field::default();
    let g2w = field.goal_to_world();
    let scene = Scene {
        field,
        robot: g2w.pose(Pose2::from_xy_heading(goal_x, goal_y, heading)),
        obstacles: robots
            .iter()
            .map(|&(x, y)| g2w.point(Point2::new(x, y)))
            .collect(),
        ball: Some(g2w.point(Point2::new(goal_x - 0.5, goal_y + 0.5))),
    };
    let lighting = common::dim_lighting();
    Renderer::new(CameraModel::default_2002())
        .render(&scene, &lighting, 1)
        .expect("bench scene renders")
}

fn bench(c: &mut Criterion) {
    let camera = CameraModel::default_2002();
    let mut localizer = common::localizer(&camera, Field::default());
    let frames = [
        ("front_1m", frame(0.3, 1.0, 0.5)),
        ("beside_post", frame(1.8, 0.4, 2.0)),
        ("far_3.5m", frame(-2.0, 3.5, -1.0)),
        // Both posts hidden by robots: the field-line fallback's candidate search.
        (
            "posts_hidden_lines",
            frame_with(0.2, 2.0, 1.0, &[(-0.45, 1.0), (0.55, 1.0)]),
        ),
    ];
    for (name, img) in &frames {
        assert!(
            localizer.localize(RgbView::from(img), None).is_ok(),
            "{name} localizes"
        );
        c.bench_function(&format!("localize/{name}"), |b| {
            b.iter(|| localizer.localize(RgbView::from(img), None))
        });
    }

    // The same goal-colour contour for both Hough forms: goal pixels whose right or
    // lower neighbour is not goal.
    let (_, img) = &frames[0];
    let table = ColourTable::default();
    let goal = |u: u32, v: u32| {
        let p = img.get_pixel(u, v).0;
        table.class(p[0], p[1], p[2]) == ColourClass::Blue
    };
    let contour = GrayImage::from_fn(img.width(), img.height(), |u, v| {
        let edge = goal(u, v)
            && (u + 1 >= img.width()
                || !goal(u + 1, v)
                || v + 1 >= img.height()
                || !goal(u, v + 1));
        Luma([if edge { 255 } else { 0 }])
    });
    let options = LineDetectionOptions {
        vote_threshold: 20,
        suppression_radius: 4,
    };
    c.bench_function("hough/imageproc_general_on_contour", |b| {
        b.iter(|| detect_lines(&contour, options))
    });
}

// criterion's macros generate undocumented items.
#[allow(missing_docs)]
mod harness {
    use super::{bench, criterion_group};
    criterion_group!(benches, bench);
}
criterion_main!(harness::benches);
