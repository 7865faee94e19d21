//! Test support: scripted ball paths and situations, run by the control
//! cycle's core ([`CycleCore`], the one every driver of the keeper runs),
//! shared by the cycle's tests and its examples (`tracker_compare`, `trace`;
//! included by path). Shots with physics run through the one shot driver
//! (`simrobot::SimWorld`, `experiment`); these scripts test what physics
//! cannot stage: ghosts, a ball that leaves the view, a push, an old pose.
//!
//! A [`Scenario`] scripts the true ball (a still or constant-velocity ball that a
//! kick can redirect), when vision sees it, how often it misses it and how often
//! it reports an orange ghost instead, the keeper's start and an optional push,
//! the pose's source and age and what self-localization would answer. [`run`]
//! hands the core each frame as the robot loop does — the detections in the
//! robot frame of the true pose, the odometry (the scripted estimate) with its
//! wheel speeds, on an integer-nanosecond clock — and closes the loop
//! kinematically: the command passes the body's acceleration limits and is
//! integrated exactly. Randomness comes only from the caller's [`Noise`] (seed it).

use std::time::Duration;

use behaviour::GoalkeeperConfig;
use cycle::{CoreConfig, CycleCore, PoseSourceKind, Sensed};
use field::{Field, Point2, Pose2, Robot, Transform, Vector2, World};
use hardware::{OdometrySample, Timestamp};
use kinematics::{DiffDrive, Twist, WheelSpeeds, integrate_exact};
use messages::{
    BallSeen, CycleOutput, KickCommand, LocalizationReport, OpponentsSeen, PoseSource,
    PoseTrackStatus, TrackedPose, VisionFrame, VisionMode,
};

/// The scripted keeper's wheel track, m (the Scout's): its odometry reports
/// wheel speeds, and the core turns them back into (u, ω).
const TRACK_WIDTH_M: f64 = 0.34;

/// A source of random numbers, supplied (and seeded) by the caller.
pub trait Noise {
    /// A standard normal sample.
    fn gaussian(&mut self) -> f64;
    /// A uniform sample in [0, 1).
    fn uniform(&mut self) -> f64;
}

/// No noise: every sample is 0 (Gaussian) or 0.5 (uniform, so no probability < 0.5 fires).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoNoise;

impl Noise for NoNoise {
    fn gaussian(&mut self) -> f64 {
        0.0
    }
    fn uniform(&mut self) -> f64 {
        0.5
    }
}

/// When vision can see the real ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Visibility {
    /// Always.
    Always,
    /// Never.
    Never,
    /// Until this time, s.
    Until(f64),
    /// While the ball's world x is below this (the keeper sees about its own half).
    WorldXBelow(f64),
}

/// How the true ball moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallPath {
    /// Position until `start_s`, m.
    pub start: Point2<World>,
    /// Constant velocity from `start_s` on, m/s.
    pub velocity_mps: Vector2<World>,
    /// When the ball starts moving, s.
    pub start_s: f64,
}

impl BallPath {
    /// A ball lying at `p`.
    #[must_use]
    pub const fn still(p: Point2<World>) -> Self {
        Self {
            start: p,
            velocity_mps: Vector2::new(0.0, 0.0),
            start_s: 0.0,
        }
    }

    /// A ball at `from` moving towards `to` at `speed` from `start_s`.
    #[must_use]
    pub fn shot(from: Point2<World>, to: Point2<World>, speed_mps: f64, start_s: f64) -> Self {
        let d = to - from;
        Self {
            start: from,
            velocity_mps: d * (speed_mps / d.norm()),
            start_s,
        }
    }
}

