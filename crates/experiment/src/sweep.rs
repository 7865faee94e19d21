//! The report's three chapter-6 tests as data, and the comparison of keeper designs.

use behaviour::{GoalkeeperConfig, Improvements, Preset, TrackerKind};
use serde::{Deserialize, Serialize};

use sim::Shot;

use crate::{Experiment, ExperimentConfig, ExperimentError, SeriesConfig, ShotRecord, Summary};

/// One configuration of the danger zone and arc radius.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// The report's test number (1: depth h, 2: h × width w, 3: radius r).
    pub test: u8,
    /// Danger-zone depth h, m.
    pub depth_m: f64,
    /// Danger-zone width w, m.
    pub width_m: f64,
    /// Arc radius r, m.
    pub radius_m: f64,
    /// The report's save rate for it, where the report gives a number.
    pub report_rate: Option<f64>,
}

/// The report's 18 configurations: test 1 (h ∈ {2, 3, 3.5, 4.5, 5, 6, 7}, r = 1.2,
/// w = 5), test 2 (h ∈ {4, 4.5, 5} × w ∈ {3, 4}), test 3 (r ∈ {0.6, 1, 1.2, 1.5, 2},
/// h = 4.5, w = 5), with the figures the report states: 57.6 % at h = 4.5 (= r = 1.2),
/// 64.6 % at r = 0.6, 42.7 % at r = 2.
#[must_use]
pub fn report_sweep() -> Vec<SweepPoint> {
    let mut v = Vec::with_capacity(18);
    for h in [2.0, 3.0, 3.5, 4.5, 5.0, 6.0, 7.0] {
        let report_rate = (h == 4.5).then_some(0.576);
        v.push(SweepPoint {
            test: 1,
            depth_m: h,
            width_m: 5.0,
            radius_m: 1.2,
            report_rate,
        });
    }
    for h in [4.0, 4.5, 5.0] {
        for w in [3.0, 4.0] {
            v.push(SweepPoint {
                test: 2,
                depth_m: h,
                width_m: w,
                radius_m: 1.2,
                report_rate: None,
            });
        }
    }
    for (r, rate) in [
        (0.6, Some(0.646)),
        (1.0, None),
        (1.2, Some(0.576)),
        (1.5, None),
        (2.0, Some(0.427)),
    ] {
        v.push(SweepPoint {
            test: 3,
            depth_m: 4.5,
            width_m: 5.0,
            radius_m: r,
            report_rate: rate,
        });
    }
    v
}

impl SweepPoint {
    /// `keeper` with this danger zone and arc radius (the rZone kept beyond the
    /// zone, `gk_far_goal` as far beyond the arc as it was beyond the keeper's own).
    #[must_use]
    pub fn apply(&self, mut keeper: GoalkeeperConfig) -> GoalkeeperConfig {
        let far_beyond_arc_m = keeper.predicates.far_m - keeper.arc.radius_m;
        keeper.predicates.far_m = keeper
            .predicates
            .far_m
            .max(self.radius_m + far_beyond_arc_m);
        keeper.predicates.danger_zone.depth_m = self.depth_m;
        keeper.predicates.danger_zone.width_m = self.width_m;
        keeper.arc.radius_m = self.radius_m;
        keeper.radius.rzone_depth_m = keeper.radius.rzone_depth_m.max(self.depth_m + 1.0);
        keeper.radius.r_max_m = keeper.radius.r_max_m.max(self.radius_m);
        keeper.radius.r_min_m = keeper.radius.r_min_m.min(self.radius_m);
        keeper
    }
}

/// The result of one labelled configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row<L> {
    /// What was run.
    pub label: L,
    /// Counts, rates, bounds.
    pub summary: Summary,
    /// The earliest time the sensing allowed the keeper to know a shot, s.
    pub knowledge_s: f64,
}

/// Runs every sweep point on `shots` from `base` (its keeper is modified per point).
pub fn run_sweep(
    base: &ExperimentConfig,
    points: &[SweepPoint],
    shots: &[Shot],
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Row<SweepPoint>>, ExperimentError> {
    points
        .iter()
        .map(|p| {
            let e = Experiment::new(ExperimentConfig {
                keeper: p.apply(base.keeper),
                ..base.clone()
            })?;
            let records = e.run_all(shots, progress)?;
            Ok(Row {
                label: *p,
                summary: Summary::of(&records),
                knowledge_s: e.knowledge_s(),
            })
        })
        .collect()
}

/// One design in the comparison table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Human-readable name.
    pub label: String,
    /// A stable name for tools (`report`: the report's keeper on the Scout model;
    /// `ours`: ours with its default improvements), where there is one.
    pub key: Option<&'static str>,
    /// The experiment.
    pub config: ExperimentConfig,
}

