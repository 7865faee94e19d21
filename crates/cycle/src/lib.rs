//! The control cycle's pure core: one frame's readings in, the behaviour's
//! commands out. No clock, device or thread.
//!
//! One core, every driver: the goalkeeper program's loop reads the devices of
//! its backend (a Scout, the simulated robot) into a [`Sensed`] and applies the
//! [`messages::CycleOutput`]; its replay feeds recorded [`Sensed`] values; the
//! shot experiments (`experiment::play`) read the simulated robot's world into
//! a [`Sensed`] as the loop reads its devices; the scripted scenarios of the
//! tests (`tests/common/scenarios.rs`) build one per scripted frame. All of
//! them run the very same [`CycleCore::step`].

use behaviour::{BehaviourError, Goalkeeper, GoalkeeperConfig};
use field::{Odometry, Point2, Pose2, Transform, World};
use hardware::{OdometrySample, RangeSample, Timestamp};
use kinematics::{DiffDrive, WheelSpeeds};
use messages::{
    BallDetection, CycleInput, CycleOutput, LocalizationFix, PoseEstimate, PoseSource,
    PoseTrackStatus, TeamBall, TrackedPose, VisionFrame, VisionMode,
};
use serde::{Deserialize, Serialize};

use perception::pose_history::PoseHistory;

mod brain;
pub use brain::{RoleBrain, team_entry};

/// Where the keeper's pose estimate comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseSourceKind {
    /// Odometry, re-anchored by self-localization.
    #[default]
    Odometry,
    /// The base's pose is ground truth (an external tracker; in simulation with
    /// `sim.odometry_slip_sd = 0` it is exact). What the shot experiments use.
    Truth,
}

/// Everything one cycle reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sensed {
    /// The clock when the frame had arrived.
    pub now: Timestamp,
    /// Play restarted before this frame (the keeper starts afresh, its time at 0).
    pub restart: bool,
    /// This cycle's frame.
    pub frame: VisionFrame,
    /// Odometry, or `None` when the base did not answer.
    pub odometry: Option<OdometrySample>,
    /// Sonars and bumpers, or `None` when they did not answer.
    pub ranges: Option<RangeSample>,
    /// Teammates' positions from the blackboard, world frame.
    pub teammates: Vec<Point2<World>>,
    /// Teammates' ball beliefs from the blackboard (ages as of reading).
    pub team_balls: Vec<TeamBall>,
    /// Halt's comparison of the floor mouse with the odometry, if the robot
    /// has a mouse and it answered.
    pub floor: Option<halt::HaltReport>,
}

impl Sensed {
    /// `frame`, read at `now` with the odometry of a robot standing at `pose`
    /// (wheels still, measured now; its odometry defined on the world frame); no ranges, no
    /// floor mouse, no teammates, no restart: what a warm-up or a scripted test frame reads.
    #[must_use]
    pub const fn standing(now: Timestamp, frame: VisionFrame, pose: Pose2<World>) -> Self {
        Self {
            now,
            restart: false,
            frame,
            odometry: Some(OdometrySample {
                pose: Odometry::aligned(pose),
                wheels: WheelSpeeds::ZERO,
                measured_at: now,
            }),
            ranges: None,
            floor: None,
            teammates: Vec::new(),
            team_balls: Vec::new(),
        }
    }
}

/// The core's fixed parameters (recorded with a run, so replay rebuilds it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoreConfig {
    /// Where the pose estimate comes from.
    pub pose_source: PoseSourceKind,
    /// Convert each frame with the pose at its capture time ([`PoseHistory`]).
    pub pose_history: bool,
    /// Interpolate that pose with the measured wheel speeds of the readings
    /// around the capture, not just their poses (matters when odometry is read
    /// once per 5 Hz cycle).
    pub pose_rates: bool,
    /// Distance between the wheels, m: turns measured wheel speeds into (u, ω).
    pub track_width_m: f64,
}

/// How long odometry readings are kept for capture-time poses.
const POSE_HISTORY: std::time::Duration = std::time::Duration::from_millis(1500);

