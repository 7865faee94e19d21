//! Parameters of the primitive tasks (a leaf: the keeper's configuration holds
//! them, the tasks read them through it).

use serde::{Deserialize, Serialize};

use crate::{BehaviourError, check_duration_s, check_non_negative, check_positive};

/// Parameters of the primitive tasks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// Finish the arc and line laws with the posture law (control::FinalApproach). Default: `true`.
    pub final_approach: bool,
    /// Use the report's `newRadius` for the arc (the report built it and left it off). Default: `false`.
    pub radius_adaptation: bool,
    /// Use BLOCK at all (the chapter-6 model has none). Default: `true`.
    pub block: bool,
    /// BLOCK when the ball is this close to the keeper, m (report: 0.7). Default: 0.7.
    pub block_distance_m: f64,
    /// In BLOCK stand still, as the report did (its front-camera angle was broken). Default: `false`.
    pub block_stands_still: bool,
    /// FIND_BALL once a confirmed ball has gone unseen this long, s (0: at once). Default: 0.3.
    pub find_ball_after_s: f64,
    /// Wait4Ball's safe spot: goal-frame y on the centre line, m. Default: 0.6.
    pub safe_spot_y_m: f64,
    /// Go2Area's target: goal-frame y on the centre line (inside r_min), m. Default: 0.5.
    pub go2area_y_m: f64,
    /// Speed limit of Wait4Ball and Go2Area, m/s. Default: 0.8.
    pub return_speed_mps: f64,
    /// Speed limit when driving to an interception point, m/s. Default: 1.0.
    pub intercept_speed_mps: f64,
    /// Coverage positioning: closest to the goal line, m. Default: 0.35.
    pub coverage_min_depth_m: f64,
    /// Coverage positioning: farthest from the goal centre, m. Default: 1.5.
    pub coverage_max_radius_m: f64,
    /// Coverage positioning: closest to the ball, m. Default: 0.5.
    pub coverage_min_ball_gap_m: f64,
    /// A ball within this of the body centre is blocked, m (body half-length plus ball radius). Default: 0.4.
    pub block_reach_m: f64,
    /// KICK_BALL: kick only when the kicker faces the ball within this, rad. Default: 0.2.
    pub kick_facing_tolerance_rad: f64,
    /// KICK_BALL: and the kick direction is within this of the chosen one, rad. Default: 0.15.
    pub kick_direction_tolerance_rad: f64,
    /// KICK_BALL: never kick more than this from the field direction (world +x), rad. Default: 1.3.
    pub kick_max_angle_rad: f64,
    /// KICK_BALL: orbit speed limit, m/s. Default: 0.15.
    pub kick_orbit_speed_mps: f64,
    /// KICK_BALL: turn gain to face the ball, 1/s. Default: 3.0.
    pub kick_turn_gain_per_s: f64,
    /// KICK_BALL: a direction this far (angle seen from the ball) from every opponent is open, rad. Default: 0.5.
    pub kick_clearance_rad: f64,
    /// KICK_BALL: opponents farther than this are ignored when choosing, m. Default: 4.0.
    pub kick_opponent_range_m: f64,
    /// The robot has a front camera looking where the kicker faces: BLOCK and
    /// KICK_BALL ask for it (`VisionMode::Front`) while the ball is in its view.
    /// Default: `false`.
    pub front_camera: bool,
    /// The front camera's view for that choice: ball centres at most this far
    /// from the keeper's centre, m (the 740K as mounted sees to 1.13 m). Default: 1.0.
    pub front_view_m: f64,
    /// … and at most this far off the kicker's direction, rad (the 740K's half
    /// field of view is 0.54 rad). Default: 0.45.
    pub front_view_half_angle_rad: f64,
    /// SELF_LOCALIZE: give up waiting for a result after this long, s (report §5.1.3: the
    /// algorithm must finish within 0.5 s). Default: 0.5.
    pub localize_timeout_s: f64,
    /// SELF_LOCALIZE: reject a posture more than this outside the field, m (report: 0.5). Default: 0.5.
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
            front_camera: false,
            front_view_m: 1.0,
            front_view_half_angle_rad: 0.45,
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
        check_duration_s("tasks.find_ball_after_s", self.find_ball_after_s, false)?;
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
        check_duration_s("tasks.localize_timeout_s", self.localize_timeout_s, true)?;
        check_positive("tasks.front_view_m", self.front_view_m)?;
        check_positive(
            "tasks.front_view_half_angle_rad",
            self.front_view_half_angle_rad,
        )?;
        check_non_negative(
            "tasks.localize_field_margin_m",
            self.localize_field_margin_m,
        )?;
        Ok(self)
    }
}
