//! The frame's opponents reach the behaviour in the world frame.

use behaviour::GoalkeeperConfig;
use cycle::{CoreConfig, CycleCore, PoseSourceKind, Sensed};
use field::{Point2, Pose2};
use hardware::Timestamp;
use messages::{OpponentsSeen, VisionFrame, VisionMode};

#[test]
fn opponents_seen_in_the_robot_frame_are_handed_on_in_the_world_frame() {
    let mut core = CycleCore::new(
        GoalkeeperConfig::ours(),
        CoreConfig {
            pose_source: PoseSourceKind::Truth,
            pose_history: false,
            pose_rates: true,
            track_width_m: 0.35,
        },
    )
    .unwrap();
    let mut opponents = OpponentsSeen::default();
    // 2 m ahead and 1 m to the left of a keeper at (−4, 0.5) facing +y.
    assert!(opponents.push(Point2::new(2.0, 1.0)));
    let now = Timestamp::from_duration(std::time::Duration::from_millis(100));
    let frame = VisionFrame {
        sequence: 1,
        captured_at: now,
        mode: VisionMode::Up,
        ball: None,
        localization: None,
        opponents,
        free_sector: None,
        tracked: None,
    };
    let keeper = Pose2::from_xy_heading(-4.0, 0.5, std::f64::consts::FRAC_PI_2);
    let sensed = Sensed::standing(now, frame, keeper);
    core.step(&sensed);
    let world = core.opponents();
    assert_eq!(world.len(), 1);
    let p = world.as_slice()[0];
    assert!(p.distance(Point2::new(-5.0, 2.5)) < 1e-9, "{p:?}");
    // The next frame sees nobody: nobody is handed on.
    let empty = Sensed {
        frame: VisionFrame {
            opponents: OpponentsSeen::default(),
            ..sensed.frame
        },
        ..sensed
    };
    core.step(&empty);
    assert!(core.opponents().is_empty());
}
