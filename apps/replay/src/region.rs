//! Regions of the defensive area for the summary, by ground truth in the goal frame.

use field::{Goal, Point2};
use serde::Serialize;

/// Where a frame was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    /// Goal-frame y < 0.25 m.
    GoalLine,
    /// y in [0.25, 2] m and |x| ≤ half the goal width.
    InFront,
    /// y in [0.25, 2] m and |x| > half the goal width.
    BesidePosts,
    /// y > 2 m.
    Beyond2m,
}

impl Region {
    /// All regions, in report order.
    pub const ALL: [Self; 4] = [
        Self::GoalLine,
        Self::InFront,
        Self::BesidePosts,
        Self::Beyond2m,
    ];

    /// The region of a goal-frame position for a goal of `goal_width_m`.
    #[must_use]
    pub fn of(p: Point2<Goal>, goal_width_m: f64) -> Self {
        if p.y < 0.25 {
            Self::GoalLine
        } else if p.y > 2.0 {
            Self::Beyond2m
        } else if p.x.abs() <= goal_width_m / 2.0 {
            Self::InFront
        } else {
            Self::BesidePosts
        }
    }

    /// Name for reports.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::GoalLine => "goal line",
            Self::InFront => "in front",
            Self::BesidePosts => "beside posts",
            Self::Beyond2m => "beyond 2 m",
        }
    }
}
