//! The report's predicates (§3.1.1), each a small pure function of the
//! keeper's beliefs, with hysteresis where a boundary would make it chatter.
//!
//! The eight report names are kept exactly. Four more (`gk_still`,
//! `localize_due`, `pose_doubtful`, `pose_lost`) are the conditions the report's
//! Fig. 3.4 and our SelfLocalize need; they are marked as ours.
//!
//! Reading of the report's definitions: `gk_near_goal` is "inside the minimum
//! defensive arc" (r < r_min) and `gk_far_goal` "outside" — taken as outside the
//! region where the arc law still works (the report saw it fail beyond 0.75 m
//! from the arc), else a keeper standing on its own arc would be "far". Between
//! the two neither holds, which is the hysteresis of Go2Area.

use control::DangerZone;
use field::{Goal, Point2, Pose2, Vector2};
use serde::{Deserialize, Serialize};

use crate::{BehaviourError, MAX_DURATION_S};
use messages::{BallEstimate, Predicate, PredicateSet};

/// The most cycles between self-localizations: an hour at 30 Hz (0 turns
/// them off; a longer gap is that).
pub const MAX_GO_LOCALIZE: u32 = 108_000;

/// Parameters of the predicates. Defaults are ours; [`PredicateConfig::report`]
/// gives the report's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredicateConfig {
    /// The danger zone (report chapter 6: w = 5 m, h = 4.5 m).
    pub danger_zone: DangerZone,
    /// Hysteresis of `ball_in_dangerzone`: enter 1× inside, leave 1× outside, m. Default: 0.1.
    pub danger_hysteresis_m: f64,
    /// `ball_in_front`: ball centre within this of the keeper centre, m. Default: 0.45.
    pub front_distance_m: f64,
    /// `ball_in_front`: and within this of the kicker's direction, rad. Default: 0.5.
    pub front_half_angle_rad: f64,
    /// `ball_in_front` stays true until the ball is this much further out, m. Default: 0.1.
    pub front_hysteresis_m: f64,
    /// `ball_moving_towards_goal` turns on above this approach speed, m/s (report: 0.8). Default: 0.8.
    pub towards_speed_mps: f64,
    /// … and off below this one, m/s. Default: 0.5.
    pub towards_release_mps: f64,
    /// `ball_moving_away_goal` above this receding speed, m/s. Default: 0.3.
    pub away_speed_mps: f64,
    /// Approach speed counts only beyond this many velocity standard deviations
    /// (0: ignore the uncertainty, as the report did). Default: 1.0.
    pub velocity_sigmas: f64,
    /// When set, `ball_moving_towards_goal` also needs the ball's path to cross
    /// the goal line within the mouth widened by `aim_margin_m` (ours). Default: `true`.
    pub require_on_target: bool,
    /// Widening of the mouth for `require_on_target`, m (each side). Default: 0.5.
    pub aim_margin_m: f64,
    /// `gk_far_goal` beyond this distance from the goal centre, m. Default: 2.0.
    pub far_m: f64,
    /// `gk_far_goal` stays until the keeper is this much closer, m. Default: 0.3.
    pub far_hysteresis_m: f64,
    /// `gk_near_goal` inside this distance (the minimum arc r_min), m. Default: 0.8.
    pub near_m: f64,
    /// `gk_still`: |u| below this, m/s. Default: 0.03.
    pub still_speed_mps: f64,
    /// `gk_still`: |ω| below this, rad/s. Default: 0.1.
    pub still_turn_radps: f64,
    /// `localize_due`: cycles between self-localizations (report `goLocalize` = 25);
    /// 0 disables self-localization; at most [`MAX_GO_LOCALIZE`]. Default: 25.
    pub go_localize: u32,
    /// `pose_doubtful`: an odometry pose older than this since its last fix, s. Default: 30.0.
    pub max_pose_age_s: f64,
}

