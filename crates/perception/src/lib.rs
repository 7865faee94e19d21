//! What the robot's senses hand the control cycle, as traits with one
//! implementation per source.
//!
//! - [`Vision`]: one `messages::VisionFrame` per omni-camera frame — the ball as
//!   seen from the robot and, when the behaviour asked for it, a
//!   self-localization fix. The simulated backend implements it with direct
//!   noisy measurements (`simrobot::SimVision`); `omnipercept::OmniVision`
//!   implements it with real vision over [`hardware::Camera`] frames.
//! - [`Referee`]: game events (`messages::GameEvent`: a simulated restart with
//!   the robot placed, the end, and a referee box's START and STOP — a set
//!   piece, a dropped ball, the end of a half: every command but START stops
//!   play).
//!
//! The frames and events themselves are messages (crate `messages`); this crate
//! holds the traits that deliver them, the odometry news the loop hands a
//! vision that tracks the pose ([`OdometryNews`]), and the odometry trail both
//! that vision and the control cycle keep ([`pose_history::PoseHistory`]).
//!
//! Detections are in the **robot frame**: that is what a camera on the robot
//! measures. The control cycle turns them into the world frame with its own pose
//! estimate, so a wrong pose (a kidnapped robot) gives a wrong ball, as on the
//! real robot.

use std::time::Duration;

use field::{Pose2, World};
use hardware::{HardwareError, OdometrySample, Timestamp};
use messages::{GameEvent, VisionFrame, VisionMode};

pub mod pose_history;

/// What the loop tells vision about the odometry: a vision that tracks the pose
/// predicts it from frame to frame with the odometry between the captures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdometryNews {
    /// A reading of the base.
    Reading(OdometrySample),
    /// The odometry was redefined on the world frame at `at`, the robot at
    /// `pose` (a self-localization fix): the readings after `at` continue from
    /// there. The robot did not move.
    Redefined {
        /// When, on the backend's clock.
        at: Timestamp,
        /// Where the robot was then, world frame: what the odometry read then.
        pose: Pose2<World>,
    },
    /// The robot was put down at `pose` and its odometry defined there (a
    /// simulated restart, the operator's start pose): the robot moved.
    Placed {
        /// When, on the backend's clock.
        at: Timestamp,
        /// Where it stands, world frame.
        pose: Pose2<World>,
    },
    /// The floor mouse says the odometry did not follow the body over
    /// `[from, to]` (the wheels slipped, the robot was pushed or carried): a
    /// step over that time is not to be trusted.
    Doubted {
        /// Start of the doubt, on the backend's clock.
        from: Timestamp,
        /// Its end.
        to: Timestamp,
        /// The robot is off the floor: a kidnap may be under way.
        lifted: bool,
    },
}

/// A source of vision frames: blocks until the next frame is processed.
pub trait Vision: Send {
    /// The next frame newer than the last one returned, processed in `mode`
    /// (the mode the behaviour asked for in the previous cycle), or an error
    /// after `timeout`.
    ///
    /// # Errors
    /// [`HardwareError::Timeout`] when no frame arrived in time; any device failure.
    fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError>;

    /// Odometry news from the loop (after each reading, reset, placement). A
    /// vision without a pose tracker ignores it.
    fn odometry(&mut self, news: OdometryNews) {
        let _ = news;
    }
}

/// Game events, polled once per cycle.
pub trait Referee: Send {
    /// The next pending event, if any (never blocks).
    fn poll(&mut self) -> Option<GameEvent>;

    /// How long the link to the referee has been lost (since start-up when it
    /// never came up), so the loop can hold the keeper still; `None` while it
    /// is up, and always for a referee without a link (the simulated one).
    fn link_lost_for(&self) -> Option<Duration> {
        None
    }
}
