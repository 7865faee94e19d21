//! What the robot loop runs each cycle: a team role's brain behind one trait.
//! The keeper's is [`CycleCore`]; another role (the simulated defender,
//! `defender::DefenderBrain`) implements the same trait, and the same loop —
//! devices, watchdog, safe start, recording, team — runs it (`runtime::run`).

use blackboard::{BallBelief, GlobalEntry, PoseBelief, RobotId, Role};
use field::World;
use hardware::Timestamp;
use messages::{BallEstimate, CycleOutput, Opponents, PoseEstimate};

use crate::{CycleCore, PoseSourceKind, Sensed};

/// A role's decisions, one cycle at a time: pure (no clock, device or thread),
/// so a loop on a real robot, a simulated one or a recording can drive it.
pub trait RoleBrain {
    /// One cycle: this frame's readings in, the commands out. Must not panic
    /// on any input (the loop catches a panic, stops the motors and calls
    /// [`Self::reset`], but that is the last line of defence).
    fn step(&mut self, sensed: &Sensed) -> CycleOutput;

    /// Starts afresh at `now` (after a caught panic).
    fn reset(&mut self, now: Timestamp);

    /// Where the robot believes it is, after the last step.
    fn pose_estimate(&self) -> Option<PoseEstimate>;

    /// The pose is known from the start (ground truth): the safe start then
    /// does not wait for a fix.
    fn posed_at_start(&self) -> bool {
        false
    }

    /// Other robots seen in the last step, world frame (the loop leaves them
    /// on the blackboard, and the referee-box board sends them).
    fn opponents(&self) -> Opponents<World> {
        Opponents::default()
    }

    /// What this robot (`robot` on the blackboard) tells its teammates after
    /// the step that read `sensed` and answered `out`.
    fn team_entry(&self, robot: RobotId, sensed: &Sensed, out: &CycleOutput) -> GlobalEntry;
}

impl RoleBrain for CycleCore {
    fn step(&mut self, sensed: &Sensed) -> CycleOutput {
        Self::step(self, sensed)
    }

    fn reset(&mut self, now: Timestamp) {
        Self::reset(self, now);
    }

    fn pose_estimate(&self) -> Option<PoseEstimate> {
        Self::pose_estimate(self)
    }

    fn posed_at_start(&self) -> bool {
        self.config().pose_source == PoseSourceKind::Truth
    }

    fn opponents(&self) -> Opponents<World> {
        Self::opponents(self)
    }

    /// The keeper's pose estimate, its tracked ball (when valid) and its behaviour.
    fn team_entry(&self, robot: RobotId, sensed: &Sensed, out: &CycleOutput) -> GlobalEntry {
        let mut e = team_entry(robot, sensed, self.pose_estimate(), &out.trace.ball);
        e.behaviour = Some(out.trace.behaviour);
        e
    }
}

/// A team entry of `robot` after the step that read `sensed`: its pose
/// estimate, and its ball when the estimate is valid; role goalkeeper, no
/// behaviour (another role sets its own).
#[must_use]
pub fn team_entry(
    robot: RobotId,
    sensed: &Sensed,
    pose: Option<PoseEstimate>,
    ball: &BallEstimate,
) -> GlobalEntry {
    GlobalEntry {
        robot,
        stamp: sensed.now,
        pose: pose.map(|e| PoseBelief {
            pose: e.pose,
            source: e.source,
            age_s: e.age_s,
        }),
        ball: ball.is_valid().then_some(BallBelief {
            position: ball.position,
            velocity_mps: ball.velocity.map(|v| v.velocity_mps),
            age_s: ball.age_s,
            spread_m: ball.position_std_m,
        }),
        role: Role::Goalkeeper,
        behaviour: None,
    }
}
