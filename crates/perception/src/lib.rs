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
//! holds only the traits that deliver them.
//!
//! Detections are in the **robot frame**: that is what a camera on the robot
//! measures. The control cycle turns them into the world frame with its own pose
//! estimate, so a wrong pose (a kidnapped robot) gives a wrong ball, as on the
//! real robot.

use std::time::Duration;

use hardware::HardwareError;
use messages::{GameEvent, VisionFrame, VisionMode};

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

/// Game events, polled once per cycle.
pub trait Referee: Send {
    /// The next pending event, if any (never blocks).
    fn poll(&mut self) -> Option<GameEvent>;
}
