//! The top-level keeper: one [`Goalkeeper::step`] per cycle, from raw input to
//! motion, kicker and vision commands plus a trace. Allocation-free.
//!
//! A cycle runs in stages, each in its own module:
//! 1. the ball [`crate::tracker`] (skipped by [`Goalkeeper::step_world`]);
//! 2. the view: keeper and ball in the goal frame, predicted over the look-ahead;
//! 3. the [`crate::predicates`];
//! 4. the machine's decision and what a switch resets ([`crate::switching`]);
//! 5. the primitive task's choice and control ([`crate::tasks`]).

use field::{Goal, Pose2, Transform, World};
use kinematics::{Twist, integrate_exact};
use messages::{
    BallDetection, BallEstimate, BallSource, CycleInput, CycleOutput, InputFault, KickCommand,
    PoseSource, PredicateSet, Task, TeamBall, Trace, TrackStatus, VisionMode,
};

use crate::BehaviourError;
use crate::beliefs::WorldSnapshot;
use crate::config::GoalkeeperConfig;
use crate::laws::Laws;
use crate::predicates::{self, BallView, PredicateInputs};
use crate::switching::Switching;
use crate::tasks::{self, TaskContext, TaskInputs, TaskOutput};
use crate::tracker::{
    BallTracker, FUTURE_TOLERANCE_S, KalmanTracker, MAX_DETECTION_AGE_S, ReportTracker,
};

/// The cycle period assumed until two cycles have been seen, s (5 Hz, the report's camera).
const INITIAL_CYCLE_S: f64 = 0.2;
/// Bounds on the measured cycle period, s (a stall is not a period).
const MIN_CYCLE_S: f64 = 0.005;
const MAX_CYCLE_S: f64 = 0.5;

/// The goalkeeper.
#[derive(Clone, Debug)]
pub struct Goalkeeper {
    config: GoalkeeperConfig,
    tracker: BallTracker,
    laws: Laws,
    to_goal: Transform<World, Goal>,
    to_world: Transform<Goal, World>,
    switching: Switching,
    task: Task,
    predicates: PredicateSet,
    last_twist: Twist,
    last_time_s: Option<f64>,
    ball_seen_once: bool,
    /// Since when the tracker has held an unconfirmed ball without a break, s.
    tentative_since_s: Option<f64>,
    /// Capture time of the last team ball fed to the tracker, s.
    team_ball_used_s: Option<f64>,
    /// The time between the last two cycles, s: how long a command is held.
    cycle_s: f64,
    /// The vision mode asked for in the last cycle.
    last_vision: VisionMode,
}

/// Stage 2: what the keeper acts on this cycle, goal frame.
struct View {
    keeper: Pose2<Goal>,
    keeper_twist: Twist,
    ball: Option<BallView>,
}

impl GoalkeeperConfig {
    /// Checks every parameter, naming the first bad one: every control law
    /// and both trackers (built once here and dropped; the kind not chosen
    /// too, so that switching `tracker.kind` cannot reveal a bad value), then
    /// the plain parameters and the rules between tables (the laws first: a
    /// rule about `arc.radius_m` must not hide that radius's own bound).
    /// (Defined here, with what it builds, so the configuration does not
    /// depend on the laws built from it.)
    pub fn validate(self) -> Result<Self, BehaviourError> {
        Laws::new(&self)?;
        ReportTracker::new(self.tracker.report)?;
        KalmanTracker::new(self.tracker.kalman)?;
        self.check_parameters()
    }
}

impl Goalkeeper {
    /// Validates the configuration and builds the keeper in its initial state
    /// (FollowBall, GO_CENTER), validated as [`GoalkeeperConfig::validate`].
    pub fn new(config: GoalkeeperConfig) -> Result<Self, BehaviourError> {
        let config = config.validate()?;
        Ok(Self {
            tracker: BallTracker::new(&config.tracker)?,
            laws: Laws::new(&config)?,
            to_goal: config.field.world_to_goal(),
            to_world: config.field.goal_to_world(),
            switching: Switching::new(&config),
            task: Task::GoCenter,
            predicates: PredicateSet::EMPTY,
            last_twist: Twist::ZERO,
            last_time_s: None,
            ball_seen_once: false,
            tentative_since_s: None,
            team_ball_used_s: None,
            cycle_s: INITIAL_CYCLE_S,
            last_vision: VisionMode::Up,
            config,
        })
    }

    /// Parses a TOML configuration (see [`GoalkeeperConfig::from_toml_str`]) and builds the keeper.
    pub fn from_toml_str(text: &str) -> Result<Self, BehaviourError> {
        Self::new(GoalkeeperConfig::from_toml_str(text)?)
    }

