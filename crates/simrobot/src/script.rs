//! What the simulated game plays, where, and what came of it.

use field::{Field, Goal, Point2, Pose2, World};
use kinematics::Twist;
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
    /// Shots of a set played in a row by one keeper, never placed again (an
    /// in-game series, see [`Series`]).
    Series(Series),
    /// A ball lying still at `ball`, the keeper placed at `keeper`; never ends.
    PlacedBall {
        /// Ball centre, world frame.
        ball: Point2<World>,
        /// The keeper's start, world frame.
        keeper: Pose2<World>,
    },
}

/// Consecutive shots with the same keeper: only the first shot places it (at
/// the arena's start, with a restart); after each shot ends the next ball lies
/// still at its kick point for `gap_s`, in view, while the keeper goes on from
/// wherever the last shot left it, and then it is kicked. The ball gets to its
/// kick point at once (a teleport), or with `ball_return_mps` it rolls there
/// in view first, in a straight line from where the last shot's ball ended. The keeper's body is
/// stopped where it is at each kick and at each gap's start (the shot physics
/// starts a body at rest), or with `carry_motion` it moves on through both at
/// the speeds it had; its odometry runs on, as on a robot nobody lifts.
/// The shots are seeded as those of the set from `first_index` on.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The shots, in order.
    pub shots: Vec<Shot>,
    /// The set index of `shots[0]`.
    pub first_index: usize,
    /// From one shot's end to the next kick, s, in [0, 60].
    pub gap_s: f64,
    /// Share of omni frames that show an orange ghost (uniform over the own
    /// half, seeded from the world's `seed` and `first_index`) instead of the
    /// ball, in [0, 1].
    pub ghost_rate: f64,
    /// The next ball is rolled to its kick point off at this speed, m/s, in
    /// (0, 12], from where the last one ended, decelerating uniformly to rest
    /// there, before it lies there for `gap_s`; `None`: it appears there when
    /// the last shot ends.
    pub ball_return_mps: Option<f64>,
    /// The keeper's body keeps its speeds through each gap's start and each
    /// kick (a robot nobody stops); `false`: it is stopped there.
    pub carry_motion: bool,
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
    /// Where the keeper stood at the kick: the arena's start for the
    /// shot, or in a [`Series`] wherever the shot before left it.
    pub kicked_from: Pose2<Goal>,
    /// How the keeper's body moved at the kick: at rest but in a [`Series`]
    /// that carries its motion.
    #[serde(default)]
    pub kicked_with: Twist,
    /// Frames the camera delivered during the shot (from the kick to its end):
    /// the control cycles of a loop paced by the camera.
    pub frames: u32,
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
