//! What the keeper's camera delivers: ball positions at the frame rate, late by the
//! processing latency, with noise; or perfect knowledge (the report's model).

use std::collections::VecDeque;

use field::{BlindSector, Goal, Point2, Pose2, Robot, Transform, Vector2};
use pinhole::{Pinhole, PinholeConfig, Pixel};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::SimError;

/// The front camera as the simulator sees through it: the pinhole and how
/// well a ball's blob centroid is found. Its frames are taken with the omni
/// camera's (same instants, same latency: ASSUMPTION, one trigger for both).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrontCameraConfig {
    /// The camera's calibration (default: the Philips 740K as mounted in
    /// `pinhole::PinholeConfig::philips_740k`).
    pub calibration: PinholeConfig,
    /// Standard deviation of the ball blob's centroid, pixels per axis
    /// (ASSUMPTION: one pixel). Default: 1.0.
    pub centroid_sd_px: f64,
}

impl Default for FrontCameraConfig {
    fn default() -> Self {
        Self {
            calibration: PinholeConfig::philips_740k(),
            centroid_sd_px: 1.0,
        }
    }
}

/// The fastest camera, Hz: a kilohertz, past any omni or front camera a
/// robot carries (the report's ran at 5 Hz, ours at 30).
pub const MAX_CAMERA_RATE_HZ: f64 = 1000.0;

/// The camera as the robot has it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Frames per second (the report measured 5 Hz; 10 and 30 selectable), at
    /// most [`MAX_CAMERA_RATE_HZ`]. Default: 5.0.
    pub rate_hz: f64,
    /// From capture to the behaviour having the measurement, s (0.1 s ASSUMED). Default: 0.1.
    pub latency_s: f64,
    /// Each frame's latency is `latency_s` plus a seeded uniform draw in
    /// [0, `latency_jitter_s`] (a loaded vision computer); frames still arrive
    /// in capture order, one waiting for the one before it. Default: 0.0.
    pub latency_jitter_s: f64,
    /// Position noise standard deviation at the robot, m. Default: 0.02.
    pub noise_sd_m: f64,
    /// Extra standard deviation per metre of ball distance (catadioptric
    /// resolution drops with range), at most 1 (the whole distance). Default: 0.01.
    pub noise_sd_per_m: f64,
    /// Probability that a frame misses the ball. Default: 0.0.
    pub miss_probability: f64,
    /// The kicker's blind sector: a ball whose centre lies in it is not seen
    /// (`None`: the camera sees all around, as the shot experiments have always
    /// assumed). Default: `None`.
    pub blind_sector: Option<BlindSector>,
    /// A second camera looking where the kicker faces (`None`: none, as the
    /// shot experiments have always had). Default: `None`.
    pub front: Option<FrontCameraConfig>,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            rate_hz: 5.0,
            latency_s: 0.1,
            latency_jitter_s: 0.0,
            noise_sd_m: 0.02,
            noise_sd_per_m: 0.01,
            miss_probability: 0.0,
            blind_sector: None,
            front: None,
        }
    }
}

impl CameraConfig {
    /// Validates the settings.
    pub fn validate(self) -> Result<Self, SimError> {
        bounds::fields!(self, "camera.", positive_at_most(MAX_CAMERA_RATE_HZ): rate_hz)?;
        bounds::fields!(self, "camera.", finite_in(0.0..=10.0): latency_s, latency_jitter_s)?;
        bounds::fields!(self, "camera.", non_negative_at_most(bounds::ceiling::POSITION_SD_M):
            noise_sd_m)?;
        // A standard deviation of the whole distance: no measurement at all.
        bounds::fields!(self, "camera.", non_negative_at_most(1.0): noise_sd_per_m)?;
        bounds::fields!(self, "camera.", probability: miss_probability)?;
        let blind_sector = match self.blind_sector.map(BlindSector::validate) {
            Some(Err(e)) => {
                return Err(SimError::Config {
                    name: match e.name {
                        "range_m" => "camera.blind_sector.range_m",
                        "half_width_m" => "camera.blind_sector.half_width_m",
                        _ => "camera.blind_sector.bearing_rad",
                    },
                    reason: e.reason,
                });
            }
            Some(Ok(b)) => Some(b),
            None => None,
        };
        if let Some(f) = self.front {
            match Pinhole::new(f.calibration) {
                Ok(_) => {}
                Err(pinhole::PinholeError::Bound(b)) => {
                    return Err(SimError::Bound(bounds::BoundError {
                        name: front_calibration_key(b.name),
                        ..b
                    }));
                }
                Err(pinhole::PinholeError::Toml(_)) => {
                    return Err(SimError::Config {
                        name: "camera.front.calibration",
                        reason: "not a valid pinhole calibration",
                    });
                }
            }
            bounds::fields!(f, "camera.front.", finite_in(0.0..=100.0): centroid_sd_px)?;
        }
        Ok(Self {
            blind_sector,
            ..self
        })
    }
}

