//! One control cycle's messages: what the brain is given and what it answers.

use field::{Point2, Pose2, World};
use kinematics::Twist;
use serde::{Deserialize, Serialize};

use crate::{
    BallDetection, BallEstimate, BallSource, Behaviour, Event, FreeSector, LocalizationFix,
    PoseEstimate, PredicateSet, Task, TeamBall, VisionMode,
};

/// Everything the keeper receives in one cycle. Borrowed slices keep the step
/// free of allocation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CycleInput<'a> {
    /// Time of this cycle, s (any origin; must not run backwards). The input is
    /// valid at this time except where a part carries its own (`captured_s`).
    pub time_s: f64,
    /// This frame's ball detection, or `None` when vision saw nothing orange.
    pub ball: Option<BallDetection>,
    /// The keeper's pose estimate.
    pub keeper: PoseEstimate,
    /// Measured (odometry) body velocity, if known; else the last command is assumed.
    pub keeper_twist: Option<Twist>,
    /// The floor mouse's word (Halt): the floor does not move under the
    /// keeper. `None`: no mouse; `gk_still` comes from `keeper_twist`.
    pub floor_still: Option<bool>,
    /// Result of a pending self-localization, if one arrived this cycle.
    pub localization: Option<LocalizationFix>,
    /// Teammate positions, world frame.
    pub teammates: &'a [Point2<World>],
    /// Teammates' ball beliefs (used when the keeper has no detection of its own).
    pub team_balls: &'a [TeamBall],
    /// Opponent positions, world frame.
    pub opponents: &'a [Point2<World>],
    /// The emptiest sector around the keeper this frame (`emptyspot`), world frame.
    pub free_sector: Option<FreeSector<World>>,
}

/// The kicker command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum KickCommand {
    /// Keep the valve closed.
    #[default]
    Hold,
    /// Fire the kicker this cycle.
    Kick,
}

/// Something wrong with this cycle's input; the keeper keeps running safely.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum InputFault {
    /// The time is NaN or infinite: the last time is used.
    NonFiniteTime,
    /// The time went backwards: the last time is used.
    TimeWentBack,
    /// The keeper pose is NaN or infinite: the keeper stops.
    NonFinitePose,
    /// The ball detection has a NaN or infinite coordinate: treated as none.
    NonFiniteDetection,
    /// The ball detection's capture time is non-finite, later than now or older
    /// than the tracker admits (`behaviour::tracker::CaptureClock`): treated as none.
    DetectionTime,
    /// A control law rejected its input: the keeper stops this cycle.
    ControlLaw,
}

/// The last behaviour switch and why it happened.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwitchRecord {
    /// When, s.
    pub time_s: f64,
    /// From which behaviour.
    pub from: Behaviour,
    /// To which behaviour.
    pub to: Behaviour,
    /// The event that fired.
    pub event: Event,
}

impl SwitchRecord {
    /// The guard that held, as text.
    #[must_use]
    pub const fn reason(&self) -> &'static str {
        self.event.guard()
    }
}

/// What happened this cycle, for logs and pictures.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Cycle time, s.
    pub time_s: f64,
    /// The behaviour that ran.
    pub behaviour: Behaviour,
    /// The primitive task that ran.
    pub task: Task,
    /// The predicates that were true (after a switch cleared the state-bound ones).
    pub predicates: PredicateSet,
    /// The last switch (this cycle or earlier).
    pub last_switch: Option<SwitchRecord>,
    /// Switches made this cycle (0 when the behaviour stayed).
    pub switches_this_cycle: u8,
    /// A switch the machine decided but `switch_delay_cycles` still holds back.
    pub switch_pending: Option<Behaviour>,
    /// The tracker's estimate.
    pub ball: BallEstimate,
    /// Where the task is driving to, world frame, if it has a point.
    pub target: Option<Point2<World>>,
    /// An input problem, if any.
    pub fault: Option<InputFault>,
    /// Where this cycle's ball detection came from.
    pub ball_source: BallSource,
}

/// One cycle's commands.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleOutput {
    /// Motion command (u, ω).
    pub twist: Twist,
    /// Kicker command.
    pub kick: KickCommand,
    /// Requested vision mode.
    pub vision: VisionMode,
    /// An accepted self-localization: reset odometry to this pose.
    pub pose_correction: Option<Pose2<World>>,
    /// The trace.
    pub trace: Trace,
}
