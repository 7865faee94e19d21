//! One control cycle (the pure core: pose bookkeeping, frame conversion,
//! `behaviour::Goalkeeper::step`) and cycle + motion command on the simulated
//! base, with the stand-in ball detection; then the loop's own figures over a
//! simulated game (compute from frame in hand to command handed to the base).
//!
//! `cargo bench -p runtime --bench cycle`

use std::hint::black_box;

use criterion::{Criterion, Throughput};
use kinematics::Twist;
use runtime::backend;
use runtime::config::Config;
use runtime::cycle::Sensed;
use runtime::run::{self, median_ns};
use simrobot::Script;

/// The inputs of a short game (with slip and the stand-in localization on).
fn recorded_inputs(c: &Config) -> Vec<Sensed> {
    let (_robot, mut dev, mut core) = sim(c);
    let dir = std::env::temp_dir().join(format!("gk-bench-{}.gkrec", std::process::id()));
    let mut rec = runtime::recording::Recorder::create(&dir, &core).unwrap();
    run::run_alone(
        &mut dev,
        &mut core,
        &backend::loop_config(c),
        Some(&mut rec),
    )
    .unwrap();
    rec.finish().unwrap();
    let r = runtime::recording::Recording::read(&dir).unwrap();
    let _ = std::fs::remove_file(&dir);
    r.cycles.into_iter().map(|c| c.sensed).collect()
}

fn sim(c: &Config) -> (simrobot::SimRobot, run::Devices, runtime::cycle::CycleCore) {
    backend::simulated_game(c, Script::Shots(c.robot.shots.shots().unwrap())).unwrap()
}

fn main() {
    let c = Config::load(None, &["shots.limit=100".to_string()]).unwrap();

    // The loop's own measurement over a whole game.
    let (robot, mut dev, mut core) = sim(&c);
    let stats = run::run_alone(&mut dev, &mut core, &backend::loop_config(&c), None).unwrap();
    let mut sorted = stats.compute_ns.clone();
    sorted.sort_unstable();
    let p99 = sorted[sorted.len() * 99 / 100];
    println!(
        "loop over {} shots: {} cycles; compute (frame in hand -> command handed to the base) median {:.2} us, p99 {:.2} us, max {:.2} us; frame capture -> command on the simulated clock median {:.1} ms (the configured camera latency)",
        robot.results().len(),
        stats.cycles,
        median_ns(&stats.compute_ns).unwrap_or(0) as f64 / 1e3,
        p99 as f64 / 1e3,
        sorted.last().copied().unwrap_or(0) as f64 / 1e3,
        median_ns(&stats.frame_to_command_ns).unwrap_or(0) as f64 / 1e6,
    );

    let inputs = recorded_inputs(&c);
    let n = inputs.len() as u64;
    let mut crit = Criterion::default().configure_from_args();
    let mut g = crit.benchmark_group("cycle");
    g.throughput(Throughput::Elements(n));
    g.bench_function("core_step_x_recorded_cycles", |b| {
        b.iter(|| {
            let mut core = backend::core(&c, 0.34).unwrap();
            for s in &inputs {
                black_box(core.step(black_box(s)));
            }
        });
    });
    g.bench_function("core_step_and_command_x_recorded_cycles", |b| {
        let (_robot, mut dev, _) = sim(&c);
        b.iter(|| {
            let mut core = backend::core(&c, 0.34).unwrap();
            for s in &inputs {
                let out = core.step(black_box(s));
                dev.base
                    .set_velocity(Twist::new(out.twist.linear_mps, out.twist.angular_radps))
                    .unwrap();
            }
        });
    });
    g.finish();
    println!("({n} recorded cycles per iteration: divide the times above by {n} for one cycle)");
    crit.final_summary();
}