    /// The configuration in use.
    #[must_use]
    pub const fn config(&self) -> &GoalkeeperConfig {
        &self.config
    }

    /// The current behaviour.
    #[must_use]
    pub const fn behaviour(&self) -> messages::Behaviour {
        self.switching.behaviour
    }

    /// The current primitive task.
    #[must_use]
    pub const fn task(&self) -> Task {
        self.task
    }

    /// One cycle from raw input: the tracker, then [`Self::step_world`]'s work.
    pub fn step(&mut self, input: &CycleInput<'_>) -> CycleOutput {
        let (time_s, mut fault) = self.check_time(input.time_s);
        if input.ball.is_some_and(|d| {
            !d.position.is_finite() || d.velocity_mps.is_some_and(|v| !v.is_finite())
        }) {
            fault = Some(InputFault::NonFiniteDetection);
        }
        let (detection, source) = match input.ball {
            Some(d) => (Some(d), BallSource::Own),
            None => match self.team_detection(time_s, input.team_balls) {
                Some((d, robot)) => (Some(d), BallSource::Team { robot }),
                None => (None, BallSource::None),
            },
        };
        // Without latency compensation (or capture times) every frame is taken
        // as seen now (the report's keeper); with it, the tracker works on the
        // capture times.
        let imp = self.config.improvements;
        let detection = detection.map(|d| {
            if imp.latency_compensation && imp.capture_times {
                d
            } else {
                BallDetection {
                    captured_s: time_s,
                    ..d
                }
            }
        });
        if fault.is_none()
            && detection.is_some_and(|d| {
                let age_s = time_s - d.captured_s;
                !(age_s.is_finite() && (-FUTURE_TOLERANCE_S..=MAX_DETECTION_AGE_S).contains(&age_s))
            })
        {
            fault = Some(InputFault::DetectionTime);
        }
        // The camera sits on the keeper: its pose is the observer.
        let observer = Some(input.keeper.pose.position);
        let ball = self.tracker.update(time_s, detection, observer);
        let world = WorldSnapshot {
            time_s,
            keeper: input.keeper,
            keeper_twist: input.keeper_twist,
            floor_still: input.floor_still,
            ball,
            localization: input.localization,
            teammates: input.teammates,
            opponents: input.opponents,
            // A non-finite sector is no sector.
            free_sector: input
                .free_sector
                .filter(|f| f.direction.is_finite() && f.direction.norm() > 0.0),
        };
        let mut out = self.behave(&world, fault);
        out.trace.ball_source = source;
        out
    }

    /// The team ball, when the keeper has no detection of its own: the
    /// freshest teammate ball whose age and spread pass the gates, as a
    /// detection captured `age_s` ago — only if newer than the last one used
    /// (a teammate's sighting is fed to the tracker once).
    fn team_detection(&mut self, time_s: f64, team: &[TeamBall]) -> Option<(BallDetection, u8)> {
        let imp = self.config.improvements;
        if !imp.team_ball {
            return None;
        }
        let best = team
            .iter()
            .filter(|b| {
                b.position.is_finite()
                    && b.age_s.is_finite()
                    && (0.0..=imp.team_ball_max_age_s).contains(&b.age_s)
                    && b.spread_m
                        .is_some_and(|s| s.is_finite() && s <= imp.team_ball_max_spread_m)
            })
            .min_by(|a, b| a.age_s.total_cmp(&b.age_s))?;
        let captured_s = time_s - best.age_s;
        if self
            .team_ball_used_s
            .is_some_and(|t| captured_s <= t + 1e-9)
        {
            return None;
        }
        self.team_ball_used_s = Some(captured_s);
        Some((
            BallDetection {
                position: best.position,
                velocity_mps: None,
                captured_s,
            },
            best.robot,
        ))
    }

    /// One cycle from beliefs: predicates, machine, task and control law, with
    /// the ball estimated elsewhere (the keeper's own tracker is not run).
    pub fn step_world(&mut self, world: &WorldSnapshot<'_>) -> CycleOutput {
        let (time_s, fault) = self.check_time(world.time_s);
        self.behave(&WorldSnapshot { time_s, ..*world }, fault)
    }

    /// The cycle time to use: a non-finite or backwards time is replaced by the last one.
    fn check_time(&mut self, time_s: f64) -> (f64, Option<InputFault>) {
        let checked = match (time_s.is_finite(), self.last_time_s) {
            (false, last) => (last.unwrap_or(0.0), Some(InputFault::NonFiniteTime)),
            (true, Some(last)) if time_s < last => (last, Some(InputFault::TimeWentBack)),
            (true, _) => (time_s, None),
        };
        if let Some(last) = self.last_time_s
            && checked.0 > last
        {
            self.cycle_s = (checked.0 - last).clamp(MIN_CYCLE_S, MAX_CYCLE_S);
        }
        self.last_time_s = Some(checked.0);
        checked
    }

