//! The simulated world: the one driver of `sim`'s shot physics. It plays a
//! script (a restart and a START per shot, the end), steps the physics with the
//! held command, and answers as the robot's devices do: the camera's frames
//! (rate, latency, drops, outages, the stand-in localization), the odometry
//! (with seeded wheel slip), sonars and bumpers, on a clock of physics steps.
//! The simulated robot's devices share one world behind a lock; the shot
//! experiments (`experiment`) own one per shot and read it directly, in the
//! order the robot loop reads the devices, so both give the same bits.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use field::{Field, Goal, Odometry, Point2, Pose2, Robot, Transform, Vector2, World};
use hardware::{
    Bumpers, CameraFrame, CameraId, HardwareError, OdometrySample, RangeSample, SONAR_COUNT,
    SonarRange, Timestamp,
};
use kinematics::{DiffDrive, Twist};
use messages::{BallSeen, GameEvent, VisionFrame, VisionMode};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::{ArcStart, PlantModel, Sensing, Shot, ShotRun, SimSetup, shot_seed};

use crate::clock::SimClock;
use crate::mouse::{Disturbances, MouseState};
use crate::noise::{opponents_seen, stand_in_fix};
use crate::odometry::WheelOdometry;
use crate::ranges::{bumper_for, sonar_ranges};
use crate::rendered::FrameRenderer;
use crate::script::{Arena, Script, ShotOutcome};
use crate::series::{GAP_SEED, InGame};
use crate::{Pace, SimRobotConfig, SimRobotError};

/// The simulated world of one script: the shot in play, the keeper's odometry,
/// the devices' state. Single-threaded; [`crate::SimRobot`] shares one among its
/// devices.
pub struct SimWorld {
    pub(crate) config: SimRobotConfig,
    pub(crate) setup: Arc<SimSetup>,
    pub(crate) start: ArcStart,
    pub(crate) field: Field,
    pub(crate) to_goal: Transform<World, Goal>,
    pub(crate) to_world: Transform<Goal, World>,
    pub(crate) geometry: DiffDrive,
    pub(crate) shots: Vec<Shot>,
    /// The set index of `shots[0]` (its seeds are that shot's of the set).
    pub(crate) first_index: usize,
    pub(crate) placed: Option<(Point2<World>, Pose2<World>)>,
    /// A series in play: later shots find the keeper where the last left it.
    pub(crate) series: Option<InGame>,
    /// Where the keeper stood at the current shot's kick.
    pub(crate) kicked_from: Pose2<Goal>,
    /// How its body moved then.
    pub(crate) kicked_with: Twist,
    /// Frames delivered since the current shot's kick.
    pub(crate) frames: u32,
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
    /// The odometry, goal frame (see [`WheelOdometry`]).
    pub(crate) odom: WheelOdometry,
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
    /// The last omni frame's scene, for the front camera's frame taken with it.
    pub(crate) front_due: Option<FrontScene>,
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

pub(crate) type Shared = Arc<Mutex<SimWorld>>;

pub(crate) fn lock(w: &Shared) -> MutexGuard<'_, SimWorld> {
    w.lock().unwrap_or_else(PoisonError::into_inner)
}

impl std::fmt::Debug for SimWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimWorld")
            .field("next_shot", &self.next_shot)
            .field("results", &self.results.len())
            .finish_non_exhaustive()
    }
}

impl SimWorld {
    /// A world playing `script` in `arena` on the Scout plant with the
    /// configured dynamics, camera, friction and step (see [`crate::SimRobot::new`]).
    ///
    /// # Errors
    /// A bad setting, named.
    pub fn new(
        config: SimRobotConfig,
        arena: Arena,
        script: Script,
    ) -> Result<Self, SimRobotError> {
        config.validate()?;
        let setup = SimSetup::new(
            &arena.field,
            &arena.footprint,
            PlantModel::scout(config.dynamics)?,
            Sensing::Camera(config.camera.validate()?),
            config.friction_mps2,
            config.dt_s,
        )?;
        Self::with_physics(Arc::new(setup), config, arena.field, arena.start, script)
    }