/// A scripted situation.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Short name.
    pub name: &'static str,
    /// Control and vision rate, Hz.
    pub rate_hz: f64,
    /// Length, s.
    pub duration_s: f64,
    /// The true ball.
    pub ball: BallPath,
    /// When vision sees it.
    pub visibility: Visibility,
    /// Detection noise (each axis), m.
    pub detection_std_m: f64,
    /// Chance that a visible ball is missed in a frame.
    pub miss_probability: f64,
    /// Chance of an orange ghost in a frame without the ball (vision reports the
    /// largest orange blob, which then is not the ball).
    pub ghost_probability: f64,
    /// Chance that a ghost replaces the ball in a frame where the ball is visible.
    pub ghost_replace_probability: f64,
    /// Ghosts appear uniformly in this world rectangle: (min, max) corners.
    pub ghost_region: (Point2<World>, Point2<World>),
    /// Keeper's true start pose.
    pub keeper_start: Pose2<World>,
    /// At this time the keeper is moved to this pose (a push); the pose
    /// estimate follows it (ground truth, or a fresh fix).
    pub push: Option<(f64, Pose2<World>)>,
    /// Where the pose comes from: [`PoseSource::Truth`] (the core trusts the
    /// odometry as ground truth), [`PoseSource::Tracking`] / [`PoseSource::Lost`]
    /// (vision's pose tracker vouches for the odometry's pose / has lost it
    /// until the first self-localization fix), else the odometry alone.
    pub pose_source: PoseSource,
    /// The pose estimate's age at the start, s: the core's clock starts that
    /// long after its epoch (the robot has run that long without a fix).
    pub pose_age_s: f64,
    /// Opponents, world frame.
    pub opponents: Vec<Point2<World>>,
    /// Speed a kick gives the ball, m/s.
    pub kick_speed_mps: f64,
}

impl Scenario {
    fn base(name: &'static str, ball: BallPath, keeper_start: Pose2<World>) -> Self {
        Self {
            name,
            rate_hz: 10.0,
            duration_s: 4.0,
            ball,
            visibility: Visibility::Always,
            detection_std_m: 0.03,
            miss_probability: 0.0,
            ghost_probability: 0.0,
            ghost_replace_probability: 0.0,
            ghost_region: (Point2::new(-5.0, -2.5), Point2::new(0.0, 2.5)),
            keeper_start,
            push: None,
            pose_source: PoseSource::Truth,
            pose_age_s: 0.0,
            opponents: Vec::new(),
            kick_speed_mps: 3.0,
        }
    }
}

/// The keeper on its arc centre facing along the goal line (kicker to the field):
/// world (−5 + 1.2, 0), heading −π/2 (goal frame heading 0).
#[must_use]
pub fn keeper_on_arc(field: &Field) -> Pose2<World> {
    Pose2::from_xy_heading(
        -field.half_length_m() + 1.2,
        0.0,
        -std::f64::consts::FRAC_PI_2,
    )
}

/// A ball lying 3 m out, then shot at 3 m/s at the near post: InterceptBall
/// must start in the cycle the shot is recognised.
#[must_use]
pub fn fast_approach(field: &Field) -> Scenario {
    let goal = field.goal_centre(field::GoalSide::Own);
    let from = Point2::new(goal.x + 3.0, 0.8);
    Scenario {
        duration_s: 2.5,
        ..Scenario::base(
            "fast_approach",
            BallPath::shot(from, Point2::new(goal.x, 0.6), 3.0, 0.5),
            keeper_on_arc(field),
        )
    }
}

/// A ball lying still in view, then out of sight for good at t = 1 s.
#[must_use]
pub fn ball_lost(field: &Field) -> Scenario {
    Scenario {
        duration_s: 6.0,
        visibility: Visibility::Until(1.0),
        ..Scenario::base(
            "ball_lost",
            BallPath::still(Point2::new(-2.5, 1.0)),
            keeper_on_arc(field),
        )
    }
}

