//! Primitive tasks: the states inside each behaviour (report §3.3.2, Figs. 3.5–3.6).
//!
//! FollowBall = GO_CENTER (a virtual ball at the field centre; the initial task),
//! FOLLOW_ARC, FIND_BALL. InterceptBall = FIND_BALL, INTERCEPT, BLOCK. The other
//! behaviours have one task each: WAIT4BALL (safe spot while searching),
//! GO2AREA (posture law back inside r_min), KICK_BALL, SELF_LOCALIZE.
//! Their control is in [`crate::goalkeeper`]; the choice is [`select`].

use serde::{Deserialize, Serialize};

use crate::{BehaviourError, check_non_negative, check_positive};
use messages::{Behaviour, Task};

/// Parameters of the primitive tasks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// Finish the arc and line laws with the posture law (control::FinalApproach).
    pub final_approach: bool,
    /// Use the report's `newRadius` for the arc (the report built it and left it off).
    pub radius_adaptation: bool,
    /// Use BLOCK at all (the chapter-6 model has none).
    pub block: bool,
    /// BLOCK when the ball is this close to the keeper, m (report: 0.7).
    pub block_distance_m: f64,
    /// In BLOCK stand still, as the report did (its front-camera angle was broken).
    pub block_stands_still: bool,
    /// FIND_BALL once a confirmed ball has gone unseen this long, s (0: at once).
    pub find_ball_after_s: f64,
    /// Wait4Ball's safe spot: goal-frame y on the centre line, m.
    pub safe_spot_y_m: f64,
    /// Go2Area's target: goal-frame y on the centre line (inside r_min), m.
    pub go2area_y_m: f64,
    /// Speed limit of Wait4Ball and Go2Area, m/s.
    pub return_speed_mps: f64,
    /// Speed limit when driving to an interception point, m/s.
    pub intercept_speed_mps: f64,
    /// Coverage positioning: closest to the goal line, m.
    pub coverage_min_depth_m: f64,
    /// Coverage positioning: farthest from the goal centre, m.
    pub coverage_max_radius_m: f64,
    /// Coverage positioning: closest to the ball, m.
    pub coverage_min_ball_gap_m: f64,
    /// A ball within this of the body centre is blocked, m (body half-length plus ball radius).
    pub block_reach_m: f64,
    /// KICK_BALL: kick only when the kicker faces the ball within this, rad.
    pub kick_facing_tolerance_rad: f64,
    /// KICK_BALL: and the kick direction is within this of the chosen one, rad.
    pub kick_direction_tolerance_rad: f64,
    /// KICK_BALL: never kick more than this from the field direction (world +x), rad.
    pub kick_max_angle_rad: f64,
    /// KICK_BALL: orbit speed limit, m/s.
    pub kick_orbit_speed_mps: f64,
    /// KICK_BALL: turn gain to face the ball, 1/s.
    pub kick_turn_gain_per_s: f64,
    /// KICK_BALL: a direction this far (angle seen from the ball) from every opponent is open, rad.
    pub kick_clearance_rad: f64,
    /// KICK_BALL: opponents farther than this are ignored when choosing, m.
    pub kick_opponent_range_m: f64,
    /// SELF_LOCALIZE: give up waiting for a result after this long, s (report §5.1.3: the
    /// algorithm must finish within 0.5 s).
    pub localize_timeout_s: f64,
    /// SELF_LOCALIZE: reject a posture more than this outside the field, m (report: 0.5).
    pub localize_field_margin_m: f64,
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            final_approach: true,
            radius_adaptation: false,
            block: true,
            block_distance_m: 0.7,
            block_stands_still: false,
            find_ball_after_s: 0.3,
            safe_spot_y_m: 0.6,
            go2area_y_m: 0.5,
            return_speed_mps: 0.8,
            intercept_speed_mps: 1.0,
            coverage_min_depth_m: 0.35,
            coverage_max_radius_m: 1.5,
            coverage_min_ball_gap_m: 0.5,
            block_reach_m: 0.4,
            kick_facing_tolerance_rad: 0.2,
            kick_direction_tolerance_rad: 0.15,
            kick_max_angle_rad: 1.3,
            kick_orbit_speed_mps: 0.15,
            kick_clearance_rad: 0.5,
            kick_turn_gain_per_s: 3.0,
            kick_opponent_range_m: 4.0,
            localize_timeout_s: 0.5,
            localize_field_margin_m: 0.5,
        }
    }
}

