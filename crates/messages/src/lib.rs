//! The messages the goalkeeper's crates exchange, below everything that
//! exchanges them (hardware, perception, the brain, the blackboard, the
//! simulated robot, the control loop, the tools).
//!
//! Value types only: no logic beyond what defines a value (a predicate set's
//! bits, an event's guard, a ball estimate's rolled prediction). Every message
//! that crosses a crate boundary says when it is valid: a [`Timestamp`] on the
//! backend's clock ([`VisionFrame::captured_at`]), or seconds on the keeper's
//! clock ([`CycleInput::time_s`], [`BallDetection::captured_s`],
//! [`LocalizationFix::captured_s`], [`Trace::time_s`]).
//!
//! Motion values (`kinematics::Twist`, wheel speeds, drive geometry) stay in
//! `kinematics`, the one place the motion model lives.
//!
//! | module | holds |
//! |---|---|
//! | [`time`] | [`Timestamp`] |
//! | [`ball`] | [`BallSeen`] (robot frame), [`BallDetection`] (world frame), the tracker's [`BallEstimate`], a teammate's [`TeamBall`], [`BallSource`] |
//! | [`pose`] | [`PoseEstimate`], [`PoseSource`], [`LocalizationReport`], [`LocalizationFix`], vision's [`TrackedPose`] and its [`PoseTrackStatus`] |
//! | [`vision`] | [`VisionMode`], [`VisionFrame`], [`OpponentsSeen`], [`FreeSector`] |
//! | [`game`] | [`GameEvent`], [`StopCause`], [`SetPiece`] |
//! | [`names`] | [`Behaviour`], [`Event`], [`Predicate`], [`PredicateSet`], [`Task`] |
//! | [`cycle`] | [`CycleInput`], [`CycleOutput`], [`KickCommand`], [`Trace`], [`SwitchRecord`], [`InputFault`] |

pub mod ball;
pub mod cycle;
pub mod game;
pub mod names;
pub mod pose;
pub mod time;
pub mod vision;

pub use ball::{
    BallDetection, BallEstimate, BallSeen, BallSource, TeamBall, TrackStatus, VelocityEstimate,
};
pub use cycle::{CycleInput, CycleOutput, InputFault, KickCommand, SwitchRecord, Trace};
pub use game::{GameEvent, SetPiece, StopCause};
pub use names::{Behaviour, Event, Predicate, PredicateSet, Task};
pub use pose::{
    LocalizationFix, LocalizationReport, PoseEstimate, PoseSource, PoseTrackStatus, TrackedPose,
};
pub use time::Timestamp;
pub use vision::{FreeSector, MAX_OPPONENTS, Opponents, OpponentsSeen, VisionFrame, VisionMode};
