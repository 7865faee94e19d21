//! Telemetry frames from the keeper's cycles: a [`Snapshot`] is what the loop
//! hands over (cheap to copy, no formatting; the runtime fills it from its cycle
//! event), a [`Scene`] turns it into a
//! [`telemetry::CycleView`] on the consumer's side (names, geometry, the ball's
//! predicted path). Recordings go through the same [`Scene`], so a replayed
//! game and a live one are drawn from the same code.

use behaviour::{BallTracker, GoalkeeperConfig};
use control::DangerZone;
use field::{Goal, Point2, Transform, World};
use messages::{
    CycleOutput, KickCommand, PoseEstimate, PoseSource, Predicate, Task, Timestamp, TrackStatus,
    VisionMode,
};
use telemetry::{
    ArcView, BallView, CommandView, CycleView, FieldView, HealthView, PoseView, RefereeView, Score,
    Xy,
};

use crate::{RecordError, Recording};

/// Horizon of the drawn ball path, s.
const PATH_HORIZON_S: f64 = 2.0;
/// Points on the drawn ball path (including now).
const PATH_POINTS: usize = 21;

/// One cycle as the loop hands it over.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Blackboard id.
    pub robot: u8,
    /// Cycle index.
    pub cycle: u64,
    /// Backend clock at the cycle.
    pub stamp: Timestamp,
    /// The pose estimate the keeper was given.
    pub estimate: Option<PoseEstimate>,
    /// Teammates' positions.
    pub teammates: Vec<Point2<World>>,
    /// The cycle's output (commands and trace).
    pub output: CycleOutput,
    /// Odometry answered.
    pub odometry_ok: bool,
    /// Ranges answered.
    pub ranges_ok: bool,
    /// Frames lost so far.
    pub dropped_frames: u64,
    /// Watchdog stops so far (`None` when the source does not know).
    pub watchdog_stops: Option<u64>,
    /// Refused commands so far (`None` when the source does not know).
    pub command_failures: Option<u64>,
    /// Referee state, when there is a referee.
    pub referee: Option<RefereeView>,
    /// Shot outcomes so far, when known.
    pub score: Option<Score>,
}

/// What is fixed for a game: field, zone, lines, laws' parameters.
#[derive(Clone, Debug)]
pub struct Scene {
    config: GoalkeeperConfig,
    to_world: Transform<Goal, World>,
    to_goal: Transform<World, Goal>,
    field: FieldView,
    danger_zone: Vec<Xy>,
    defending_line: Option<[Xy; 2]>,
    friction_mps2: f64,
}

fn xy(p: Point2<World>) -> Xy {
    [p.x, p.y]
}

impl Scene {
    /// The scene of a keeper configuration.
    ///
    /// # Errors
    /// A configuration the keeper itself would refuse.
    pub fn new(config: &GoalkeeperConfig) -> Result<Self, behaviour::BehaviourError> {
        let config = config.validate()?;
        let f = config.field.config();
        let to_world = config.field.goal_to_world();
        let g = |x: f64, y: f64| xy(to_world.point(Point2::new(x, y)));
        let DangerZone { width_m, depth_m } = config.predicates.danger_zone;
        let half = width_m / 2.0;
        let line = config.line;
        Ok(Self {
            to_goal: config.field.world_to_goal(),
            field: FieldView {
                length_m: f.length_m,
                width_m: f.width_m,
                goal_width_m: f.goal.width_m,
                goal_depth_m: f.goal.depth_m,
                goal_area_depth_m: f.goal_area.depth_m,
                goal_area_width_m: f.goal_area.width_m,
                centre_circle_radius_m: f.centre_circle_radius_m,
                ball_radius_m: f.ball_radius_m,
                keeper_size_m: [config.body.length_m, config.body.width_m],
                own_goal_centre: g(0.0, 0.0),
            },
            danger_zone: vec![
                g(-half, 0.0),
                g(half, 0.0),
                g(half, depth_m),
                g(-half, depth_m),
            ],
            // With the line at the keeper's entry depth it moves at every switch
            // into InterceptBall, and the trace does not say where: not drawn.
            defending_line: (!config.improvements.defending_line_at_entry).then(|| {
                [
                    g(-line.target_x_limit_m, line.line_y_m),
                    g(line.target_x_limit_m, line.line_y_m),
                ]
            }),
            friction_mps2: BallTracker::new(&config.tracker)?.friction_mps2(),
            to_world,
            config,
        })
    }

    /// The arc the keeper tracks this cycle: with coverage positioning the
    /// keeper's FollowArc target sets the radius, with radius adaptation the
    /// ball does, otherwise it is the configured one.
    fn arc(
        &self,
        ball: Option<Point2<Goal>>,
        task: Task,
        target: Option<Point2<World>>,
    ) -> ArcView {
        let arc = self.config.arc;
        let centre = self.to_world.point(Point2::new(0.0, 0.0));
        let radius_m = match (ball, target) {
            (_, Some(t))
                if self.config.improvements.coverage_positioning && task == Task::FollowArc =>
            {
                t.distance(centre)
            }
            (Some(b), _) if self.config.tasks.radius_adaptation => self
                .config
                .radius
                .radius_for(b, &self.config.predicates.danger_zone),
            _ => arc.radius_m,
        };
        let r = self.to_world.rotation();
        ArcView {
            centre: self.field.own_goal_centre,
            radius_m,
            angles_rad: [
                arc.psi_margin_rad + r,
                std::f64::consts::PI - arc.psi_margin_rad + r,
            ],
        }
    }