impl TaskConfig {
    /// The report's tasks: no posture finish, BLOCK stands still, FIND_BALL at once.
    #[must_use]
    pub fn report() -> Self {
        Self {
            final_approach: false,
            block_stands_still: true,
            find_ball_after_s: 0.0,
            ..Self::default()
        }
    }

    /// Validates every parameter.
    pub fn validate(self) -> Result<Self, BehaviourError> {
        check_positive("tasks.block_distance_m", self.block_distance_m)?;
        check_non_negative("tasks.find_ball_after_s", self.find_ball_after_s)?;
        check_positive("tasks.safe_spot_y_m", self.safe_spot_y_m)?;
        check_positive("tasks.go2area_y_m", self.go2area_y_m)?;
        check_positive("tasks.return_speed_mps", self.return_speed_mps)?;
        check_positive("tasks.intercept_speed_mps", self.intercept_speed_mps)?;
        check_positive("tasks.coverage_min_depth_m", self.coverage_min_depth_m)?;
        check_positive("tasks.coverage_max_radius_m", self.coverage_max_radius_m)?;
        check_non_negative(
            "tasks.coverage_min_ball_gap_m",
            self.coverage_min_ball_gap_m,
        )?;
        check_positive("tasks.block_reach_m", self.block_reach_m)?;
        check_positive(
            "tasks.kick_facing_tolerance_rad",
            self.kick_facing_tolerance_rad,
        )?;
        check_positive(
            "tasks.kick_direction_tolerance_rad",
            self.kick_direction_tolerance_rad,
        )?;
        check_positive("tasks.kick_max_angle_rad", self.kick_max_angle_rad)?;
        check_positive("tasks.kick_orbit_speed_mps", self.kick_orbit_speed_mps)?;
        check_positive("tasks.kick_turn_gain_per_s", self.kick_turn_gain_per_s)?;
        check_positive("tasks.kick_opponent_range_m", self.kick_opponent_range_m)?;
        check_positive("tasks.kick_clearance_rad", self.kick_clearance_rad)?;
        check_positive("tasks.localize_timeout_s", self.localize_timeout_s)?;
        check_non_negative(
            "tasks.localize_field_margin_m",
            self.localize_field_margin_m,
        )?;
        Ok(self)
    }
}

/// What the task choice looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskInputs {
    /// A confirmed ball has been seen since the start.
    pub ball_seen_once: bool,
    /// The ball is usable now (confirmed and not unseen for too long).
    pub ball_usable: bool,
    /// The ball is within the BLOCK distance (and BLOCK is enabled).
    pub ball_close: bool,
}

/// The primitive task for `behaviour` (explicit `match`): FollowBall starts in
/// GO_CENTER until a ball is seen, and both defending behaviours fall back to
/// FIND_BALL while the ball is not usable.
#[must_use]
pub const fn select(behaviour: Behaviour, i: TaskInputs) -> Task {
    match (behaviour, i.ball_seen_once, i.ball_usable, i.ball_close) {
        (Behaviour::FollowBall, false, false, _) => Task::GoCenter,
        (Behaviour::FollowBall | Behaviour::InterceptBall, _, false, _) => Task::FindBall,
        (Behaviour::FollowBall, _, true, _) => Task::FollowArc,
        (Behaviour::InterceptBall, _, true, true) => Task::Block,
        (Behaviour::InterceptBall, _, true, false) => Task::Intercept,
        (Behaviour::Wait4Ball, ..) => Task::Wait4Ball,
        (Behaviour::KickBall, ..) => Task::KickBall,
        (Behaviour::Go2Area, ..) => Task::Go2Area,
        (Behaviour::SelfLocalize, ..) => Task::SelfLocalize,
    }
}
