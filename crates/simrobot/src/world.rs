//! The shared world: the current shot, the keeper's odometry, the devices' state.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use field::{Field, Goal, Point2, Pose2, Robot, Transform, World};
use hardware::{
    Bumpers, CameraFrame, CameraId, HardwareError, RangeSample, SONAR_COUNT, SonarRange, Timestamp,
    sonar_bearing_rad,
};
use kinematics::{DiffDrive, Twist, WheelSpeeds, integrate_exact};
use messages::{BallSeen, GameEvent, LocalizationReport, VisionFrame, VisionMode};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use sim::{ArcStart, BodyShape, PlantModel, Sensing, Shot, ShotResult, ShotRun, SimSetup};

use crate::devices::{SimBase, SimCamera, SimClock, SimKicker, SimReferee, SimVision};
use crate::rendered::FrameRenderer;
use crate::{Pace, SimRobotConfig, SimRobotError};

/// What the world plays.
#[derive(Clone, Debug, PartialEq)]
pub enum Script {
    /// These shots, one after the other; each starts with the keeper placed at
    /// the arena's start for it, as an experiment's shot does.
    Shots(Vec<Shot>),
    /// A ball lying still at `ball`, the keeper placed at `keeper`; never ends.
    PlacedBall {
        /// Ball centre, world frame.
        ball: Point2<World>,
        /// The keeper's start, world frame.
        keeper: Pose2<World>,
    },
}

/// One finished shot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotOutcome {
    /// Index of the shot in the script.
    pub index: usize,
    /// The shot.
    pub shot: Shot,
    /// How it ended.
    pub result: ShotResult,
}

/// The keeper as the simulated world needs it: the field it plays on, its
/// footprint, and where each shot finds it. The goalkeeper program derives it
/// from the keeper's configuration (`experiment::scout_footprint`,
/// `experiment::arc_start`), as an experiment over the same shots does.
#[derive(Clone, Debug, PartialEq)]
pub struct Arena {
    /// The field.
    pub field: Field,
    /// The keeper's footprint, for contact.
    pub footprint: BodyShape,
    /// Where each shot finds the keeper.
    pub start: ArcStart,
}

pub(crate) struct State {
    pub(crate) config: SimRobotConfig,
    setup: SimSetup,
    start: ArcStart,
    pub(crate) field: Field,
    to_goal: Transform<World, Goal>,
    to_world: Transform<Goal, World>,
    pub(crate) geometry: DiffDrive,
    shots: Vec<Shot>,
    placed: Option<(Point2<World>, Pose2<World>)>,
    next_shot: usize,
    run: Option<(usize, ShotRun)>,
    /// The current step's sensor poll is done (a frame was delivered at it).
    polled: bool,
    events: VecDeque<GameEvent>,
    restarts: u64,
    ended: bool,
    pub(crate) command: Twist,
    pub(crate) commands: u64,
    pub(crate) limp: bool,
    /// Odometry pose, goal frame (see [`State::step_physics`]).
    odom: Pose2<Goal>,
    odom_wheels: WheelSpeeds,
    noise: ChaCha8Rng,
    pub(crate) clock: Arc<SimClock>,
    sequence: u64,
    drop_frames: u32,
    drop_from: Timestamp,
    pub(crate) vision_failed: bool,
    outage: Option<(Timestamp, Timestamp)>,
    results: Vec<ShotOutcome>,
    bumpers: Bumpers,
    pub(crate) last_kick: Option<Timestamp>,
    pub(crate) kicks: u32,
    wall_epoch: Instant,
    /// Renders omni frames for the [`SimCamera`](crate::SimCamera).
    renderer: FrameRenderer,
    /// Keeper pose and ball centre when the last delivered frame was captured.
    captured_scene: Option<(Pose2<Goal>, Point2<Goal>)>,
}

pub(crate) type Shared = Arc<Mutex<State>>;

pub(crate) fn lock(w: &Shared) -> MutexGuard<'_, State> {
    w.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The simulated robot and its world; hands out the devices.
#[derive(Clone)]
pub struct SimRobot {
    world: Shared,
}

impl std::fmt::Debug for SimRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimRobot").finish_non_exhaustive()
    }
}

impl SimRobot {
    /// A world playing `script` in `arena`.
    ///
    /// The physics is `sim::SimSetup::new`'s for the Scout plant with the
    /// configured dynamics, camera, friction and step, and the per-shot seeds
    /// are `sim::shot_seed`'s: an experiment over the same shots with the same
    /// settings sees the same physics.
    ///
    /// # Errors
    /// A bad setting, named.
    pub fn new(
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
        let mut world = State {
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
            odom: Pose2::default(),
            odom_wheels: WheelSpeeds::ZERO,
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
            captured_scene: None,
            renderer: FrameRenderer::new(field, config.noise_seed),
            config,
        };
        world.start_next();
        Ok(Self {
            world: Arc::new(Mutex::new(world)),
        })
    }

