//! The team blackboard with the referee box listening: every global entry the
//! loop publishes also becomes the worldstate sent to the RefBox.

use std::sync::Arc;
use std::time::Instant;

use blackboard::{Blackboard, GlobalEntry, LocalEntry, LocalKey, RobotId};
use hardware::Clock;
use refbox::{BallState, RobotState, Worldstate, WorldstateSink};

/// A blackboard that also feeds a [`WorldstateSink`].
pub struct RefboxBoard<B: Blackboard> {
    inner: B,
    sink: WorldstateSink,
    team_name: String,
    clock: Arc<dyn Clock>,
}

impl<B: Blackboard> RefboxBoard<B> {
    /// `inner`, whose published entries (stamped on `clock`) also go to `sink`.
    pub fn new(inner: B, sink: WorldstateSink, team_name: String, clock: Arc<dyn Clock>) -> Self {
        Self {
            inner,
            sink,
            team_name,
            clock,
        }
    }
}

/// Our robot's entry as the RefBox's worldstate.
#[must_use]
pub fn worldstate(team_name: &str, e: &GlobalEntry) -> Worldstate {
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
        obstacles: Vec::new(),
    }
}

impl<B: Blackboard> Blackboard for RefboxBoard<B> {
    fn robot(&self) -> RobotId {
        self.inner.robot()
    }

    fn put_local(&mut self, entry: LocalEntry) {
        self.inner.put_local(entry);
    }

    fn local(&self, key: LocalKey) -> Option<LocalEntry> {
        self.inner.local(key)
    }

    fn publish(&mut self, entry: GlobalEntry) {
        let age = self.clock.now().saturating_since(entry.stamp);
        let measured_at = Instant::now().checked_sub(age).unwrap_or_else(Instant::now);
        self.sink
            .publish(worldstate(&self.team_name, &entry), measured_at);
        self.inner.publish(entry);
    }

    fn global(&self, robot: RobotId) -> Option<GlobalEntry> {
        self.inner.global(robot)
    }

    fn teammates(&self, out: &mut Vec<GlobalEntry>) {
        self.inner.teammates(out);
    }
}
