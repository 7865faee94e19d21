//! The pose tracker: the keeper's pose on every frame, from odometry and what the
//! frame shows, with its uncertainty.
//!
//! An extended Kalman filter on (x, y, heading). Prediction: the odometry step,
//! with slip noise proportional to the distance driven and the angle turned
//! (without trusted odometry: the keeper's top speed over the frame interval).
//! Correction, on every frame: a maximum-a-posteriori Gauss–Newton fit of the
//! own posts' bearings, the goal's foot points against its outline and the white
//! line points against the field lines' distance map, with the prediction as a
//! prior (an iterated EKF update). Robust weights (Huber, and nothing beyond 10 σ)
//! keep a wrongly associated point from pulling.
//!
//! The single-frame [`Localizer`] initializes it, checks it every few frames (a
//! posture within its odometry gate of the tracked pose), and re-initializes it
//! when the frames contradict the prediction (a kidnap, a collision): two
//! single-frame postures that agree with each other through odometry but not
//! with the track. Continuity resolves what one frame cannot: beside the goal on
//! the goal line, and the field lines' half-turn symmetry.

use field::{Frame, Point2, Pose2, Vector2, World, angle_difference, normalize_angle};
use nalgebra::{Matrix3, Vector3};
use omnivision::{ClassMap, RgbView};
use serde::{Deserialize, Serialize};

use crate::distance_map::DistanceMap;
use crate::field_lines::FieldLines;
use crate::localizer::{Localization, Localizer, OdometryPose};
use crate::solve::{self, State};
use messages::PoseTrackStatus;

/// Huber threshold, in standard deviations.
const HUBER: f64 = 2.5;
/// Residuals beyond this many standard deviations are not used at all.
const OUTLIER: f64 = 10.0;
/// Gauss–Newton iterations of one correction.
const ITERATIONS: usize = 4;

/// Tuning of the tracker.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoseTrackerConfig {
    /// Translation slip, standard deviation per metre driven (along and across). Default: 0.1.
    pub slip_per_metre: f64,
    /// Heading slip, standard deviation (radians) per radian turned. Default: 0.1.
    pub turn_slip_per_rad: f64,
    /// Heading slip, standard deviation (radians) per metre driven. Default: 0.05.
    pub heading_slip_per_metre: f64,
    /// Process noise per frame even when standing still, metres and radians. Default: 0.002.
    pub floor_sigma_m: f64,
    /// See `floor_sigma_m`. Default: 0.002.
    pub floor_sigma_rad: f64,
    /// Without trusted odometry the keeper may have moved at this speed, m/s. Default: 3.0.
    pub max_speed_m_s: f64,
    /// … and turned at this rate, rad/s. Default: 6.0.
    pub max_turn_rate_rad_s: f64,
    /// Bearing noise of a post for the tracker, radians. Default: 0.01.
    pub bearing_sigma_rad: f64,
    /// Information of one foot or line point relative to an independent one:
    /// neighbouring columns see the same stretch of a line, so their errors
    /// are correlated. Default: 0.25.
    pub point_weight: f64,
    /// Inlying points (feet and line points) a frame needs to count as evidence. Default: 15.
    pub min_evidence_points: usize,
    /// Share of the points that must fit for the frame to agree with the track. Default: 0.5.
    pub min_inlier_share: f64,
    /// Largest normalized innovation squared (χ², 3 degrees of freedom) of a
    /// correction that agrees with the prediction. Default: 16.3.
    pub innovation_gate: f64,
    /// The single-frame localizer checks the track every this many frames. Default: 15.
    pub check_every_frames: u32,
    /// Frames in a row that contradict the track before it is declared lost. Default: 10.
    pub lost_after_frames: u32,
    /// A track whose position standard deviation exceeds this is lost, metres. Default: 0.3.
    pub max_position_sigma_m: f64,
    /// Two single-frame postures agree (through odometry) within this, metres …. Default: 0.2.
    pub agree_m: f64,
    /// … and this, radians. Default: 0.15.
    pub agree_rad: f64,
    /// Standard deviation of a placement ([`Tracker::place`]: where the robot
    /// was put down), metres …. Default: 0.1.
    pub placed_sigma_m: f64,
    /// … and radians. Default: 0.05.
    pub placed_sigma_rad: f64,
}

