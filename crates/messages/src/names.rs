//! The names the brain's decisions are told by: behaviours, the events that
//! switch them, the predicates those events test, and the primitive tasks.
//! Logs, the blackboard and a viewer read them without the brain itself.

use std::fmt;

use serde::{Deserialize, Serialize};

/// A behaviour (a state of the top-level machine).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
pub enum Behaviour {
    /// Cover the goal from an arc; the initial behaviour.
    #[default]
    FollowBall,
    /// Defend on a line; intercept shots.
    InterceptBall,
    /// The ball is lost: go to a safe spot and search.
    Wait4Ball,
    /// The ball is at the kicker: kick it away.
    KickBall,
    /// Too far out: drive straight back inside r_min.
    Go2Area,
    /// Stand still and let vision fix the pose.
    SelfLocalize,
}

impl Behaviour {
    /// Every behaviour.
    pub const ALL: [Self; 6] = [
        Self::FollowBall,
        Self::InterceptBall,
        Self::Wait4Ball,
        Self::KickBall,
        Self::Go2Area,
        Self::SelfLocalize,
    ];

    /// The report's name.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::FollowBall => "FollowBall",
            Self::InterceptBall => "InterceptBall",
            Self::Wait4Ball => "Wait4Ball",
            Self::KickBall => "KickBall",
            Self::Go2Area => "Go2Area",
            Self::SelfLocalize => "SelfLocalize",
        }
    }
}

/// A named condition on the predicates that may switch the behaviour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Event {
    /// `pose_lost` (ours): first, because every other guard but `ball_in_front`
    /// is judged in the goal frame, which a lost pose does not know.
    PoseLost,
    /// `gk_far_goal`.
    GkFarGoal,
    /// `success`.
    Success,
    /// `ball_in_front`.
    BallInFront,
    /// `ball_lost`.
    BallLost,
    /// `ball_in_dangerzone ∧ ball_moving_towards_goal`.
    Shot,
    /// `ball_in_dangerzone`.
    Danger,
    /// `gk_still ∧ localize_due` (the report's SelfLocalize condition).
    LocalizeDue,
    /// `pose_doubtful ∧ gk_still ∧ localize_due ∧ ¬ball_in_dangerzone` (ours).
    PoseDoubtful,
    /// `ball_moving_away_goal`.
    MovingAway,
    /// `¬ball_in_dangerzone ∧ ¬ball_lost`.
    NoDanger,
    /// `¬ball_in_front`.
    BallGone,
    /// `¬ball_lost`.
    BallFound,
    /// `gk_near_goal`.
    GkNearGoal,
}

impl Event {
    /// Evaluation order: the first event that holds and leaves the state wins.
    pub const PRIORITY: [Self; 14] = [
        Self::PoseLost,
        Self::GkFarGoal,
        Self::Success,
        Self::BallInFront,
        Self::BallLost,
        Self::Shot,
        Self::Danger,
        Self::LocalizeDue,
        Self::PoseDoubtful,
        Self::MovingAway,
        Self::NoDanger,
        Self::BallGone,
        Self::BallFound,
        Self::GkNearGoal,
    ];

    /// Whether the event holds for these predicates.
    #[must_use]
    pub const fn holds(self, p: PredicateSet) -> bool {
        use Predicate::*;
        match self {
            Self::PoseLost => p.has(PoseLost),
            Self::GkFarGoal => p.has(GkFarGoal),
            Self::Success => p.has(Success),
            Self::BallInFront => p.has(BallInFront),
            Self::BallLost => p.has(BallLost),
            Self::Shot => p.has(BallInDangerzone) && p.has(BallMovingTowardsGoal),
            Self::Danger => p.has(BallInDangerzone),
            Self::LocalizeDue => p.has(GkStill) && p.has(LocalizeDue),
            Self::PoseDoubtful => {
                p.has(PoseDoubtful)
                    && p.has(GkStill)
                    && p.has(LocalizeDue)
                    && !p.has(BallInDangerzone)
            }
            Self::MovingAway => p.has(BallMovingAwayGoal),
            Self::NoDanger => !p.has(BallInDangerzone) && !p.has(BallLost),
            Self::BallGone => !p.has(BallInFront),
            Self::BallFound => !p.has(BallLost),
            Self::GkNearGoal => p.has(GkNearGoal),
        }
    }

    /// The guard as written in the diagrams.
    #[must_use]
    pub const fn guard(self) -> &'static str {
        match self {
            Self::PoseLost => "pose_lost",
            Self::GkFarGoal => "gk_far_goal",
            Self::Success => "success",
            Self::BallInFront => "ball_in_front",
            Self::BallLost => "ball_lost",
            Self::Shot => "ball_in_dangerzone ∧ ball_moving_towards_goal",
            Self::Danger => "ball_in_dangerzone",
            Self::LocalizeDue => "gk_still ∧ countLocalize ≥ goLocalize",
            Self::PoseDoubtful => "pose_doubtful ∧ gk_still ∧ localize_due ∧ ¬ball_in_dangerzone",
            Self::MovingAway => "ball_moving_away_goal",
            Self::NoDanger => "¬ball_in_dangerzone ∧ ¬ball_lost",
            Self::BallGone => "¬ball_in_front",
            Self::BallFound => "¬ball_lost",
            Self::GkNearGoal => "gk_near_goal",
        }
    }
}

