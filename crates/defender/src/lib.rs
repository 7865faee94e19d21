//! A minimal defender: the team's second role, built on the keeper's crates.
//!
//! It stands at a configured pose and watches the ball with its own camera
//! (`sim::Sensor`: rate, delay, noise, misses) limited to a field of view and
//! a range. Each delivered frame it makes the [`GlobalEntry`] it tells the team:
//! its pose, and its ball belief — the last sighting, a velocity from the last
//! two, and a spread from its camera's noise at that distance. Pure: the
//! simulated world calls [`Defender::step`] with the true ball; who carries the
//! entry (in-process or zenoh) is the blackboard's business.

use field::{Goal, Point2, Pose2, Transform, Vector2, World, normalize_angle};
use blackboard::{BallBelief, GlobalEntry, PoseBelief, Role};
use hardware::Timestamp;
use serde::{Deserialize, Serialize};
use sim::{CameraConfig, Sensing, Sensor};

/// Where the defender stands and how it sees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DefenderConfig {
    /// Its robot id on the team blackboard.
    pub robot_id: u8,
    /// Position, world frame, m.
    pub x_m: f64,
    /// Position, world frame, m.
    pub y_m: f64,
    /// Heading, world frame, rad (its camera's axis).
    pub heading_rad: f64,
    /// Full field of view, rad (a front camera, not an omni one).
    pub fov_rad: f64,
    /// Farthest ball it sees, m.
    pub range_m: f64,
    /// Its camera: rate, delay (`latency_s`), noise, misses.
    pub camera: CameraConfig,
    /// A sighting older than this is not told, s.
    pub forget_s: f64,
    /// Seed of its camera noise.
    pub seed: u64,
}

impl Default for DefenderConfig {
    fn default() -> Self {
        Self {
            robot_id: 2,
            // In front of the own goal (x = −9 m on today's field), to the left, facing the field.
            x_m: -6.0,
            y_m: 2.0,
            heading_rad: 0.0,
            fov_rad: 120_f64.to_radians(),
            range_m: 8.0,
            camera: CameraConfig {
                rate_hz: 30.0,
                latency_s: 0.05,
                noise_sd_m: 0.03,
                noise_sd_per_m: 0.01,
                miss_probability: 0.05,
            },
            forget_s: 1.0,
            seed: 22,
        }
    }
}

/// A defender setting that cannot be used.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum DefenderError {
    /// A value out of range.
    #[error("defender.{0}: {1}")]
    Config(&'static str, &'static str),
    /// The camera settings.
    #[error("defender.camera: {0}")]
    Camera(#[from] sim::SimError),
}

impl DefenderConfig {
    /// Checks every value.
    ///
    /// # Errors
    /// [`DefenderError`] naming the value.
    pub fn validate(&self) -> Result<(), DefenderError> {
        let finite = [self.x_m, self.y_m, self.heading_rad]
            .iter()
            .all(|v| v.is_finite() && v.abs() < 1e3);
        if !finite {
            return Err(DefenderError::Config("x_m/y_m/heading_rad", "must be finite and < 1000"));
        }
        if !(self.fov_rad > 0.0 && self.fov_rad <= std::f64::consts::TAU) {
            return Err(DefenderError::Config("fov_rad", "must be in (0, 2π]"));
        }
        if !(self.range_m > 0.0 && self.range_m < 100.0) {
            return Err(DefenderError::Config("range_m", "must be in (0, 100) m"));
        }
        if !(self.forget_s > 0.0 && self.forget_s < 60.0) {
            return Err(DefenderError::Config("forget_s", "must be in (0, 60) s"));
        }
        self.camera.validate()?;
        Ok(())
    }

    /// Its pose, world frame.
    #[must_use]
    pub fn pose(&self) -> Pose2<World> {
        Pose2::from_xy_heading(self.x_m, self.y_m, self.heading_rad)
    }

    /// Whether a ball at `p` is inside its field of view and range.
    #[must_use]
    pub fn sees(&self, p: Point2<World>) -> bool {
        let d = p - Point2::new(self.x_m, self.y_m);
        let dist = d.norm();
        dist <= self.range_m
            && normalize_angle(d.y.atan2(d.x) - self.heading_rad).abs() <= self.fov_rad / 2.0
    }
}

#[derive(Clone, Copy, Debug)]
struct Sighting {
    captured_s: f64,
    position: Point2<World>,
}

/// The defender's state.
#[derive(Debug)]
pub struct Defender {
    config: DefenderConfig,
    to_goal: Transform<World, Goal>,
    to_world: Transform<Goal, World>,
    sensor: Sensor,
    last: Option<Sighting>,
    previous: Option<Sighting>,
}

impl Defender {
    /// A defender on the field whose goal frame `to_goal` maps into.
    ///
    /// # Errors
    /// A bad configuration.
    pub fn new(config: DefenderConfig, to_goal: Transform<World, Goal>) -> Result<Self, DefenderError> {
        config.validate()?;
        Ok(Self {
            sensor: Sensor::new(Sensing::Camera(config.camera), config.seed),
            to_world: to_goal.inverse(),
            to_goal,
            config,
            last: None,
            previous: None,
        })
    }

    /// Forgets the ball (a new shot).
    pub fn reset(&mut self) {
        self.last = None;
        self.previous = None;
    }

    /// One physics step at `now_s` (stamped `stamp`) with the true ball:
    /// the entry to publish when a frame is delivered in this step.
    pub fn step(
        &mut self,
        now_s: f64,
        stamp: Timestamp,
        ball: Point2<World>,
        velocity: Vector2<World>,
    ) -> Option<GlobalEntry> {
        let me = self.to_goal.point(Point2::new(self.config.x_m, self.config.y_m));
        let m = self.sensor.poll(
            now_s,
            self.to_goal.point(ball),
            self.to_goal.vector(velocity),
            me,
        )?;
        if let Some(p) = m.position.map(|p| self.to_world.point(p))
            && self.config.sees(p)
        {
            self.previous = self.last;
            self.last = Some(Sighting {
                captured_s: m.captured_s,
                position: p,
            });
        }
        Some(self.entry(now_s, stamp))
    }

    fn entry(&self, now_s: f64, stamp: Timestamp) -> GlobalEntry {
        let ball = self
            .last
            .filter(|s| now_s - s.captured_s <= self.config.forget_s)
            .map(|s| {
                let velocity_mps = self.previous.and_then(|p| {
                    let dt = s.captured_s - p.captured_s;
                    (dt > 1e-6 && dt <= 0.5).then(|| (s.position - p.position) / dt)
                });
                let c = self.config.camera;
                let dist = s.position.distance(Point2::new(self.config.x_m, self.config.y_m));
                BallBelief {
                    position: s.position,
                    velocity_mps,
                    age_s: (now_s - s.captured_s).max(0.0),
                    spread_m: Some(c.noise_sd_m + c.noise_sd_per_m * dist),
                }
            });
        GlobalEntry {
            robot: self.config.robot_id,
            stamp,
            pose: Some(PoseBelief {
                pose: self.config.pose(),
                source: messages::PoseSource::Truth,
                age_s: 0.0,
            }),
            ball,
            role: Role::Defender,
            behaviour: None,
        }
    }
}
