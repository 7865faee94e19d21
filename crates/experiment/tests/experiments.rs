//! The report's experiment and the honest model, end to end.

use behaviour::{GoalkeeperConfig, Preset};
use experiment::{Experiment, ExperimentConfig, Summary, SweepPoint, report_sweep, run_sweep};
use sim::{GridConfig, MonteCarloConfig};

/// The lower end of the 95 % interval of ours − report measured on the grid
/// (see `ours_beats_the_report_keeper_on_the_scout_model`).
const MEASURED_LOW: f64 = 0.062;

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

/// On the Scout model our design saves clearly more than the report's keeper,
/// and neither beats the oracle with knowledge at the kick.
///
/// The margin is asserted as measured, with its interval: paired over the
/// grid's shots that both keepers face on target (a shot one of them deflects
/// wide is left out), ours saves `d` more of them, with a 95 % interval from
/// the discordant pairs (McNemar's; the shots are the same, so the two save
/// rates' own intervals overlap more than the difference's). Measured on main
/// after issue 9: d = 8.9 points [6.2, 11.7] over the 605 shots both face
/// on target (65 saved by ours only, 11 by the report's only). The test fails
/// when the interval's lower end falls below 0 (no better than the report's
/// keeper) or when `d` falls below the lower end measured here — a loss this
/// shot set can resolve. (It asserted a 10-point margin until 4ae65a5 lowered
/// it to 5 when the pre-kick warm-up brought the measured margin to 9.1.)
#[test]
fn ours_beats_the_report_keeper_on_the_scout_model() {
    let shots = GridConfig::default().shots().unwrap();
    let run = |p: Preset| {
        let e =
            Experiment::new(ExperimentConfig::scout_model(GoalkeeperConfig::preset(p))).unwrap();
        e.run_all(&shots, &|| {}).unwrap()
    };
    let (report, ours) = (run(Preset::Report), run(Preset::Ours));
    let on_target = |o: sim::Outcome| matches!(o, sim::Outcome::Save | sim::Outcome::Goal);
    let (mut n, mut only_ours, mut only_report) = (0_u32, 0_u32, 0_u32);
    for (r, o) in report.iter().zip(&ours) {
        let (r, o) = (r.result.outcome, o.result.outcome);
        if !(on_target(r) && on_target(o)) {
            continue;
        }
        n += 1;
        match (o == sim::Outcome::Save, r == sim::Outcome::Save) {
            (true, false) => only_ours += 1,
            (false, true) => only_report += 1,
            _ => {}
        }
    }
    let (n, b, c) = (f64::from(n), f64::from(only_ours), f64::from(only_report));
    let d = (b - c) / n;
    let se = (b + c - (b - c).powi(2) / n).sqrt() / n;
    let (low, high) = (d - 1.96 * se, d + 1.96 * se);
    println!(
        "ours - report: {:.1} points [{:.1}, {:.1}] over {n} shots ({b} saved by ours only, {c} by the report's only)",
        100.0 * d,
        100.0 * low,
        100.0 * high
    );
    assert!(low > 0.0, "ours not better: {d} [{low}, {high}]");
    assert!(
        d >= MEASURED_LOW,
        "ours - report = {d}, below {MEASURED_LOW}"
    );
    for s in [Summary::of(&report), Summary::of(&ours)] {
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
