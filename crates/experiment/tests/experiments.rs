//! The report's experiment and the honest model, end to end.

use behaviour::{GoalkeeperConfig, Preset};
use experiment::{Experiment, ExperimentConfig, Summary, SweepPoint, report_sweep, run_sweep};
use sim::{GridConfig, MonteCarloConfig};

fn point(test: u8, h: f64, r: f64) -> SweepPoint {
    *report_sweep()
        .iter()
        .find(|p| p.test == test && p.depth_m == h && p.radius_m == r && p.width_m == 5.0)
        .expect("a report configuration")
}

/// The seed model reproduces the report's trends (not its numbers): a shallow
/// danger zone (h = 2) saves least in test 1, and a larger arc radius saves less in
/// test 3 (r = 0.6 > 1.2 > 2), with a near-point keeper as CheckMate's was.
#[test]
fn seed_model_sweep_trends() {
    let shots = GridConfig::default().shots().unwrap();
    let base = ExperimentConfig {
        seed_keeper_radius_m: Some(0.05),
        ..ExperimentConfig::seed_model()
    };
    let pts = [
        point(1, 2.0, 1.2),
        point(1, 4.5, 1.2),
        point(3, 4.5, 0.6),
        point(3, 4.5, 2.0),
    ];
    let rows = run_sweep(&base, &pts, &shots, &|| {}).unwrap();
    let rate = |i: usize| rows[i].summary.save_rate;
    assert!(
        rate(0) + 0.05 < rate(1),
        "h = 2 ({}) should save clearly less than h = 4.5 ({})",
        rate(0),
        rate(1)
    );
    assert!(
        rate(2) > rate(1) + 0.05 && rate(1) > rate(3) + 0.05,
        "r trend: {} {} {}",
        rate(2),
        rate(1),
        rate(3)
    );
    for r in &rows {
        assert!(
            r.summary.save_rate <= r.summary.oracle_body_rate + 1e-12,
            "the oracle bounds every keeper"
        );
    }
}

/// On the Scout model our design saves clearly more than the report's keeper
/// (9 points on the grid after the pre-kick warm-up, 20 blind), with disjoint
/// intervals, and neither beats the oracle with knowledge at the kick.
#[test]
fn ours_beats_the_report_keeper_on_the_scout_model() {
    let shots = GridConfig::default().shots().unwrap();
    let run = |p: Preset| {
        let e =
            Experiment::new(ExperimentConfig::scout_model(GoalkeeperConfig::preset(p))).unwrap();
        Summary::of(&e.run_all(&shots, &|| {}).unwrap())
    };
    let (report, ours) = (run(Preset::Report), run(Preset::Ours));
    assert!(
        ours.save_rate > report.save_rate + 0.05,
        "ours {} vs report {}",
        ours.save_rate,
        report.save_rate
    );
    assert!(
        ours.wilson_95[0] > report.wilson_95[1],
        "intervals overlap: {:?} {:?}",
        ours.wilson_95,
        report.wilson_95
    );
    for s in [report, ours] {
        assert!(s.save_rate <= s.oracle_body_rate + 1e-12);
    }
}

/// Results do not depend on the number of threads.
#[test]
fn deterministic_across_thread_counts() {
    let shots = MonteCarloConfig::default().shots(120, 5).unwrap();
    let e = Experiment::new(ExperimentConfig::scout_model(GoalkeeperConfig::preset(
        Preset::Ours,
    )))
    .unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| e.run_all(&shots, &|| {}).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
    assert!(one.iter().any(|r| r.result.outcome == sim::Outcome::Save));
}

/// A bad keeper setting is reported with its name, not swallowed.
#[test]
fn bad_keeper_configuration_is_named() {
    let mut keeper = GoalkeeperConfig::preset(Preset::Ours);
    keeper.arc.radius_m = -1.0;
    let err = Experiment::new(ExperimentConfig::scout_model(keeper))
        .unwrap_err()
        .to_string();
    assert!(err.contains("radius_m"), "{err}");
}
