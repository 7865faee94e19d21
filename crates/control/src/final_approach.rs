//! A path law with the posture law for the last centimetres.
//!
//! The arc and line laws converge to their path only while the keeper moves; once
//! the P-law on the along-path error has nearly stopped it, a remaining path error
//! stays. So near the target along the path (within `along_window_m`) and still off
//! the path (by more than `path_error_m`), the posture law drives the keeper to the
//! same target posture the path law aims at. The rule depends on the position only
//! (never on the commanded speed, which the two laws would fight over) and is
//! memoryless: the same state always yields the same command.

use field::{Goal, Pose2};
use kinematics::Twist;
use serde::{Deserialize, Serialize};

use crate::{ArcLaw, ArcOutput, ControlError, LineLaw, LineOutput, PostureLaw, PostureLawConfig};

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
}

impl Default for FinalApproachConfig {
    fn default() -> Self {
        Self {
            path_error_m: 0.012,
            along_window_m: 0.3,
            posture: PostureLawConfig::default(),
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
        bounds::fields!(config, "", positive_at_most(bounds::ceiling::FIELD_M): path_error_m,
            along_window_m)?;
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
            Ok((
                self.posture.command(pose, target, u_max)?,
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