/// The cycle core: the goalkeeper plus the pose bookkeeping around it.
#[derive(Debug, Clone)]
pub struct CycleCore {
    keeper_config: GoalkeeperConfig,
    config: CoreConfig,
    geometry: DiffDrive,
    keeper: Goalkeeper,
    /// Time origin of the keeper's clock: the last restart.
    epoch: Timestamp,
    /// The last odometry pose, used (flagged suspect) when the base does not answer.
    last_pose: Option<Pose2<Odometry>>,
    /// Odometry frame → world, from vision's last tracked pose (aligned until
    /// one arrives, and after an odometry reset): the base's odometry is not
    /// reset on every frame, the cycle re-anchors it here.
    odometry_to_world: Transform<Odometry, World>,
    /// The last frame's tracker status (`None`: the vision has no tracker).
    track: Option<PoseTrackStatus>,
    /// When a tracked pose last re-anchored the odometry.
    last_track: Option<Timestamp>,
    /// When a self-localization fix last re-anchored the odometry.
    last_fix: Option<Timestamp>,
    /// The pose estimate handed to the keeper in the last cycle.
    estimate: Option<PoseEstimate>,
    /// Odometry readings of the last 1.5 s.
    history: PoseHistory,
    /// The last ball detection in the world frame, as converted.
    last_ball: Option<Point2<World>>,
    /// This cycle's opponents in the world frame (a reused buffer).
    opponents: Vec<Point2<World>>,
}

impl CycleCore {
    /// A core with a fresh keeper.
    ///
    /// # Errors
    /// A bad behaviour configuration or track width.
    pub fn new(keeper_config: GoalkeeperConfig, config: CoreConfig) -> Result<Self, CoreError> {
        let geometry =
            DiffDrive::new(config.track_width_m).map_err(|e| CoreError::Geometry(e.to_string()))?;
        Ok(Self {
            keeper: Goalkeeper::new(keeper_config)?,
            keeper_config,
            config,
            geometry,
            epoch: Timestamp::ZERO,
            last_pose: None,
            odometry_to_world: Transform::aligned(),
            track: None,
            last_track: None,
            last_fix: None,
            estimate: None,
            history: PoseHistory::new(POSE_HISTORY),
            last_ball: None,
            opponents: Vec::with_capacity(messages::MAX_OPPONENTS),
        })
    }

    /// The behaviour configuration.
    #[must_use]
    pub const fn keeper_config(&self) -> &GoalkeeperConfig {
        &self.keeper_config
    }

    /// The core configuration.
    #[must_use]
    pub const fn config(&self) -> &CoreConfig {
        &self.config
    }

    /// The pose estimate the keeper was given in the last cycle.
    #[must_use]
    pub const fn pose_estimate(&self) -> Option<PoseEstimate> {
        self.estimate
    }

    /// The last ball detection as the cycle converted it to the world frame.
    #[must_use]
    pub const fn last_ball(&self) -> Option<Point2<World>> {
        self.last_ball
    }

    /// The opponents of the last cycle as converted to the world frame.
    #[must_use]
    pub fn opponents(&self) -> messages::Opponents<World> {
        let mut out = messages::Opponents::default();
        for &p in &self.opponents {
            out.push(p);
        }
        out
    }

    /// Starts the keeper afresh (a restart, or after a caught panic).
    pub fn reset(&mut self, now: Timestamp) {
        // The configuration was validated by `new`, so this cannot fail; keep the
        // old keeper if it somehow does.
        if let Ok(k) = Goalkeeper::new(self.keeper_config) {
            self.keeper = k;
        }
        self.epoch = now;
        self.last_fix = None;
        self.last_track = None;
        // The odometry is redefined at a placement.
        self.history.clear();
        self.odometry_to_world = Transform::aligned();
    }

