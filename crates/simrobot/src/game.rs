//! The simulated game, shared by the devices: the shot in play and its
//! scheduling (a restart per shot, the end), the camera's frame times with
//! drops and outages, pacing, and the physics step with the held command.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use field::{Field, Goal, Point2, Pose2, Robot, Transform, Vector2, World};
use hardware::{
    Bumpers, CameraFrame, CameraId, HardwareError, RangeSample, SONAR_COUNT, SonarRange, Timestamp,
};
use kinematics::{DiffDrive, Twist, WheelSpeeds};
use messages::{BallSeen, GameEvent, VisionFrame, VisionMode};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::{ArcStart, PlantModel, Sensing, Shot, ShotRun, SimSetup};

use crate::clock::SimClock;
use crate::mouse::{Disturbances, MouseState};
use crate::noise::{opponents_seen, stand_in_fix};
use crate::odometry::Odometry;
use crate::ranges::{bumper_for, sonar_ranges};
use crate::rendered::FrameRenderer;
use crate::script::{Arena, Script, ShotOutcome};
use crate::{Pace, SimRobotConfig, SimRobotError};

/// The simulated game: the shot in play, the keeper's odometry, the devices' state.
pub(crate) struct Game {
    pub(crate) config: SimRobotConfig,
    pub(crate) setup: SimSetup,
    pub(crate) start: ArcStart,
    pub(crate) field: Field,
    pub(crate) to_goal: Transform<World, Goal>,
    pub(crate) to_world: Transform<Goal, World>,
    pub(crate) geometry: DiffDrive,
    pub(crate) shots: Vec<Shot>,
    pub(crate) placed: Option<(Point2<World>, Pose2<World>)>,
    pub(crate) next_shot: usize,
    pub(crate) run: Option<(usize, ShotRun)>,
    /// The current step's sensor poll is done (a frame was delivered at it).
    pub(crate) polled: bool,
    pub(crate) events: VecDeque<GameEvent>,
    pub(crate) restarts: u64,
    pub(crate) ended: bool,
    pub(crate) command: Twist,
    pub(crate) commands: u64,
    pub(crate) limp: bool,
    /// The odometry, goal frame (see [`Odometry`]).
    pub(crate) odom: Odometry,
    pub(crate) noise: ChaCha8Rng,
    pub(crate) clock: Arc<SimClock>,
    pub(crate) sequence: u64,
    pub(crate) drop_frames: u32,
    pub(crate) drop_from: Timestamp,
    pub(crate) vision_failed: bool,
    pub(crate) outage: Option<(Timestamp, Timestamp)>,
    pub(crate) results: Vec<ShotOutcome>,
    pub(crate) bumpers: Bumpers,
    pub(crate) last_kick: Option<Timestamp>,
    pub(crate) kicks: u32,
    pub(crate) wall_epoch: Instant,
    /// Renders omni frames for the [`SimCamera`](crate::SimCamera).
    pub(crate) renderer: FrameRenderer,
    /// Keeper pose and ball centre when the last delivered frame was captured.
    pub(crate) captured_scene: Option<(Pose2<Goal>, Point2<Goal>)>,
    /// The current shot's occluder centre, goal frame.
    pub(crate) occluder_at: Option<Point2<Goal>>,
    pub(crate) spectators: Vec<Box<dyn Spectator>>,
    /// Slips, pushes and carries scheduled on the body.
    pub(crate) disturbances: Disturbances,
    /// The floor mouse, once asked for.
    pub(crate) mouse: Option<MouseState>,
}

/// Something else in the simulated world that watches the true ball every
/// physics step (a simulated teammate with its own camera).
pub trait Spectator: Send {
    /// At `now`, during shot `shot` (none between shots), the true ball (world frame).
    fn watch(
        &mut self,
        now: Timestamp,
        shot: Option<usize>,
        ball: Option<(Point2<World>, Vector2<World>)>,
    );
}

pub(crate) type Shared = Arc<Mutex<Game>>;

