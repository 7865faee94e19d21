//! What the simulated game plays, where, and what came of it.

use field::{Field, Point2, Pose2, World};
use serde::{Deserialize, Serialize};
use sim::{ArcStart, BodyShape, Shot, ShotResult};

/// What the world plays.
#[derive(Clone, Debug, PartialEq)]
pub enum Script {
    /// These shots, one after the other; each starts with the keeper placed at
    /// the arena's start for it, as an experiment's shot does.
    Shots(Vec<Shot>),
    /// Shot number `index` of a set, alone: seeded as that shot of the set (its
    /// frame phase, camera noise and device noise), so it plays as it does in
    /// the set (a shot experiment runs each shot of a set in its own world).
    OneShot {
        /// The shot.
        shot: Shot,
        /// Its index in the set.
        index: usize,
    },
    /// A ball lying still at `ball`, the keeper placed at `keeper`; never ends.
    PlacedBall {
        /// Ball centre, world frame.
        ball: Point2<World>,
        /// The keeper's start, world frame.
        keeper: Pose2<World>,
    },
}

/// One finished shot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotOutcome {
    /// Index of the shot in the script.
    pub index: usize,
    /// The shot.
    pub shot: Shot,
    /// How it ended.
    pub result: ShotResult,
}

/// The keeper as the simulated world needs it: the field it plays on, its
/// footprint, and where each shot finds it. The goalkeeper program derives it
/// from the keeper's configuration (`experiment::scout_footprint`,
/// `experiment::arc_start`), as an experiment over the same shots does.
#[derive(Clone, Debug, PartialEq)]
pub struct Arena {
    /// The field.
    pub field: Field,
    /// The keeper's footprint, for contact.
    pub footprint: BodyShape,
    /// Where each shot finds the keeper.
    pub start: ArcStart,
}
