//! Omni-camera perception for the control cycle.
//!
//! [`OmniVision`] turns each frame of a [`hardware::Camera`] into a
//! [`messages::VisionFrame`]: the ball (largest orange blob, `omnivision`) and
//! the other robots (black blobs of a robot's size) in the robot frame, the pose tracked on **every** frame (`selfloc::Tracker`,
//! predicted with the odometry between the frames' captures), and — when the
//! behaviour asked for `self` mode — a single-frame self-localization gated by
//! the tracker's dead-reckoned pose. The frame is borrowed, never copied; the
//! buffers are reused from frame to frame.
//!
//! The odometry reaches it as [`perception::OdometryNews`] from the loop: each
//! reading goes into an odometry trail ([`PoseHistory`]), an odometry reset moves
//! the trail rigidly (so the motion between two captures is unchanged by it),
//! and a placement places the tracker.

use std::time::Duration;

use field::{BlindSector, Field, Vector2};
use hardware::{Camera, HardwareError, Timestamp};
use image::RgbImage;
use messages::{BallSeen, OpponentsSeen, TrackedPose, VisionFrame};
use messages::{FreeSector, LocalizationReport, VisionMode};
use omnivision::{
    BallDetector, Calibration, ClassMap, ColourTable, ColourThresholds, EmptySpot, EmptySpotConfig,
    EmptySpotFinder, ImagePoint, RgbView, RobotDetector, RobotDetectorConfig,
};
use perception::pose_history::PoseHistory;
use perception::{OdometryNews, Vision};
use selfloc::{
    Localizer, LocalizerConfig, OdometryPose, OdometryStep, PoseTrackerConfig, TrackEstimate,
    Tracker,
};

/// The vision pipeline could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// A setting of the colour thresholds, the robot detector, the localizer
    /// or the tracker is out of its bound (named `colours.…`, `robots.…`,
    /// `localizer.…`, `tracker.…`).
    #[error(transparent)]
    Setting(#[from] bounds::BoundError),
}

/// Smallest orange blob taken for the ball, pixels.
const MIN_BALL_PIXELS: u32 = 6;

/// Odometry readings kept for the frames' capture times (a frame is ~0.1 s late).
const TRAIL: Duration = Duration::from_millis(1500);

/// The odometry step between two captures is trusted only when the trail has a
/// reading this close to the later capture (else the base stopped answering).
const MAX_ODOMETRY_GAP: Duration = Duration::from_millis(250);

/// What one frame gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameResult {
    /// The ball, robot frame.
    pub ball: Option<BallSeen>,
    /// Other robots' centres, robot frame, nearest first.
    pub opponents: OpponentsSeen,
    /// The tracked pose at the frame's capture.
    pub tracked: TrackedPose,
    /// In `self` mode: the single-frame localizer's answer.
    pub localization: Option<LocalizationReport>,
    /// The tracker's own account of the frame (events, features), for tools.
    pub estimate: TrackEstimate,
}

/// Ball and robot detection, pose tracking and self-localization on one omni
/// frame, all reading one classification of it.
pub struct FrameVision {
    calibration: Calibration,
    ball_radius_m: f64,
    table: ColourTable,
    classes: ClassMap,
    ball: BallDetector,
    robots: RobotDetector,
    tracker: Tracker,
    empty: EmptySpotFinder,
}

impl FrameVision {
    /// The pipeline for a calibrated camera on `field`.
    ///
    /// # Errors
    /// Invalid colours, robot detector, localizer or tracker settings.
    pub fn new(
        calibration: Calibration,
        field: Field,
        colours: ColourThresholds,
        config: LocalizerConfig,
        tracking: PoseTrackerConfig,
    ) -> Result<Self, SetupError> {
        let table = ColourTable::new(colours)?;
        let ball = BallDetector::new(
            calibration.clone(),
            field.config().ball_radius_m,
            MIN_BALL_PIXELS,
        );
        let robots = RobotDetector::new(calibration.clone(), RobotDetectorConfig::default())?;
        let classes = ClassMap::new(&calibration);
        let empty = EmptySpotFinder::new(&calibration, EmptySpotConfig::default(), |_, _| false)?;
        let localizer = Localizer::new(calibration.clone(), field, table.clone(), config)?;
        let tracker = Tracker::new(localizer, tracking)?;
        Ok(Self {
            calibration,
            ball_radius_m: field.config().ball_radius_m,
            table,
            classes,
            ball,
            robots,
            tracker,
            empty,
        })
    }

