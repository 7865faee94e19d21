//! What the task tests share: one task run on a hand-made cycle.

use behaviour::GoalkeeperConfig;
use behaviour::WorldSnapshot;
use behaviour::laws::Laws;
use behaviour::predicates::BallView;
use behaviour::tasks::{TaskContext, TaskOutput, run};
use field::{Goal, Pose2};
use kinematics::Twist;
use messages::{PredicateSet, Task};

/// The cycle period the task sees, s (the report's 5 Hz).
pub const CYCLE_S: f64 = 0.2;

/// `task`'s output for `keeper` moving at `keeper_twist` with `ball` in
/// view, no predicate set, the defending line at the line law's.
pub fn run_task(
    config: &GoalkeeperConfig,
    task: Task,
    keeper: Pose2<Goal>,
    keeper_twist: Twist,
    ball: BallView,
) -> TaskOutput {
    let laws = Laws::new(config).unwrap();
    let to_goal = config.field.world_to_goal();
    let world = WorldSnapshot::default();
    let c = TaskContext {
        config,
        laws: &laws,
        to_goal: &to_goal,
        world: &world,
        keeper,
        keeper_twist,
        ball: Some(ball),
        predicates: PredicateSet::default(),
        friction_mps2: 0.4,
        entry_line_y_m: config.line.line_y_m,
        localize_since_s: 0.0,
        cycle_s: CYCLE_S,
    };
    run(task, &c).unwrap()
}
