//! One full behaviour step: tracker, predicates, state machine, task and control law.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use behaviour::{Goalkeeper, GoalkeeperConfig, Preset};
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use field::{Point2, Pose2};
use messages::{BallDetection, CycleInput, PoseEstimate, PoseSource};

/// Warms a keeper up on a shot at `speed_mps` from the halfway line, so the
/// step measured tracks it and runs the interception (for `Ours`: the
/// feasible-intercept search).
fn warmed(preset: Preset, speed_mps: f64, cycles: usize) -> (Goalkeeper, f64) {
    let mut gk = Goalkeeper::new(GoalkeeperConfig::preset(preset)).expect("presets are valid");
    let mut t = 0.0;
    for k in 0..cycles {
        t = k as f64 * 0.1;
        gk.step(&input(t, speed_mps));
    }
    (gk, t)
}

fn input(t: f64, speed_mps: f64) -> CycleInput<'static> {
    CycleInput {
        time_s: t,
        ball: Some(BallDetection::at(
            Point2::new(-speed_mps * t, 0.4 - 0.1 * t),
            t,
        )),
        keeper: PoseEstimate {
            pose: Pose2::from_xy_heading(-4.2, 0.0, -std::f64::consts::FRAC_PI_2),
            source: PoseSource::Odometry,
            age_s: 1.0,
            suspect: false,
        },
        ..CycleInput::default()
    }
}

fn step(c: &mut Criterion) {
    // The report's tracker never accepts a 3 m/s ball: it is also measured on a
    // 1 m/s one it tracks.
    for (name, preset, speed, cycles) in [
        ("ours_3mps", Preset::Ours, 3.0, 8),
        ("report_3mps", Preset::Report, 3.0, 8),
        ("report_1mps", Preset::Report, 1.0, 30),
        ("chapter6_3mps", Preset::Chapter6, 3.0, 8),
    ] {
        let (gk, t) = warmed(preset, speed, cycles);
        let input = input(t + 0.1, speed);
        let probe = gk.clone().step(&input).trace;
        eprintln!(
            "{name}: measured step runs {} / {} [{}]",
            probe.behaviour.name(),
            probe.task.name(),
            probe.predicates
        );
        c.bench_function(&format!("goalkeeper_step_{name}"), |b| {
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