impl Default for PoseTrackerConfig {
    fn default() -> Self {
        Self {
            slip_per_metre: 0.1,
            turn_slip_per_rad: 0.1,
            heading_slip_per_metre: 0.05,
            floor_sigma_m: 0.002,
            floor_sigma_rad: 0.002,
            max_speed_m_s: 3.0,
            max_turn_rate_rad_s: 6.0,
            bearing_sigma_rad: 0.01,
            point_weight: 0.25,
            min_evidence_points: 15,
            min_inlier_share: 0.5,
            innovation_gate: 16.3,
            check_every_frames: 15,
            lost_after_frames: 10,
            max_position_sigma_m: 0.3,
            agree_m: 0.2,
            agree_rad: 0.15,
            placed_sigma_m: 0.1,
            placed_sigma_rad: 0.05,
        }
    }
}

impl PoseTrackerConfig {
    /// Checks ranges: positive finite noises and gates, a share in (0, 1].
    pub fn validate(&self) -> Result<(), bounds::BoundError> {
        bounds::fields!(self, "tracker.", positive: slip_per_metre, turn_slip_per_rad,
            heading_slip_per_metre, floor_sigma_m, floor_sigma_rad, max_speed_m_s,
            max_turn_rate_rad_s, bearing_sigma_rad, point_weight, innovation_gate,
            max_position_sigma_m, agree_m, agree_rad, placed_sigma_m, placed_sigma_rad)?;
        bounds::fields!(self, "tracker.", finite_in(bounds::Interval::above(0.0, 1.0)):
            min_inlier_share)?;
        bounds::count_at_least(
            "tracker.check_every_frames",
            self.check_every_frames.into(),
            1,
        )?;
        bounds::count_at_least(
            "tracker.lost_after_frames",
            self.lost_after_frames.into(),
            1,
        )?;
        Ok(())
    }
}

/// Odometry between two frames: the motion in the robot frame of the earlier one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryStep {
    /// Forward, metres.
    pub dx_m: f64,
    /// Left, metres.
    pub dy_m: f64,
    /// Turn, radians.
    pub dheading_rad: f64,
    /// Untrusted odometry (a wheel in the air, a failed read) is not used.
    pub trusted: bool,
}

impl OdometryStep {
    /// The step from odometry pose `from` to `to` (both in the odometry frame).
    #[must_use]
    pub fn between<F: Frame>(from: Pose2<F>, to: Pose2<F>, trusted: bool) -> Self {
        let d = to.position - from.position;
        let (s, c) = from.heading().sin_cos();
        Self {
            dx_m: c * d.x + s * d.y,
            dy_m: -s * d.x + c * d.y,
            dheading_rad: angle_difference(to.heading(), from.heading()),
            trusted,
        }
    }

    fn is_finite(&self) -> bool {
        self.dx_m.is_finite() && self.dy_m.is_finite() && self.dheading_rad.is_finite()
    }
}

/// What a frame did to the track.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackEvent {
    /// Corrected by the frame's features.
    Corrected,
    /// Too little in view: prediction only.
    Predicted,
    /// The frame contradicted the prediction (not used).
    Contradicted,
    /// (Re-)initialized from the single-frame localizer.
    Initialized,
    /// Lost, waiting for two agreeing single-frame postures.
    Searching,
}

/// The tracker's answer for one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackEstimate {
    /// World-frame pose (while lost: the last pose dead-reckoned).
    pub pose: Pose2<World>,
    /// Covariance of (x m, y m, heading rad).
    pub covariance: Matrix3<f64>,
    /// Tracking or lost.
    pub status: PoseTrackStatus,
    /// What this frame did.
    pub event: TrackEvent,
    /// Own posts whose bearing was fitted (0–2).
    pub post_bearings: u8,
    /// Foot points of the own goal that fitted the corrected pose.
    pub foot_points: u16,
    /// Field-line points that fitted the corrected pose.
    pub line_points: u16,
    /// Whether the single-frame localizer ran on this frame.
    pub localizer_ran: bool,
}