    /// Stage 2: keeper and ball in the goal frame, both predicted `lookahead_s`
    /// past now when latency compensation is on (the tracker has already
    /// brought the ball from its capture time to now).
    fn view(&self, input: &WorldSnapshot<'_>) -> View {
        let keeper_twist = input
            .keeper_twist
            .filter(|t| t.validate().is_ok())
            .unwrap_or(self.last_twist);
        let imp = self.config.improvements;
        let lookahead_s = if imp.latency_compensation {
            imp.lookahead_s
        } else {
            0.0
        };
        let keeper = integrate_exact(
            self.to_goal.pose(input.keeper.pose),
            keeper_twist,
            lookahead_s,
        );
        let estimate = input.ball;
        let ball = estimate
            .is_valid()
            .then(|| self.ball_view(&estimate, lookahead_s));
        View {
            keeper,
            keeper_twist,
            ball,
        }
    }

    /// `estimate` in the goal frame, predicted `lookahead_s` past now.
    fn ball_view(&self, estimate: &BallEstimate, lookahead_s: f64) -> BallView {
        let friction = self.tracker.friction_mps2();
        BallView {
            position: self
                .to_goal
                .point(estimate.predicted_position(lookahead_s, friction)),
            velocity: estimate.velocity.map(|v| {
                (
                    self.to_goal.vector(v.velocity_mps),
                    v.std_mps.unwrap_or(0.0),
                )
            }),
            position_std_m: estimate.position_std_m.unwrap_or(0.0),
        }
    }

    /// A tentative pair that is already a shot on target, for `tentative_shots`.
    fn tentative_shot(&self, estimate: &BallEstimate) -> Option<BallView> {
        let imp = self.config.improvements;
        if !(imp.tentative_shots && imp.planned_intercept)
            || estimate.status != TrackStatus::Tentative
            || estimate.velocity.is_none()
        {
            return None;
        }
        let lookahead_s = if imp.latency_compensation {
            imp.lookahead_s
        } else {
            0.0
        };
        let view = self.ball_view(estimate, lookahead_s);
        let mouth = self.config.field.config().goal.width_m;
        predicates::ball_moving_towards_goal(Some(&view), &self.config.predicates, mouth, false)
            .then_some(view)
    }

    fn behave(&mut self, input: &WorldSnapshot<'_>, mut fault: Option<InputFault>) -> CycleOutput {
        let time_s = input.time_s;
        let estimate = input.ball;
        if estimate.is_valid() {
            self.ball_seen_once = true;
        }
        if !input.keeper.pose.is_finite() {
            return self.stop(time_s, estimate, InputFault::NonFinitePose);
        }
        let View {
            keeper,
            keeper_twist,
            ball,
        } = self.view(input);
        let inputs = PredicateInputs {
            ball,
            estimate,
            keeper,
            keeper_twist,
            floor_still: input.floor_still,
            success: self.switching.success,
            localize_count: self.switching.localize_count,
            pose_suspect: input.keeper.suspect,
            pose_age_s: (input.keeper.source != PoseSource::Truth).then_some(input.keeper.age_s),
            pose_lost: input.keeper.source == PoseSource::Lost,
            mouth_width_m: self.config.field.config().goal.width_m,
            kicker_mount_rad: self.config.kicker.mount_rad(),
        };
        self.predicates = predicates::evaluate(&self.config.predicates, &inputs, self.predicates);
        let (decision, held) = self
            .switching
            .decide(&self.config, self.predicates, keeper, time_s);
        let t = &self.config.tasks;
        let task = tasks::select(
            self.switching.behaviour,
            TaskInputs {
                ball_seen_once: self.ball_seen_once,
                ball_usable: estimate.is_valid() && estimate.age_s <= t.find_ball_after_s,
                ball_close: t.block
                    && ball
                        .is_some_and(|b| b.position.distance(keeper.position) < t.block_distance_m),
            },
        );
        self.task = task;
        let context = TaskContext {
            config: &self.config,
            laws: &self.laws,
            to_goal: &self.to_goal,
            world: input,
            keeper,
            keeper_twist,
            ball,
            predicates: decision.predicates,
            friction_mps2: self.tracker.friction_mps2(),
            entry_line_y_m: self.switching.entry_line_y_m,
            localize_since_s: self.switching.localize_since_s,
            cycle_s: self.cycle_s,
        };
        // Not turning away from a ball about to be confirmed (improvement):
        // at the start, and after the last ball was lost.
        self.tentative_since_s = (estimate.status == TrackStatus::Tentative)
            .then(|| self.tentative_since_s.unwrap_or(time_s));
        let imp = self.config.improvements;
        let hold = imp.hold_for_tentative
            && matches!(task, Task::GoCenter | Task::Wait4Ball)
            && self
                .tentative_since_s
                .is_some_and(|t0| time_s - t0 <= imp.hold_max_s);
        // Held for a tentative ball that is already a shot: meet it (improvement).
        let tentative_shot = if hold && !held {
            self.tentative_shot(&estimate)
        } else {
            None
        };
        let out = match tasks::run(task, &context) {
            Ok(_) if tentative_shot.is_some() => tentative_shot
                .and_then(|b| tasks::planned_meeting_output(&context, b))
                .unwrap_or(TaskOutput::STILL),
            // A held switch stands still, but what the task achieved counts.
            Ok(o) if held || hold => TaskOutput {
                success: o.success,
                ..TaskOutput::STILL
            },
            Ok(o) => o,
            Err(_) => {
                fault = Some(InputFault::ControlLaw);
                TaskOutput::STILL
            }
        };
        if out.success {
            self.switching.success = true;
        }
        self.switching.end_cycle();
        self.last_twist = out.twist;
        let vision = self.vision_mode(task, ball, keeper, &estimate);
        self.last_vision = vision;
        CycleOutput {
            twist: out.twist,
            kick: out.kick,
            vision,
            pose_correction: out.correction,
            trace: Trace {
                time_s,
                behaviour: self.switching.behaviour,
                task,
                predicates: decision.predicates,
                last_switch: self.switching.last_switch,
                switches_this_cycle: decision.switches,
                switch_pending: self.switching.pending.map(|(to, _)| to),
                ball: estimate,
                target: out.target.map(|p| self.to_world.point(p)),
                fault,
                ball_source: BallSource::None,
            },
        }
    }

