//! What the simulated robot's device tests share: a keeper placed on the
//! default field, with the game started.
#![allow(dead_code)]

use field::{Field, Point2, Pose2, World};
use messages::GameEvent;
use perception::Referee;
use sim::{ArcStart, BodyShape};
use simrobot::{Arena, Script, SimRobot, SimRobotConfig};

/// A Scout-sized keeper on the default field, placed for each shot on a 1.2 m
/// arc facing the ball (for a placed ball the arc start is unused).
pub fn arena() -> Arena {
    Arena {
        field: Field::default(),
        footprint: BodyShape::stadium(0.6, 0.42, 13),
        start: ArcStart {
            radius_m: 1.2,
            alpha_star_rad: 0.0,
            ball_gap_m: 0.0,
        },
    }
}

/// A robot with `config` at `keeper`, the ball placed 4 m out in front of the
/// goal; play has started (the restart and its START are taken).
pub fn placed(config: SimRobotConfig, keeper: Pose2<World>) -> SimRobot {
    let a = arena();
    let ball = a.field.goal_to_world().point(Point2::new(0.0, 4.0));
    let r = SimRobot::new(config, a, Script::PlacedBall { ball, keeper }).unwrap();
    let mut referee = r.referee();
    assert!(matches!(referee.poll(), Some(GameEvent::Restart { .. })));
    assert_eq!(referee.poll(), Some(GameEvent::Start));
    r
}