/// The comparison: the report's keeper in the report's model and on the Scout model,
/// our design on the Scout model, each with the other's ball tracker, our design with
/// each improvement off, and the report's keeper with each improvement on.
#[must_use]
pub fn comparison_variants(seed: u64) -> Vec<Variant> {
    let scout = |keeper: GoalkeeperConfig| ExperimentConfig {
        seed,
        ..ExperimentConfig::scout_model(keeper)
    };
    let mut v = vec![
        Variant {
            label: "report keeper, report model".into(),
            key: None,
            config: ExperimentConfig {
                seed,
                ..ExperimentConfig::seed_model()
            },
        },
        Variant {
            label: "report keeper, scout model".into(),
            key: Some("report"),
            config: scout(GoalkeeperConfig::preset(Preset::Report)),
        },
        Variant {
            label: "ours (default improvements), scout model".into(),
            key: Some("ours"),
            config: scout(GoalkeeperConfig::preset(Preset::Ours)),
        },
    ];
    let mut report_kalman = GoalkeeperConfig::preset(Preset::Report);
    report_kalman.tracker.kind = TrackerKind::Kalman;
    v.push(Variant {
        label: "report keeper with our tracker".into(),
        key: None,
        config: scout(report_kalman),
    });
    let mut ours_report_tracker = GoalkeeperConfig::preset(Preset::Ours);
    ours_report_tracker.tracker.kind = TrackerKind::Report;
    v.push(Variant {
        label: "ours with the report's tracker".into(),
        key: None,
        config: scout(ours_report_tracker),
    });
    type Toggle = fn(&mut Improvements, bool);
    let toggles: [(&str, Toggle); 13] = [
        ("defending line at entry", |i, on| {
            i.defending_line_at_entry = on
        }),
        ("shortest-path interception", |i, on| {
            i.shortest_path_interception = on
        }),
        ("coverage positioning", |i, on| i.coverage_positioning = on),
        ("latency compensation", |i, on| i.latency_compensation = on),
        ("capture times", |i, on| i.capture_times = on),
        ("feasible intercept", |i, on| i.feasible_intercept = on),
        ("axis intercept", |i, on| i.axis_intercept = on),
        ("planned intercept", |i, on| i.planned_intercept = on),
        ("hold for a tentative ball", |i, on| {
            i.hold_for_tentative = on
        }),
        ("tentative shots", |i, on| i.tentative_shots = on),
        ("return to arc", |i, on| i.return_to_arc = on),
        ("cover from arc", |i, on| i.cover_from_arc = on),
        ("brake for leaving ball", |i, on| {
            i.brake_for_leaving_ball = on
        }),
    ];
    for (name, set) in toggles {
        let mut ours = GoalkeeperConfig::preset(Preset::Ours);
        // Each improvement the other way round from our default.
        let default = ours.improvements;
        set(&mut ours.improvements, false);
        let on = ours.improvements != default;
        if !on {
            set(&mut ours.improvements, true);
        }
        v.push(Variant {
            label: format!("ours {} {name}", if on { "without" } else { "with" }),
            key: None,
            config: scout(ours),
        });
    }
    let mut no_kick = GoalkeeperConfig::preset(Preset::Ours);
    no_kick.tracker.kalman.kick_from_rest = false;
    v.push(Variant {
        label: "ours without kick from rest".into(),
        key: None,
        config: scout(no_kick),
    });
    // The detection noise as assumed before it grew with range: 5 cm everywhere.
    let mut constant_noise = GoalkeeperConfig::preset(Preset::Ours);
    constant_noise.tracker.kalman.measurement_std_m = 0.05;
    constant_noise.tracker.kalman.measurement_std_per_m = 0.0;
    v.push(Variant {
        label: "ours with constant detection noise (5 cm)".into(),
        key: None,
        config: scout(constant_noise),
    });
    // Capture times need latency compensation, which the report's keeper lacks.
    for (name, set) in toggles.into_iter().filter(|(n, _)| *n != "capture times") {
        let mut report = GoalkeeperConfig::preset(Preset::Report);
        set(&mut report.improvements, true);
        v.push(Variant {
            label: format!("report keeper with {name}"),
            key: None,
            config: scout(report),
        });
    }
    v
}

/// Runs every variant on the same shots, each shot alone or, with `series`,
/// as consecutive shots ([`Experiment::run_series`]).
pub fn run_comparison(
    variants: &[Variant],
    shots: &[Shot],
    series: Option<&SeriesConfig>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Row<String>>, ExperimentError> {
    variants
        .iter()
        .map(|v| {
            let e = Experiment::new(v.config.clone())?;
            let records: Vec<ShotRecord> = match series {
                Some(s) => e.run_series(shots, s, progress)?,
                None => e.run_all(shots, progress)?,
            };
            Ok(Row {
                label: v.label.clone(),
                summary: Summary::of(&records),
                knowledge_s: e.knowledge_s(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eighteen_points_and_valid_keepers() {
        let pts = report_sweep();
        assert_eq!(pts.len(), 18);
        for p in &pts {
            p.apply(GoalkeeperConfig::preset(Preset::Chapter6))
                .validate()
                .unwrap();
        }
        // Five designs, thirteen toggles of ours, its tracker's kick test and
        // constant noise, twelve of the report keeper's (capture times need its
        // missing latency compensation).
        assert_eq!(comparison_variants(1).len(), 32);
        let labels: Vec<String> = comparison_variants(1)
            .into_iter()
            .map(|v| v.label)
            .collect();
        // Our default has coverage positioning and axis intercept off.
        assert!(labels.contains(&"ours with coverage positioning".to_string()));
        assert!(labels.contains(&"ours with axis intercept".to_string()));
        assert!(labels.contains(&"ours without feasible intercept".to_string()));
        assert!(labels.contains(&"ours without capture times".to_string()));
        assert!(labels.contains(&"ours without hold for a tentative ball".to_string()));
        assert!(labels.contains(&"ours without return to arc".to_string()));
        assert!(labels.contains(&"ours without cover from arc".to_string()));
        assert!(labels.contains(&"ours without brake for leaving ball".to_string()));
        assert!(!labels.contains(&"report keeper with capture times".to_string()));
    }
}