impl CameraConfig {
    /// Whether a noise-free frame shows a ball centred at `ball` to a keeper
    /// at `keeper`: with `front`, the front camera's (the centre in its image),
    /// else the omni camera's (unless the kicker hides it). What a keeper
    /// watching a ball lying still can see of it, misses and noise aside.
    #[must_use]
    pub fn shows(
        &self,
        ball: Point2<Goal>,
        keeper: Pose2<Goal>,
        front: bool,
        ball_radius_m: f64,
    ) -> bool {
        let rel = robot_frame(keeper, ball);
        if front {
            self.front
                .and_then(|f| Pinhole::new(f.calibration).ok())
                .and_then(|camera| camera.project(rel, ball_radius_m))
                .is_some()
        } else {
            !self.blind_sector.is_some_and(|b| b.hides(rel))
        }
    }
}

/// The full key of the front camera's calibration setting `name` (as
/// `pinhole::Pinhole::new` names it).
fn front_calibration_key(name: &str) -> &'static str {
    match name {
        "width_px" => "camera.front.calibration.width_px",
        "height_px" => "camera.front.calibration.height_px",
        "focal_u_px" => "camera.front.calibration.focal_u_px",
        "focal_v_px" => "camera.front.calibration.focal_v_px",
        "centre_u_px" => "camera.front.calibration.centre_u_px",
        "centre_v_px" => "camera.front.calibration.centre_v_px",
        "k1" => "camera.front.calibration.k1",
        "mounting.x_m" => "camera.front.calibration.mounting.x_m",
        "mounting.y_m" => "camera.front.calibration.mounting.y_m",
        "mounting.height_m" => "camera.front.calibration.mounting.height_m",
        "mounting.yaw_rad" => "camera.front.calibration.mounting.yaw_rad",
        "mounting.tilt_rad" => "camera.front.calibration.mounting.tilt_rad",
        _ => "camera.front.calibration",
    }
}

/// How the keeper learns where the ball is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sensing {
    /// The report's model: true position and velocity at every control cycle, no delay.
    Perfect {
        /// Control cycles per second.
        control_rate_hz: f64,
    },
    /// A camera with rate, latency and noise; one control cycle per delivered frame.
    Camera(CameraConfig),
}

/// A ball measurement handed to the keeper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// When the keeper gets it, s.
    pub delivered_s: f64,
    /// When the frame was captured, s.
    pub captured_s: f64,
    /// Measured position, goal frame (`None` when the frame missed the ball).
    pub position: Option<Point2<Goal>>,
    /// True velocity, only under perfect sensing.
    pub velocity: Option<Vector2<Goal>>,
    /// The scene at the capture: the keeper's true pose, from which the frame
    /// was taken (a robot-frame measurement is relative to it) …
    pub keeper_at_capture: Pose2<Goal>,
    /// … and the ball's true centre.
    pub ball_at_capture: Point2<Goal>,
    /// The front camera's measurement of the same capture, goal frame (`None`
    /// without a front camera, when the ball is out of its view, or missed).
    pub front: Option<Point2<Goal>>,
}

/// Produces measurements as simulated time passes.
#[derive(Debug)]
pub struct Sensor {
    sensing: Sensing,
    rng: ChaCha8Rng,
    next_capture_s: f64,
    /// Frames captured but not yet delivered (more than one when latency > period).
    pending: VecDeque<Measurement>,
    /// The front camera and its own noise stream (the omni camera's draws stay
    /// the same with or without it).
    front: Option<(Pinhole, f64, ChaCha8Rng)>,
    /// Height of the ball's centre above the floor, m.
    ball_radius_m: f64,
}

