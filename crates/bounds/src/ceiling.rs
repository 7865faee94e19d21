//! Ceilings shared by the workspace's settings: the most a soccer robot could
//! meaningfully use, each with its reason. A value past one is a typo or a
//! unit mix-up (millimetres typed as metres, degrees as radians), refused at
//! load rather than driven on. A setting with a tighter reason of its own
//! says it in its doc comment.

use std::f64::consts::{PI, TAU};

/// Any length on or around a field, m: the largest MSL field is 22 m × 14 m
/// (the 2003 one 10 m × 5 m); a hundred metres is a whole venue, and a
/// length in millimetres typed as metres is past it.
pub const FIELD_M: f64 = 100.0;

/// A size of the robot or of a part of the field near its scale (a body, a
/// wheel, a goal's depth or height, a line's width, a pole), m: an MSL robot
/// fits a 0.52 m square and is at most 0.8 m tall, an MSL goal is 1 m high.
pub const ROBOT_M: f64 = 2.0;

/// A speed of the robot, m/s: MSL robots drive at up to about 4 m/s (the
/// Scout at 1 m/s).
pub const ROBOT_SPEED_MPS: f64 = 10.0;

/// A speed of the ball, m/s: MSL kickers shoot at up to about 12 m/s, a
/// human's hardest shot is about 35 m/s.
pub const BALL_SPEED_MPS: f64 = 50.0;

/// A linear acceleration, m/s²: wheels on carpet slip past about 1 g (the
/// Scout's limit is 1 m/s²); 5 g is no wheeled robot.
pub const ACCELERATION_MPS2: f64 = 50.0;

/// A turn rate, rad/s: eight turns a second.
pub const TURN_RATE_RADPS: f64 = 50.0;

/// An angular acceleration, rad/s²: the turn-rate ceiling reached in 0.1 s.
pub const ANGULAR_ACCELERATION_RADPS2: f64 = 500.0;

/// A gain or rate constant of a control law, 1/s (or per radian, per metre):
/// the loop runs at most at 1 kHz (the camera-rate ceiling), and a discrete
/// loop whose gain times its period passes 1 overshoots every cycle, so no
/// larger rate can act.
pub const RATE_PER_S: f64 = 1000.0;

/// A dimensionless weight of one error against another (a Lyapunov
/// function's h): a thousand to one already ignores the lighter error.
pub const WEIGHT: f64 = 1000.0;

/// A count of standard deviations: past ten, the probability is below 1e-23
/// and the test it sets never passes.
pub const SIGMAS: f64 = 10.0;

/// A χ² gate (two degrees of freedom): 1000 is a 31σ gate, which gates
/// nothing.
pub const CHI2: f64 = 1000.0;

/// A standard deviation of a position, m: a position known to ±10 m is not
/// known on a field.
pub const POSITION_SD_M: f64 = 10.0;

/// A half-angle (a field of view's, a tolerance's), rad: π is the whole
/// circle.
pub const HALF_TURN_RAD: f64 = PI;

/// A direction (a mounting, a bearing), either way, rad: one full turn; a
/// direction typed in degrees (90) is past it.
pub const TURN_RAD: f64 = TAU;

/// A rolling or braking deceleration of the ball, m/s²: 1 g, more than any
/// carpet.
pub const BALL_DECELERATION_MPS2: f64 = 10.0;