    /// A world playing `script` on `physics` (any plant and sensing, the
    /// report's kinematic model with perfect sensing too), the keeper starting
    /// each shot at `start`, with `config`'s device models: odometry slip, the
    /// stand-in localization, sonars, kicker, pace, occluder, seeds. The
    /// physics' step is the clock's; `config`'s dynamics, camera, friction and
    /// step are not read (the physics has its own), except the track width of
    /// the odometry's wheels.
    ///
    /// # Errors
    /// A bad setting, named.
    pub fn with_physics(
        physics: Arc<SimSetup>,
        config: SimRobotConfig,
        field: Field,
        start: ArcStart,
        script: Script,
    ) -> Result<Self, SimRobotError> {
        config.validate()?;
        let geometry = DiffDrive::new(config.dynamics.drive.track_width_m)?;
        let dt_ns = (physics.dt_s * 1e9).round() as u64;
        let (shots, first_index, placed, series) = match script {
            Script::Shots(s) => (s, 0, None, None),
            Script::OneShot { shot, index } => (vec![shot], index, None, None),
            Script::Series(s) => {
                let in_game = InGame::new(&s, &physics, config.seed)?;
                (s.shots, s.first_index, None, Some(in_game))
            }
            Script::PlacedBall { ball, keeper } => (Vec::new(), 0, Some((ball, keeper)), None),
        };
        let mut world = Self {
            setup: physics,
            start,
            to_goal: field.world_to_goal(),
            to_world: field.goal_to_world(),
            field,
            geometry,
            shots,
            first_index,
            placed,
            series,
            kicked_from: Pose2::default(),
            kicked_with: Twist::ZERO,
            frames: 0,
            next_shot: 0,
            run: None,
            polled: false,
            events: VecDeque::new(),
            restarts: 0,
            ended: false,
            command: Twist::ZERO,
            commands: 0,
            limp: false,
            odom: WheelOdometry::default(),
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
            renderer: FrameRenderer::new(
                field,
                config.noise_seed,
                config.camera.blind_sector,
                config
                    .camera
                    .front
                    .and_then(|f| pinhole::Pinhole::new(f.calibration).ok()),
            ),
            front_due: None,
            captured_scene: None,
            occluder_at: None,
            spectators: Vec::new(),
            disturbances: Disturbances::default(),
            mouse: None,
            config,
        };
        world.start_next();
        Ok(world)
    }

    /// The same world with its clock starting at `origin` instead of 0 (a
    /// shot that follows frames its keeper saw before, on the keeper's clock).
    #[must_use]
    pub fn starting_at(mut self, origin: Timestamp) -> Self {
        self.clock = Arc::new(SimClock::starting_at(origin, self.clock.dt_ns()));
        self
    }

    /// Simulated time: the clock's origin plus physics steps × the step.
    #[must_use]
    pub fn now(&self) -> Timestamp {
        self.clock.now_ts()
    }

    /// Finished shots so far, in order.
    #[must_use]
    pub fn results(&self) -> &[ShotOutcome] {
        &self.results
    }