/// The ball is never seen; vision reports an orange ghost in 40 % of the frames.
/// The keeper starts at Wait4Ball's safe spot and must not move.
#[must_use]
pub fn ghosts_while_lost(field: &Field) -> Scenario {
    Scenario {
        duration_s: 10.0,
        visibility: Visibility::Never,
        ghost_probability: 0.4,
        ..Scenario::base(
            "ghosts_while_lost",
            BallPath::still(Point2::new(3.0, 0.0)),
            Pose2::from_xy_heading(
                -field.half_length_m() + 0.6,
                0.0,
                -std::f64::consts::FRAC_PI_2,
            ),
        )
    }
}

/// A 4 m/s shot from the opponent half, seen from the moment it crosses the
/// halfway line.
#[must_use]
pub fn shot_entering_view(field: &Field, speed_mps: f64) -> Scenario {
    let goal = field.goal_centre(field::GoalSide::Own);
    Scenario {
        duration_s: 3.0,
        visibility: Visibility::WorldXBelow(0.0),
        ..Scenario::base(
            "shot_entering_view",
            BallPath::shot(
                Point2::new(2.0, 1.2),
                Point2::new(goal.x, -0.5),
                speed_mps,
                0.0,
            ),
            keeper_on_arc(field),
        )
    }
}

/// The ball lies still right at the kicker of a keeper standing in front of the goal.
#[must_use]
pub fn ball_at_kicker(field: &Field) -> Scenario {
    let keeper = Pose2::from_xy_heading(
        -field.half_length_m() + 0.8,
        0.3,
        -std::f64::consts::FRAC_PI_2,
    );
    // Kicker on the left: heading −π/2 + π/2 = world +x.
    let ball = Point2::new(keeper.position.x + 0.33, keeper.position.y);
    Scenario {
        duration_s: 3.0,
        opponents: vec![Point2::new(keeper.position.x + 2.5, 0.3)],
        ..Scenario::base("ball_at_kicker", BallPath::still(ball), keeper)
    }
}

/// The keeper is pushed 2 m out at t = 0.5 s while the ball lies far away.
#[must_use]
pub fn keeper_pushed_out(field: &Field) -> Scenario {
    let start = keeper_on_arc(field);
    let pushed = Pose2::from_xy_heading(start.position.x + 2.0, 0.8, 0.4);
    Scenario {
        duration_s: 12.0,
        push: Some((0.5, pushed)),
        ..Scenario::base(
            "keeper_pushed_out",
            BallPath::still(Point2::new(2.0, -0.5)),
            start,
        )
    }
}

/// The ball lies far out of danger; the odometry pose is a minute old.
#[must_use]
pub fn doubtful_pose(field: &Field) -> Scenario {
    Scenario {
        duration_s: 8.0,
        pose_source: PoseSource::Odometry,
        pose_age_s: 60.0,
        ..Scenario::base(
            "doubtful_pose",
            BallPath::still(Point2::new(2.0, 0.0)),
            keeper_on_arc(field),
        )
    }
}

/// What vision reported in a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DetectionKind {
    /// Nothing.
    None,
    /// The ball (with noise).
    Ball,
    /// A ghost.
    Ghost,
}

/// One cycle of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunFrame {
    /// Time, s.
    pub time_s: f64,
    /// True ball position.
    pub ball: Point2<World>,
    /// The ball is visible this frame.
    pub visible: bool,
    /// What vision reported.
    pub detection: DetectionKind,
    /// True keeper pose (before this cycle's motion).
    pub keeper: Pose2<World>,
    /// The keeper's output.
    pub output: CycleOutput,
}

/// A finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Every cycle.
    pub frames: Vec<RunFrame>,
    /// True keeper pose at the end.
    pub final_keeper: Pose2<World>,
}

impl Run {
    /// Frames from the first frame with a real ball detection until the tracker
    /// holds a valid ball (1 = the same frame); `None` if it never does.
    #[must_use]
    pub fn frames_to_lock(&self) -> Option<usize> {
        let first = self
            .frames
            .iter()
            .position(|f| f.detection == DetectionKind::Ball)?;
        self.frames[first..]
            .iter()
            .position(|f| f.output.trace.ball.is_valid())
            .map(|k| k + 1)
    }

