//! The beliefs the keeper forms from a cycle's input (`messages::CycleInput`): the
//! keeper's view of the world (named beliefs, not "world", which is the frame).

use field::{Point2, World};
use messages::{BallEstimate, FreeSector, LocalizationFix, PoseEstimate};

/// The keeper's beliefs for one cycle: the pose estimate, the tracker's ball
/// estimate and the rest of the input. [`crate::Goalkeeper::step`] builds it from a
/// `messages::CycleInput`; [`crate::Goalkeeper::step_world`] takes it directly (a replay of
/// logged beliefs, or a ball estimated elsewhere).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WorldSnapshot<'a> {
    /// Time of this cycle, s.
    pub time_s: f64,
    /// The keeper's pose estimate.
    pub keeper: PoseEstimate,
    /// Measured body velocity, if known.
    pub keeper_twist: Option<kinematics::Twist>,
    /// The floor mouse says the floor does not move under the keeper (`None`: no mouse).
    pub floor_still: Option<bool>,
    /// The ball estimate (world frame).
    pub ball: BallEstimate,
    /// Result of a pending self-localization, if one arrived this cycle.
    pub localization: Option<LocalizationFix>,
    /// Teammate positions, world frame.
    pub teammates: &'a [Point2<World>],
    /// Opponent positions, world frame.
    pub opponents: &'a [Point2<World>],
    /// The emptiest sector around the keeper (`emptyspot`), world frame.
    pub free_sector: Option<FreeSector<World>>,
}
