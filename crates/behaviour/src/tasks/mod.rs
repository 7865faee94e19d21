//! Primitive tasks: the states inside each behaviour (report §3.3.2, Figs. 3.5–3.6).
//!
//! FollowBall = GO_CENTER (a virtual ball at the field centre; the initial task),
//! FOLLOW_ARC, FIND_BALL. InterceptBall = FIND_BALL, INTERCEPT, BLOCK. The other
//! behaviours have one task each: WAIT4BALL (safe spot while searching),
//! GO2AREA (posture law back inside r_min), KICK_BALL, SELF_LOCALIZE.
//! The choice is [`select`]; each task's control is its own module, a function
//! of a borrowed [`TaskContext`] returning a [`TaskOutput`] ([`run`]).

mod follow_arc;
mod go_home;
mod intercept;

pub use intercept::planned_meeting_output;
mod kick_ball;
mod self_localize;

use std::f64::consts::{FRAC_PI_2, PI};

use field::{Goal, Point2, Pose2, Transform, World, angle_difference};
use kinematics::Twist;
use messages::{Behaviour, KickCommand, PredicateSet, Task};

use crate::beliefs::WorldSnapshot;
use crate::config::GoalkeeperConfig;
use crate::improvements::CoverageLimits;
use crate::laws::Laws;
use crate::predicates::BallView;

/// What the task choice looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskInputs {
    /// A confirmed ball has been seen since the start.
    pub ball_seen_once: bool,
    /// The ball is usable now (confirmed and not unseen for too long).
    pub ball_usable: bool,
    /// The ball is within the BLOCK distance (and BLOCK is enabled).
    pub ball_close: bool,
}

/// The primitive task for `behaviour` (explicit `match`): FollowBall starts in
/// GO_CENTER until a ball is seen, and both defending behaviours fall back to
/// FIND_BALL while the ball is not usable.
#[must_use]
pub const fn select(behaviour: Behaviour, i: TaskInputs) -> Task {
    match (behaviour, i.ball_seen_once, i.ball_usable, i.ball_close) {
        (Behaviour::FollowBall, false, false, _) => Task::GoCenter,
        (Behaviour::FollowBall | Behaviour::InterceptBall, _, false, _) => Task::FindBall,
        (Behaviour::FollowBall, _, true, _) => Task::FollowArc,
        (Behaviour::InterceptBall, _, true, true) => Task::Block,
        (Behaviour::InterceptBall, _, true, false) => Task::Intercept,
        (Behaviour::Wait4Ball, ..) => Task::Wait4Ball,
        (Behaviour::KickBall, ..) => Task::KickBall,
        (Behaviour::Go2Area, ..) => Task::Go2Area,
        (Behaviour::SelfLocalize, ..) => Task::SelfLocalize,
    }
}

/// Everything a task reads this cycle, borrowed from the keeper.
#[derive(Clone, Copy, Debug)]
pub struct TaskContext<'a> {
    /// The configuration.
    pub config: &'a GoalkeeperConfig,
    /// The control laws.
    pub laws: &'a Laws,
    /// World to goal frame.
    pub to_goal: &'a Transform<World, Goal>,
    /// The beliefs of this cycle (opponents, a localization result).
    pub world: &'a WorldSnapshot<'a>,
    /// The keeper's pose, goal frame, predicted over the latency.
    pub keeper: Pose2<Goal>,
    /// The keeper's body velocity (measured, or the last command).
    pub keeper_twist: Twist,
    /// The ball, goal frame, predicted over the latency, if valid.
    pub ball: Option<BallView>,
    /// This cycle's predicates (after the switch cleared the state-bound ones).
    pub predicates: PredicateSet,
    /// The tracker's rolling deceleration, m/s².
    pub friction_mps2: f64,
    /// InterceptBall's defending line fixed on entry (goal frame y), m.
    pub entry_line_y_m: f64,
    /// When SelfLocalize was entered, s.
    pub localize_since_s: f64,
    /// The time between the last two cycles: how long this cycle's command is held, s.
    pub cycle_s: f64,
}

