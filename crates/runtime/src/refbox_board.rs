//! The team blackboard with the referee box listening: every global entry the
//! loop publishes also becomes the worldstate sent to the RefBox.

use std::sync::Arc;
use std::time::Instant;

use blackboard::{Blackboard, GlobalEntry, LocalEntry, LocalKey, RobotId};
use field::{Point2, World};
use hardware::Clock;
use messages::Opponents;
use refbox::{BallState, ObstacleState, RobotState, Worldstate, WorldstateSink};

/// A blackboard that also feeds a [`WorldstateSink`].
pub struct RefboxBoard<B: Blackboard> {
    inner: B,
    sink: WorldstateSink,
    /// The opponents of the last local entry, sent with the next worldstate.
    obstacles: Opponents<World>,
    team_name: String,
    clock: Arc<dyn Clock>,
}

impl<B: Blackboard> RefboxBoard<B> {
    /// `inner`, whose published entries (stamped on `clock`) also go to `sink`.
    pub fn new(inner: B, sink: WorldstateSink, team_name: String, clock: Arc<dyn Clock>) -> Self {
        Self {
            inner,
            sink,
            obstacles: Opponents::default(),
            team_name,
            clock,
        }
    }
}

/// The radius sent for every obstacle, m: an MSL robot's (vision reports centres
/// only; the RefBox does not read it — the entry layout is a guess, docs/robot.md).
const OBSTACLE_RADIUS_M: f64 = 0.25;

/// Our robot's entry and the opponents it sees as the RefBox's worldstate.
#[must_use]
pub fn worldstate(team_name: &str, e: &GlobalEntry, obstacles: &[Point2<World>]) -> Worldstate {
    let intention = format!("{:?}", e.behaviour);
    Worldstate {
        team_name: team_name.into(),
        intention: intention.clone(),
        robots: e
            .pose
            .map(|p| RobotState {
                id: e.robot,
                pose: [p.pose.position.x, p.pose.position.y, p.pose.heading()],
                velocity: None,
                intention,
            })
            .into_iter()
            .collect(),
        balls: e
            .ball
            .map(|b| BallState {
                position: [b.position.x, b.position.y, 0.0],
                velocity: b.velocity_mps.map(|v| [v.x, v.y, 0.0]),
                confidence: 1.0,
            })
            .into_iter()
            .collect(),
        obstacles: obstacles
            .iter()
            .map(|p| ObstacleState {
                position: [p.x, p.y],
                radius: OBSTACLE_RADIUS_M,
                confidence: 1.0,
            })
            .collect(),
    }
}

impl<B: Blackboard> Blackboard for RefboxBoard<B> {
    fn robot(&self) -> RobotId {
        self.inner.robot()
    }

    fn put_local(&mut self, entry: LocalEntry) {
        if let LocalEntry::Opponents(o) = entry {
            self.obstacles = o;
        }
        self.inner.put_local(entry);
    }

    fn local(&self, key: LocalKey) -> Option<LocalEntry> {
        self.inner.local(key)
    }

    fn publish(&mut self, entry: GlobalEntry) {
        let age = self.clock.now().saturating_since(entry.stamp);
        let measured_at = Instant::now().checked_sub(age).unwrap_or_else(Instant::now);
        self.sink.publish(
            worldstate(&self.team_name, &entry, self.obstacles.as_slice()),
            measured_at,
        );
        self.inner.publish(entry);
    }

    fn global(&self, robot: RobotId) -> Option<GlobalEntry> {
        self.inner.global(robot)
    }

    fn teammates(&self, out: &mut Vec<GlobalEntry>) {
        self.inner.teammates(out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use blackboard::Role;
    use hardware::Timestamp;

    #[test]
    fn the_opponents_seen_become_the_worldstates_obstacles() {
        let entry = GlobalEntry {
            robot: 1,
            stamp: Timestamp::ZERO,
            pose: None,
            ball: None,
            role: Role::Goalkeeper,
            behaviour: None,
        };
        let seen = [Point2::new(-2.0, 1.0), Point2::new(0.5, -1.5)];
        let w = worldstate("t", &entry, &seen);
        let at: Vec<[f64; 2]> = w.obstacles.iter().map(|o| o.position).collect();
        assert_eq!(at, vec![[-2.0, 1.0], [0.5, -1.5]]);
        assert!(worldstate("t", &entry, &[]).obstacles.is_empty());
    }
}