    /// One control cycle.
    pub fn step(&mut self, s: &Sensed) -> CycleOutput {
        if s.restart {
            self.reset(s.now);
        }
        let bumped = s.ranges.is_some_and(|r| r.bumpers.any());
        let (raw, wheels, fresh) = match s.odometry {
            Some(o) => {
                self.last_pose = Some(o.pose);
                let twist = self
                    .config
                    .pose_rates
                    .then(|| self.geometry.twist(o.wheels).ok());
                self.history.push(o.measured_at, o.pose, twist.flatten());
                (o.pose, Some(o.wheels), true)
            }
            None => (self.last_pose.unwrap_or_default(), None, false),
        };
        let captured_at = s.frame.captured_at;
        // The odometry pose at the frame's capture (or at delivery without history).
        let raw_then = if self.config.pose_history {
            self.history.at(captured_at).unwrap_or(raw)
        } else {
            raw
        };
        self.track = s.frame.tracked.map(|t| t.status);
        if self.config.pose_source == PoseSourceKind::Odometry
            && let Some(t) = s.frame.tracked.filter(usable)
        {
            // The tracked pose is where the robot was at the capture.
            self.odometry_to_world = raw_then
                .robot_to_frame()
                .inverse()
                .then(&t.pose.robot_to_frame());
            self.last_track = Some(s.now);
        }
        let pose = self.odometry_to_world.pose(raw);
        let age_since = |t: Timestamp| s.now.saturating_since(t).as_secs_f64();
        let anchored = self.last_fix.max(self.last_track);
        let keeper = PoseEstimate {
            pose,
            source: match (self.config.pose_source, self.track, self.last_fix) {
                (PoseSourceKind::Truth, ..) => PoseSource::Truth,
                (PoseSourceKind::Odometry, Some(PoseTrackStatus::Lost), _) => PoseSource::Lost,
                (PoseSourceKind::Odometry, Some(_), _) => PoseSource::Tracking,
                (PoseSourceKind::Odometry, None, Some(_)) => PoseSource::SelfLocalization,
                (PoseSourceKind::Odometry, None, None) => PoseSource::Odometry,
            },
            age_s: age_since(anchored.unwrap_or(self.epoch)),
            // With a tracker, its status says whether the pose holds (it sees a
            // bump's or a stale odometry's consequences); without one, the
            // sensors' flags do.
            suspect: match self.track {
                Some(status) => status == PoseTrackStatus::Lost,
                None => !fresh || bumped,
            },
        };
        self.estimate = Some(keeper);
        // What the frame saw is relative to the pose at its capture.
        let seen_from = self.odometry_to_world.pose(raw_then);
        let to_world = seen_from.robot_to_frame();
        // Signed: a frame captured between the restart and the cycle that took
        // it (the clock's origin) is a few ms before 0, not at 0 — the tracker
        // orders frames by these times.
        let captured_s = s
            .frame
            .captured_at
            .saturating_since(self.epoch)
            .as_secs_f64()
            - self
                .epoch
                .saturating_since(s.frame.captured_at)
                .as_secs_f64();
        let ball = s.frame.ball.map(|b| BallDetection {
            position: to_world.point(b.position),
            velocity_mps: b.velocity_mps.map(|v| to_world.vector(v)),
            captured_s,
        });
        self.opponents.clear();
        self.opponents.extend(
            s.frame
                .opponents
                .as_slice()
                .iter()
                .map(|&p| to_world.point(p)),
        );
        let input = CycleInput {
            time_s: age_since(self.epoch),
            ball,
            keeper,
            keeper_twist: wheels.and_then(|w| self.geometry.twist(w).ok()),
            floor_still: s.floor.map(|f| f.still),
            localization: s
                .frame
                .localization
                .map(|report| LocalizationFix { captured_s, report }),
            teammates: &s.teammates,
            team_balls: &s.team_balls,
            opponents: &self.opponents,
            free_sector: s.frame.free_sector.map(|f| f.to_frame(&to_world)),
        };
        self.last_ball = ball.map(|b| b.position);
        let mut out = self.keeper.step(&input);
        if let Some(fix) = out.pose_correction {
            self.last_fix = Some(s.now);
            // The odometry is reset to the fix: it reads world poses again.
            self.odometry_to_world = Transform::aligned();
            // The fix is the pose at capture: correct the history there and carry
            // the correction to the present pose the odometry is reset to.
            if self.config.pose_history
                && let Some(delta) = self.history.correct(captured_at, fix)
            {
                let present = delta.pose(raw);
                self.last_pose = Some(Odometry::aligned(present));
                out.pose_correction = Some(present);
            } else {
                self.last_pose = Some(Odometry::aligned(fix));
            }
        }
        out
    }
}

/// A tracked pose the cycle re-anchors on: tracked (not doubtful or lost) and finite.
fn usable(t: &TrackedPose) -> bool {
    t.status == PoseTrackStatus::Tracking && t.pose.is_finite()
}

/// The vision mode a fresh keeper starts in.
pub const INITIAL_VISION_MODE: VisionMode = VisionMode::Up;

/// A core that cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    /// The behaviour configuration is invalid.
    #[error("keeper: {0}")]
    Behaviour(#[from] BehaviourError),
    /// The track width is invalid.
    #[error("track width: {0}")]
    Geometry(String),
}
