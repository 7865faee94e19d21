//! The defender as a role of its own on a robot: a [`RoleBrain`] the runtime's
//! loop runs exactly as it runs the keeper's `CycleCore` (same devices,
//! watchdog, safe start, recording and team wiring). Each cycle it takes its
//! pose from odometry, drives to its post with the posture law, keeps the
//! ball its camera sees inside its field of view and range, and tells the team
//! its pose and that ball.

use blackboard::{GlobalEntry, RobotId, Role};
use control::{PostureLaw, PostureLawConfig};
use cycle::{RoleBrain, Sensed};
use field::{Goal, Point2, Pose2, Transform, World};
use hardware::Timestamp;
use kinematics::Twist;
use messages::{
    BallEstimate, BallSource, CycleOutput, KickCommand, PoseEstimate, PoseSource, Trace,
    TrackStatus, VelocityEstimate, VisionMode,
};

use crate::{DefenderConfig, DefenderError, Lookout};

/// Speed limit on the way to its post, m/s.
const POST_SPEED_MPS: f64 = 0.5;
/// Closer to its post than this it stands, m.
const AT_POST_M: f64 = 0.05;

/// The defender's brain: its post, what it has seen, where it believes it is.
#[derive(Debug)]
pub struct DefenderBrain {
    lookout: Lookout,
    law: PostureLaw,
    estimate: Option<PoseEstimate>,
    /// When odometry last answered (the estimate's age counts from there).
    odometry_at: Option<Timestamp>,
}

impl DefenderBrain {
    /// A defender with its post and eyes from `config`, on the field whose
    /// goal frame `to_goal` maps into.
    ///
    /// # Errors
    /// A bad configuration.
    pub fn new(
        config: DefenderConfig,
        to_goal: Transform<World, Goal>,
    ) -> Result<Self, DefenderError> {
        let lookout = Lookout::new(config, to_goal)?;
        let law = PostureLaw::new(PostureLawConfig {
            arrival_m: AT_POST_M,
            ..PostureLawConfig::default()
        })?;
        Ok(Self {
            lookout,
            law,
            estimate: None,
            odometry_at: None,
        })
    }

    /// Its post, world frame.
    #[must_use]
    pub fn post(&self) -> Pose2<World> {
        self.lookout.to_world.pose(self.lookout.config.pose())
    }

    /// The pose from this cycle's odometry, or the last one, suspect, when the
    /// base did not answer. Its odometry is defined on the world frame where it
    /// is placed and never corrected: read as world poses, drift and all.
    fn update_pose(&mut self, s: &Sensed) {
        match s.odometry {
            Some(o) if o.pose.is_finite() => {
                self.odometry_at = Some(o.measured_at);
                self.estimate = Some(PoseEstimate {
                    pose: Transform::aligned().pose(o.pose),
                    source: PoseSource::Odometry,
                    age_s: 0.0,
                    suspect: false,
                });
            }
            _ => {
                if let (Some(e), Some(at)) = (self.estimate.as_mut(), self.odometry_at) {
                    e.age_s = s.now.saturating_since(at).as_secs_f64();
                    e.suspect = true;
                }
            }
        }
    }

    /// Keeps this frame's ball if it lies inside its view from where it
    /// stands; true when it did.
    fn look(&mut self, s: &Sensed, pose: Pose2<World>) -> bool {
        let Some(seen) = s.frame.ball else {
            return false;
        };
        let world = pose.robot_to_frame().point(seen.position);
        let l = &mut self.lookout;
        let me = l.to_goal.pose(pose);
        let p = l.to_goal.point(world);
        let kept = p.is_finite() && l.config.sees_from(me, p);
        if kept {
            l.see(s.frame.captured_at.as_secs_f64(), p);
        }
        kept
    }

    /// Drives to its post; stands there (and on a pose it cannot use).
    fn drive(&self, pose: Pose2<World>) -> Twist {
        let post = self.post();
        if pose.position.distance(post.position) < AT_POST_M {
            return Twist::ZERO;
        }
        self.law
            .command(pose, post, POST_SPEED_MPS)
            .unwrap_or(Twist::ZERO)
    }

    /// The ball it would tell the team now, as the trace's estimate
    /// (`accepted`: a sighting was kept this cycle).
    fn estimate(&self, now_s: f64, from: Point2<Goal>, accepted: bool) -> BallEstimate {
        match self.lookout.ball(now_s, from) {
            Some(b) => BallEstimate {
                status: TrackStatus::Tracking,
                position: b.position,
                position_std_m: b.spread_m,
                velocity: b.velocity_mps.map(|v| VelocityEstimate {
                    velocity_mps: v,
                    std_mps: None,
                }),
                age_s: b.age_s,
                accepted_detection: accepted,
            },
            None => BallEstimate::default(),
        }
    }
}