/// The tracker: owns a [`Localizer`] (its image stages and buffers) and the line
/// distance map; nothing is allocated per frame.
#[derive(Debug)]
pub struct Tracker {
    localizer: Localizer,
    config: PoseTrackerConfig,
    map: DistanceMap,
    state: State,
    covariance: Matrix3<f64>,
    status: PoseTrackStatus,
    /// A single-frame posture waiting for a second one to agree (dead-reckoned).
    pending: Option<State>,
    contradicted: u32,
    since_check: u32,
    /// The state is a pose (initialized or placed, dead-reckoned since), not
    /// the zeros of a fresh tracker.
    anchored: bool,
    /// A kidnap may be under way ([`Tracker::suspect_kidnap`]).
    suspect: bool,
}

impl Tracker {
    /// A tracker over `localizer` (its camera, field and colours). Precomputes the
    /// line distance map.
    pub fn new(
        localizer: Localizer,
        config: PoseTrackerConfig,
    ) -> Result<Self, bounds::BoundError> {
        config.validate()?;
        let field = *localizer.field();
        let lines = FieldLines::new(&field);
        let margin = field.config().carpet_margin_m.max(0.5);
        let map = DistanceMap::new(
            &lines,
            field.half_length_m() + margin,
            field.half_width_m() + margin,
        );
        Ok(Self {
            localizer,
            config,
            map,
            state: State::zeros(),
            covariance: Matrix3::identity(),
            status: PoseTrackStatus::Lost,
            pending: None,
            contradicted: 0,
            since_check: 0,
            anchored: false,
            suspect: false,
        })
    }

    /// The localizer (for its trace of the last frame).
    #[must_use]
    pub const fn localizer(&self) -> &Localizer {
        &self.localizer
    }

    /// Forgets the track (e.g. the robot was put down somewhere unknown).
    pub fn reset(&mut self) {
        self.status = PoseTrackStatus::Lost;
        self.pending = None;
        self.contradicted = 0;
        self.anchored = false;
        self.suspect = false;
    }

    /// A kidnap may be under way (the floor mouse lost the floor: the robot is
    /// carried). Until a single-frame posture agrees with the track, every
    /// frame runs the single-frame localizer without the odometry's gate, the
    /// track is reported doubtful (not to be re-anchored on), and two postures
    /// that agree with each other but not with the track re-initialize it —
    /// without waiting for the frames to contradict the track first.
    pub fn suspect_kidnap(&mut self) {
        self.suspect = true;
        self.pending = None;
    }

    /// The robot was put down at `pose` (a placement, the operator's start
    /// pose): tracked from there with the placement's uncertainty
    /// (`placed_sigma_*`). Frames that contradict it lose it as usual. A
    /// non-finite pose resets the track instead.
    pub fn place(&mut self, pose: Pose2<World>) {
        if !pose.is_finite() {
            self.reset();
            return;
        }
        let c = &self.config;
        self.state = State::new(pose.position.x, pose.position.y, pose.heading());
        self.covariance = Matrix3::from_diagonal(&Vector3::new(
            c.placed_sigma_m * c.placed_sigma_m,
            c.placed_sigma_m * c.placed_sigma_m,
            c.placed_sigma_rad * c.placed_sigma_rad,
        ));
        self.status = PoseTrackStatus::Tracking;
        self.pending = None;
        self.contradicted = 0;
        self.since_check = 0;
        self.anchored = true;
        self.suspect = false;
    }

    /// The tracker's pose: tracked, or dead-reckoned since it was last tracked
    /// or placed; `None` before it ever had one (or after [`Self::reset`]).
    #[must_use]
    pub fn dead_reckoned(&self) -> Option<Pose2<World>> {
        self.anchored.then(|| self.pose())
    }

    /// The single-frame localizer on the frame [`Self::track`] last segmented
    /// (no second segmentation), gated by `odometry` when trusted.
    ///
    /// # Errors
    /// Why no posture was found (also when the last frame could not be segmented).
    pub fn localize_last(
        &mut self,
        odometry: Option<OdometryPose>,
    ) -> Result<Localization, crate::LocalizeError> {
        self.localizer.localize_segmented(odometry)
    }