    /// RMS distance between the estimate and the true ball over the frames where
    /// the estimate is valid and the ball visible, m; `None` if there are none.
    #[must_use]
    pub fn rms_error_m(&self) -> Option<f64> {
        let (sum, n) = self
            .frames
            .iter()
            .filter(|f| f.visible && f.output.trace.ball.is_valid())
            .fold((0.0, 0usize), |(s, n), f| {
                (
                    s + f.output.trace.ball.position.distance(f.ball).powi(2),
                    n + 1,
                )
            });
        (n > 0).then(|| (sum / n as f64).sqrt())
    }

    /// Frames where a ghost moved the estimate.
    #[must_use]
    pub fn false_acceptances(&self) -> usize {
        self.frames
            .iter()
            .filter(|f| {
                f.detection == DetectionKind::Ghost && f.output.trace.ball.accepted_detection
            })
            .count()
    }

    /// Frames where the keeper believes in a ball (valid estimate) more than
    /// `threshold_m` from the true one: ghosts and stale beliefs acted upon.
    #[must_use]
    pub fn wrong_ball_frames(&self, threshold_m: f64) -> usize {
        self.frames
            .iter()
            .filter(|f| {
                f.output.trace.ball.is_valid()
                    && f.output.trace.ball.position.distance(f.ball) > threshold_m
            })
            .count()
    }

    /// Frames where a ghost was reported.
    #[must_use]
    pub fn ghosts(&self) -> usize {
        self.frames
            .iter()
            .filter(|f| f.detection == DetectionKind::Ghost)
            .count()
    }

    /// Largest distance of the true keeper position from its start, m.
    #[must_use]
    pub fn max_keeper_excursion_m(&self) -> f64 {
        let start = self
            .frames
            .first()
            .map_or(self.final_keeper.position, |f| f.keeper.position);
        self.frames
            .iter()
            .map(|f| f.keeper.position.distance(start))
            .fold(self.final_keeper.position.distance(start), f64::max)
    }
}

fn visible(v: Visibility, t: f64, ball: Point2<World>) -> bool {
    match v {
        Visibility::Always => true,
        Visibility::Never => false,
        Visibility::Until(end) => t < end,
        Visibility::WorldXBelow(x) => ball.x < x,
    }
}

fn ghost(s: &Scenario, noise: &mut impl Noise) -> Point2<World> {
    let (lo, hi) = s.ghost_region;
    Point2::new(
        lo.x + (hi.x - lo.x) * noise.uniform(),
        lo.y + (hi.y - lo.y) * noise.uniform(),
    )
}