    /// The drive base and range sensors.
    #[must_use]
    pub fn base(&self) -> SimBase {
        SimBase::new(Arc::clone(&self.world))
    }

    /// The ball camera with the stand-in localization.
    #[must_use]
    pub fn vision(&self) -> SimVision {
        SimVision::new(Arc::clone(&self.world))
    }

    /// The omni camera: rendered frames of the true scene, for real vision
    /// (`omnipercept::OmniVision`) instead of [`Self::vision`]'s direct measurements.
    #[must_use]
    pub fn camera(&self) -> SimCamera {
        SimCamera::new(Arc::clone(&self.world))
    }

    /// The kicker.
    #[must_use]
    pub fn kicker(&self) -> SimKicker {
        SimKicker::new(Arc::clone(&self.world))
    }

    /// The game's events.
    #[must_use]
    pub fn referee(&self) -> SimReferee {
        SimReferee::new(Arc::clone(&self.world))
    }

    /// Simulated time.
    #[must_use]
    pub fn clock(&self) -> Arc<SimClock> {
        Arc::clone(&lock(&self.world).clock)
    }

    /// Finished shots so far, in order.
    #[must_use]
    pub fn results(&self) -> Vec<ShotOutcome> {
        lock(&self.world).results.clone()
    }

    /// Number of shots in the script.
    #[must_use]
    pub fn shot_count(&self) -> usize {
        lock(&self.world).shots.len()
    }

    /// The keeper's true pose, world frame (`None` between shots).
    #[must_use]
    pub fn true_pose(&self) -> Option<Pose2<World>> {
        let w = lock(&self.world);
        w.run.as_ref().map(|(_, r)| w.to_world.pose(r.plant().pose))
    }

    /// The motion command the base holds now.
    #[must_use]
    pub fn command(&self) -> Twist {
        lock(&self.world).command
    }

    /// Motion commands received so far.
    #[must_use]
    pub fn commands_received(&self) -> u64 {
        lock(&self.world).commands
    }

    /// Kicks fired so far.
    #[must_use]
    pub fn kicks(&self) -> u32 {
        lock(&self.world).kicks
    }

    /// Lifts the keeper and puts it down at `pose` (world frame) without telling
    /// its odometry: the report's kidnapping.
    pub fn kidnap(&self, pose: Pose2<World>) {
        let mut w = lock(&self.world);
        let goal_pose = w.to_goal.pose(pose);
        let State { run, setup, .. } = &mut *w;
        if let Some((_, r)) = run {
            r.teleport_keeper(goal_pose, setup);
        }
    }

    /// The first `n` frames from simulated time `from` on are lost (never delivered).
    pub fn drop_frames(&self, from: Timestamp, n: u32) {
        let mut w = lock(&self.world);
        w.drop_from = from;
        w.drop_frames = n;
    }

    /// Schedules a camera outage over `[from, to)` of simulated time.
    pub fn vision_outage(&self, from: Timestamp, to: Timestamp) {
        lock(&self.world).outage = Some((from, to));
    }

    /// Breaks (or repairs) the camera: while broken, no frame is delivered and
    /// `next_frame` fails after its timeout.
    pub fn set_vision_failed(&self, failed: bool) {
        lock(&self.world).vision_failed = failed;
    }
}

fn gauss(rng: &mut ChaCha8Rng, sd: f64) -> f64 {
    Normal::new(0.0, sd).map_or(0.0, |n| n.sample(rng))
}

