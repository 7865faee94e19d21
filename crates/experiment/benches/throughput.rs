//! Throughput of the shot simulator (a bench binary printing figures).
//!
//! `cargo bench -p experiment --bench throughput`: the whole seed-2003 sweep (18
//! configurations × 625 shots) on the scout model (our keeper also blind at the
//! kick, `pre_kick_s = 0`, to show what the warm-up costs), and 100 000 Monte
//! Carlo shots, each repeated; medians, shots per second and per core.

use std::time::Instant;

use behaviour::{GoalkeeperConfig, Preset};
use experiment::{Experiment, ExperimentConfig, report_sweep, run_sweep};
use sim::{GridConfig, MonteCarloConfig};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let cores = rayon::current_num_threads();
    let grid = GridConfig::default()
        .shots()
        .expect("default grid is valid");
    for (name, preset, pre_kick_s) in [
        ("report keeper", Preset::Report, 1.0),
        ("our keeper", Preset::Ours, 1.0),
        ("our keeper blind at the kick", Preset::Ours, 0.0),
    ] {
        let base = ExperimentConfig {
            pre_kick_s,
            ..ExperimentConfig::scout_model(GoalkeeperConfig::preset(preset))
        };
        let points = report_sweep();
        let times: Vec<f64> = (0..5)
            .map(|_| {
                let t = Instant::now();
                run_sweep(&base, &points, &grid, &|| {}).expect("sweep runs");
                t.elapsed().as_secs_f64()
            })
            .collect();
        let n = (points.len() * grid.len()) as f64;
        let m = median(times.clone());
        println!(
            "seed-2003 sweep, scout model, {name}: {} shots, median {:.3} s of 5 (min {:.3}, max {:.3}), {:.0} shots/s, {:.0} shots/s/core ({cores} threads)",
            n,
            m,
            times.iter().copied().fold(f64::MAX, f64::min),
            times.iter().copied().fold(0.0, f64::max),
            n / m,
            n / m / cores as f64
        );
    }
    let shots = MonteCarloConfig::default()
        .shots(100_000, 1)
        .expect("default Monte Carlo is valid");
    let e = Experiment::new(ExperimentConfig::scout_model(GoalkeeperConfig::preset(
        Preset::Ours,
    )))
    .expect("valid");
    let times: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            e.run_all(&shots, &|| {}).expect("runs");
            t.elapsed().as_secs_f64()
        })
        .collect();
    let m = median(times);
    println!(
        "Monte Carlo, scout model, our keeper: 100000 shots, median {:.3} s of 3, {:.0} shots/s, {:.0} shots/s/core",
        m,
        1e5 / m,
        1e5 / m / cores as f64
    );
}