    /// One frame: predicts with `step` over `dt_s` seconds, then corrects with the
    /// frame. A non-finite or negative `dt_s` counts as one second, a non-finite
    /// step as no odometry.
    pub fn track(
        &mut self,
        frame: RgbView<'_>,
        step: Option<OdometryStep>,
        dt_s: f64,
    ) -> TrackEstimate {
        self.track_with(step, dt_s, |l| l.segment(frame).is_ok())
    }

    /// [`Self::track`] on a frame the caller classified (one [`ClassMap`]
    /// shared with the ball and robot detectors), with the localizer's colours.
    pub fn track_classes(
        &mut self,
        classes: &ClassMap,
        step: Option<OdometryStep>,
        dt_s: f64,
    ) -> TrackEstimate {
        self.track_with(step, dt_s, |l| l.segment_classes(classes).is_ok())
    }

    /// One frame, segmented by `segment` (false: the frame was unusable).
    fn track_with(
        &mut self,
        step: Option<OdometryStep>,
        dt_s: f64,
        segment: impl FnOnce(&mut Localizer) -> bool,
    ) -> TrackEstimate {
        let dt_s = if dt_s.is_finite() && dt_s >= 0.0 {
            dt_s.min(1.0)
        } else {
            1.0
        };
        let step = step.filter(|s| s.trusted && s.is_finite());
        self.predict(step, dt_s);
        let segmented = segment(&mut self.localizer);
        let mut estimate = TrackEstimate {
            pose: self.pose(),
            covariance: self.covariance,
            status: self.status,
            event: TrackEvent::Searching,
            post_bearings: 0,
            foot_points: 0,
            line_points: 0,
            localizer_ran: false,
        };
        if !segmented {
            estimate.event = TrackEvent::Predicted;
            return self.finish(estimate);
        }
        if self.status == PoseTrackStatus::Lost {
            estimate.localizer_ran = true;
            if let Ok(l) = self.localizer.localize_segmented(None) {
                estimate.event = self.offer(&l);
            }
            return self.finish(estimate);
        }
        let (event, fitted) = self.correct();
        estimate.event = event;
        estimate.post_bearings = fitted.0;
        estimate.foot_points = fitted.1;
        estimate.line_points = fitted.2;
        self.since_check += 1;
        if event == TrackEvent::Contradicted {
            self.contradicted += 1;
        } else {
            self.contradicted = 0;
        }
        // The single-frame localizer checks the track: gated by it while the
        // frames agree, free when they contradict it.
        let free = event == TrackEvent::Contradicted || self.suspect;
        if free || self.since_check >= self.config.check_every_frames {
            self.since_check = 0;
            estimate.localizer_ran = true;
            let gate = (!free).then(|| OdometryPose {
                pose: self.pose(),
                trusted: true,
            });
            match self.localizer.localize_segmented(gate) {
                Ok(l) if !self.agrees(&l) => {
                    if self.offer(&l) == TrackEvent::Initialized {
                        estimate.event = TrackEvent::Initialized;
                    }
                }
                Ok(_) => {
                    self.pending = None;
                    self.suspect = false;
                }
                Err(_) => {}
            }
        }
        if self.contradicted >= self.config.lost_after_frames {
            self.status = PoseTrackStatus::Lost;
        }
        self.finish(estimate)
    }

    fn pose(&self) -> Pose2<World> {
        Pose2::from_xy_heading(self.state.x, self.state.y, self.state.z)
    }

    fn finish(&mut self, mut estimate: TrackEstimate) -> TrackEstimate {
        let sigma = self.covariance[(0, 0)].max(self.covariance[(1, 1)]);
        let usable = sigma.is_finite()
            && sigma.sqrt() <= self.config.max_position_sigma_m
            && self.state.iter().all(|v| v.is_finite());
        if !usable {
            self.status = PoseTrackStatus::Lost;
        }
        estimate.pose = self.pose();
        estimate.covariance = self.covariance;
        estimate.status = match (self.status, estimate.event) {
            (PoseTrackStatus::Tracking, TrackEvent::Contradicted) => PoseTrackStatus::Doubtful,
            (PoseTrackStatus::Tracking, _) if self.suspect => PoseTrackStatus::Doubtful,
            (status, _) => status,
        };
        estimate
    }

