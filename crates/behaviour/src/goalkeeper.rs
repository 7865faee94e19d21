//! The top-level keeper: one [`Goalkeeper::step`] per cycle, from raw input to
//! motion, kicker and vision commands plus a trace. Allocation-free.

use control::arc_law::front_bearing;
use control::{ArcLaw, FinalApproach, Interception, LineLaw, PostureLaw};
use std::f64::consts::{FRAC_PI_2, PI};

use field::{Goal, Point2, Pose2, Transform, Vector2, World, angle_difference};
use kinematics::{Twist, integrate_exact};
use messages::{
    BallEstimate, Behaviour, CycleInput, CycleOutput, InputFault, KickCommand, LocalizationReport,
    PoseSource, Predicate, PredicateSet, SwitchRecord, Task, Trace, VisionMode,
};

use crate::BehaviourError;
use crate::config::GoalkeeperConfig;
use crate::improvements::{CoverageLimits, coverage_point, feasible_intercept, nearest_path_point};
use crate::machine::Decision;
use crate::predicates::{self, BallView, PredicateInputs};
use crate::tasks::{self, TaskInputs};
use crate::tracker::BallTracker;
use crate::world::WorldSnapshot;

/// The goalkeeper.
#[derive(Clone, Debug)]
pub struct Goalkeeper {
    config: GoalkeeperConfig,
    tracker: BallTracker,
    arc: ArcLaw,
    line: LineLaw,
    posture: PostureLaw,
    finish: Option<FinalApproach>,
    interception: Interception,
    to_goal: Transform<World, Goal>,
    to_world: Transform<Goal, World>,
    behaviour: Behaviour,
    task: Task,
    predicates: PredicateSet,
    last_switch: Option<SwitchRecord>,
    last_twist: Twist,
    last_time_s: Option<f64>,
    ball_seen_once: bool,
    success: bool,
    localize_count: u32,
    entry_line_y_m: f64,
    localize_since_s: f64,
    /// A decided switch held back by `switch_delay_cycles`: target and cycles waited.
    pending_switch: Option<(Behaviour, u32)>,
}

/// What a task produced.
struct TaskOutput {
    twist: Twist,
    kick: KickCommand,
    target: Option<Point2<Goal>>,
    correction: Option<Pose2<World>>,
}

impl TaskOutput {
    const fn motion(twist: Twist, target: Option<Point2<Goal>>) -> Self {
        Self {
            twist,
            kick: KickCommand::Hold,
            target,
            correction: None,
        }
    }
}

