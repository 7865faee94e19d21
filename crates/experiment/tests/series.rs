//! Consecutive shots (`Experiment::run_series`) are played by the same driver
//! as single shots: a series of one shot is that shot's experiment, bit for bit.

use behaviour::{GoalkeeperConfig, Preset};
use cycle::PoseSourceKind;
use experiment::{Experiment, ExperimentConfig, SeriesConfig};
use sim::{GridConfig, Shot};

/// Our keeper on the Scout model.
fn ours() -> Experiment {
    Experiment::new(ExperimentConfig::scout_model(GoalkeeperConfig::preset(
        Preset::Ours,
    )))
    .unwrap()
}

/// Every fifth shot of the grid: near and far, central and wide.
fn shots() -> Vec<Shot> {
    let all = GridConfig::default().shots().unwrap();
    all.into_iter().step_by(5).collect()
}

/// Series of one shot each against the shots played alone, `==` per record
/// (outcome, end time, first touch, crossing, the three bounds, cycles).
fn assert_series_of_one_is_the_experiment(config: ExperimentConfig) {
    let shots = shots();
    let e = Experiment::new(config).unwrap();
    let alone = e.run_all(&shots, &|| {}).unwrap();
    for ghost_rate in [0.0, 0.3] {
        // A gap comes before a series' second shot: a series of one has none,
        // so its length does not matter. Ghosts do reach a series' frames
        // (and a single shot has none): without them the bits must match, with
        // them some shot must change.
        let series = SeriesConfig {
            shots_per_series: 1,
            gap_s: 2.0,
            ghost_rate,
            ball_return_mps: None,
            carry_motion: false,
        };
        let one_by_one = e.run_series(&shots, &series, &|| {}).unwrap();
        assert_eq!(one_by_one.len(), alone.len());
        let same = one_by_one
            .iter()
            .zip(&alone)
            .filter(|(s, a)| s == a)
            .count();
        if ghost_rate == 0.0 {
            for (i, (s, a)) in one_by_one.iter().zip(&alone).enumerate() {
                assert_eq!(s, a, "shot {i}: series of one vs alone");
            }
        } else {
            assert!(same < alone.len(), "ghosts changed no shot: {same}");
        }
    }
}

#[test]
fn a_series_of_one_warm_shot_is_that_shot_played_alone() {
    assert_series_of_one_is_the_experiment(ExperimentConfig::scout_model(
        GoalkeeperConfig::preset(Preset::Ours),
    ));
}

#[test]
fn a_series_of_one_blind_shot_with_slip_and_the_stand_in_is_that_shot_played_alone() {
    let mut keeper = GoalkeeperConfig::preset(Preset::Ours);
    // A pose doubtful after 1 s: the keeper stops to look, the stand-in answers.
    keeper.predicates.max_pose_age_s = 1.0;
    let config = ExperimentConfig {
        pre_kick_s: 0.0,
        pose_source: PoseSourceKind::Odometry,
        odometry_slip_sd: 0.02,
        localization: simrobot::LocalizationStandIn::default(),
        ..ExperimentConfig::scout_model(keeper)
    };
    assert_series_of_one_is_the_experiment(config);
}

/// In a series the keeper is carried from shot to shot: the same shots give
/// other records than alone (the keeper is elsewhere at the kick), and every
/// shot still ends.
#[test]
fn in_a_series_the_keeper_goes_on_from_where_the_last_shot_left_it() {
    let shots = shots();
    let e = ours();
    let alone = e.run_all(&shots, &|| {}).unwrap();
    let series = SeriesConfig {
        shots_per_series: 25,
        gap_s: 0.5,
        ghost_rate: 0.0,
        ball_return_mps: None,
        carry_motion: false,
    };
    let played = e.run_series(&shots, &series, &|| {}).unwrap();
    assert_eq!(played.len(), shots.len());
    for k in (0..shots.len()).step_by(25) {
        assert_eq!(
            played[k], alone[k],
            "shot {k} opens a series: placed as alone"
        );
    }
    let differ = played.iter().zip(&alone).filter(|(p, a)| p != a).count();
    assert!(
        differ > shots.len() / 2,
        "only {differ} of {} shots differ from alone",
        shots.len()
    );
}

/// A traced series is the series `run_series` plays, cycle by cycle: the same
/// records; its cycles run in time, through every shot of the series in
/// order.
#[test]
fn a_traced_series_is_the_series_played() {
    let shots = shots();
    let e = ours();
    let series = SeriesConfig {
        shots_per_series: 10,
        gap_s: 1.0,
        ghost_rate: 0.0,
        ball_return_mps: Some(3.0),
        carry_motion: false,
    };
    let played = e.run_series(&shots, &series, &|| {}).unwrap();
    // Shot 23 is in the third series, shots 20..30.
    let trace = e.trace_series(&shots, &series, 23).unwrap();
    assert_eq!(trace.records, played[20..30]);
    let indices: Vec<usize> = trace.cycles.iter().map(|(i, _)| *i).collect();
    assert!(indices.windows(2).all(|w| w[0] <= w[1]), "{indices:?}");
    assert!(
        trace
            .cycles
            .windows(2)
            .all(|w| w[0].1.after_kick_s < w[1].1.after_kick_s)
    );
    for shot in 20..30 {
        assert!(indices.contains(&shot), "no cycle of shot {shot}");
    }
    assert!(e.trace_series(&shots, &series, shots.len()).is_err());
}

/// The gap's bound (`Experiment::drive_bound_knowing_earlier`): told nothing
/// earlier it is the record's drive bound for a keeper at rest on its arc;
/// told earlier it saves more (never less), from far off only if told early
/// enough; a time that is no time is an error.
#[test]
fn a_keeper_told_the_shot_earlier_saves_more_never_less() {
    let e = ours();
    let shots = shots();
    let records = e.run_all(&shots, &|| {}).unwrap();
    let (mut more, mut threats) = (0, 0);
    for (i, (shot, record)) in shots.iter().zip(&records).enumerate() {
        let on_arc = e.keeper_start(shot);
        let now = e.drive_bound_knowing_earlier(shot, i, on_arc, 0.0).unwrap();
        assert_eq!(now, record.oracle_drive, "shot {i}");
        // 1.5 m to the side of its arc point, facing the goal line.
        let aside = field::Pose2::from_xy_heading(
            on_arc.position.x + if on_arc.position.x > 0.0 { -1.5 } else { 1.5 },
            on_arc.position.y,
            -std::f64::consts::FRAC_PI_2,
        );
        let late = e.drive_bound_knowing_earlier(shot, i, aside, 0.0).unwrap();
        let early = e.drive_bound_knowing_earlier(shot, i, aside, 2.0).unwrap();
        assert_eq!(late.is_some(), early.is_some(), "shot {i}: threat or not");
        if let (Some(l), Some(r)) = (late, early) {
            threats += 1;
            assert!(r || !l, "shot {i}: saved late, lost when told earlier");
            more += usize::from(r && !l);
        }
    }
    assert!(
        threats > 50 && more > 10,
        "{more} of {threats} saved only when told earlier"
    );
    for bad in [-0.1, f64::NAN, 1e300] {
        assert!(
            e.drive_bound_knowing_earlier(&shots[0], 0, e.keeper_start(&shots[0]), bad)
                .is_err(),
            "{bad}"
        );
    }
}