    /// A frame for `s`.
    #[must_use]
    pub fn view(&self, s: &Snapshot) -> CycleView {
        let t = &s.output.trace;
        let b = t.ball;
        let seen = b.status != TrackStatus::Lost;
        let ball_goal = b.is_valid().then(|| self.to_goal.point(b.position));
        let velocity = b.velocity.filter(|_| b.is_valid());
        let predicted_path = match velocity {
            Some(_) => (0..PATH_POINTS)
                .map(|i| {
                    let dt = PATH_HORIZON_S * i as f64 / (PATH_POINTS - 1) as f64;
                    xy(b.predicted_position(dt, self.friction_mps2))
                })
                .collect(),
            None => Vec::new(),
        };
        // Where the keeper means to meet a shot: its own Intercept target, whichever
        // of the interception improvements chose it.
        let intercept = t
            .target
            .filter(|_| {
                t.task == Task::Intercept && t.predicates.has(Predicate::BallMovingTowardsGoal)
            })
            .map(xy);
        CycleView {
            robot: s.robot,
            cycle: s.cycle,
            time_s: t.time_s,
            stamp_s: s.stamp.as_secs_f64(),
            field: self.field,
            keeper: s.estimate.map(pose_view),
            teammates: s.teammates.iter().copied().map(xy).collect(),
            ball: seen.then(|| BallView {
                position: xy(b.position),
                position_std_m: b.position_std_m,
                velocity_mps: b.velocity.map(|v| [v.velocity_mps.x, v.velocity_mps.y]),
                velocity_std_mps: b.velocity.and_then(|v| v.std_mps),
                status: format!("{:?}", b.status).to_lowercase(),
                age_s: b.age_s,
            }),
            predicted_path,
            arc: self.arc(ball_goal, t.task, t.target),
            danger_zone: self.danger_zone.clone(),
            defending_line: self.defending_line,
            intercept,
            target: t.target.map(xy),
            command: CommandView {
                linear_mps: s.output.twist.linear_mps,
                angular_radps: s.output.twist.angular_radps,
                kick: s.output.kick == KickCommand::Kick,
                vision: match s.output.vision {
                    VisionMode::Up => "up",
                    VisionMode::SelfLocalization => "self",
                    VisionMode::Front => "front",
                }
                .into(),
            },
            behaviour: t.behaviour.name().into(),
            task: t.task.name().into(),
            predicates: Predicate::ALL
                .iter()
                .filter(|p| t.predicates.has(**p))
                .map(|p| p.name().to_owned())
                .collect(),
            last_switch: t.last_switch.map(|w| {
                format!(
                    "{} → {} at {:.2} s ({})",
                    w.from.name(),
                    w.to.name(),
                    w.time_s,
                    w.reason()
                )
            }),
            fault: t.fault.map(|f| format!("{f:?}")),
            score: s.score,
            health: HealthView {
                odometry_ok: s.odometry_ok,
                ranges_ok: s.ranges_ok,
                dropped_frames: s.dropped_frames,
                watchdog_stops: s.watchdog_stops,
                command_failures: s.command_failures,
            },
            referee: s.referee.clone(),
        }
    }
}

fn pose_view(e: PoseEstimate) -> PoseView {
    PoseView {
        position: xy(e.pose.position),
        heading_rad: e.pose.heading(),
        // The estimate carries no covariance (odometry has no model of its drift
        // yet); the viewer draws age and the suspect flag instead.
        position_std_m: None,
        source: match e.source {
            PoseSource::Odometry => "odometry",
            PoseSource::SelfLocalization => "self_localization",
            PoseSource::Truth => "truth",
            PoseSource::Tracking => "tracking",
            PoseSource::Lost => "lost",
        }
        .into(),
        age_s: e.age_s,
        suspect: e.suspect,
    }
}

/// Every cycle of a recording as frames (robot id 0: recordings carry none).
/// The pose estimates are rebuilt by rerunning the recorded inputs through the
/// recorded core (replay is bit-exact); everything else is the recorded output.
///
/// # Errors
/// A recording whose core or configuration no longer loads.
pub fn recording_views(rec: &Recording) -> Result<Vec<CycleView>, RecordError> {
    let mut core = rec.core()?;
    let scene = Scene::new(core.keeper_config()).map_err(|e| RecordError::Config(e.to_string()))?;
    let mut restarts = 0;
    let mut dropped = 0;
    let mut last_seq: Option<u64> = None;
    let mut frames = Vec::with_capacity(rec.cycles.len());
    for (i, c) in rec.cycles.iter().enumerate() {
        core.step(&c.sensed);
        let seq = c.sensed.frame.sequence;
        if let Some(l) = last_seq {
            dropped += seq.saturating_sub(l + 1);
        }
        last_seq = Some(seq);
        restarts += u64::from(c.sensed.restart);
        frames.push(scene.view(&Snapshot {
            robot: 0,
            cycle: i as u64,
            stamp: c.sensed.now,
            estimate: core.pose_estimate(),
            teammates: c.sensed.teammates.clone(),
            output: c.output,
            odometry_ok: c.sensed.odometry.is_some(),
            ranges_ok: c.sensed.ranges.is_some(),
            dropped_frames: dropped,
            watchdog_stops: None,
            command_failures: None,
            referee: Some(RefereeView {
                restarts,
                restart_now: c.sensed.restart,
            }),
            score: None,
        }));
    }
    Ok(frames)
}