/// Salt of the front camera's noise stream.
const FRONT_STREAM: u64 = 0x0F40_7CA3;

impl Sensor {
    /// A sensor whose frame phase and noise come from `seed`.
    #[must_use]
    pub fn new(sensing: Sensing, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let next_capture_s = match sensing {
            Sensing::Perfect { .. } => 0.0,
            Sensing::Camera(c) => rng.random_range(0.0..1.0) / c.rate_hz,
        };
        let front = match sensing {
            Sensing::Camera(CameraConfig { front: Some(f), .. }) => {
                Pinhole::new(f.calibration).ok().map(|p| {
                    (
                        p,
                        f.centroid_sd_px,
                        ChaCha8Rng::seed_from_u64(seed ^ FRONT_STREAM),
                    )
                })
            }
            _ => None,
        };
        Self {
            sensing,
            rng,
            next_capture_s,
            pending: VecDeque::with_capacity(8),
            front,
            ball_radius_m: field::FieldConfig::default().ball_radius_m,
        }
    }

    /// The same sensor for a ball of `radius_m` (its centre's height, which the
    /// front camera's geometry depends on; default: the field's default ball).
    #[must_use]
    pub fn with_ball_radius(self, radius_m: f64) -> Self {
        Self {
            ball_radius_m: radius_m,
            ..self
        }
    }

    /// What the front camera measures of a ball at `ball` (goal frame) seen
    /// from `keeper`: its centre projected, a noisy centroid, back onto the
    /// plane of the ball's centre. `None` without a front camera or when the
    /// centre is out of the image.
    fn front_measurement(
        &mut self,
        ball: Point2<Goal>,
        keeper: Pose2<Goal>,
    ) -> Option<Point2<Goal>> {
        let r = self.ball_radius_m;
        let (camera, sd, rng) = self.front.as_mut()?;
        let pixel = camera.project(robot_frame(keeper, ball), r)?;
        let noise = Normal::new(0.0, *sd).ok();
        let mut draw = || noise.map_or(0.0, |n| n.sample(&mut *rng));
        let seen = Pixel {
            u: pixel.u + draw(),
            v: pixel.v + draw(),
        };
        let p = camera.on_plane(seen, r)?;
        Some(keeper.robot_to_frame().point(p))
    }

    /// The earliest time a keeper can know a shot that starts at t = 0 (the sensor
    /// limit of the oracle): the first frame after the kick plus `frames_needed − 1`
    /// frames and the latency, assuming a frame right at the kick (best case).
    #[must_use]
    pub fn earliest_knowledge_s(sensing: Sensing, frames_needed: u32) -> f64 {
        match sensing {
            Sensing::Perfect { .. } => 0.0,
            Sensing::Camera(c) => {
                f64::from(frames_needed.saturating_sub(1)) / c.rate_hz + c.latency_s
            }
        }
    }

