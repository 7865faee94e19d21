//! One shot, start to end: a plain function call shared by tests and tools.

use field::{Goal, Point2, Pose2, Vector2};
use kinematics::Twist;
use serde::{Deserialize, Serialize};

use crate::{
    BallEvent, BallModel, BallState, ContactModel, KeeperPlant, Measurement, PlantModel, Sensing,
    Sensor, Shot,
};

/// What the keeper's decision-maker is told at a control cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Simulated time, s.
    pub time_s: f64,
    /// The ball measurement delivered at this cycle.
    pub ball: Measurement,
    /// The keeper's true pose (odometry is perfect over a single shot).
    pub keeper_pose: Pose2<Goal>,
    /// The keeper's actual twist.
    pub keeper_twist: Twist,
}

/// The keeper's decisions: in the simulator always the behaviour crate behind an
/// adapter; the simulator has no keeper logic of its own.
pub trait Brain {
    /// One control cycle; the command is held until the next cycle.
    fn cycle(&mut self, observation: &Observation) -> Twist;
}

/// Everything that stays fixed over a set of shots.
#[derive(Debug)]
pub struct SimSetup {
    /// Ball dynamics and field bounds.
    pub ball: BallModel,
    /// Keeper body dynamics.
    pub plant: PlantModel,
    /// Ball–body contact.
    pub contact: ContactModel,
    /// How the keeper senses the ball.
    pub sensing: Sensing,
    /// Half the goal mouth width, m.
    pub half_mouth_m: f64,
    /// Physics step, s.
    pub dt_s: f64,
    /// A shot still running after this long ends as `Timeout`, s.
    pub max_time_s: f64,
}

/// How a shot ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The ball touched the keeper before its centre crossed the goal line.
    Save,
    /// The ball's centre crossed the goal line between the posts (|x| < w/2 − r_ball).
    Goal,
    /// It crossed the goal line outside the posts.
    Wide,
    /// It stopped rolling on the field (friction).
    Stopped,
    /// Nothing happened within the time limit.
    Timeout,
}

/// The result of one shot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotResult {
    /// How it ended.
    pub outcome: Outcome,
    /// When, s after the kick.
    pub time_s: f64,
    /// Where the ball touched the keeper (saves only), goal frame.
    pub contact: Option<Point2<Goal>>,
    /// Where the ball's centre crossed the goal line (goals and wides), m.
    pub crossing_x_m: Option<f64>,
}

/// The keeper's start for a shot: on the arc of `radius_m` on the line from the goal
/// centre to the ball, at rest, heading along the arc with the kicker outward
/// (`alpha_star_rad` from the radial direction), as if it had been following the ball.
#[must_use]
pub fn start_on_arc(shot: &Shot, radius_m: f64, alpha_star_rad: f64) -> Pose2<Goal> {
    let bearing = shot.start.y.atan2(shot.start.x);
    Pose2::from_xy_heading(
        radius_m * bearing.cos(),
        radius_m * bearing.sin(),
        bearing + alpha_star_rad,
    )
}

/// Simulates `shot` with `brain` deciding, from `keeper_start`, with frame phase and
/// noise drawn from `seed`. Deterministic: the same arguments give the same result.
pub fn simulate_shot(
    setup: &SimSetup,
    brain: &mut dyn Brain,
    shot: &Shot,
    keeper_start: Pose2<Goal>,
    seed: u64,
) -> ShotResult {
    let mut ball = BallState {
        position: shot.start,
        velocity: shot.velocity(),
    };
    let mut plant = KeeperPlant::at_rest(keeper_start, setup.plant);
    let mut sensor = Sensor::new(setup.sensing, seed);
    let mut command = Twist::ZERO;
    let steps = (setup.max_time_s / setup.dt_s).ceil() as usize;
    for k in 0..steps {
        let t = k as f64 * setup.dt_s;
        if let Some(m) = sensor.poll(t, ball.position, ball.velocity, plant.pose.position) {
            let obs = Observation {
                time_s: t,
                ball: m,
                keeper_pose: plant.pose,
                keeper_twist: plant.twist,
            };
            command = brain.cycle(&obs);
        }
        let pose_before = plant.pose;
        let moved = plant.step(command, setup.dt_s);
        let keeper_velocity = Vector2::from_angle(pose_before.heading()) * moved.linear_mps;
        let contact = setup.contact.first_contact(
            ball.position,
            ball.velocity,
            pose_before,
            keeper_velocity,
            moved.angular_radps,
            setup.dt_s,
        );
        let event = setup.ball.advance(&mut ball, setup.dt_s);
        let crossing_after = match event {
            Some(BallEvent::CrossedGoalLine { after_s, .. }) => after_s,
            _ => f64::INFINITY,
        };
        if let Some(c) = contact.filter(|c| c.after_s <= crossing_after) {
            return ShotResult {
                outcome: Outcome::Save,
                time_s: t + c.after_s,
                contact: Some(c.point),
                crossing_x_m: None,
            };
        }
        match event {
            Some(BallEvent::CrossedGoalLine { x_m, after_s }) => {
                let outcome = if x_m.abs() < setup.half_mouth_m - setup.ball.radius_m {
                    Outcome::Goal
                } else {
                    Outcome::Wide
                };
                return ShotResult {
                    outcome,
                    time_s: t + after_s,
                    contact: None,
                    crossing_x_m: Some(x_m),
                };
            }
            Some(BallEvent::Stopped) => {
                return ShotResult {
                    outcome: Outcome::Stopped,
                    time_s: t,
                    contact: None,
                    crossing_x_m: None,
                };
            }
            None => {}
        }
    }
    ShotResult {
        outcome: Outcome::Timeout,
        time_s: setup.max_time_s,
        contact: None,
        crossing_x_m: None,
    }
}
