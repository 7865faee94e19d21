//! What the robot's senses hand the control cycle, as traits with one
//! implementation per source.
//!
//! - [`Vision`]: one [`VisionFrame`] per omni-camera frame — the ball as seen
//!   from the robot and, when the behaviour asked for it, a self-localization
//!   fix. Today the simulated backend implements it with direct noisy
//!   measurements (`simrobot`); the omni-frame renderer and the real vision
//!   (ball blob detection, Hough self-localization) will implement the same
//!   trait over [`hardware::Camera`] frames.
//! - [`Referee`]: game events (a restart with the robot placed, the end).
//!
//! Detections are in the **robot frame**: that is what a camera on the robot
//! measures. The control cycle turns them into the world frame with its own pose
//! estimate, so a wrong pose (a kidnapped robot) gives a wrong ball, as on the
//! real robot.

use std::time::Duration;

use behaviour::{LocalizationReport, VisionMode};
use field::{Point2, Pose2, Robot, Vector2, World};
use hardware::{HardwareError, Timestamp};
use serde::{Deserialize, Serialize};

/// The ball in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BallSeen {
    /// Ball centre, robot frame, m.
    pub position: Point2<Robot>,
    /// Ball velocity relative to the ground, expressed in the robot frame, m/s:
    /// only a simulator's perfect knowledge has it; real vision leaves `None`.
    pub velocity_mps: Option<Vector2<Robot>>,
}

/// What vision made of one camera frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VisionFrame {
    /// Frame counter; a gap means frames were dropped.
    pub sequence: u64,
    /// When the exposure happened, on the backend's clock.
    pub captured_at: Timestamp,
    /// The mode the frame was processed in.
    pub mode: VisionMode,
    /// The ball, or `None` when nothing orange was found.
    pub ball: Option<BallSeen>,
    /// In [`VisionMode::SelfLocalization`]: the fix, or why there is none.
    pub localization: Option<LocalizationReport>,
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
}

/// A game event from the referee (or the simulated game).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum GameEvent {
    /// Play restarts; the robot has been placed at `placed_at` and its odometry
    /// defined there. The keeper starts afresh.
    Restart {
        /// Where the robot stands, world frame.
        placed_at: Pose2<World>,
        /// Counter of restarts (the shot number in a simulated game).
        number: u64,
    },
    /// The referee's START: play (the keeper may move).
    Start,
    /// The referee's STOP: hold still until the next START.
    Stop,
    /// The game is over: the program may stop.
    End,
}

/// Game events, polled once per cycle.
pub trait Referee: Send {
    /// The next pending event, if any (never blocks).
    fn poll(&mut self) -> Option<GameEvent>;
}