impl TaskContext<'_> {
    /// The goal mouth's width, m.
    fn mouth_width_m(&self) -> f64 {
        self.config.field.config().goal.width_m
    }

    /// The coverage positioning's limits.
    fn coverage_limits(&self) -> CoverageLimits {
        let t = &self.config.tasks;
        CoverageLimits {
            min_depth_m: t.coverage_min_depth_m,
            max_radius_m: t.coverage_max_radius_m,
            min_ball_gap_m: t.coverage_min_ball_gap_m,
        }
    }
}

/// What a task produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskOutput {
    /// Motion command.
    pub twist: Twist,
    /// Kicker command.
    pub kick: KickCommand,
    /// Where the task drives to, goal frame.
    pub target: Option<Point2<Goal>>,
    /// An accepted self-localization.
    pub correction: Option<Pose2<World>>,
    /// The behaviour succeeded (a kick fired, a localization finished).
    pub success: bool,
}

impl TaskOutput {
    /// A motion towards `target`, nothing else.
    #[must_use]
    pub const fn motion(twist: Twist, target: Option<Point2<Goal>>) -> Self {
        Self {
            twist,
            kick: KickCommand::Hold,
            target,
            correction: None,
            success: false,
        }
    }

    /// Standing still.
    pub const STILL: Self = Self::motion(Twist::ZERO, None);
}

/// With `return_to_arc`: the bang-bang command back to the posture `target`
/// on this keeper's drive (`control::return_to`), arriving within
/// `arrive_m` and staying arrived within `return_off_arc_m` (or `arrive_m`,
/// the larger) while turned by at most `return_heading_rad` (FOLLOW_ARC's
/// band; WAIT4BALL and GO2AREA run it every cycle, on a pose that may
/// jitter), dashing once turned to within `dash_heading_rad`. With
/// `return_either_way` the target's heading is taken the nearer way round.
fn return_to(
    c: &TaskContext<'_>,
    target: Pose2<Goal>,
    dash_heading_rad: f64,
    arrive_m: f64,
) -> Twist {
    let drive = crate::improvements::drive_model(&c.config.body, c.cycle_s);
    let imp = &c.config.improvements;
    let turned = angle_difference(target.heading(), c.keeper.heading()).abs() > FRAC_PI_2;
    let target = if imp.return_either_way && turned {
        Pose2::new(target.position, target.heading() + PI)
    } else {
        target
    };
    control::return_to(
        target,
        c.keeper,
        c.keeper_twist,
        &drive,
        c.cycle_s,
        &control::Arrival {
            arrive_m,
            hold_m: imp.return_off_arc_m.max(arrive_m),
            hold_heading_rad: imp.return_heading_rad,
        },
        dash_heading_rad,
    )
}

/// Runs `task`. A task that needs the ball and has none stands still.
///
/// # Errors
/// A control law that rejects its input.
pub fn run(task: Task, c: &TaskContext<'_>) -> Result<TaskOutput, control::ControlError> {
    match (task, c.ball) {
        (Task::GoCenter, _) => follow_arc::go_center(c),
        (Task::FollowArc, Some(b)) => follow_arc::follow_arc(c, b.position),
        (Task::Intercept, Some(b)) => intercept::intercept(c, b),
        (Task::Block, Some(b)) => intercept::block(c, b),
        (Task::Wait4Ball, _) => go_home::wait4ball(c),
        (Task::Go2Area, _) => go_home::go2area(c),
        (Task::KickBall, Some(b)) => Ok(kick_ball::kick_ball(c, b.position)),
        (Task::SelfLocalize, _) => Ok(self_localize::self_localize(c)),
        (Task::FindBall | Task::FollowArc | Task::Intercept | Task::Block | Task::KickBall, _) => {
            Ok(TaskOutput::STILL)
        }
    }
}