    /// The pipeline with the default localizer and tracker settings: what the
    /// simulated camera and the real one both run.
    ///
    /// # Errors
    /// Invalid colours.
    pub fn with_defaults(
        calibration: Calibration,
        field: Field,
        colours: ColourThresholds,
    ) -> Result<Self, SetupError> {
        Self::new(
            calibration,
            field,
            colours,
            LocalizerConfig::default(),
            PoseTrackerConfig::default(),
        )
    }

    /// The kicker hides `sector` from the camera (report §4.3.3): the pixels that
    /// look at it at a ball centre's height are never classified, so no ball,
    /// robot or goal post is found behind the kicker.
    #[must_use]
    pub fn with_blind_sector(mut self, sector: BlindSector) -> Self {
        let (cal, r) = (&self.calibration, self.ball_radius_m);
        let hidden = |u, v| kicker_hides(cal, sector, r, u, v);
        self.classes = ClassMap::masked(cal, hidden);
        if let Ok(empty) = EmptySpotFinder::new(cal, self.empty.config(), hidden) {
            self.empty = empty;
        }
        self
    }

    /// The emptiest sector around the robot in the last frame processed (the
    /// report's `emptyspot` mode), robot frame; `None` before the first frame.
    pub fn empty_spot(&mut self) -> Option<EmptySpot> {
        self.empty.find(&self.classes)
    }

    /// The robot is off the floor (the floor mouse): a kidnap may be under
    /// way (see `selfloc::Tracker::suspect_kidnap`).
    pub fn suspect_kidnap(&mut self) {
        self.tracker.suspect_kidnap();
    }

    /// The robot was put down at `pose`: the tracker starts from there.
    pub fn place(&mut self, pose: field::Pose2<field::World>) {
        self.tracker.place(pose);
    }

    /// The ball, the robots, the tracked pose (predicted with `step` over `dt_s`), and in
    /// `self` mode a single-frame localization gated by the tracker's pose when
    /// the odometry is trusted (a refused frame is `Failed`).
    pub fn process(
        &mut self,
        frame: &RgbImage,
        mode: VisionMode,
        step: Option<OdometryStep>,
        dt_s: f64,
    ) -> FrameResult {
        // One classification of the frame; every stage reads it.
        self.classes.classify(RgbView::from(frame), &self.table);
        let ball = self.ball.detect(&self.classes).map(|b| BallSeen {
            position: b.position,
            velocity_mps: None,
        });
        let mut opponents = OpponentsSeen::default();
        for r in self.robots.detect(&self.classes) {
            if !opponents.push(r.centre) {
                break;
            }
        }
        let estimate = self.tracker.track_classes(&self.classes, step, dt_s);
        let localization = (mode == VisionMode::SelfLocalization).then(|| {
            let gate = self.tracker.dead_reckoned().map(|pose| OdometryPose {
                pose,
                trusted: step.is_some_and(|s| s.trusted),
            });
            match self.tracker.localize_last(gate) {
                Ok(fix) => LocalizationReport::Pose(fix.pose),
                Err(_) => LocalizationReport::Failed,
            }
        });
        FrameResult {
            ball,
            opponents,
            tracked: tracked_pose(&estimate),
            localization,
            estimate,
        }
    }
}

/// True when pixel (u, v) looks at `sector` at the height of a ball's centre
/// (`ball_radius_m`): a blob's centroid there would be a ball in the sector.
#[must_use]
pub fn kicker_hides(
    calibration: &Calibration,
    sector: BlindSector,
    ball_radius_m: f64,
    u: u32,
    v: u32,
) -> bool {
    let (rho, bearing) = calibration.pixel_polar(ImagePoint {
        u: f64::from(u),
        v: f64::from(v),
    });
    calibration
        .distance_at_radius(rho)
        .and_then(|d_eq| calibration.distance_from_equivalent(d_eq, ball_radius_m))
        .is_some_and(|d| sector.hides(field::Point2::new(d * bearing.cos(), d * bearing.sin())))
}