impl RoleBrain for DefenderBrain {
    /// Its command and, in the trace, its ball and its post as the target (the
    /// trace's keeper names keep their defaults: a defender has none of them).
    fn step(&mut self, s: &Sensed) -> CycleOutput {
        if s.restart {
            self.lookout.forget();
        }
        self.update_pose(s);
        let pose = self.estimate.map(|e| e.pose);
        let accepted = pose.is_some_and(|p| self.look(s, p));
        let now_s = s.now.as_secs_f64();
        let l = &self.lookout;
        let from = pose.map_or(l.config.pose().position, |p| l.to_goal.point(p.position));
        CycleOutput {
            twist: pose.map_or(Twist::ZERO, |p| self.drive(p)),
            kick: KickCommand::Hold,
            vision: VisionMode::Up,
            pose_correction: None,
            trace: Trace {
                time_s: now_s,
                behaviour: messages::Behaviour::default(),
                task: messages::Task::default(),
                predicates: messages::PredicateSet::default(),
                last_switch: None,
                switches_this_cycle: 0,
                switch_pending: None,
                ball: self.estimate(now_s, from, accepted),
                target: Some(self.post().position),
                fault: None,
                ball_source: if s.frame.ball.is_some() {
                    BallSource::Own
                } else {
                    BallSource::None
                },
            },
        }
    }

    fn reset(&mut self, _now: Timestamp) {
        self.lookout.forget();
    }

    fn pose_estimate(&self) -> Option<PoseEstimate> {
        self.estimate
    }

    /// Its pose (odometry) and the ball it saw last, if not forgotten.
    fn team_entry(&self, robot: RobotId, sensed: &Sensed, out: &CycleOutput) -> GlobalEntry {
        GlobalEntry {
            role: Role::Defender,
            ..cycle::team_entry(robot, sensed, self.estimate, &out.trace.ball)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use field::Vector2;
    use hardware::OdometrySample;
    use kinematics::WheelSpeeds;
    use messages::{BallSeen, OpponentsSeen, VisionFrame};
    use std::time::Duration;

    fn sensed(pose: Pose2<World>, ball: Option<Point2<field::Robot>>) -> Sensed {
        let now = Timestamp::from_duration(Duration::from_secs(2));
        Sensed {
            floor: None,
            now,
            restart: false,
            frame: VisionFrame {
                sequence: 1,
                captured_at: now,
                mode: VisionMode::Up,
                ball: ball.map(|position| BallSeen {
                    position,
                    velocity_mps: None,
                }),
                localization: None,
                tracked: None,
                opponents: OpponentsSeen::default(),
                free_sector: None,
            },
            odometry: Some(OdometrySample {
                pose: field::Odometry::aligned(pose),
                wheels: WheelSpeeds::default(),
                measured_at: now,
            }),
            ranges: None,
            teammates: Vec::new(),
            team_balls: Vec::new(),
        }
    }

    fn brain() -> DefenderBrain {
        // World = goal frame.
        DefenderBrain::new(
            DefenderConfig::default(),
            Transform::new(Vector2::zeros(), 0.0),
        )
        .unwrap()
    }

    #[test]
    fn at_its_post_it_stands_and_tells_a_ball_in_view_only() {
        let mut b = brain();
        let post = b.post();
        // 2 m straight ahead of its axis (it faces +y).
        let out = b.step(&sensed(post, Some(Point2::new(2.0, 0.0))));
        assert_eq!(out.twist, Twist::ZERO);
        let e = b.team_entry(2, &sensed(post, None), &out);
        assert_eq!((e.robot, e.role, e.behaviour), (2, Role::Defender, None));
        let told = e.ball.unwrap();
        assert!(
            told.position.distance(Point2::new(1.5, 4.0)) < 1e-9,
            "{told:?}"
        );
        // Behind it: not in its 120° view.
        let mut b = brain();
        let out = b.step(&sensed(post, Some(Point2::new(-2.0, 0.0))));
        assert!(b.team_entry(2, &sensed(post, None), &out).ball.is_none());
    }

    #[test]
    fn off_its_post_it_drives_there_and_a_pose_it_cannot_use_stops_it() {
        let mut b = brain();
        let off = Pose2::from_xy_heading(0.5, 1.0, 0.0);
        let out = b.step(&sensed(off, None));
        assert!(out.twist.linear_mps.abs() > 0.01 || out.twist.angular_radps.abs() > 0.01);
        let mut b = brain();
        let nan = Pose2::from_xy_heading(f64::NAN, 1.0, 0.0);
        let out = b.step(&sensed(nan, Some(Point2::new(1.0, 0.0))));
        assert_eq!(out.twist, Twist::ZERO);
        assert!(b.pose_estimate().is_none());
        assert!(b.team_entry(2, &sensed(nan, None), &out).ball.is_none());
    }
}