impl Default for PredicateConfig {
    fn default() -> Self {
        Self {
            danger_zone: DangerZone::default(),
            danger_hysteresis_m: 0.1,
            front_distance_m: 0.45,
            front_half_angle_rad: 0.5,
            front_hysteresis_m: 0.1,
            towards_speed_mps: 0.8,
            towards_release_mps: 0.5,
            away_speed_mps: 0.3,
            velocity_sigmas: 1.0,
            require_on_target: true,
            aim_margin_m: 0.5,
            far_m: 2.0,
            far_hysteresis_m: 0.3,
            near_m: 0.8,
            still_speed_mps: 0.03,
            still_turn_radps: 0.1,
            go_localize: 25,
            max_pose_age_s: 30.0,
        }
    }
}

impl PredicateConfig {
    /// The report's predicates: no uncertainty, no aim test, the danger zone
    /// hysteresis kept small.
    #[must_use]
    pub fn report() -> Self {
        Self {
            velocity_sigmas: 0.0,
            require_on_target: false,
            towards_release_mps: 0.8,
            ..Self::default()
        }
    }

    /// Validates every parameter.
    pub fn validate(self) -> Result<Self, BehaviourError> {
        use bounds::ceiling::{
            BALL_SPEED_MPS, FIELD_M, HALF_TURN_RAD, ROBOT_SPEED_MPS, SIGMAS, TURN_RATE_RADPS,
        };
        self.danger_zone
            .validate()
            .map_err(crate::in_table("predicates"))?;
        bounds::fields!(self, "predicates.", positive_at_most(FIELD_M): front_distance_m, near_m,
            far_m)?;
        bounds::fields!(self, "predicates.", positive_at_most(HALF_TURN_RAD): front_half_angle_rad)?;
        bounds::fields!(self, "predicates.", positive_at_most(BALL_SPEED_MPS): towards_speed_mps,
            towards_release_mps, away_speed_mps)?;
        bounds::fields!(self, "predicates.", positive_at_most(ROBOT_SPEED_MPS): still_speed_mps)?;
        bounds::fields!(self, "predicates.", positive_at_most(TURN_RATE_RADPS): still_turn_radps)?;
        bounds::fields!(self, "predicates.", non_negative_at_most(FIELD_M): danger_hysteresis_m,
            front_hysteresis_m, aim_margin_m, far_hysteresis_m)?;
        bounds::fields!(self, "predicates.", non_negative_at_most(SIGMAS): velocity_sigmas)?;
        bounds::count_in(
            "predicates.go_localize",
            u64::from(self.go_localize),
            0..=u64::from(MAX_GO_LOCALIZE),
        )?;
        bounds::fields!(self, "predicates.", positive_at_most(MAX_DURATION_S): max_pose_age_s)?;
        bounds::require(
            "predicates.towards_release_mps",
            self.towards_release_mps,
            self.towards_release_mps <= self.towards_speed_mps,
            "must not exceed towards_speed_mps",
        )?;
        bounds::require(
            "predicates.far_m",
            self.far_m,
            self.far_m - self.far_hysteresis_m > self.near_m,
            "far_m − far_hysteresis_m must exceed near_m",
        )?;
        Ok(self)
    }
}

/// The ball in the goal frame, as the predicates see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallView {
    /// Position, m.
    pub position: Point2<Goal>,
    /// Velocity and its standard deviation (0 when unknown), if known.
    pub velocity: Option<(Vector2<Goal>, f64)>,
    /// Position standard deviation (the larger axis; 0 when unknown), m.
    pub position_std_m: f64,
}

/// What the predicates are computed from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredicateInputs {
    /// The ball, if the tracker has a valid one.
    pub ball: Option<BallView>,
    /// The tracker's raw estimate (for `ball_lost`).
    pub estimate: BallEstimate,
    /// The keeper's pose, goal frame.
    pub keeper: Pose2<Goal>,
    /// The keeper's body velocity (measured, or the last command).
    pub keeper_twist: kinematics::Twist,
    /// The floor mouse says the floor does not move under the keeper (`None`: no mouse).
    pub floor_still: Option<bool>,
    /// The behaviour's own success flag from the last cycle.
    pub success: bool,
    /// Cycles since the last self-localization (`countLocalize`).
    pub localize_count: u32,
    /// The pose is flagged suspect by the caller.
    pub pose_suspect: bool,
    /// Age of the pose fix, s (`None`: ground truth, never doubtful).
    pub pose_age_s: Option<f64>,
    /// Vision's pose tracker lost its track: the goal frame is unknown.
    pub pose_lost: bool,
    /// The goal mouth's width (the field's), m.
    pub mouth_width_m: f64,
    /// The kicker's mounting direction in the robot frame (the configured side), rad.
    pub kicker_mount_rad: f64,
}