impl State {
    pub(crate) fn now(&self) -> Timestamp {
        self.clock.now_ts()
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
            let run = ShotRun::placed_ball(
                &self.setup,
                self.to_goal.point(ball),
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
        self.odom = start;
        self.odom_wheels = WheelSpeeds::ZERO;
        self.bumpers = Bumpers::default();
        self.run = Some((index, run));
        self.restarts += 1;
        self.events.push_back(GameEvent::Restart {
            placed_at: self.to_world.pose(start),
            number: self.restarts,
        });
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
        let image =
            self.renderer
                .render(robot, Some(ball_then))
                .ok_or(HardwareError::Disconnected {
                    reason: "simulated omni camera: the scene cannot be rendered".into(),
                })?;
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
        let ball = m.position.map(|p| BallSeen {
            position: to_robot.point(p),
            velocity_mps: m.velocity.map(|v| to_robot.vector(v)),
        });
        let localization = (mode == VisionMode::SelfLocalization
            && self.config.localization.enabled)
            .then(|| self.stand_in_fix(truth));
        let now = self.now().since_epoch();
        let age = Duration::from_secs_f64((m.delivered_s - m.captured_s).max(0.0));
        Some(VisionFrame {
            sequence: self.sequence,
            captured_at: Timestamp::from_duration(now.saturating_sub(age)),
            mode,
            ball,
            localization,
        })
    }

    /// The stand-in self-localization: the true pose with seeded noise, or a failure.
    fn stand_in_fix(&mut self, truth: Pose2<Goal>) -> LocalizationReport {
        let l = self.config.localization;
        let u: f64 = rand::RngExt::random_range(&mut self.noise, 0.0..1.0);
        if u < l.failure_probability {
            return LocalizationReport::Failed;
        }
        let p = self.to_world.pose(truth);
        let dx = gauss(&mut self.noise, l.position_sd_m);
        let dy = gauss(&mut self.noise, l.position_sd_m);
        let dh = gauss(&mut self.noise, l.heading_sd_rad);
        LocalizationReport::Pose(Pose2::from_xy_heading(
            p.position.x + dx,
            p.position.y + dy,
            p.heading() + dh,
        ))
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

    /// One physics step with the held command. The odometry integrates the
    /// body's actual motion with each wheel's travel off by a seeded slip
    /// fraction; with no slip it is integrated exactly like the body itself, so
    /// it stays bit-equal to the true pose.
    fn step_physics(&mut self) {
        let Some((index, run)) = self.run.as_mut() else {
            return;
        };
        let setup = &self.setup;
        let command = if self.limp { Twist::ZERO } else { self.command };
        let before = run.plant().pose;
        let result = run.step(setup, command);
        if let Some(p) = run.bump() {
            // Latched until the next read: a 10 ms touch between two frames is felt.
            self.bumpers.pressed |= bumper_for(before, p).pressed;
        }
        let moved = run.plant().twist;
        let slip = self.config.odometry_slip_sd;
        let measured = if slip > 0.0 {
            let w = self
                .geometry
                .wheel_speeds(moved)
                .unwrap_or(WheelSpeeds::ZERO);
            let noisy = WheelSpeeds {
                left_mps: w.left_mps * (1.0 + gauss(&mut self.noise, slip)),
                right_mps: w.right_mps * (1.0 + gauss(&mut self.noise, slip)),
            };
            self.geometry.twist(noisy).unwrap_or(Twist::ZERO)
        } else {
            moved
        };
        self.odom_wheels = self
            .geometry
            .wheel_speeds(measured)
            .unwrap_or(WheelSpeeds::ZERO);
        self.odom = integrate_exact(self.odom, measured, setup.dt_s);
        self.clock.advance();
        self.polled = false;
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
        (self.to_world.pose(self.odom), self.odom_wheels)
    }

    pub(crate) fn set_odometry(&mut self, pose: Pose2<World>) {
        self.odom = self.to_goal.pose(pose);
    }

    /// Sonars: range from each sonar face along its axis to the field boundary;
    /// bumpers: every switch pressed since the last read (then released).
    pub(crate) fn ranges(&mut self) -> RangeSample {
        let mut sonars = [SonarRange::NoEcho; SONAR_COUNT];
        if let Some((_, run)) = &self.run {
            let pose = self.to_world.pose(run.plant().pose);
            let (hx, hy) = (self.field.half_length_m(), self.field.half_width_m());
            let r0 = self.config.sonar_ring_radius_m;
            for (i, s) in sonars.iter_mut().enumerate() {
                let a = pose.heading() + sonar_bearing_rad(i);
                let (c, d) = (a.cos(), a.sin());
                let (x, y) = (pose.position.x, pose.position.y);
                let tx = if c > 1e-12 {
                    (hx - x) / c
                } else if c < -1e-12 {
                    (-hx - x) / c
                } else {
                    f64::INFINITY
                };
                let ty = if d > 1e-12 {
                    (hy - y) / d
                } else if d < -1e-12 {
                    (-hy - y) / d
                } else {
                    f64::INFINITY
                };
                let range = tx.min(ty) - r0;
                if range.is_finite() && range <= self.config.sonar_max_range_m {
                    *s = SonarRange::Echo(range.max(0.0));
                }
            }
        }
        RangeSample {
            sonars,
            bumpers: std::mem::take(&mut self.bumpers),
            measured_at: self.now(),
        }
    }
}

/// Eight bumper switches around the body, switch 0 at the front, counter-clockwise.
fn bumper_for(keeper: Pose2<Goal>, contact: Point2<Goal>) -> Bumpers {
    let rel = contact - keeper.position;
    let bearing = field::normalize_angle(rel.angle() - keeper.heading());
    let sector = (bearing.rem_euclid(std::f64::consts::TAU) / (std::f64::consts::TAU / 8.0)).round()
        as u32
        % 8;
    Bumpers {
        pressed: 1 << sector,
    }
}