    /// Odometry prediction of the track (and of a pending posture).
    fn predict(&mut self, step: Option<OdometryStep>, dt_s: f64) {
        let c = &self.config;
        let (d, turn, sigma_t, sigma_h) = match step {
            Some(s) => {
                let d = s.dx_m.hypot(s.dy_m);
                (
                    Vector2::<field::Robot>::new(s.dx_m, s.dy_m),
                    s.dheading_rad,
                    c.floor_sigma_m + c.slip_per_metre * d,
                    c.floor_sigma_rad
                        + c.turn_slip_per_rad * s.dheading_rad.abs()
                        + c.heading_slip_per_metre * d,
                )
            }
            None => (
                Vector2::zeros(),
                0.0,
                c.floor_sigma_m + c.max_speed_m_s * dt_s,
                c.floor_sigma_rad + c.max_turn_rate_rad_s * dt_s,
            ),
        };
        let moved = |x: State| {
            let (s, co) = x.z.sin_cos();
            State::new(
                x.x + co * d.x - s * d.y,
                x.y + s * d.x + co * d.y,
                normalize_angle(x.z + turn),
            )
        };
        let (s, co) = self.state.z.sin_cos();
        let mut jac = Matrix3::identity();
        jac[(0, 2)] = -s * d.x - co * d.y;
        jac[(1, 2)] = co * d.x - s * d.y;
        let q = Matrix3::from_diagonal(&Vector3::new(
            sigma_t * sigma_t,
            sigma_t * sigma_t,
            sigma_h * sigma_h,
        ));
        self.state = moved(self.state);
        self.covariance = jac * self.covariance * jac.transpose() + q;
        self.pending = self.pending.map(moved);
    }

    /// A single-frame posture offered for (re-)initialization: taken when it
    /// agrees with the pending one, else it becomes the pending one.
    fn offer(&mut self, l: &Localization) -> TrackEvent {
        let x = State::new(l.pose.position.x, l.pose.position.y, l.pose.heading());
        let agrees = self.pending.is_some_and(|p| {
            (p.xy() - x.xy()).norm() <= self.config.agree_m
                && angle_difference(p.z, x.z).abs() <= self.config.agree_rad
        });
        if agrees {
            self.state = x;
            self.covariance = l.covariance;
            self.status = PoseTrackStatus::Tracking;
            self.anchored = true;
            self.pending = None;
            self.contradicted = 0;
            self.since_check = 0;
            self.suspect = false;
            TrackEvent::Initialized
        } else {
            self.pending = Some(x);
            TrackEvent::Searching
        }
    }

    /// Whether a single-frame posture is consistent with the track (within the
    /// agreement distance, or within the innovation gate of both covariances).
    fn agrees(&self, l: &Localization) -> bool {
        let dx = Vector3::new(
            l.pose.position.x - self.state.x,
            l.pose.position.y - self.state.y,
            angle_difference(l.pose.heading(), self.state.z),
        );
        if dx.xy().norm() <= self.config.agree_m && dx.z.abs() <= self.config.agree_rad {
            return true;
        }
        (self.covariance + l.covariance)
            .try_inverse()
            .is_some_and(|inv| (dx.transpose() * inv * dx)[0] <= self.config.innovation_gate)
    }

