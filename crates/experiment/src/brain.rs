//! The behaviour crate as the simulator's [`Brain`]: frames converted at the
//! boundary, nothing decided here.

use behaviour::{Goalkeeper, GoalkeeperConfig};
use field::{Goal, Transform, World};
use kinematics::Twist;
use messages::{BallDetection, CycleInput, PoseEstimate, PoseSource};

use sim::{Brain, Observation};

/// A [`behaviour::Goalkeeper`] driven by simulated observations.
#[derive(Debug)]
pub struct BehaviourBrain {
    keeper: Goalkeeper,
    goal_to_world: Transform<Goal, World>,
}

impl BehaviourBrain {
    /// A fresh keeper (new tracker, machine in its initial state).
    pub fn new(config: GoalkeeperConfig) -> Result<Self, behaviour::BehaviourError> {
        let goal_to_world = config.field.goal_to_world();
        Ok(Self {
            keeper: Goalkeeper::new(config)?,
            goal_to_world,
        })
    }
}

impl Brain for BehaviourBrain {
    fn cycle(&mut self, o: &Observation) -> Twist {
        let t = &self.goal_to_world;
        let ball = o.ball.position.map(|p| BallDetection {
            position: t.point(p),
            velocity_mps: o.ball.velocity.map(|v| t.vector(v)),
            captured_s: o.ball.captured_s,
        });
        let input = CycleInput {
            time_s: o.time_s,
            ball,
            keeper: PoseEstimate {
                pose: t.pose(o.keeper_pose),
                source: PoseSource::Truth,
                age_s: 0.0,
                // A bump makes the pose doubtful, as the robot's cycle does.
                suspect: o.bumped,
            },
            keeper_twist: Some(o.keeper_twist),
            localization: None,
            teammates: &[],
            opponents: &[],
        };
        self.keeper.step(&input).twist
    }
}