/// The tracker's estimate as the cycle's message.
#[must_use]
pub fn tracked_pose(e: &TrackEstimate) -> TrackedPose {
    let c = &e.covariance;
    TrackedPose {
        pose: e.pose,
        covariance: [
            [c[(0, 0)], c[(0, 1)], c[(0, 2)]],
            [c[(1, 0)], c[(1, 1)], c[(1, 2)]],
            [c[(2, 0)], c[(2, 1)], c[(2, 2)]],
        ],
        status: e.status,
    }
}

/// [`perception::Vision`] over a camera, with the odometry trail the tracker
/// predicts from.
pub struct OmniVision<C: Camera> {
    camera: C,
    vision: FrameVision,
    trail: PoseHistory,
    /// Capture time of the last frame processed.
    last_capture: Option<Timestamp>,
    /// The floor mouse doubts the odometry over this time (the latest doubt,
    /// extended while it goes on).
    doubted: Option<(Timestamp, Timestamp)>,
}

impl<C: Camera> OmniVision<C> {
    /// Vision on `camera`'s frames.
    pub fn new(camera: C, vision: FrameVision) -> Self {
        Self {
            camera,
            vision,
            trail: PoseHistory::new(TRAIL),
            last_capture: None,
            doubted: None,
        }
    }

    /// The odometry step from the last capture to `captured` (in the earlier
    /// pose's frame), from the trail as it is now; untrusted when the trail has
    /// no reading near `captured`. `None` for the first frame or without readings.
    fn step_to(&self, captured: Timestamp) -> Option<OdometryStep> {
        let last = self.last_capture?;
        let (from, to) = (self.trail.at(last)?, self.trail.at(captured)?);
        let near = self
            .trail
            .newest()
            .is_some_and(|t| captured.saturating_since(t) <= MAX_ODOMETRY_GAP);
        // A step over a time the floor mouse doubts is not the body's.
        let doubted = self.doubted.is_some_and(|(a, b)| last < b && captured > a);
        Some(OdometryStep::between(from, to, near && !doubted))
    }
}

impl<C: Camera> Vision for OmniVision<C> {
    fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        let frame = self.camera.next_frame(timeout)?;
        let captured = frame.captured_at;
        let step = self.step_to(captured);
        let dt_s = self
            .last_capture
            .map_or(1.0, |t| captured.saturating_since(t).as_secs_f64());
        self.last_capture = Some(captured);
        let r = self.vision.process(&frame.image, mode, step, dt_s);
        Ok(VisionFrame {
            sequence: frame.sequence,
            captured_at: captured,
            mode,
            ball: r.ball,
            localization: r.localization,
            opponents: r.opponents,
            tracked: Some(r.tracked),
            free_sector: self.vision.empty_spot().map(|e| FreeSector {
                direction: Vector2::from_angle(e.bearing_rad),
                width_rad: e.width_rad,
                nearest_obstacle_m: e.nearest_obstacle_m,
            }),
        })
    }

    fn odometry(&mut self, news: OdometryNews) {
        match news {
            OdometryNews::Reading(o) => self.trail.push(o.measured_at, o.pose, None),
            OdometryNews::Redefined { at, pose } => {
                // The trail keeps its shape; only its frame changes.
                let _ = self.trail.correct(at, pose);
            }
            OdometryNews::Placed { at, pose } => {
                self.trail.clear();
                self.trail.push(at, field::Odometry::aligned(pose), None);
                self.last_capture = Some(at);
                self.doubted = None;
                self.vision.place(pose);
            }
            OdometryNews::Doubted { from, to, lifted } => {
                self.doubted = Some(match self.doubted {
                    Some((a, b)) if from <= b => (a.min(from), b.max(to)),
                    _ => (from, to),
                });
                if lifted {
                    self.vision.suspect_kidnap();
                }
            }
        }
    }
}
