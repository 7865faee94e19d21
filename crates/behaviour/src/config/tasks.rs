//! Parameters of the primitive tasks: part of the keeper's configuration, below
//! the tasks that read them (`crate::tasks`).

use serde::{Deserialize, Serialize};

use crate::{BehaviourError, MAX_DURATION_S};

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
    /// Speed limit of Wait4Ball and Go2Area with `improvements.return_to_arc`
    /// off (on, they drive the return manoeuvre on the body's limits), m/s.
    /// Default: 0.8.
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
        use bounds::ceiling::{FIELD_M, HALF_TURN_RAD, RATE_PER_S, ROBOT_SPEED_MPS};
        bounds::fields!(self, "tasks.", positive_at_most(FIELD_M): block_distance_m, safe_spot_y_m,
            go2area_y_m, coverage_min_depth_m, coverage_max_radius_m, block_reach_m,
            kick_opponent_range_m, front_view_m)?;
        bounds::fields!(self, "tasks.", positive_at_most(ROBOT_SPEED_MPS): return_speed_mps,
            intercept_speed_mps, kick_orbit_speed_mps)?;
        bounds::fields!(self, "tasks.", positive_at_most(HALF_TURN_RAD): kick_facing_tolerance_rad,
            kick_direction_tolerance_rad, kick_max_angle_rad, kick_clearance_rad,
            front_view_half_angle_rad)?;
        bounds::fields!(self, "tasks.", positive_at_most(RATE_PER_S): kick_turn_gain_per_s)?;
        bounds::fields!(self, "tasks.", non_negative_at_most(FIELD_M): coverage_min_ball_gap_m,
            localize_field_margin_m)?;
        bounds::fields!(self, "tasks.", finite_in(0.0..=MAX_DURATION_S): find_ball_after_s)?;
        bounds::fields!(self, "tasks.", positive_at_most(MAX_DURATION_S): localize_timeout_s)?;
        Ok(self)
    }
}