pub(crate) fn lock(w: &Shared) -> MutexGuard<'_, Game> {
    w.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Game {
    /// A game playing `script` in `arena` (see [`crate::SimRobot::new`]).
    pub(crate) fn new(
        config: SimRobotConfig,
        arena: Arena,
        script: Script,
    ) -> Result<Self, SimRobotError> {
        config.validate()?;
        let field = arena.field;
        let setup = SimSetup::new(
            &field,
            &arena.footprint,
            PlantModel::scout(config.dynamics)?,
            Sensing::Camera(config.camera.validate()?),
            config.friction_mps2,
            config.dt_s,
        )?;
        let geometry = DiffDrive::new(config.dynamics.drive.track_width_m).map_err(|_| {
            SimRobotError::Config {
                name: "sim.dynamics.drive.track_width_m",
                reason: "must be in (0, 10] m",
            }
        })?;
        let dt_ns = (config.dt_s * 1e9).round() as u64;
        let (shots, placed) = match script {
            Script::Shots(s) => (s, None),
            Script::PlacedBall { ball, keeper } => (Vec::new(), Some((ball, keeper))),
        };
        let mut game = Self {
            setup,
            start: arena.start,
            to_goal: field.world_to_goal(),
            to_world: field.goal_to_world(),
            field,
            geometry,
            shots,
            placed,
            next_shot: 0,
            run: None,
            polled: false,
            events: VecDeque::new(),
            restarts: 0,
            ended: false,
            command: Twist::ZERO,
            commands: 0,
            limp: false,
            odom: Odometry::default(),
            noise: ChaCha8Rng::seed_from_u64(config.noise_seed),
            clock: Arc::new(SimClock::new(dt_ns)),
            sequence: 0,
            drop_frames: 0,
            drop_from: Timestamp::ZERO,
            vision_failed: false,
            outage: None,
            results: Vec::new(),
            bumpers: Bumpers::default(),
            last_kick: None,
            kicks: 0,
            wall_epoch: Instant::now(),
            renderer: FrameRenderer::new(field, config.noise_seed, config.camera.blind_sector),
            captured_scene: None,
            occluder_at: None,
            spectators: Vec::new(),
            disturbances: Disturbances::default(),
            mouse: None,
            config,
        };
        game.start_next();
        Ok(game)
    }

    pub(crate) fn now(&self) -> Timestamp {
        self.clock.now_ts()
    }

    /// The occluder's centre for a shot kicked off (or a ball placed) at `start`.
    fn occluder_for(&self, start: Point2<Goal>) -> Option<Point2<Goal>> {
        // The goal centre is the goal frame's origin.
        self.config
            .occluder
            .map(|o| Point2::new(start.x * (1.0 - o.fraction), start.y * (1.0 - o.fraction)))
    }

    fn camera_down(&self) -> bool {
        let now = self.now();
        self.vision_failed || self.outage.is_some_and(|(a, b)| now >= a && now < b)
    }

    /// Starts the next shot (or the placed ball), queueing its restart; or the end.
    fn start_next(&mut self) {
        self.polled = false;
        self.command = Twist::ZERO;
        if let Some((ball, keeper)) = self.placed.take() {
            let start = self.to_goal.pose(keeper);
            let ball = self.to_goal.point(ball);
            self.occluder_at = self.occluder_for(ball);
            let run = ShotRun::placed_ball(
                &self.setup,
                ball,
                start,
                sim::shot_seed(self.config.seed, 0),
            );
            self.begin(0, run, start);
            return;
        }
        let Some(shot) = self.shots.get(self.next_shot).copied() else {
            if !self.ended {
                self.ended = true;
                self.events.push_back(GameEvent::End);
            }
            return;
        };
        let index = self.next_shot;
        self.next_shot += 1;
        let start = self.start.for_shot(&shot);
        self.occluder_at = self.occluder_for(shot.start);
        let run = ShotRun::new(
            &self.setup,
            &shot,
            start,
            sim::shot_seed(self.config.seed, index as u64),
        );
        self.begin(index, run, start);
    }

    fn begin(&mut self, index: usize, run: ShotRun, start: Pose2<Goal>) {
        // The robot is placed and its odometry defined at its placement.
        self.odom = Odometry::placed(start);
        self.bumpers = Bumpers::default();
        self.run = Some((index, run));
        self.restarts += 1;
        self.events.push_back(GameEvent::Restart {
            placed_at: self.to_world.pose(start),
            number: self.restarts,
        });
        // The shot is in play at once: the simulated referee says START.
        self.events.push_back(GameEvent::Start);
    }

    /// The next game event; starts the next shot once the last one is over.
    pub(crate) fn poll_event(&mut self) -> Option<GameEvent> {
        if self.events.is_empty() && self.run.is_none() {
            self.start_next();
        }
        self.events.pop_front()
    }

    /// Steps the physics until a frame is delivered, at most `timeout` of
    /// simulated time.
    pub(crate) fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        let dt = self.config.dt_s;
        let max_steps = (timeout.as_secs_f64() / dt).ceil() as u64;
        let mut steps = 0u64;
        loop {
            if self.run.is_none() || !self.events.is_empty() {
                // Between shots (or a restart not yet taken): the game is stopped.
                return Err(HardwareError::Timeout {
                    operation: "simulated frame (play stopped)",
                    after: Duration::ZERO,
                });
            }
            if !self.polled {
                self.polled = true;
                if let Some(frame) = self.poll_frame(mode) {
                    self.pace();
                    return Ok(frame);
                }
            }
            if steps >= max_steps {
                return Err(if self.camera_down() {
                    HardwareError::Disconnected {
                        reason: "simulated camera failure".into(),
                    }
                } else {
                    HardwareError::Timeout {
                        operation: "simulated frame",
                        after: timeout,
                    }
                });
            }
            self.step_physics();
            steps += 1;
        }
    }

    /// The next omni frame, rendered: the same frame times, drops and outages as
    /// [`Self::next_frame`], the picture of the true scene at the capture time
    /// (keeper pose and ball as they were then, delivered after the latency).
    pub(crate) fn next_camera_frame(
        &mut self,
        timeout: Duration,
    ) -> Result<CameraFrame, HardwareError> {
        let frame = self.next_frame(VisionMode::Up, timeout)?;
        let (_, run) = self.run.as_ref().ok_or(HardwareError::Timeout {
            operation: "simulated frame (play stopped)",
            after: Duration::ZERO,
        })?;
        // The scene as it was at the capture: the keeper's pose and the ball then.
        let (keeper, ball) = self
            .captured_scene
            .unwrap_or((run.plant().pose, run.ball().position));
        let ball_then = self.to_world.point(ball);
        let robot = self.to_world.pose(keeper);
        // The view-only occluder drawn as a robot, unless the keeper drove into
        // it (no contact model stops it; a camera inside a body sees nothing).
        let robots: Vec<Point2<World>> = self
            .occluder_at
            .map(|c| self.to_world.point(c))
            .filter(|c| c.distance(robot.position) > omnirender::OBSTACLE_RADIUS_M)
            .into_iter()
            .collect();
        let image = self.renderer.render(robot, robots, Some(ball_then)).ok_or(
            HardwareError::Disconnected {
                reason: "simulated omni camera: the scene cannot be rendered".into(),
            },
        )?;
        Ok(CameraFrame {
            camera: CameraId::Omni,
            image: Arc::new(image),
            captured_at: frame.captured_at,
            sequence: frame.sequence,
        })
    }

    /// The frame delivered at this step, if the camera works and does not drop it.
    fn poll_frame(&mut self, mode: VisionMode) -> Option<VisionFrame> {
        let down = self.camera_down();
        let (_, run) = self.run.as_mut()?;
        let m = run.poll(&self.setup)?;
        self.sequence += 1;
        if down {
            return None;
        }
        if self.drop_frames > 0 && self.clock.now_ts() >= self.drop_from {
            self.drop_frames -= 1;
            return None;
        }
        // Measured relative to the pose the keeper had at the capture.
        let truth = m.keeper_at_capture;
        self.captured_scene = Some((truth, m.ball_at_capture));
        let to_robot: Transform<Goal, Robot> = truth.robot_to_frame().inverse();
        let hidden = |p: Point2<Goal>| {
            self.occluder_at
                .zip(self.config.occluder)
                .is_some_and(|(c, o)| segment_distance(truth.position, p, c) < o.radius_m)
        };
        let ball = m.position.filter(|p| !hidden(*p)).map(|p| BallSeen {
            position: to_robot.point(p),
            velocity_mps: m.velocity.map(|v| to_robot.vector(v)),
        });
        let localization =
            (mode == VisionMode::SelfLocalization && self.config.localization.enabled).then(|| {
                stand_in_fix(
                    &self.config.localization,
                    self.to_world.pose(truth),
                    &mut self.noise,
                )
            });
        // The occluder is a robot: seen as one, like the ball (drawn from the
        // noise stream only when there is one, so runs without stay as they were).
        let opponents = opponents_seen(
            &self.config.camera,
            self.occluder_at,
            truth,
            &mut self.noise,
        );
        let now = self.now().since_epoch();
        // The latency is validated to [0, 10] s; saturate rather than panic.
        let age = Duration::try_from_secs_f64((m.delivered_s - m.captured_s).max(0.0))
            .unwrap_or(Duration::MAX);
        Some(VisionFrame {
            sequence: self.sequence,
            captured_at: Timestamp::from_duration(now.saturating_sub(age)),
            mode,
            ball,
            localization,
            tracked: None,
            opponents,
            free_sector: None,
        })
    }

    /// In real time, waits until the wall clock has caught up with simulated time.
    fn pace(&self) {
        if self.config.pace == Pace::RealTime {
            let due = self.wall_epoch + self.now().since_epoch();
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }

    /// One physics step with the held command; the odometry follows the body
    /// ([`Odometry::advance`]).
    fn step_physics(&mut self) {
        let Some((index, run)) = self.run.as_mut() else {
            return;
        };
        let setup = &self.setup;
        let command = if self.limp { Twist::ZERO } else { self.command };
        let before = run.plant().pose;
        let result = run.step(setup, command);
        let lifted =
            self.disturbances
                .apply(run, before, self.clock.now_ts(), setup.dt_s, &self.to_goal);
        if let Some(p) = run.bump() {
            // Latched until the next read: a 10 ms touch between two frames is felt.
            self.bumpers.pressed |= bumper_for(before, p).pressed;
        }
        self.odom.advance(
            &self.geometry,
            run.plant().twist,
            self.config.odometry_slip_sd,
            &mut self.noise,
            setup.dt_s,
        );
        self.clock.advance();
        self.polled = false;
        if let Some(m) = self.mouse.as_mut() {
            m.step(before, run.plant().pose, lifted, self.clock.now_ts());
        }
        if !self.spectators.is_empty() {
            let now = self.clock.now_ts();
            let b = run.ball();
            let ball = (
                self.to_world.point(b.position),
                self.to_world.vector(b.velocity),
            );
            let shot = Some(*index);
            for s in &mut self.spectators {
                s.watch(now, shot, Some(ball));
            }
        }
        if let Some(result) = result {
            let index = *index;
            if let Some(shot) = self.shots.get(index).copied() {
                self.results.push(ShotOutcome {
                    index,
                    shot,
                    result,
                });
            }
            self.run = None;
        }
    }

    pub(crate) fn odometry(&self) -> (Pose2<World>, WheelSpeeds) {
        (self.to_world.pose(self.odom.pose), self.odom.wheels)
    }

    pub(crate) fn set_odometry(&mut self, pose: Pose2<World>) {
        self.odom.pose = self.to_goal.pose(pose);
    }

    /// Sonars to the field boundary; bumpers: every switch pressed since the
    /// last read (then released).
    pub(crate) fn ranges(&mut self) -> RangeSample {
        let sonars = self
            .run
            .as_ref()
            .map_or([SonarRange::NoEcho; SONAR_COUNT], |(_, run)| {
                sonar_ranges(
                    self.to_world.pose(run.plant().pose),
                    &self.field,
                    self.config.sonar_ring_radius_m,
                    self.config.sonar_max_range_m,
                )
            });
        RangeSample {
            sonars,
            bumpers: std::mem::take(&mut self.bumpers),
            measured_at: self.now(),
        }
    }
}

/// Distance from `c` to the segment `a`–`b`.
fn segment_distance(a: Point2<Goal>, b: Point2<Goal>, c: Point2<Goal>) -> f64 {
    let ab = b - a;
    let len2 = ab.dot(ab);
    let t = if len2 > 0.0 {
        ((c - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    c.distance(a + ab * t)
}