    /// The camera for the next frame: the front camera in BLOCK and KICK_BALL
    /// while the ball is in its view (where the kicker hides it from the omni
    /// camera), and while the ball is not known (GO_CENTER, FIND_BALL,
    /// WAIT4BALL) every other frame while the tracker holds nothing at all,
    /// and on while the front camera's sighting is being confirmed (it may lie
    /// right in front of the kicker, the one place the omni camera cannot
    /// see; a candidate the omni camera found is left to it); but the omni camera again for one
    /// frame after a front frame that found no ball (it left the front
    /// camera's view, or was not there); self-localization in SELF_LOCALIZE;
    /// the omni camera otherwise.
    fn vision_mode(
        &self,
        task: Task,
        ball: Option<BallView>,
        keeper: Pose2<Goal>,
        estimate: &BallEstimate,
    ) -> VisionMode {
        let measured = estimate.accepted_detection;
        let t = &self.config.tasks;
        let in_view = ball.is_some_and(|b| {
            let rel = b.position - keeper.position;
            let off = field::angle_difference(
                rel.angle(),
                keeper.heading() + self.config.kicker.mount_rad(),
            );
            rel.norm() <= t.front_view_m && off.abs() <= t.front_view_half_angle_rad
        });
        let lost_in_front = self.last_vision == VisionMode::Front && !measured;
        // The tracker holds nothing at all (no track, no candidate to pair).
        let nothing = estimate.status == TrackStatus::Lost;
        let found_in_front = self.last_vision == VisionMode::Front && !nothing;
        match task {
            Task::SelfLocalize => VisionMode::SelfLocalization,
            Task::Block | Task::KickBall if t.front_camera && in_view && !lost_in_front => {
                VisionMode::Front
            }
            Task::GoCenter | Task::FindBall | Task::Wait4Ball
                if t.front_camera && (found_in_front || nothing && !lost_in_front) =>
            {
                VisionMode::Front
            }
            _ => VisionMode::Up,
        }
    }

    fn stop(&mut self, time_s: f64, estimate: BallEstimate, fault: InputFault) -> CycleOutput {
        self.last_twist = Twist::ZERO;
        self.last_vision = VisionMode::Up;
        CycleOutput {
            twist: Twist::ZERO,
            kick: KickCommand::Hold,
            vision: VisionMode::Up,
            pose_correction: None,
            trace: Trace {
                time_s,
                behaviour: self.switching.behaviour,
                task: self.task,
                predicates: self.predicates,
                last_switch: self.switching.last_switch,
                switches_this_cycle: 0,
                switch_pending: self.switching.pending.map(|(to, _)| to),
                ball: estimate,
                target: None,
                fault: Some(fault),
                ball_source: BallSource::None,
            },
        }
    }
}