    /// The truth now, goal frame: the keeper's body and the ball's centre
    /// (`None` between shots). For judging a scenario, never for the keeper.
    #[must_use]
    pub fn truth(&self) -> Option<(Pose2<Goal>, Point2<Goal>)> {
        self.run
            .as_ref()
            .map(|(_, run)| (run.plant().pose, run.ball().position))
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
        // A body that moves on through a series' kicks keeps its command too.
        if !self
            .series
            .as_ref()
            .is_some_and(|g| g.carry_motion && g.keeper.is_some())
        {
            self.command = Twist::ZERO;
        }
        if let Some((ball, keeper)) = self.placed.take() {
            let start = self.to_goal.pose(keeper);
            let ball = self.to_goal.point(ball);
            self.occluder_at = self.occluder_for(ball);
            let run =
                ShotRun::placed_ball(&self.setup, ball, start, shot_seed(self.config.seed, 0));
            // No shot of a set: the robot's own stream, `noise_seed` itself.
            self.noise = ChaCha8Rng::seed_from_u64(self.config.noise_seed);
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
        let index = self.first_index + self.next_shot;
        let seed = shot_seed(self.config.seed, index as u64);
        self.occluder_at = self.occluder_for(shot.start);
        // In a series every shot but the first finds the keeper where the last
        // run left it, after the gap (the ball lying at the kick point, or
        // rolling there first).
        let carried = self.series.as_mut().and_then(|g| g.keeper.map(|k| (g, k)));
        if let Some((g, keeper)) = carried {
            let twist = g.keeper_twist;
            if let Some(ball) = g.begin_gap(shot.start) {
                let gap = ShotRun::placed_ball(&self.setup, ball, keeper, seed ^ GAP_SEED)
                    .with_keeper_twist(twist);
                self.run = Some((index, gap));
                return;
            }
            self.next_shot += 1;
            self.noise = ChaCha8Rng::seed_from_u64(shot_seed(self.config.noise_seed, index as u64));
            let run = ShotRun::new(&self.setup, &shot, keeper, seed).with_keeper_twist(twist);
            self.kick(index, run, keeper);
            return;
        }
        self.next_shot += 1;
        let start = self.start.for_shot(&shot);
        let run = ShotRun::new(&self.setup, &shot, start, seed);
        // Its own noise stream (odometry slip, stand-in localization,
        // opponents), so a shot gives the same draws alone as in its set.
        self.noise = ChaCha8Rng::seed_from_u64(shot_seed(self.config.noise_seed, index as u64));
        self.begin(index, run, start);
    }

    /// Shot `index` (or the placed ball) is kicked with the keeper at `start`.
    fn kick(&mut self, index: usize, run: ShotRun, start: Pose2<Goal>) {
        self.kicked_with = run.plant().twist;
        self.run = Some((index, run));
        self.kicked_from = start;
        self.frames = 0;
    }

    /// Shot `index` of the set (or the placed ball, 0) begins with the keeper
    /// at `start`.
    fn begin(&mut self, index: usize, run: ShotRun, start: Pose2<Goal>) {
        // The robot is placed and its odometry defined at its placement.
        self.odom = WheelOdometry::placed(start);
        self.bumpers = Bumpers::default();
        self.kick(index, run, start);
        self.restarts += 1;
        self.events.push_back(GameEvent::Restart {
            placed_at: self.to_world.pose(start),
            number: self.restarts,
        });
        // The shot is in play at once: the simulated referee says START.
        self.events.push_back(GameEvent::Start);
    }

    /// The next game event (the referee's); starts the next shot once the last
    /// one is over.
    pub fn poll_event(&mut self) -> Option<GameEvent> {
        if self.events.is_empty() && self.run.is_none() {
            self.start_next();
        }
        self.events.pop_front()
    }

    /// Steps the physics until a frame is delivered, at most `timeout` of
    /// simulated time: the camera paces the loop.
    ///
    /// # Errors
    /// [`HardwareError::Timeout`] between shots (play stopped) or when no frame
    /// came in time; [`HardwareError::Disconnected`] while the camera is down.
    pub fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        let dt = self.setup.dt_s;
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
                    self.frames += 1;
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
        if self.renderer.has_front() {
            self.front_due = Some(FrontScene {
                sequence: frame.sequence,
                captured_at: frame.captured_at,
                robot,
                robots: robots.clone(),
                ball: ball_then,
            });
        }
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
        // Drawn per measurement, as the camera's own noise is.
        let ghost = self.series.as_mut().and_then(InGame::ghost);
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
        // The camera the last cycle asked for: the front camera's measurement
        // (no velocity) in `front` mode, else the omni camera's.
        let seen = match (mode, ghost) {
            (VisionMode::Front, _) => m.front.map(|p| (p, None)),
            (VisionMode::Up | VisionMode::SelfLocalization, Some(ghost)) => Some((ghost, None)),
            (VisionMode::Up | VisionMode::SelfLocalization, None) => {
                m.position.map(|p| (p, m.velocity))
            }
        };
        let ball = seen.filter(|(p, _)| !hidden(*p)).map(|(p, v)| BallSeen {
            position: to_robot.point(p),
            velocity_mps: v.map(|v| to_robot.vector(v)),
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
    /// ([`WheelOdometry::advance`]).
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
        if let Some((p, v)) = self.series.as_mut().and_then(InGame::roll_step) {
            run.carry_ball(p, v);
        }
        let gap_over = self.series.as_mut().is_some_and(InGame::gap_stepped);
        if (result.is_some() || gap_over)
            && let Some(g) = self.series.as_mut()
        {
            g.keeper_left(run.plant().pose, run.plant().twist);
            if result.is_some() {
                g.ball_end = Some(run.ball().position);
            }
        }
        if gap_over {
            self.run = None;
        } else if let Some(result) = result {
            let index = *index;
            if let Some(shot) = index
                .checked_sub(self.first_index)
                .and_then(|i| self.shots.get(i))
                .copied()
            {
                self.results.push(ShotOutcome {
                    index,
                    shot,
                    result,
                    kicked_from: self.kicked_from,
                    kicked_with: self.kicked_with,
                    frames: self.frames,
                });
            }
            self.run = None;
        }
    }

    /// The odometry reading now: its pose and wheel speeds. The odometry is
    /// defined on the world frame at each placement and reset, and drifts
    /// from it with the slip and the pushes its wheels do not see.
    #[must_use]
    pub fn odometry(&self) -> OdometrySample {
        OdometrySample {
            pose: Odometry::aligned(self.to_world.pose(self.odom.pose)),
            wheels: self.odom.wheels,
            measured_at: self.now(),
        }
    }

    /// Defines the odometry on the world frame, the robot at `pose`.
    ///
    /// # Errors
    /// A non-finite pose.
    pub fn set_odometry(&mut self, pose: Pose2<World>) -> Result<(), HardwareError> {
        if !pose.is_finite() {
            return Err(HardwareError::NonFinite {
                quantity: "odometry pose",
                value: f64::NAN,
            });
        }
        self.odom.pose = self.to_goal.pose(pose);
        Ok(())
    }

    /// Holds `velocity` (u, ω) from the next physics step on, as the base
    /// does: the plant sees exactly this command (it saturates the wheels
    /// itself).
    ///
    /// # Errors
    /// A non-finite command (not applied).
    pub fn command(&mut self, velocity: Twist) -> Result<(), HardwareError> {
        let v = velocity.validate()?;
        self.command = v;
        self.limp = false;
        self.commands += 1;
        Ok(())
    }

    /// Sonars to the field boundary; bumpers: every switch pressed since the
    /// last read (then released).
    pub fn ranges(&mut self) -> RangeSample {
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

/// The scene of an omni frame, world frame, that the front camera's frame
/// is taken of (one trigger for both cameras, as `sim::FrontCameraConfig` has it).
pub(crate) struct FrontScene {
    sequence: u64,
    captured_at: Timestamp,
    robot: Pose2<World>,
    robots: Vec<Point2<World>>,
    ball: Point2<World>,
}

impl SimWorld {
    /// The front camera's frame taken with the last omni frame delivered
    /// (same capture time and counter): the true scene then, through
    /// `sim.camera.front`'s pinhole. Each omni frame gives one front frame.
    ///
    /// # Errors
    /// [`HardwareError::Timeout`] when no omni frame has come since the last
    /// front frame (or there is no front camera);
    /// [`HardwareError::Disconnected`] when the scene cannot be rendered.
    pub(crate) fn next_front_frame(&mut self) -> Result<CameraFrame, HardwareError> {
        let due = self.front_due.take().ok_or(HardwareError::Timeout {
            operation: "simulated front frame (taken with the omni camera's)",
            after: Duration::ZERO,
        })?;
        let image = self
            .renderer
            .render_front(due.robot, due.robots, Some(due.ball))
            .ok_or(HardwareError::Disconnected {
                reason: "simulated front camera: the scene cannot be rendered".into(),
            })?;
        Ok(CameraFrame {
            camera: CameraId::Front,
            image: Arc::new(image),
            captured_at: due.captured_at,
            sequence: due.sequence,
        })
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