/// Runs a keeper of configuration `keeper` through `scenario`, by the control
/// cycle's core. The odometry starts at the true pose and integrates the same
/// commands (perfect odometry); an accepted self-localization redefines it.
///
/// # Panics
/// A bad keeper configuration (test support).
pub fn run(keeper: GoalkeeperConfig, scenario: &Scenario, noise: &mut impl Noise) -> Run {
    let pose_source = match scenario.pose_source {
        PoseSource::Truth => PoseSourceKind::Truth,
        _ => PoseSourceKind::Odometry,
    };
    let core_config = CoreConfig {
        pose_source,
        pose_history: true,
        pose_rates: true,
        track_width_m: TRACK_WIDTH_M,
    };
    let mut core =
        CycleCore::new(keeper, core_config).unwrap_or_else(|e| panic!("scenario keeper: {e}"));
    let geometry = DiffDrive::new(TRACK_WIDTH_M).unwrap_or_else(|e| panic!("track: {e}"));
    let limits = keeper.body.acceleration;
    let dt = 1.0 / scenario.rate_hz;
    let steps = (scenario.duration_s * scenario.rate_hz).round() as usize;
    let clock_at =
        |t: f64| Timestamp::from_duration(Duration::from_secs_f64(scenario.pose_age_s + t));
    let mut pose = scenario.keeper_start;
    let mut estimate = scenario.keeper_start;
    let mut twist = Twist::ZERO;
    let mut pushed = false;
    let (mut ball, mut ball_v) = (scenario.ball.start, Vector2::<World>::zeros());
    let mut kicked = false;
    let mut mode = cycle::INITIAL_VISION_MODE;
    let mut track = match scenario.pose_source {
        PoseSource::Tracking => Some(PoseTrackStatus::Tracking),
        PoseSource::Lost => Some(PoseTrackStatus::Lost),
        _ => None,
    };
    let mut frames = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let now = clock_at(t);
        if !kicked && t >= scenario.ball.start_s {
            ball_v = scenario.ball.velocity_mps;
        }
        if let Some((at, to)) = scenario.push
            && !pushed
            && t >= at
        {
            // The estimate follows the push (ground truth or a fresh fix), so the
            // keeper knows it is out of place.
            pose = to;
            estimate = to;
            pushed = true;
        }
        let is_visible = visible(scenario.visibility, t, ball);
        let real = is_visible && noise.uniform() >= scenario.miss_probability;
        let (detection, kind) = if real && noise.uniform() >= scenario.ghost_replace_probability {
            let p = Point2::new(
                ball.x + scenario.detection_std_m * noise.gaussian(),
                ball.y + scenario.detection_std_m * noise.gaussian(),
            );
            (Some(p), DetectionKind::Ball)
        } else if real || noise.uniform() < scenario.ghost_probability {
            (Some(ghost(scenario, noise)), DetectionKind::Ghost)
        } else {
            (None, DetectionKind::None)
        };
        // The camera sees from the true pose; the core places it with the odometry.
        let to_robot: Transform<World, Robot> = pose.robot_to_frame().inverse();
        let mut opponents = OpponentsSeen::default();
        for &o in &scenario.opponents {
            opponents.push(to_robot.point(o));
        }
        let sensed = Sensed {
            now,
            restart: false,
            frame: VisionFrame {
                sequence: k as u64 + 1,
                captured_at: now,
                mode,
                ball: detection.map(|p| BallSeen {
                    position: to_robot.point(p),
                    velocity_mps: None,
                }),
                // Asked for in the last cycle: the true pose.
                localization: (mode == VisionMode::SelfLocalization)
                    .then_some(LocalizationReport::Pose(pose)),
                free_sector: None,
                tracked: track.map(|status| TrackedPose {
                    pose: estimate,
                    covariance: [[1e-4, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 1e-4]],
                    status,
                }),
                opponents,
            },
            odometry: Some(OdometrySample {
                pose: field::Odometry::aligned(estimate),
                wheels: geometry.wheel_speeds(twist).unwrap_or(WheelSpeeds::ZERO),
                measured_at: now,
            }),
            ranges: None,
            floor: None,
            teammates: Vec::new(),
            team_balls: Vec::new(),
        };
        let output = core.step(&sensed);
        mode = output.vision;
        if let Some(fix) = output.pose_correction {
            estimate = fix;
            // A tracker takes the fix and tracks from it.
            track = track.map(|_| PoseTrackStatus::Tracking);
        }
        frames.push(RunFrame {
            time_s: t,
            ball,
            visible: is_visible,
            detection: kind,
            keeper: pose,
            output,
        });
        if output.kick == KickCommand::Kick && !kicked {
            let kicker = pose.heading() + keeper.kicker.mount_rad();
            ball_v = Vector2::from_angle(kicker) * scenario.kick_speed_mps;
            kicked = true;
        }
        twist = limits.limit(twist, output.twist, dt).unwrap_or(Twist::ZERO);
        pose = integrate_exact(pose, twist, dt);
        estimate = integrate_exact(estimate, twist, dt);
        ball = ball + ball_v * dt;
    }
    Run {
        frames,
        final_keeper: pose,
    }
}
