//! One evaluation of each control law.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use control::{ArcLaw, ArcLawConfig, LineLaw, LineLawConfig};
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use field::{Goal, Point2, Pose2};

fn laws(c: &mut Criterion) {
    let arc = ArcLaw::new(ArcLawConfig::default(), control::KickerSide::Left)
        .expect("defaults are valid");
    let line = LineLaw::new(LineLawConfig::default(), control::KickerSide::Left)
        .expect("defaults are valid");
    let pose = Pose2::<Goal>::from_xy_heading(-0.7, 0.9, 0.3);
    let ball = Point2::<Goal>::new(1.5, 3.0);
    c.bench_function("arc_law_command", |b| {
        b.iter(|| arc.command_for_ball(black_box(pose), black_box(ball)))
    });
    c.bench_function("line_law_command", |b| {
        b.iter(|| line.command_for_ball(black_box(pose), black_box(ball)))
    });
}

criterion_group!(benches, laws);
criterion_main!(benches);
