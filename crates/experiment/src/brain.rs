//! The control cycle's core as the simulator's [`Brain`], for the
//! consecutive-shot series ([`crate::series`]) only: single shots (the
//! experiments) are played in the simulated robot's world instead
//! ([`crate::play`]), the one driver the simulated game shares.
//!
//! Each observation reaches [`CycleCore::step`] as the simulated robot's
//! devices hand it to the goalkeeper program's loop: the ball in the robot
//! frame, the pose as a ground-truth odometry reading with the wheel speeds,
//! time on an integer-nanosecond [`Timestamp`].

use std::time::Duration;

use behaviour::GoalkeeperConfig;
use cycle::{CoreConfig, CycleCore, PoseSourceKind, Sensed};
use field::{Goal, Point2, Pose2, Robot, Transform, Vector2, World};
use hardware::{Bumpers, OdometrySample, RangeSample, SONAR_COUNT, SonarRange, Timestamp};
use kinematics::{DiffDrive, Twist, WheelSpeeds};
use messages::{BallSeen, OpponentsSeen, VisionFrame, VisionMode};
use sim::{Brain, Observation};

use crate::ExperimentError;

/// A fresh [`CycleCore`] per shot, fed by simulated observations.
#[derive(Debug)]
pub struct CycleBrain {
    core: CycleCore,
    geometry: DiffDrive,
    goal_to_world: Transform<Goal, World>,
    mode: VisionMode,
    sequence: u64,
    /// The core's clock at the kick (after a [`Self::warm_up`]), s.
    kick_s: f64,
}

impl CycleBrain {
    /// A core with a fresh keeper on a base of `track_width_m`, its pose ground truth.
    ///
    /// # Errors
    /// A bad keeper configuration or track width.
    pub fn new(config: GoalkeeperConfig, track_width_m: f64) -> Result<Self, ExperimentError> {
        let core = CycleCore::new(
            config,
            CoreConfig {
                pose_source: PoseSourceKind::Truth,
                // Each frame with the pose at its capture, as the robot does.
                pose_history: true,
                pose_rates: true,
                track_width_m,
            },
        )?;
        Ok(Self {
            core,
            geometry: DiffDrive::new(track_width_m)
                .map_err(|e| ExperimentError::Core(format!("track width: {e}")))?,
            goal_to_world: config.field.goal_to_world(),
            mode: VisionMode::Up,
            sequence: 0,
            kick_s: 0.0,
        })
    }

    /// The keeper watches the ball lying at `ball` for `duration_s` before the
    /// kick, one frame per `period_s`, each `latency_s` old, standing at `keeper`
    /// (its commands are dropped: the experiment starts it at rest there). So at
    /// the kick it has a confirmed track of a still ball, as in a game, instead of
    /// starting blind and heading for the field centre (GO_CENTER).
    pub fn warm_up(
        &mut self,
        ball: Point2<Goal>,
        keeper: Pose2<Goal>,
        duration_s: f64,
        period_s: f64,
        latency_s: f64,
    ) {
        let frames = (duration_s / period_s).floor().clamp(0.0, 1e4) as u32;
        for k in 1..=frames {
            let now = f64::from(k) * period_s;
            let seen = Seen {
                now_s: now,
                captured_s: (now - latency_s).max(0.0),
                ball: Some((ball, None)),
                keeper_at_capture: keeper,
                keeper,
                twist: Twist::ZERO,
                bumped: false,
            };
            self.step(&seen);
        }
        self.kick_s = f64::from(frames) * period_s;
    }

    fn step(&mut self, o: &Seen) -> Twist {
        // The camera saw the ball from where the keeper was at the capture.
        let to_robot: Transform<Goal, Robot> = o.keeper_at_capture.robot_to_frame().inverse();
        let now = stamp(o.now_s);
        self.sequence += 1;
        let sensed = Sensed {
            floor: None,
            now: Timestamp::from_duration(now),
            restart: false,
            frame: VisionFrame {
                sequence: self.sequence,
                captured_at: Timestamp::from_duration(stamp(o.captured_s)),
                mode: self.mode,
                ball: o.ball.map(|(p, v)| BallSeen {
                    position: to_robot.point(p),
                    velocity_mps: v.map(|v| to_robot.vector(v)),
                }),
                localization: None,
                tracked: None,
                // The shot simulator has no other robots.
                opponents: OpponentsSeen::default(),
                free_sector: None,
            },
            odometry: Some(OdometrySample {
                pose: self.goal_to_world.pose(o.keeper),
                wheels: self
                    .geometry
                    .wheel_speeds(o.twist)
                    .unwrap_or(WheelSpeeds::ZERO),
                measured_at: Timestamp::from_duration(now),
            }),
            // The bumpers, so a bump makes the pose suspect as on the robot; no sonars.
            ranges: o.bumped.then(|| RangeSample {
                sonars: [SonarRange::NoEcho; SONAR_COUNT],
                bumpers: Bumpers { pressed: 1 },
                measured_at: Timestamp::from_duration(now),
            }),
            teammates: Vec::new(),
            team_balls: Vec::new(),
        };
        let out = self.core.step(&sensed);
        self.mode = out.vision;
        out.twist
    }
}

/// One observation on the core's clock (s since the core started).
struct Seen {
    now_s: f64,
    captured_s: f64,
    ball: Option<(Point2<Goal>, Option<Vector2<Goal>>)>,
    keeper_at_capture: Pose2<Goal>,
    keeper: Pose2<Goal>,
    twist: Twist,
    bumped: bool,
}

/// The simulation time `t_s` on an integer-nanosecond clock (as the simulated
/// robot's clock counts it: steps × the step in ns).
fn stamp(t_s: f64) -> Duration {
    Duration::from_secs_f64(t_s.max(0.0))
}

impl Brain for CycleBrain {
    fn cycle(&mut self, o: &Observation) -> Twist {
        // The frame of the camera the cycle before asked for.
        let ball = match self.mode {
            VisionMode::Front => o.ball.front.map(|p| (p, None)),
            VisionMode::Up | VisionMode::SelfLocalization => {
                o.ball.position.map(|p| (p, o.ball.velocity))
            }
        };
        let seen = Seen {
            now_s: self.kick_s + o.time_s,
            captured_s: self.kick_s + o.time_s - (o.ball.delivered_s - o.ball.captured_s),
            ball,
            keeper_at_capture: o.ball.keeper_at_capture,
            keeper: o.keeper_pose,
            twist: o.keeper_twist,
            bumped: o.bumped,
        };
        self.step(&seen)
    }
}
