//! The front camera's vision (report §4.3.3: the kicker hides a ball close in
//! front of the robot from the omni camera; a second camera looks there).
//!
//! - [`FrontBallDetector`]: the ball on a front frame, robot frame: the
//!   largest orange blob (the omni camera's colour thresholds), the cone of
//!   rays tangent to its outline (or its centroid when the outline is too
//!   short), down to the plane of a ball's centre through the pinhole model
//!   (`pinhole::Pinhole`); [`FrontBallDetector::sight`] adds the frame's
//!   capture time.
//! - [`WithFrontCamera`]: a `perception::Vision` that serves
//!   `VisionMode::Front` from the front camera beside the omni vision.
//!
//! Frames come from any `hardware::Camera`; no device I/O here.

mod ball;
mod vision;

pub use ball::{BallFit, FrontBall, FrontBallDetector, FrontVisionError, MIN_BALL_PIXELS};
pub use vision::{FRONT_WAIT, FrontSighting, MAX_SKEW, WithFrontCamera};
