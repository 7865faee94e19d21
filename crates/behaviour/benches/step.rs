//! One full behaviour step: tracker, predicates, state machine, task and control law.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use behaviour::{
    BallDetection, CycleInput, Goalkeeper, GoalkeeperConfig, PoseEstimate, PoseSource, Preset,
};
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use field::{Point2, Pose2};

/// Warms a keeper up on a 3 m/s shot, so the step measured tracks a shot and
/// runs the interception (for `Ours`: the feasible-intercept search).
fn warmed(preset: Preset) -> (Goalkeeper, f64) {
    let mut gk = Goalkeeper::new(GoalkeeperConfig::preset(preset)).expect("presets are valid");
    let mut t = 0.0;
    for k in 0..8 {
        t = k as f64 * 0.1;
        let input = input(t);
        gk.step(&input);
    }
    (gk, t)
}

fn input(t: f64) -> CycleInput<'static> {
    CycleInput {
        time_s: t,
        ball: Some(BallDetection::at(Point2::new(-3.0 * t, 0.4 - 0.1 * t))),
        keeper: PoseEstimate {
            pose: Pose2::from_xy_heading(-4.2, 0.0, -std::f64::consts::FRAC_PI_2),
            source: PoseSource::Odometry,
            age_s: 1.0,
            suspect: false,
        },
        keeper_twist: None,
        localization: None,
        teammates: &[],
        opponents: &[],
    }
}

fn step(c: &mut Criterion) {
    for preset in [Preset::Ours, Preset::Report, Preset::Chapter6] {
        let (gk, t) = warmed(preset);
        let input = input(t + 0.1);
        let probe = gk.clone().step(&input).trace;
        eprintln!(
            "{preset:?}: measured step runs {} / {} [{}]",
            probe.behaviour.name(),
            probe.task.name(),
            probe.predicates
        );
        c.bench_function(&format!("goalkeeper_step_{preset:?}"), |b| {
            b.iter_batched_ref(
                || gk.clone(),
                |gk| black_box(gk.step(black_box(&input))),
                criterion::BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(benches, step);
criterion_main!(benches);
