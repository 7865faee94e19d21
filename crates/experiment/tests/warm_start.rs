//! The pre-kick warm-up (`ExperimentConfig::pre_kick_s`): what it changes in the
//! keeper at the kick, in the sensor bound, and which values are refused.

use std::time::Duration;

use behaviour::{GoalkeeperConfig, Preset, TrackerKind};
use cycle::{CoreConfig, CycleCore, PoseSourceKind, Sensed};
use experiment::{Experiment, ExperimentConfig, WarmUp, arc_start, warm_up};
use field::{Goal, Point2, Robot, Transform};
use hardware::Timestamp;
use kinematics::Twist;
use messages::{BallSeen, OpponentsSeen, VisionFrame, VisionMode};
use sim::Shot;

/// The first cycle after a kick from (2.5, 2) m, the keeper at rest at its arc
/// start: its command with and without having watched the ball lie there (1 s
/// at 5 Hz, 0.1 s old), and with and without the hold for a ball it has not
/// confirmed yet. The frame arrives 0.11 s after the kick, captured at 0.01 s;
/// blind, it is the first frame since the restart, as in `experiment::play`.
fn first_command(warm: bool, hold: bool) -> Twist {
    let mut keeper = GoalkeeperConfig::preset(Preset::Ours);
    keeper.improvements.hold_for_tentative = hold;
    let shot = Shot {
        start: Point2::new(2.5, 2.0),
        aim_x_m: 0.8,
        speed_mps: 2.0,
    };
    let start = arc_start(&keeper).for_shot(&shot);
    let config = CoreConfig {
        pose_source: PoseSourceKind::Truth,
        pose_history: true,
        pose_rates: true,
        track_width_m: 0.33,
    };
    let mut core = CycleCore::new(keeper, config).unwrap();
    let kick = if warm {
        let clip = WarmUp {
            duration_s: 1.0,
            period_s: 0.2,
            latency_s: 0.1,
        };
        warm_up(&mut core, shot.start, start, clip)
    } else {
        Timestamp::ZERO
    };
    let at = |s: f64| kick.saturating_add(Duration::from_secs_f64(s));
    let to_robot: Transform<Goal, Robot> = start.robot_to_frame().inverse();
    let frame = VisionFrame {
        sequence: 1,
        captured_at: at(0.01),
        mode: VisionMode::Up,
        ball: Some(BallSeen {
            position: to_robot.point(Point2::new(2.49, 1.99)),
            velocity_mps: None,
        }),
        localization: None,
        tracked: None,
        opponents: OpponentsSeen::default(),
        free_sector: None,
    };
    let pose = keeper.field.goal_to_world().pose(start);
    core.step(&Sensed {
        restart: !warm,
        ..Sensed::standing(at(0.11), frame, pose)
    })
    .twist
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