    /// Called once per physics step at time `now_s` with the true ball state; returns
    /// a measurement when one is delivered in this step.
    pub fn poll(
        &mut self,
        now_s: f64,
        ball: Point2<Goal>,
        velocity: Vector2<Goal>,
        keeper: Pose2<Goal>,
    ) -> Option<Measurement> {
        const EPS: f64 = 1e-9;
        match self.sensing {
            Sensing::Perfect { control_rate_hz } => {
                if now_s + EPS < self.next_capture_s {
                    return None;
                }
                self.next_capture_s += 1.0 / control_rate_hz;
                Some(Measurement {
                    delivered_s: now_s,
                    captured_s: now_s,
                    position: Some(ball),
                    velocity: Some(velocity),
                    keeper_at_capture: keeper,
                    ball_at_capture: ball,
                    front: None,
                })
            }
            Sensing::Camera(c) => {
                if now_s + EPS >= self.next_capture_s {
                    let seen = self.rng.random_range(0.0..1.0) >= c.miss_probability;
                    let sd = c.noise_sd_m + c.noise_sd_per_m * ball.distance(keeper.position);
                    let noise = Normal::new(0.0, sd).ok();
                    let mut draw = || noise.map_or(0.0, |n| n.sample(&mut self.rng));
                    // Drawn before the kicker hides it, so the streams do not
                    // depend on the blind sector.
                    let position = seen
                        .then(|| Point2::new(ball.x + draw(), ball.y + draw()))
                        .filter(|_| {
                            !c.blind_sector
                                .is_some_and(|b| b.hides(robot_frame(keeper, ball)))
                        });
                    // Drawn only with a jitter, so runs without keep their streams.
                    let jitter_s = if c.latency_jitter_s > 0.0 {
                        self.rng.random_range(0.0..=c.latency_jitter_s)
                    } else {
                        0.0
                    };
                    let front = self.front_measurement(ball, keeper).filter(|_| seen);
                    let behind_s = self.pending.back().map_or(0.0, |m| m.delivered_s);
                    self.pending.push_back(Measurement {
                        delivered_s: (now_s + c.latency_s + jitter_s).max(behind_s),
                        captured_s: now_s,
                        position,
                        velocity: None,
                        keeper_at_capture: keeper,
                        ball_at_capture: ball,
                        front,
                    });
                    self.next_capture_s += 1.0 / c.rate_hz;
                }
                match self.pending.front() {
                    Some(m) if now_s + EPS >= m.delivered_s => self.pending.pop_front(),
                    _ => None,
                }
            }
        }
    }
}

