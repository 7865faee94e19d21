//! One 640 × 480 omni frame rendered (rays precomputed, rows spread over the
//! cores by rayon): the cost of every frame `render-set`, the venue trial and
//! the simulated camera make. Nominal light, and with blur and noise on.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use field::{Field, Point2, Pose2};
use omnirender::{CameraModel, Lighting, Renderer, Scene};

fn render(c: &mut Criterion) {
    let renderer = Renderer::new(CameraModel::default_2002());
    // Keeper 1 m in front of its goal, two robots, ball 2.5 m out.
    let scene = Scene {
        field: Field::default(),
        robot: Pose2::from_xy_heading(-4.0, 0.2, 1.2),
        obstacles: vec![Point2::new(-2.0, 1.0), Point2::new(-1.5, -1.5)],
        ball: Some(Point2::new(-2.5, -0.5)),
    };
    let nominal = Lighting::default();
    let harsh = Lighting {
        blur_sigma_px: 1.0,
        noise_sigma: 4.0,
        ..Lighting::default()
    };
    c.bench_function("render_omni_640x480", |b| {
        b.iter(|| renderer.render(black_box(&scene), &nominal, 1))
    });
    c.bench_function("render_omni_640x480_blur_and_noise", |b| {
        b.iter(|| renderer.render(black_box(&scene), &harsh, 1))
    });
}

criterion_group!(benches, render);
criterion_main!(benches);
