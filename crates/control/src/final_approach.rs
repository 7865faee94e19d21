//! A path law with the posture law for the last centimetres.
//!
//! The arc and line laws converge to their path only while the keeper moves; once
//! the P-law on the along-path error has nearly stopped it, a remaining path error
//! stays. So near the target along the path (within `along_window_m`) and still off
//! the path (by more than `path_error_m`), the posture law drives the keeper to the
//! same target posture the path law aims at, forwards or backwards, whichever
//! faces the target. It first turns in place, to face the target's position (or
//! put its back to it) when farther than `turn_first_m`, or to the target's
//! heading when closer, if that is more than `turn_first_rad` off: the posture
//! law spins in loops around a close target it faces away from (a keeper left
//! turned round by a save wobbled for seconds on its arc). The rule depends on
//! the pose only (never on the commanded speed, which the two laws would fight
//! over) and is memoryless: the same state always yields the same command.

use std::f64::consts::PI;

use field::{Goal, Pose2, angle_difference};
use kinematics::Twist;
use serde::{Deserialize, Serialize};

use crate::{
    ArcLaw, ArcOutput, ControlError, LineLaw, LineOutput, PostureLaw, PostureLawConfig, positive,
};

/// When the posture law takes over.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FinalApproachConfig {
    /// Path error above which the posture law takes over near the target, m. Default: 0.012.
    pub path_error_m: f64,
    /// "Near the target": the along-path distance to it below this, m. Default: 0.3.
    pub along_window_m: f64,
    /// The posture law's parameters.
    pub posture: PostureLawConfig,
    /// A heading more than this off the target's (within `turn_first_m` of
    /// it) or off facing the target (or backing onto it, farther) is first
    /// turned in place, at the posture law's heading gain, rad. Default: 0.8.
    pub turn_first_rad: f64,
    /// Within this of the target's position the turn in place is to the
    /// target's heading, farther to face it, m. Default: 0.1.
    pub turn_first_m: f64,
    /// The turn in place is at most this fast, rad/s. Default: 3.0.
    pub turn_first_max_radps: f64,
}

impl Default for FinalApproachConfig {
    fn default() -> Self {
        Self {
            path_error_m: 0.012,
            along_window_m: 0.3,
            posture: PostureLawConfig::default(),
            turn_first_rad: 0.8,
            turn_first_m: 0.1,
            turn_first_max_radps: 3.0,
        }
    }
}

/// Which law produced the command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tracking {
    /// The arc or line law.
    Path,
    /// The posture law (final approach).
    Posture,
}

/// The validated switching rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FinalApproach {
    config: FinalApproachConfig,
    posture: PostureLaw,
}

impl FinalApproach {
    /// Validates the parameters.
    pub fn new(config: FinalApproachConfig) -> Result<Self, ControlError> {
        positive("path_error_m", config.path_error_m)?;
        positive("along_window_m", config.along_window_m)?;
        positive("turn_first_rad", config.turn_first_rad)?;
        positive("turn_first_m", config.turn_first_m)?;
        positive("turn_first_max_radps", config.turn_first_max_radps)?;
        Ok(Self {
            config,
            posture: PostureLaw::new(config.posture)?,
        })
    }

    fn choose(
        &self,
        pose: Pose2<Goal>,
        path_twist: Twist,
        e1_m: f64,
        along_m: f64,
        target: Pose2<Goal>,
        u_max: f64,
    ) -> Result<(Twist, Tracking), ControlError> {
        let c = &self.config;
        if e1_m.abs() > c.path_error_m && along_m.abs() < c.along_window_m {
            let d = target.position - pose.position;
            let e = if d.norm() < c.turn_first_m {
                angle_difference(target.heading(), pose.heading())
            } else {
                let face = angle_difference(d.angle(), pose.heading());
                let back = angle_difference(d.angle() + PI, pose.heading());
                if face.abs() <= back.abs() { face } else { back }
            };
            if e.abs() > c.turn_first_rad {
                let k = c.posture.turn_gain_per_s;
                let w = (k * e).clamp(-c.turn_first_max_radps, c.turn_first_max_radps);
                return Ok((Twist::new(0.0, w), Tracking::Posture));
            }
            Ok((
                self.posture.command_either_way(pose, target, u_max)?,
                Tracking::Posture,
            ))
        } else {
            Ok((path_twist, Tracking::Path))
        }
    }

    /// The arc law towards bearing `psi_rad` on radius `radius_m`, finishing with the posture law.
    pub fn arc(
        &self,
        law: &ArcLaw,
        pose: Pose2<Goal>,
        psi_rad: f64,
        radius_m: f64,
    ) -> Result<(Twist, Tracking, ArcOutput), ControlError> {
        let out = law.command(pose, psi_rad, radius_m)?;
        let along = radius_m * (out.psi_rad - out.theta_rad);
        let (twist, tracking) = self.choose(
            pose,
            out.twist,
            out.e1_m,
            along,
            out.target,
            law.config().u_max_mps,
        )?;
        Ok((twist, tracking, out))
    }

    /// The line law towards `target_x_m` on y = `line_y_m`, finishing with the posture law.
    pub fn line(
        &self,
        law: &LineLaw,
        pose: Pose2<Goal>,
        target_x_m: f64,
        line_y_m: f64,
    ) -> Result<(Twist, Tracking, LineOutput), ControlError> {
        let out = law.command(pose, target_x_m, line_y_m)?;
        let along = out.target_x_m - pose.position.x;
        let (twist, tracking) = self.choose(
            pose,
            out.twist,
            out.e1_m,
            along,
            out.target,
            law.config().u_max_mps,
        )?;
        Ok((twist, tracking, out))
    }
}