/// `p` in the robot frame of a keeper at `keeper`.
fn robot_frame(keeper: Pose2<Goal>, p: Point2<Goal>) -> Point2<Robot> {
    let to_robot: Transform<Goal, Robot> = keeper.robot_to_frame().inverse();
    to_robot.point(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (captured, delivered) of every frame over 5 s at 30 Hz.
    fn frames(jitter_s: f64) -> Vec<(f64, f64)> {
        let camera = CameraConfig {
            rate_hz: 30.0,
            latency_jitter_s: jitter_s,
            ..CameraConfig::default()
        };
        let mut sensor = Sensor::new(Sensing::Camera(camera.validate().unwrap()), 4);
        let keeper = Pose2::from_xy_heading(0.0, 0.5, 0.0);
        (0..500)
            .filter_map(|k| {
                let now = f64::from(k) * 0.01;
                sensor
                    .poll(now, Point2::new(0.0, 3.0), Vector2::zeros(), keeper)
                    .map(|m| (m.captured_s, m.delivered_s))
            })
            .collect()
    }

    #[test]
    fn a_jittered_latency_varies_per_frame_and_keeps_the_order() {
        let steady = frames(0.0);
        assert!(steady.iter().all(|(c, d)| (d - c - 0.1).abs() < 1e-9));
        let jittered = frames(0.1);
        let ages: Vec<f64> = jittered.iter().map(|(c, d)| d - c).collect();
        let (lo, hi) = ages.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), a| {
            (lo.min(*a), hi.max(*a))
        });
        assert!(
            lo >= 0.1 - 1e-9 && hi <= 0.2 + 1.0 / 30.0 + 1e-9,
            "{lo}..{hi}"
        );
        assert!(hi - lo > 0.07, "ages {lo}..{hi}: hardly jittered");
        assert!(
            jittered
                .windows(2)
                .all(|w| w[1].0 > w[0].0 && w[1].1 >= w[0].1)
        );
        assert!(camera_rejects(f64::NAN) && camera_rejects(-0.1) && camera_rejects(1e300));
    }

    /// Which of 300 frames at 30 Hz see a ball lying at `ball`, the keeper at
    /// (0, 0.5) facing along the goal line (its kicker, on its left, faces the field).
    fn seen(blind_sector: Option<BlindSector>, ball: Point2<Goal>) -> Vec<Option<Point2<Goal>>> {
        let camera = CameraConfig {
            rate_hz: 30.0,
            blind_sector,
            ..CameraConfig::default()
        };
        let mut sensor = Sensor::new(Sensing::Camera(camera.validate().unwrap()), 9);
        let keeper = Pose2::from_xy_heading(0.0, 0.5, 0.0);
        (0..1000)
            .filter_map(|k| sensor.poll(f64::from(k) * 0.01, ball, Vector2::zeros(), keeper))
            .map(|m| m.position)
            .collect()
    }

    #[test]
    fn the_kicker_hides_a_ball_close_in_front_of_it_and_nothing_else() {
        let sector = Some(BlindSector::default());
        let in_front = Point2::new(0.05, 1.0);
        assert!(seen(None, in_front).iter().all(Option::is_some));
        let hidden = seen(sector, in_front);
        assert!(hidden.len() > 250 && hidden.iter().all(Option::is_none));
        // Farther out, beside the kicker, or behind the keeper: seen, with the
        // same noise as without a blind sector (the streams do not change).
        for ball in [
            Point2::new(0.0, 1.4),
            Point2::new(0.4, 0.9),
            Point2::new(0.0, 0.1),
        ] {
            assert_eq!(seen(sector, ball), seen(None, ball), "{ball:?}");
        }
        let bad = CameraConfig {
            blind_sector: Some(BlindSector {
                half_width_m: -1.0,
                ..BlindSector::default()
            }),
            ..CameraConfig::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(SimError::Config {
                name: "camera.blind_sector.half_width_m",
                ..
            })
        ));
    }

    #[test]
    fn a_still_ball_is_shown_as_the_camera_would_show_it() {
        let keeper = Pose2::from_xy_heading(0.0, 1.0, 0.0);
        // 0.5 m in front of the kicker (the robot's left, goal-frame +y here).
        let close = Point2::new(0.0, 1.5);
        let far = Point2::new(0.0, 4.0);
        let r = field::FieldConfig::default().ball_radius_m;
        let open = CameraConfig::default();
        let blind = CameraConfig {
            blind_sector: Some(BlindSector::default()),
            ..open
        };
        let front = CameraConfig {
            front: Some(FrontCameraConfig::default()),
            ..blind
        };
        assert!(open.shows(close, keeper, false, r));
        assert!(!blind.shows(close, keeper, false, r) && blind.shows(far, keeper, false, r));
        assert!(!blind.shows(close, keeper, true, r));
        assert!(front.shows(close, keeper, true, r) && !front.shows(far, keeper, true, r));
    }

    #[test]
    fn the_front_camera_measures_the_ball_in_front_of_the_kicker_where_the_omni_camera_is_blind() {
        let camera = CameraConfig {
            rate_hz: 30.0,
            blind_sector: Some(BlindSector::default()),
            front: Some(FrontCameraConfig::default()),
            ..CameraConfig::default()
        };
        let frames = |ball: Point2<Goal>| {
            let mut sensor = Sensor::new(Sensing::Camera(camera.validate().unwrap()), 9);
            let keeper = Pose2::from_xy_heading(0.0, 0.5, 0.0);
            (0..1000)
                .filter_map(|k| sensor.poll(f64::from(k) * 0.01, ball, Vector2::zeros(), keeper))
                .collect::<Vec<_>>()
        };
        // 0.5 m in front of the kicker: the omni camera is blind, the front
        // camera sees it within a few cm (one pixel of noise at 0.35 m).
        let close = Point2::new(0.05, 1.0);
        let f = frames(close);
        assert!(f.iter().all(|m| m.position.is_none()));
        assert!(
            f.iter()
                .all(|m| m.front.is_some_and(|p| p.distance(close) < 0.02))
        );
        // Behind the keeper, or 2 m out (above the tilted view): no front measurement.
        assert!(
            frames(Point2::new(0.0, 0.1))
                .iter()
                .all(|m| m.front.is_none())
        );
        assert!(
            frames(Point2::new(0.0, 2.5))
                .iter()
                .all(|m| m.front.is_none())
        );
        // The omni camera's draws do not change with the front camera.
        let far = Point2::new(1.0, 2.0);
        let with: Vec<_> = frames(far).iter().map(|m| m.position).collect();
        assert_eq!(with, seen(Some(BlindSector::default()), far));
        let bad = CameraConfig {
            front: Some(FrontCameraConfig {
                centroid_sd_px: f64::NAN,
                ..FrontCameraConfig::default()
            }),
            ..CameraConfig::default()
        };
        assert!(bad.validate().is_err());
    }

    fn camera_rejects(jitter_s: f64) -> bool {
        CameraConfig {
            latency_jitter_s: jitter_s,
            ..CameraConfig::default()
        }
        .validate()
        .is_err()
    }
}