/// One predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Predicate {
    /// The keeper does not know where the ball is.
    BallLost,
    /// The ball is inside the danger zone.
    BallInDangerzone,
    /// The ball is right in front of the kicker.
    BallInFront,
    /// The ball moves away from the own goal.
    BallMovingAwayGoal,
    /// The ball moves towards the own goal.
    BallMovingTowardsGoal,
    /// The keeper is too far out for the arc law.
    GkFarGoal,
    /// The keeper is inside the minimum defensive arc.
    GkNearGoal,
    /// The running behaviour reported success (a kick made, a localization done).
    Success,
    /// Ours: the keeper stands still.
    GkStill,
    /// Ours: enough cycles since the last self-localization (`countLocalize ≥ goLocalize`).
    LocalizeDue,
    /// Ours: the pose estimate is doubtful (suspect, or too old).
    PoseDoubtful,
    /// Ours: vision's pose tracker lost its track; the pose may be anywhere.
    PoseLost,
}

impl Predicate {
    /// All predicates, report names first.
    pub const ALL: [Self; 12] = [
        Self::BallLost,
        Self::BallInDangerzone,
        Self::BallInFront,
        Self::BallMovingAwayGoal,
        Self::BallMovingTowardsGoal,
        Self::GkFarGoal,
        Self::GkNearGoal,
        Self::Success,
        Self::GkStill,
        Self::LocalizeDue,
        Self::PoseDoubtful,
        Self::PoseLost,
    ];

    /// The name as the report writes it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::BallLost => "ball_lost",
            Self::BallInDangerzone => "ball_in_dangerzone",
            Self::BallInFront => "ball_in_front",
            Self::BallMovingAwayGoal => "ball_moving_away_goal",
            Self::BallMovingTowardsGoal => "ball_moving_towards_goal",
            Self::GkFarGoal => "gk_far_goal",
            Self::GkNearGoal => "gk_near_goal",
            Self::Success => "success",
            Self::GkStill => "gk_still",
            Self::LocalizeDue => "localize_due",
            Self::PoseDoubtful => "pose_doubtful",
            Self::PoseLost => "pose_lost",
        }
    }

    const fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// A set of true predicates (a bit set: copyable, no allocation).
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PredicateSet(u16);

impl PredicateSet {
    /// No predicate true.
    pub const EMPTY: Self = Self(0);

    /// Whether `p` holds.
    #[must_use]
    pub const fn has(self, p: Predicate) -> bool {
        self.0 & p.bit() != 0
    }

    /// With `p` set to `value`.
    #[must_use]
    pub const fn with(self, p: Predicate, value: bool) -> Self {
        if value {
            Self(self.0 | p.bit())
        } else {
            Self(self.0 & !p.bit())
        }
    }

    /// Builds a set from the raw bits (bit i = `Predicate::ALL[i]`).
    #[must_use]
    pub const fn from_bits(bits: u16) -> Self {
        Self(bits & ((1 << Predicate::ALL.len()) - 1))
    }

    /// The raw bits.
    #[must_use]
    pub const fn bits(self) -> u16 {
        self.0
    }

    /// The true predicates, in [`Predicate::ALL`] order.
    pub fn iter(self) -> impl Iterator<Item = Predicate> {
        Predicate::ALL.into_iter().filter(move |p| self.has(*p))
    }

    /// True when the set could come from one world: a lost ball has no position
    /// or motion, the ball cannot move both ways, the keeper cannot be both near
    /// and far, and a lost pose knows nothing in the goal frame.
    #[must_use]
    pub fn is_consistent(self) -> bool {
        use Predicate::*;
        let ball = [
            BallInDangerzone,
            BallInFront,
            BallMovingAwayGoal,
            BallMovingTowardsGoal,
        ];
        let lost_with_ball = self.has(BallLost) && ball.iter().any(|p| self.has(*p));
        let both_ways = self.has(BallMovingAwayGoal) && self.has(BallMovingTowardsGoal);
        let near_and_far = self.has(GkFarGoal) && self.has(GkNearGoal);
        let goal_frame = [
            BallInDangerzone,
            BallMovingAwayGoal,
            BallMovingTowardsGoal,
            GkFarGoal,
            GkNearGoal,
        ];
        let lost_pose_in_goal_frame = self.has(PoseLost) && goal_frame.iter().any(|p| self.has(*p));
        !(lost_with_ball || both_ways || near_and_far || lost_pose_in_goal_frame)
    }
}

impl fmt::Debug for PredicateSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set()
            .entries(self.iter().map(Predicate::name))
            .finish()
    }
}

impl fmt::Display for PredicateSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for p in self.iter() {
            if !first {
                f.write_str(" ")?;
            }
            f.write_str(p.name())?;
            first = false;
        }
        Ok(())
    }
}

/// A primitive task.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Task {
    /// Cover the goal from a virtual ball at the field centre.
    #[default]
    GoCenter,
    /// Track the arc, stop on the ball's bearing (or the coverage point).
    FollowArc,
    /// The ball is not seen: stand still and look.
    FindBall,
    /// Go to the predicted interception point, or cover the goal on the line.
    Intercept,
    /// The ball is close in front: hold (report) or keep intercepting (ours),
    /// with the front camera.
    Block,
    /// Drive to a safe spot in front of the goal while searching.
    Wait4Ball,
    /// Drive straight back to a point inside r_min.
    Go2Area,
    /// Face the ball with the kicker, orbit it to the open direction, kick.
    KickBall,
    /// Stand still, request a localization, accept or reject it.
    SelfLocalize,
}

impl Task {
    /// The report's name.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::GoCenter => "GO_CENTER",
            Self::FollowArc => "FOLLOW_ARC",
            Self::FindBall => "FIND_BALL",
            Self::Intercept => "INTERCEPT",
            Self::Block => "BLOCK",
            Self::Wait4Ball => "WAIT4BALL",
            Self::Go2Area => "GO2AREA",
            Self::KickBall => "KICK_BALL",
            Self::SelfLocalize => "SELF_LOCALIZE",
        }
    }
}
