//! The cycle with vision's tracked poses: the odometry re-anchored on every
//! tracked frame at its capture time, the ball converted with the tracked pose,
//! and SelfLocalize (stop and look) only while the track is lost.

use std::time::Duration;

use behaviour::GoalkeeperConfig;
use cycle::{CoreConfig, CycleCore, PoseSourceKind, Sensed};
use field::{Field, Goal, Point2, Pose2, Transform, Vector2, World};
use hardware::Timestamp;
use messages::{
    BallSeen, Behaviour, PoseSource, PoseTrackStatus, TrackedPose, VisionFrame, VisionMode,
};

/// Frame period (30 Hz) in ms, and the camera latency in frames (~0.1 s).
const PERIOD_MS: u64 = 33;
const LATENCY: u64 = 3;

fn at(k: u64) -> Timestamp {
    Timestamp::from_duration(Duration::from_millis(k * PERIOD_MS))
}

/// The keeper's true pose at cycle `k`: creeping sideways in front of its goal
/// while turning a little.
fn truth(field: &Field, k: u64) -> Pose2<World> {
    let t = k as f64 * PERIOD_MS as f64 / 1000.0;
    field.goal_to_world().pose(Pose2::<Goal>::from_xy_heading(
        -0.5 + 0.1 * t,
        1.0,
        0.2 * t.sin(),
    ))
}

/// A keeper whose pose is doubtful 2 s after its last fix (default 30 s), so
/// that without a tracker it would stop and look within the run.
fn core() -> CycleCore {
    let mut keeper = GoalkeeperConfig::default();
    keeper.predicates.max_pose_age_s = 2.0;
    CycleCore::new(
        keeper,
        CoreConfig {
            pose_source: PoseSourceKind::Odometry,
            pose_history: true,
            pose_rates: true,
            track_width_m: 0.4,
        },
    )
    .unwrap()
}

/// Cycle `k`: odometry read now, the frame captured `LATENCY` cycles ago showing
/// the ball lying at `ball`, with the tracker's answer `status` (the true pose)
/// and the odometry in a frame 0.9 m and 0.3 rad off the world — or no tracker
/// and the odometry exact.
fn sensed(field: &Field, k: u64, ball: Point2<World>, status: Option<PoseTrackStatus>) -> Sensed {
    let drift = if status.is_some() {
        Transform::<World, World>::new(Vector2::new(0.8, -0.4), 0.3)
    } else {
        Transform::new(Vector2::zeros(), 0.0)
    };
    let captured = k.saturating_sub(LATENCY);
    let seen_from = truth(field, captured);
    let frame = VisionFrame {
        sequence: k,
        captured_at: at(captured),
        mode: VisionMode::Up,
        ball: Some(BallSeen {
            position: seen_from.robot_to_frame().inverse().point(ball),
            velocity_mps: None,
        }),
        localization: None,
        opponents: messages::OpponentsSeen::default(),
        free_sector: None,
        tracked: status.map(|status| TrackedPose {
            pose: seen_from,
            covariance: [[1e-4, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 1e-4]],
            status,
        }),
    };
    Sensed {
        restart: k == 0,
        ..Sensed::standing(at(k), frame, drift.pose(truth(field, k)))
    }
}

/// Runs cycles `range` with `status`; returns the cycles spent in SelfLocalize.
fn play(
    core: &mut CycleCore,
    field: &Field,
    range: std::ops::Range<u64>,
    status: Option<PoseTrackStatus>,
) -> usize {
    let ball = field.goal_to_world().point(Point2::new(0.6, 5.0));
    let mut looking = 0;
    for k in range {
        let out = core.step(&sensed(field, k, ball, status));
        if out.trace.behaviour == Behaviour::SelfLocalize {
            looking += 1;
        }
        if status == Some(PoseTrackStatus::Tracking) && k > LATENCY {
            // Re-anchored at the capture: the present pose is the true one
            // (odometry is exact here apart from its frame), and so is the ball.
            let e = core.pose_estimate().unwrap();
            assert_eq!(e.source, PoseSource::Tracking);
            assert!(!e.suspect);
            let want = truth(field, k);
            assert!(e.pose.position.distance(want.position) < 1e-9, "{k}: {e:?}");
            assert!(field::angle_difference(e.pose.heading(), want.heading()).abs() < 1e-9);
            assert!(core.last_ball().unwrap().distance(ball) < 1e-9);
        }
    }
    looking
}

#[test]
fn tracked_frames_keep_the_keeper_playing_and_a_lost_track_makes_it_look() {
    let field = GoalkeeperConfig::default().field;
    // 10 s tracked: never stops to look, though the pose is 2 s "old" by then.
    let mut tracked = core();
    let tracking = Some(PoseTrackStatus::Tracking);
    assert_eq!(play(&mut tracked, &field, 0..300, tracking), 0);
    // A doubtful frame or two (a contradiction) is not a reason to stop …
    let doubtful = Some(PoseTrackStatus::Doubtful);
    assert_eq!(play(&mut tracked, &field, 300..303, doubtful), 0);
    // … a lost track is.
    let looked = play(&mut tracked, &field, 303..340, Some(PoseTrackStatus::Lost));
    assert!(looked > 0, "never looked while lost");
    assert!(tracked.pose_estimate().unwrap().suspect);
    // Without a tracker the same run stops to look once the fix is 2 s old:
    // the check above can fail.
    let mut untracked = core();
    assert!(play(&mut untracked, &field, 0..300, None) > 0);
}
