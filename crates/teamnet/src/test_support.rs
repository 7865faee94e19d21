//! What the envelope and inbox tests share.

use blackboard::{BallBelief, GlobalEntry, RobotId, Role};
use field::Point2;
use hardware::Timestamp;

/// A defender's entry with a ball and nothing else.
pub fn entry(robot: RobotId) -> GlobalEntry {
    GlobalEntry {
        robot,
        stamp: Timestamp::ZERO,
        pose: None,
        ball: Some(BallBelief {
            position: Point2::new(1.0, 2.0),
            velocity_mps: None,
            age_s: 0.0,
            spread_m: None,
        }),
        role: Role::Defender,
        behaviour: None,
    }
}
