//! The control laws the tasks drive with, built once from the configuration.

use control::{ArcLaw, ControlError, FinalApproach, Interception, LineLaw, PostureLaw};
use field::{Goal, Point2, Pose2};
use kinematics::Twist;

use crate::config::GoalkeeperConfig;
use crate::{BehaviourError, in_table};

/// Every control law of the keeper, validated.
#[derive(Clone, Debug)]
pub struct Laws {
    /// FollowBall's arc law.
    pub arc: ArcLaw,
    /// The arc law for a keeper turned round on its arc: the same law with the
    /// kicker on the other side, so its equilibrium heading is the arc's the
    /// other way round (`improvements.return_either_way`).
    pub arc_turned: ArcLaw,
    /// InterceptBall's line law.
    pub line: LineLaw,
    /// The posture law (Wait4Ball, Go2Area, interception points).
    pub posture: PostureLaw,
    /// The posture-law finish of the path laws, when `tasks.final_approach`.
    pub finish: Option<FinalApproach>,
    /// The line crossing prediction.
    pub interception: Interception,
}

impl Laws {
    /// Builds (and so validates) every law of `config`; the final approach is
    /// validated even when `tasks.final_approach` leaves it unused.
    pub fn new(config: &GoalkeeperConfig) -> Result<Self, BehaviourError> {
        // The final approach's own posture law first, so that its errors name
        // their table (`final_approach.posture.h`, not `final_approach.h`).
        PostureLaw::new(config.final_approach.posture)
            .map_err(in_table("final_approach.posture"))?;
        let finish =
            FinalApproach::new(config.final_approach).map_err(in_table("final_approach"))?;
        Ok(Self {
            arc: ArcLaw::new(config.arc, config.kicker).map_err(in_table("arc"))?,
            arc_turned: ArcLaw::new(config.arc, config.kicker.other()).map_err(in_table("arc"))?,
            line: LineLaw::new(config.line, config.kicker).map_err(in_table("line"))?,
            posture: PostureLaw::new(config.posture).map_err(in_table("posture"))?,
            finish: config.tasks.final_approach.then_some(finish),
            interception: Interception::new(config.interception)
                .map_err(in_table("interception"))?,
        })
    }

    /// The arc law towards bearing `psi` on an arc of `radius_m` (finished with the
    /// posture law when configured); the twist and the law's own target.
    pub fn arc_to(
        &self,
        keeper: Pose2<Goal>,
        psi: f64,
        radius_m: f64,
    ) -> Result<(Twist, Point2<Goal>), ControlError> {
        Ok(match &self.finish {
            Some(f) => {
                let (twist, _, out) = f.arc(&self.arc, keeper, psi, radius_m)?;
                (twist, out.target.position)
            }
            None => {
                let out = self.arc.command(keeper, psi, radius_m)?;
                (out.twist, out.target.position)
            }
        })
    }

    /// The line law to (x, y) (finished with the posture law when configured).
    pub fn line_to(&self, keeper: Pose2<Goal>, x: f64, y: f64) -> Result<Twist, ControlError> {
        Ok(match &self.finish {
            Some(f) => f.line(&self.line, keeper, x, y)?.0,
            None => self.line.command(keeper, x, y)?.twist,
        })
    }

    /// The posture law, driving backwards when the target lies behind the keeper
    /// (`control::PostureLaw::command_either_way`).
    pub fn posture_to(
        &self,
        keeper: Pose2<Goal>,
        target: Pose2<Goal>,
        u_max: f64,
    ) -> Result<Twist, ControlError> {
        self.posture.command_either_way(keeper, target, u_max)
    }
}