impl Goalkeeper {
    /// Validates the configuration and builds the keeper in its initial state
    /// (FollowBall, GO_CENTER).
    pub fn new(config: GoalkeeperConfig) -> Result<Self, BehaviourError> {
        let config = config.validate()?;
        let mut predicates_cfg = config.predicates;
        predicates_cfg.mouth_width_m = config.field.config().goal.width_m;
        let config = GoalkeeperConfig {
            predicates: predicates_cfg,
            ..config
        };
        Ok(Self {
            tracker: BallTracker::new(&config.tracker)?,
            arc: ArcLaw::new(config.arc)?,
            line: LineLaw::new(config.line)?,
            posture: PostureLaw::new(config.posture)?,
            finish: if config.tasks.final_approach {
                Some(FinalApproach::new(config.final_approach)?)
            } else {
                None
            },
            interception: Interception::new(config.interception)?,
            to_goal: config.field.world_to_goal(),
            to_world: config.field.goal_to_world(),
            behaviour: config.machine.initial(),
            task: Task::GoCenter,
            predicates: PredicateSet::EMPTY,
            last_switch: None,
            last_twist: Twist::ZERO,
            last_time_s: None,
            ball_seen_once: false,
            success: false,
            localize_count: 0,
            entry_line_y_m: config.line.line_y_m,
            localize_since_s: 0.0,
            pending_switch: None,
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
    pub const fn behaviour(&self) -> Behaviour {
        self.behaviour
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
        let ball = self.tracker.update(time_s, input.ball);
        let world = WorldSnapshot {
            time_s,
            keeper: input.keeper,
            keeper_twist: input.keeper_twist,
            ball,
            localization: input.localization,
            teammates: input.teammates,
            opponents: input.opponents,
        };
        self.behave(&world, fault)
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
        self.last_time_s = Some(checked.0);
        checked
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
        let keeper_twist = input
            .keeper_twist
            .filter(|t| t.validate().is_ok())
            .unwrap_or(self.last_twist);
        let imp = self.config.improvements;
        let lookahead_s = if imp.latency_compensation {
            imp.latency_s
        } else {
            0.0
        };
        let keeper = integrate_exact(
            self.to_goal.pose(input.keeper.pose),
            keeper_twist,
            lookahead_s,
        );
        let friction = self.tracker.friction_mps2();
        let ball = estimate.is_valid().then(|| BallView {
            position: self
                .to_goal
                .point(estimate.predicted_position(lookahead_s, friction)),
            velocity: estimate.velocity.map(|v| {
                (
                    self.to_goal.vector(v.velocity_mps),
                    v.std_mps.unwrap_or(0.0),
                )
            }),
        });
        let inputs = PredicateInputs {
            ball,
            estimate,
            keeper,
            keeper_twist,
            success: self.success,
            localize_count: self.localize_count,
            pose_suspect: input.keeper.suspect,
            pose_age_s: (input.keeper.source != PoseSource::Truth).then_some(input.keeper.age_s),
        };
        let evaluated = predicates::evaluate(&self.config.predicates, &inputs, self.predicates);
        self.predicates = evaluated;
        let mut decision = self.config.machine.decide(self.behaviour, evaluated);
        let held = self.hold_switch(&mut decision);
        if let Some((from, event, to)) = decision.last_switch {
            let first_from = self.behaviour;
            if first_from == Behaviour::SelfLocalize || to == Behaviour::SelfLocalize {
                self.localize_count = 0;
            }
            self.success = false;
            self.on_enter(to, keeper, time_s);
            self.last_switch = Some(SwitchRecord {
                time_s,
                from,
                to,
                event,
            });
        }
        self.behaviour = decision.behaviour;
        let usable = estimate.is_valid() && estimate.age_s <= self.config.tasks.find_ball_after_s;
        let close = self.config.tasks.block
            && ball.is_some_and(|b| {
                b.position.distance(keeper.position) < self.config.tasks.block_distance_m
            });
        let task = tasks::select(
            self.behaviour,
            TaskInputs {
                ball_seen_once: self.ball_seen_once,
                ball_usable: usable,
                ball_close: close,
            },
        );
        self.task = task;
        let out = match self.run_task(
            task,
            keeper,
            keeper_twist,
            ball,
            decision.predicates,
            input,
            time_s,
        ) {
            Ok(_) if held => TaskOutput::motion(Twist::ZERO, None),
            Ok(o) => o,
            Err(_) => {
                fault = Some(InputFault::ControlLaw);
                TaskOutput::motion(Twist::ZERO, None)
            }
        };
        if self.behaviour != Behaviour::SelfLocalize {
            self.localize_count = self.localize_count.saturating_add(1);
        }
        self.last_twist = out.twist;
        CycleOutput {
            twist: out.twist,
            kick: out.kick,
            vision: match task {
                Task::Block | Task::KickBall => VisionMode::Front,
                Task::SelfLocalize => VisionMode::SelfLocalization,
                _ => VisionMode::Up,
            },
            pose_correction: out.correction,
            trace: Trace {
                time_s,
                behaviour: self.behaviour,
                task,
                predicates: decision.predicates,
                last_switch: self.last_switch,
                switches_this_cycle: decision.switches,
                switch_pending: self.pending_switch.map(|(to, _)| to),
                ball: estimate,
                target: out.target.map(|p| self.to_world.point(p)),
                fault,
            },
        }
    }

    /// The report's blackboard delay: a switch takes effect only after the machine
    /// has wanted it for `switch_delay_cycles` more cycles, the keeper standing
    /// still meanwhile. Returns true while a switch is held back (0 cycles: never).
    fn hold_switch(&mut self, decision: &mut Decision) -> bool {
        let delay = self.config.switch_delay_cycles;
        if decision.switches == 0 || delay == 0 {
            self.pending_switch = None;
            return false;
        }
        let waited = match self.pending_switch {
            Some((to, n)) if to == decision.behaviour => n + 1,
            _ => 1,
        };
        if waited > delay {
            self.pending_switch = None;
            return false;
        }
        self.pending_switch = Some((decision.behaviour, waited));
        *decision = Decision {
            behaviour: self.behaviour,
            last_switch: None,
            switches: 0,
            predicates: decision.predicates,
        };
        true
    }

    fn stop(&mut self, time_s: f64, estimate: BallEstimate, fault: InputFault) -> CycleOutput {
        self.last_twist = Twist::ZERO;
        CycleOutput {
            twist: Twist::ZERO,
            kick: KickCommand::Hold,
            vision: VisionMode::Up,
            pose_correction: None,
            trace: Trace {
                time_s,
                behaviour: self.behaviour,
                task: self.task,
                predicates: self.predicates,
                last_switch: self.last_switch,
                switches_this_cycle: 0,
                switch_pending: self.pending_switch.map(|(to, _)| to),
                ball: estimate,
                target: None,
                fault: Some(fault),
            },
        }
    }

    fn on_enter(&mut self, behaviour: Behaviour, keeper: Pose2<Goal>, time_s: f64) {
        match behaviour {
            Behaviour::InterceptBall => {
                let imp = &self.config.improvements;
                self.entry_line_y_m = keeper
                    .position
                    .y
                    .clamp(imp.entry_line_min_m, imp.entry_line_max_m);
            }
            Behaviour::SelfLocalize => self.localize_since_s = time_s,
            Behaviour::FollowBall
            | Behaviour::Wait4Ball
            | Behaviour::KickBall
            | Behaviour::Go2Area => {}
        }
    }

    fn coverage_limits(&self) -> CoverageLimits {
        let t = &self.config.tasks;
        CoverageLimits {
            min_depth_m: t.coverage_min_depth_m,
            max_radius_m: t.coverage_max_radius_m,
            min_ball_gap_m: t.coverage_min_ball_gap_m,
        }
    }

    fn mouth_width_m(&self) -> f64 {
        self.config.field.config().goal.width_m
    }

    #[allow(clippy::too_many_arguments)]
    fn run_task(
        &mut self,
        task: Task,
        keeper: Pose2<Goal>,
        keeper_twist: Twist,
        ball: Option<BallView>,
        predicates: PredicateSet,
        input: &WorldSnapshot<'_>,
        time_s: f64,
    ) -> Result<TaskOutput, control::ControlError> {
        let t = self.config.tasks;
        let home = |y: f64| Pose2::new(Point2::new(0.0, y), self.line.phi_star());
        match (task, ball) {
            (Task::GoCenter, _) => {
                let centre = self.to_goal.point(Point2::origin());
                self.follow_arc(keeper, centre)
            }
            (Task::FollowArc, Some(b)) => self.follow_arc(keeper, b.position),
            (Task::Intercept | Task::Block, Some(b)) => {
                if task == Task::Block && t.block_stands_still {
                    return Ok(TaskOutput::motion(Twist::ZERO, None));
                }
                self.intercept(keeper, keeper_twist, b, predicates)
            }
            (Task::Wait4Ball, _) => {
                let target = home(t.safe_spot_y_m);
                let twist = self.posture_to(keeper, target, t.return_speed_mps)?;
                Ok(TaskOutput::motion(twist, Some(target.position)))
            }
            (Task::Go2Area, _) => {
                let target = home(t.go2area_y_m);
                let twist = self.posture_to(keeper, target, t.return_speed_mps)?;
                Ok(TaskOutput::motion(twist, Some(target.position)))
            }
            (Task::KickBall, Some(b)) => Ok(self.kick_ball(keeper, b.position, input)),
            (Task::SelfLocalize, _) => Ok(self.self_localize(input, time_s)),
            (
                Task::FindBall | Task::FollowArc | Task::Intercept | Task::Block | Task::KickBall,
                _,
            ) => Ok(TaskOutput::motion(Twist::ZERO, None)),
        }
    }

    fn follow_arc(
        &self,
        keeper: Pose2<Goal>,
        ball: Point2<Goal>,
    ) -> Result<TaskOutput, control::ControlError> {
        let (psi, radius, point) = if self.config.improvements.coverage_positioning {
            let p = coverage_point(
                ball,
                keeper.heading(),
                &self.config.body,
                self.mouth_width_m(),
                &self.coverage_limits(),
            );
            (front_bearing(p), p.coords().norm(), Some(p))
        } else {
            let radius = if self.config.tasks.radius_adaptation {
                self.config
                    .radius
                    .radius_for(ball, &self.config.predicates.danger_zone)
            } else {
                self.arc.config().radius_m
            };
            (self.arc.psi_for_ball(ball)?, radius, None)
        };
        let (twist, out) = match &self.finish {
            Some(f) => {
                let (twist, _, out) = f.arc(&self.arc, keeper, psi, radius)?;
                (twist, out)
            }
            None => {
                let out = self.arc.command(keeper, psi, radius)?;
                (out.twist, out)
            }
        };
        Ok(TaskOutput::motion(
            twist,
            Some(point.unwrap_or(out.target.position)),
        ))
    }

    fn line_to(
        &self,
        keeper: Pose2<Goal>,
        x: f64,
        y: f64,
    ) -> Result<TaskOutput, control::ControlError> {
        let twist = match &self.finish {
            Some(f) => f.line(&self.line, keeper, x, y)?.0,
            None => self.line.command(keeper, x, y)?.twist,
        };
        Ok(TaskOutput::motion(twist, Some(Point2::new(x, y))))
    }

    /// The posture law, driving backwards when the target lies behind the keeper:
    /// a unicycle flipped by π with u negated moves identically, so the law runs
    /// on the flipped pose and target and its u is negated.
    fn posture_to(
        &self,
        keeper: Pose2<Goal>,
        target: Pose2<Goal>,
        u_max: f64,
    ) -> Result<Twist, control::ControlError> {
        let d = target.position - keeper.position;
        let behind =
            d.norm() > 0.1 && angle_difference(d.angle(), keeper.heading()).abs() > FRAC_PI_2;
        if !behind {
            return self.posture.command(keeper, target, u_max);
        }
        let flip = |p: Pose2<Goal>| Pose2::new(p.position, p.heading() + PI);
        let t = self.posture.command(flip(keeper), flip(target), u_max)?;
        Ok(Twist::new(-t.linear_mps, t.angular_radps))
    }

    /// Drives straight at `target`, forwards or backwards, arriving in line with the run.
    fn drive_to(
        &self,
        keeper: Pose2<Goal>,
        target: Point2<Goal>,
    ) -> Result<TaskOutput, control::ControlError> {
        let d = target - keeper.position;
        let heading = if d.norm() < 0.1 {
            keeper.heading()
        } else if angle_difference(d.angle(), keeper.heading()).abs() > FRAC_PI_2 {
            d.angle() + PI
        } else {
            d.angle()
        };
        let twist = self.posture_to(
            keeper,
            Pose2::new(target, heading),
            self.config.tasks.intercept_speed_mps,
        )?;
        Ok(TaskOutput::motion(twist, Some(target)))
    }

    fn intercept(
        &self,
        keeper: Pose2<Goal>,
        keeper_twist: Twist,
        ball: BallView,
        predicates: PredicateSet,
    ) -> Result<TaskOutput, control::ControlError> {
        let imp = self.config.improvements;
        let line_y = if imp.defending_line_at_entry {
            self.entry_line_y_m
        } else {
            self.line.config().line_y_m
        };
        let shot = predicates.has(Predicate::BallMovingTowardsGoal);
        if let (true, Some((v, _))) = (shot, ball.velocity) {
            let point = if imp.feasible_intercept {
                feasible_intercept(
                    ball.position,
                    v,
                    self.tracker.friction_mps2(),
                    keeper,
                    keeper_twist.linear_mps,
                    self.config.tasks.block_reach_m,
                    imp.feasible_margin_s,
                    &self.config.body,
                )
            } else if imp.shortest_path_interception {
                nearest_path_point(ball.position, v, keeper.position)
            } else {
                None
            };
            if let Some(p) = point {
                return self.drive_to(keeper, p.position);
            }
            let x = match self.interception.crossing(ball.position, v, line_y)? {
                Some(c) => c.x_m,
                None => self.line.target_for_ball(ball.position, line_y)?,
            };
            return self.line_to(keeper, x, line_y);
        }
        if imp.coverage_positioning {
            let p = coverage_point(
                ball.position,
                keeper.heading(),
                &self.config.body,
                self.mouth_width_m(),
                &self.coverage_limits(),
            );
            return self.line_to(keeper, p.x, p.y);
        }
        let x = self.line.target_for_ball(ball.position, line_y)?;
        self.line_to(keeper, x, line_y)
    }

    /// Faces the ball with the kicker, orbits it until the kick direction is the
    /// most open one away from the own goal, and kicks.
    fn kick_ball(
        &mut self,
        keeper: Pose2<Goal>,
        ball: Point2<Goal>,
        input: &WorldSnapshot<'_>,
    ) -> TaskOutput {
        let t = self.config.tasks;
        let mount = self.config.predicates.kicker_mount_rad;
        let rel = ball - keeper.position;
        let rho = rel.norm().max(0.05);
        let current = rel.angle();
        let facing_error = angle_difference(current, keeper.heading() + mount);
        // Field direction (world +x) is goal-frame +y.
        let field_dir = FRAC_PI_2;
        let clearance = |a: f64| {
            input
                .opponents
                .iter()
                .map(|o| self.to_goal.point(*o) - ball)
                .filter(|d: &Vector2<Goal>| d.norm() <= t.kick_opponent_range_m)
                .map(|d| angle_difference(d.angle(), a).abs())
                .fold(PI, f64::min)
        };
        // Every direction with enough clearance is open; among the open ones (or
        // the most open, if none is) take the one needing the least orbiting.
        const CANDIDATES: usize = 13;
        // Candidates stay a tolerance inside the allowed fan, so aiming at the
        // outermost one ends inside it.
        let span = (t.kick_max_angle_rad - t.kick_direction_tolerance_rad).max(0.0);
        let mut best = (f64::NEG_INFINITY, f64::INFINITY, field_dir);
        for k in 0..CANDIDATES {
            let a = field_dir + span * (2.0 * k as f64 / (CANDIDATES - 1) as f64 - 1.0);
            let score = clearance(a).min(t.kick_clearance_rad);
            let turn = angle_difference(a, current).abs();
            if score > best.0 + 1e-9 || ((score - best.0).abs() <= 1e-9 && turn < best.1) {
                best = (score, turn, a);
            }
        }
        let direction_error = angle_difference(best.2, current);
        let side = mount.signum();
        // Turn the kicker onto the ball first; orbit only while facing it.
        let facing = facing_error.abs() <= t.kick_facing_tolerance_rad;
        let u = if facing {
            (t.kick_turn_gain_per_s * direction_error * rho * side)
                .clamp(-t.kick_orbit_speed_mps, t.kick_orbit_speed_mps)
        } else {
            0.0
        };
        let omega = side * u / rho + t.kick_turn_gain_per_s * facing_error;
        let allowed = angle_difference(current, field_dir).abs() <= t.kick_max_angle_rad;
        let fire = allowed
            && facing
            && rho <= self.config.predicates.front_distance_m
            && direction_error.abs() <= t.kick_direction_tolerance_rad;
        if fire {
            self.success = true;
        }
        TaskOutput {
            twist: Twist::new(u, omega),
            kick: if fire {
                KickCommand::Kick
            } else {
                KickCommand::Hold
            },
            target: Some(ball),
            correction: None,
        }
    }

    /// Stands still until vision reports; accepts a posture on (or near) the field.
    fn self_localize(&mut self, input: &WorldSnapshot<'_>, time_s: f64) -> TaskOutput {
        let margin = self.config.tasks.localize_field_margin_m;
        let mut out = TaskOutput::motion(Twist::ZERO, None);
        match input.localization.map(|f| f.report) {
            Some(LocalizationReport::Pose(p)) => {
                if p.is_finite() && self.config.field.within_margin(p.position, margin) {
                    out.correction = Some(p);
                }
                self.success = true;
            }
            Some(LocalizationReport::Failed) => self.success = true,
            None => {
                if time_s - self.localize_since_s >= self.config.tasks.localize_timeout_s {
                    self.success = true;
                }
            }
        }
        out
    }
}