/// `ball_lost`: the tracker holds no valid ball.
#[must_use]
pub fn ball_lost(estimate: &BallEstimate) -> bool {
    !estimate.is_valid()
}

/// `ball_in_dangerzone`, entering `margin` inside the zone and leaving `margin` outside.
#[must_use]
pub fn ball_in_dangerzone(
    ball: Option<&BallView>,
    zone: &DangerZone,
    margin_m: f64,
    was: bool,
) -> bool {
    let m = if was { margin_m } else { -margin_m };
    ball.is_some_and(|b| zone.contains(b.position, m))
}

/// Extra half-angle `ball_in_front` keeps once true, rad (the kicker turns onto the ball).
const FRONT_ANGLE_HYSTERESIS_RAD: f64 = 0.4;

/// `ball_in_front`: within `distance` of the keeper and `half_angle` of the
/// kicker's direction (mounted at `kicker_mount_rad` in the robot frame).
#[must_use]
pub fn ball_in_front(
    ball: Option<&BallView>,
    keeper: Pose2<Goal>,
    kicker_mount_rad: f64,
    c: &PredicateConfig,
    was: bool,
) -> bool {
    let Some(b) = ball else { return false };
    let rel = b.position - keeper.position;
    let (reach, cone) = if was {
        (
            c.front_distance_m + c.front_hysteresis_m,
            c.front_half_angle_rad + FRONT_ANGLE_HYSTERESIS_RAD,
        )
    } else {
        (c.front_distance_m, c.front_half_angle_rad)
    };
    let off_axis = field::angle_difference(rel.angle(), keeper.heading() + kicker_mount_rad);
    rel.norm() <= reach && off_axis.abs() <= cone
}

/// Approach speed towards the goal line (−v_y in the goal frame) less `sigmas`
/// standard deviations.
fn approach_speed(v: Vector2<Goal>, std: f64, sigmas: f64) -> f64 {
    -v.y - sigmas * std
}

/// `ball_moving_towards_goal`, on above `towards_speed_mps`, off below `towards_release_mps`.
#[must_use]
pub fn ball_moving_towards_goal(
    ball: Option<&BallView>,
    c: &PredicateConfig,
    mouth_width_m: f64,
    was: bool,
) -> bool {
    let Some(b) = ball else { return false };
    let Some((v, std)) = b.velocity else {
        return false;
    };
    let threshold = if was {
        c.towards_release_mps
    } else {
        c.towards_speed_mps
    };
    if approach_speed(v, std, c.velocity_sigmas) <= threshold {
        return false;
    }
    if !c.require_on_target {
        return true;
    }
    // Where the straight path meets y = 0 (v.y < 0 here).
    let x_cross = b.position.x + v.x * (-b.position.y / v.y);
    x_cross.abs() <= mouth_width_m / 2.0 + c.aim_margin_m
}

/// `ball_moving_away_goal`: receding faster than `away_speed_mps` (beyond the
/// uncertainty); once true, until below half of it.
#[must_use]
pub fn ball_moving_away_goal(ball: Option<&BallView>, c: &PredicateConfig, was: bool) -> bool {
    let threshold = if was {
        0.5 * c.away_speed_mps
    } else {
        c.away_speed_mps
    };
    ball.and_then(|b| b.velocity)
        .is_some_and(|(v, std)| v.y - c.velocity_sigmas * std > threshold)
}

/// `gk_far_goal`: beyond `far_m` from the goal centre, until back within `far_m − hysteresis`.
#[must_use]
pub fn gk_far_goal(keeper: Pose2<Goal>, c: &PredicateConfig, was: bool) -> bool {
    let limit = if was {
        c.far_m - c.far_hysteresis_m
    } else {
        c.far_m
    };
    keeper.position.coords().norm() > limit
}