    /// The iterated EKF update on this frame's features. Returns what happened
    /// and the features that fitted: (post bearings, foot points, line points).
    fn correct(&mut self) -> (TrackEvent, (u8, u16, u16)) {
        let c = self.config;
        let Some(prior_inv) = self.covariance.try_inverse() else {
            self.status = PoseTrackStatus::Lost;
            return (TrackEvent::Predicted, (0, 0, 0));
        };
        let prior = self.state;
        let map = &self.map;
        let obs = self.localizer.observe();
        let mut x = prior;
        let mut information = prior_inv;
        for _ in 0..ITERATIONS {
            let mut h = prior_inv;
            let dp = Vector3::new(x.x - prior.x, x.y - prior.y, angle_difference(x.z, prior.z));
            let mut g = prior_inv * dp;
            let (s, co) = x.z.sin_cos();
            let pos = Point2::<World>::new(x.x, x.y);
            let mut add = |r: f64, j: Vector3<f64>, sigma: f64, weight: f64| {
                let z = (r / sigma).abs();
                let w = if z <= HUBER {
                    1.0
                } else if z <= OUTLIER {
                    HUBER / z
                } else {
                    0.0
                } * weight
                    / (sigma * sigma);
                h += j * j.transpose() * w;
                g += j * (w * r);
            };
            for b in obs.bearings() {
                let d = b.at - pos;
                let q = d.dot(d);
                let r = angle_difference(d.angle() - x.z, b.bearing_rad);
                add(
                    r,
                    Vector3::new(d.y / q, -d.x / q, -1.0),
                    c.bearing_sigma_rad,
                    1.0,
                );
            }
            let to_world = |f: &crate::posts::FootPoint| {
                Point2::<World>::new(x.x + co * f.x - s * f.y, x.y + s * f.x + co * f.y)
            };
            for f in obs.feet {
                let w = to_world(f);
                let (r, grad) = solve::outline_residual(obs.goal, w);
                let dh = Vector2::<World>::new(-(w.y - x.y), w.x - x.x);
                add(
                    r,
                    Vector3::new(grad.x, grad.y, grad.dot(dh)),
                    f.sigma_m,
                    c.point_weight,
                );
            }
            for f in obs.line_points {
                let w = to_world(f);
                if let Some((r, grad)) = map.distance(w) {
                    let dh = Vector2::<World>::new(-(w.y - x.y), w.x - x.x);
                    add(
                        r,
                        Vector3::new(grad.x, grad.y, grad.dot(dh)),
                        f.sigma_m,
                        c.point_weight,
                    );
                }
            }
            let Some(inv) = h.try_inverse() else {
                break;
            };
            information = h;
            let step = -(inv * g);
            x += step;
            x.z = normalize_angle(x.z);
            if step.xy().norm() < 1e-5 && step.z.abs() < 1e-5 {
                break;
            }
        }
        // Which points fit the corrected pose.
        let (s, co) = x.z.sin_cos();
        let fits = |f: &crate::posts::FootPoint, r: Option<f64>| {
            r.is_some_and(|r| (r / f.sigma_m).abs() <= 3.0 * HUBER)
        };
        let world = |f: &crate::posts::FootPoint| {
            Point2::<World>::new(x.x + co * f.x - s * f.y, x.y + s * f.x + co * f.y)
        };
        let inlying_feet = obs
            .feet
            .iter()
            .filter(|f| fits(f, Some(solve::outline_residual(obs.goal, world(f)).0)))
            .count();
        let inlying_lines = obs
            .line_points
            .iter()
            .filter(|f| fits(f, map.distance(world(f)).map(|d| d.0)))
            .count();
        let inliers = inlying_feet + inlying_lines;
        let points = obs.feet.len() + obs.line_points.len();
        let bearings = obs.bearing_count;
        let short = |n: usize| n.min(usize::from(u16::MAX)) as u16;
        let fitted = (bearings as u8, short(inlying_feet), short(inlying_lines));
        if inliers < c.min_evidence_points && bearings == 0 {
            return (TrackEvent::Predicted, fitted);
        }
        let dx = Vector3::new(x.x - prior.x, x.y - prior.y, angle_difference(x.z, prior.z));
        let innovation = (dx.transpose() * prior_inv * dx)[0];
        let share = inliers as f64 / points.max(1) as f64;
        if innovation > c.innovation_gate
            || (points >= c.min_evidence_points && share < c.min_inlier_share)
        {
            return (TrackEvent::Contradicted, fitted);
        }
        let Some(covariance) = information.try_inverse() else {
            return (TrackEvent::Predicted, fitted);
        };
        self.state = x;
        self.covariance = (covariance + covariance.transpose()) * 0.5;
        (TrackEvent::Corrected, fitted)
    }
}
