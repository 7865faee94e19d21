//! The pre-kick warm-up (`ExperimentConfig::pre_kick_s`): what it changes in the
//! keeper at the kick, in the sensor bound, and which values are refused.

use behaviour::{GoalkeeperConfig, Preset, TrackerKind};
use experiment::{CycleBrain, Experiment, ExperimentConfig, arc_start};
use field::Point2;
use kinematics::Twist;
use sim::{Brain, Measurement, Observation, Shot};

/// The first cycle after a kick from (2.5, 2) m, the keeper at rest at its arc
/// start: its command with and without having watched the ball lie there, and
/// with and without the hold for a ball it has not confirmed yet.
fn first_command(warm: bool, hold: bool) -> Twist {
    let mut keeper = GoalkeeperConfig::preset(Preset::Ours);
    keeper.improvements.hold_for_tentative = hold;
    let shot = Shot {
        start: Point2::new(2.5, 2.0),
        aim_x_m: 0.8,
        speed_mps: 2.0,
    };
    let start = arc_start(&keeper).for_shot(&shot);
    let mut brain = CycleBrain::new(keeper, 0.33).unwrap();
    if warm {
        brain.warm_up(shot.start, start, 1.0, 0.2, 0.1);
    }
    brain.cycle(&Observation {
        time_s: 0.11,
        ball: Measurement {
            delivered_s: 0.11,
            captured_s: 0.01,
            position: Some(Point2::new(2.49, 1.99)),
            velocity: None,
            keeper_at_capture: start,
            ball_at_capture: Point2::new(2.49, 1.99),
            front: None,
        },
        keeper_pose: start,
        keeper_twist: Twist::ZERO,
        bumped: false,
    })
}

#[test]
fn a_keeper_that_watched_the_ball_stays_at_its_bearing_a_blind_one_turns_away() {
    let blind = first_command(false, false);
    // Blind, it has no confirmed ball and heads for the field centre's bearing …
    assert!(blind.angular_radps.abs() > 1.0, "{blind:?}");
    // … unless it holds still while the detection is not confirmed (our default).
    let holding = first_command(false, true);
    assert_eq!(holding, Twist::ZERO);
    // Having watched it, it is at its equilibrium on the ball's bearing, hold or not.
    for hold in [false, true] {
        let warm = first_command(true, hold);
        assert!(warm.angular_radps.abs() < 0.3, "{warm:?}");
        assert!(warm.linear_mps.abs() < 0.1, "{warm:?}");
    }
}

#[test]
fn after_a_warm_up_the_sensor_bound_counts_two_frames_for_every_tracker() {
    let knowledge = |tracker: TrackerKind, pre_kick_s: f64| {
        let mut keeper = GoalkeeperConfig::preset(Preset::Report);
        keeper.tracker.kind = tracker;
        Experiment::new(ExperimentConfig {
            pre_kick_s,
            ..ExperimentConfig::scout_model(keeper)
        })
        .unwrap()
        .knowledge_s()
    };
    // 5 Hz, 0.1 s latency: blind, the report's tracker needs 3 frames (0.5 s).
    assert!((knowledge(TrackerKind::Report, 0.0) - 0.5).abs() < 1e-9);
    assert!((knowledge(TrackerKind::Report, 1.0) - 0.3).abs() < 1e-9);
    assert!((knowledge(TrackerKind::Kalman, 0.0) - 0.3).abs() < 1e-9);
    assert!((knowledge(TrackerKind::Kalman, 1.0) - 0.3).abs() < 1e-9);
}

#[test]
fn a_bad_pre_kick_time_is_refused_by_name() {
    for bad in [-1.0, f64::NAN, 1e300] {
        let err = Experiment::new(ExperimentConfig {
            pre_kick_s: bad,
            ..ExperimentConfig::scout_model(GoalkeeperConfig::preset(Preset::Ours))
        })
        .unwrap_err()
        .to_string();
        assert!(err.contains("pre_kick_s"), "{err}");
    }
}