/// `gk_near_goal`: inside the minimum defensive arc.
#[must_use]
pub fn gk_near_goal(keeper: Pose2<Goal>, c: &PredicateConfig) -> bool {
    keeper.position.coords().norm() < c.near_m
}

/// `gk_still` (ours): the body velocity is below both thresholds. With a
/// floor mouse (`floor`), the floor's word replaces the wheels' speed — wheels
/// that spin in place are no motion, a push the wheels do not feel is — and
/// the wheels still say whether the body turns (a mouse at the centre cannot).
#[must_use]
pub fn gk_still(twist: kinematics::Twist, floor: Option<bool>, c: &PredicateConfig) -> bool {
    let turning = twist.angular_radps.abs() >= c.still_turn_radps;
    let moving = floor.map_or(twist.linear_mps.abs() >= c.still_speed_mps, |still| !still);
    !moving && !turning
}

/// `localize_due` (ours): `countLocalize` has reached `goLocalize` (never when 0).
#[must_use]
pub fn localize_due(count: u32, c: &PredicateConfig) -> bool {
    c.go_localize > 0 && count >= c.go_localize
}

/// `pose_doubtful` (ours): flagged suspect, or the last fix is older than allowed.
#[must_use]
pub fn pose_doubtful(suspect: bool, age_s: Option<f64>, c: &PredicateConfig) -> bool {
    age_s.is_some() && (suspect || age_s.is_some_and(|a| a > c.max_pose_age_s))
}

/// All predicates for this cycle; `previous` feeds the hysteresis.
#[must_use]
pub fn evaluate(c: &PredicateConfig, i: &PredicateInputs, previous: PredicateSet) -> PredicateSet {
    use Predicate::*;
    // A lost pose puts ball and keeper anywhere in the goal frame: every
    // goal-frame predicate is false (`ball_in_front` is relative, it stays).
    let known = !i.pose_lost;
    let ball = i.ball.as_ref().filter(|_| known);
    let towards = ball_moving_towards_goal(
        ball,
        c,
        i.mouth_width_m,
        previous.has(BallMovingTowardsGoal),
    );
    PredicateSet::EMPTY
        .with(BallLost, ball_lost(&i.estimate))
        .with(
            BallInDangerzone,
            ball_in_dangerzone(
                ball,
                &c.danger_zone,
                c.danger_hysteresis_m,
                previous.has(BallInDangerzone),
            ),
        )
        .with(
            BallInFront,
            ball_in_front(
                i.ball.as_ref(),
                i.keeper,
                i.kicker_mount_rad,
                c,
                previous.has(BallInFront),
            ),
        )
        .with(BallMovingTowardsGoal, towards)
        .with(
            BallMovingAwayGoal,
            !towards && ball_moving_away_goal(ball, c, previous.has(BallMovingAwayGoal)),
        )
        .with(
            GkFarGoal,
            known && gk_far_goal(i.keeper, c, previous.has(GkFarGoal)),
        )
        .with(GkNearGoal, known && gk_near_goal(i.keeper, c))
        .with(Success, i.success)
        .with(GkStill, gk_still(i.keeper_twist, i.floor_still, c))
        .with(LocalizeDue, localize_due(i.localize_count, c))
        .with(PoseDoubtful, pose_doubtful(i.pose_suspect, i.pose_age_s, c))
        .with(PoseLost, i.pose_lost)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gk_still_from_the_floor_when_there_is_a_mouse() {
        let c = PredicateConfig::default();
        let driving = kinematics::Twist::new(0.5, 0.0);
        let standing = kinematics::Twist::ZERO;
        // No mouse: the wheels say.
        assert!(!gk_still(driving, None, &c) && gk_still(standing, None, &c));
        // Wheels spinning in place, the floor still: still.
        assert!(gk_still(driving, Some(true), &c));
        // Wheels standing, pushed: not still.
        assert!(!gk_still(standing, Some(false), &c));
        // Turning on the spot over a mouse at the centre: not still.
        assert!(!gk_still(kinematics::Twist::new(0.0, 1.0), Some(true), &c));
    }
}
