//! Frames captured between a restart and the cycle that takes it keep their
//! order: the keeper's clock starts at that cycle, so their capture times are
//! negative, not all 0 (the tracker refuses a capture time it has had).

use std::time::Duration;

use behaviour::GoalkeeperConfig;
use cycle::{CoreConfig, CycleCore, PoseSourceKind, Sensed};
use field::{Point2, Pose2};
use hardware::Timestamp;
use messages::{BallSeen, OpponentsSeen, TrackStatus, VisionFrame, VisionMode};

fn at_ms(ms: u64) -> Timestamp {
    Timestamp::from_duration(Duration::from_millis(ms))
}

/// A 30 Hz frame captured at `captured_ms`, delivered at `now_ms`, the ball
/// lying 2 m ahead of a keeper standing at (−4, 0) facing +x.
fn frame(sequence: u64, captured_ms: u64, now_ms: u64, restart: bool) -> Sensed {
    let frame = VisionFrame {
        sequence,
        captured_at: at_ms(captured_ms),
        mode: VisionMode::Up,
        ball: Some(BallSeen {
            position: Point2::new(2.0, 0.0),
            velocity_mps: None,
        }),
        localization: None,
        opponents: OpponentsSeen::default(),
        free_sector: None,
        tracked: None,
    };
    Sensed {
        restart,
        ..Sensed::standing(at_ms(now_ms), frame, Pose2::from_xy_heading(-4.0, 0.0, 0.0))
    }
}

#[test]
fn frames_captured_before_the_restart_cycle_are_tracked_in_order() {
    let mut core = CycleCore::new(
        GoalkeeperConfig::ours(),
        CoreConfig {
            pose_source: PoseSourceKind::Truth,
            pose_history: true,
            pose_rates: true,
            track_width_m: 0.35,
        },
    )
    .unwrap();
    // The play restarts at 10 s; the first frame after it (captured at 10.000 s)
    // arrives 100 ms later with the restart, the next two were captured before
    // that cycle too.
    let mut last = None;
    for (k, (captured, now)) in [(10_000, 10_100), (10_033, 10_133), (10_067, 10_167)]
        .into_iter()
        .enumerate()
    {
        let out = core.step(&frame(k as u64 + 1, captured, now, k == 0));
        last = Some(out.trace.ball);
    }
    let ball = last.unwrap();
    // Three frames in order confirm the track; stamped all at 0 the last two
    // were refused and the ball stayed a candidate.
    assert_eq!(ball.status, TrackStatus::Tracking);
    assert!(
        ball.position.distance(Point2::new(-2.0, 0.0)) < 0.05,
        "{:?}",
        ball.position
    );
}
