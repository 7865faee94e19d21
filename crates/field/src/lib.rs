//! Coordinate frames as types, poses, and the RoboCup Middle Size League field.
//!
//! Everything here is pure: no I/O beyond parsing a TOML string handed in by the
//! caller. SI units throughout (metres, radians); angles are counter-clockwise and
//! normalized to (−π, π] by [`normalize_angle`].
//!
//! Three frames exist as marker types ([`World`], [`Goal`], [`Robot`]). A
//! [`Point2<Goal>`] cannot be passed where a [`Point2<World>`] is expected; the
//! only way across is a [`Transform`], e.g. [`Field::world_to_goal`].

mod angle;
mod blind;
mod exposure;
mod frames;
mod geometry;

pub use angle::{angle_difference, normalize_angle};
pub use blind::{BlindSector, BlindSectorError};
pub use exposure::{ExposedGoal, MouthInterval, Obstacle};
pub use frames::{Frame, Goal, Odometry, Point2, Pose2, Robot, Transform, Vector2, World};
pub use geometry::{
    Field, FieldConfig, FieldError, GoalAreaConfig, GoalColour, GoalConfig, GoalSide, PoleConfig,
    Segment,
};
