//! A minimal defender: the team's second role, built on the keeper's crates,
//! in two forms. [`DefenderBrain`] is the role on a robot: a `cycle::RoleBrain`
//! the runtime's loop runs as it runs the keeper (its own simulated robot, or
//! a real one). [`Defender`] is the teammate inside the keeper's simulated
//! world, for the team-ball experiments:
//!
//! It stands at a configured pose and watches the ball with its own camera
//! (`sim::Sensor`: rate, delay, noise, misses) limited to a field of view and
//! a range. Each delivered frame it makes the [`GlobalEntry`] it tells the team:
//! its pose, and its ball belief — the last sighting, a velocity from the last
//! two, and a spread from its camera's noise at that distance. Pure: the
//! simulated world calls [`Defender::step`] with the true ball; who carries the
//! entry (in-process or zenoh) is the blackboard's business.

mod brain;

pub use brain::DefenderBrain;

use blackboard::{BallBelief, GlobalEntry, PoseBelief, Role};
use field::{Goal, Point2, Pose2, Transform, Vector2, World, normalize_angle};
use hardware::Timestamp;
use serde::{Deserialize, Serialize};
use sim::{CameraConfig, Sensing, Sensor};

/// Where the defender stands and how it sees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DefenderConfig {
    /// Its robot id on the team blackboard. Default: 2.
    pub robot_id: u8,
    /// Position, goal frame (origin at the own goal's centre, +y into the field), m. Default: 1.5.
    pub x_m: f64,
    /// Position, goal frame, m. Default: 2.0.
    pub y_m: f64,
    /// Heading, goal frame, rad (its camera's axis; π/2 faces the field). Default: 1.5708 (90°).
    pub heading_rad: f64,
    /// Full field of view, rad (a front camera, not an omni one). Default: 2.0944 (120°).
    pub fov_rad: f64,
    /// Farthest ball it sees, m. Default: 8.0.
    pub range_m: f64,
    /// Its camera: rate, delay (`latency_s`), noise, misses.
    /// Default: its type's, except `latency_s = 0.05`, `miss_probability = 0.05`,
    /// `noise_sd_m = 0.03`, `rate_hz = 30.0`.
    pub camera: CameraConfig,
    /// A sighting older than this is not told, s. Default: 1.0.
    pub forget_s: f64,
    /// Seed of its camera noise. Default: 22.
    pub seed: u64,
}

impl Default for DefenderConfig {
    fn default() -> Self {
        Self {
            robot_id: 2,
            // 2 m in front of the own goal, 1.5 m to one side, facing the field.
            x_m: 1.5,
            y_m: 2.0,
            heading_rad: std::f64::consts::FRAC_PI_2,
            fov_rad: 120_f64.to_radians(),
            range_m: 8.0,
            camera: CameraConfig {
                rate_hz: 30.0,
                latency_s: 0.05,
                latency_jitter_s: 0.0,
                noise_sd_m: 0.03,
                noise_sd_per_m: 0.01,
                miss_probability: 0.05,
                ..CameraConfig::default()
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
            return Err(DefenderError::Config(
                "x_m/y_m/heading_rad",
                "must be finite and < 1000",
            ));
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

    /// Its pose, goal frame.
    #[must_use]
    pub fn pose(&self) -> Pose2<Goal> {
        Pose2::from_xy_heading(self.x_m, self.y_m, self.heading_rad)
    }

    /// Whether a ball at `p` (goal frame) is inside its field of view and range
    /// from where it stands.
    #[must_use]
    pub fn sees(&self, p: Point2<Goal>) -> bool {
        self.sees_from(self.pose(), p)
    }

    /// Whether a ball at `p` is inside its field of view and range from `pose`
    /// (both goal frame).
    #[must_use]
    pub fn sees_from(&self, pose: Pose2<Goal>, p: Point2<Goal>) -> bool {
        let d = p - pose.position;
        d.norm() <= self.range_m
            && normalize_angle(d.y.atan2(d.x) - pose.heading()).abs() <= self.fov_rad / 2.0
    }
}

#[derive(Clone, Copy, Debug)]
struct Sighting {
    captured_s: f64,
    position: Point2<Goal>,
}

/// What both forms share: the defender's settings, its field's frames, and
/// what it makes of its sightings — the last one, a velocity from the last
/// two, a spread from its camera's noise at that distance.
#[derive(Clone, Copy, Debug)]
struct Lookout {
    config: DefenderConfig,
    to_goal: Transform<World, Goal>,
    to_world: Transform<Goal, World>,
    last: Option<Sighting>,
    previous: Option<Sighting>,
}

impl Lookout {
    fn new(config: DefenderConfig, to_goal: Transform<World, Goal>) -> Result<Self, DefenderError> {
        config.validate()?;
        Ok(Self {
            config,
            to_world: to_goal.inverse(),
            to_goal,
            last: None,
            previous: None,
        })
    }

    /// Forgets the ball.
    fn forget(&mut self) {
        self.last = None;
        self.previous = None;
    }

    fn see(&mut self, captured_s: f64, position: Point2<Goal>) {
        self.previous = self.last;
        self.last = Some(Sighting {
            captured_s,
            position,
        });
    }

    /// The ball to tell the team at `now_s`, seen from `from` (goal frame);
    /// `None` when the last sighting is older than `forget_s`.
    fn ball(&self, now_s: f64, from: Point2<Goal>) -> Option<BallBelief> {
        let s = self
            .last
            .filter(|s| now_s - s.captured_s <= self.config.forget_s)?;
        let velocity_mps = self.previous.and_then(|p| {
            let dt = s.captured_s - p.captured_s;
            (dt > 1e-6 && dt <= 0.5).then(|| (s.position - p.position) * (1.0 / dt))
        });
        let c = self.config.camera;
        Some(BallBelief {
            position: self.to_world.point(s.position),
            velocity_mps: velocity_mps.map(|v| self.to_world.vector(v)),
            age_s: (now_s - s.captured_s).max(0.0),
            spread_m: Some(c.noise_sd_m + c.noise_sd_per_m * s.position.distance(from)),
        })
    }
}

/// The defender inside the keeper's simulated world: it sees the true ball
/// through its own camera model.
#[derive(Debug)]
pub struct Defender {
    lookout: Lookout,
    sensor: Sensor,
}

impl Defender {
    /// A defender on the field whose goal frame `to_goal` maps into (the
    /// simulated world hands it the ball in world coordinates).
    ///
    /// # Errors
    /// A bad configuration.
    pub fn new(
        config: DefenderConfig,
        to_goal: Transform<World, Goal>,
    ) -> Result<Self, DefenderError> {
        Ok(Self {
            lookout: Lookout::new(config, to_goal)?,
            sensor: Sensor::new(Sensing::Camera(config.camera), config.seed),
        })
    }

    /// Forgets the ball (a new shot).
    pub fn reset(&mut self) {
        self.lookout.forget();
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
        let l = &mut self.lookout;
        let c = l.config;
        let m = self.sensor.poll(
            now_s,
            l.to_goal.point(ball),
            l.to_goal.vector(velocity),
            c.pose(),
        )?;
        if let Some(p) = m.position
            && c.sees(p)
        {
            l.see(m.captured_s, p);
        }
        Some(self.entry(now_s, stamp))
    }

    fn entry(&self, now_s: f64, stamp: Timestamp) -> GlobalEntry {
        let l = &self.lookout;
        let c = &l.config;
        GlobalEntry {
            robot: c.robot_id,
            stamp,
            pose: Some(PoseBelief {
                pose: l.to_world.pose(c.pose()),
                source: messages::PoseSource::Truth,
                age_s: 0.0,
            }),
            ball: l.ball(now_s, c.pose().position),
            role: Role::Defender,
            behaviour: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn defender(c: DefenderConfig) -> Defender {
        // World = goal frame: the identity.
        Defender::new(c, Transform::new(Vector2::zeros(), 0.0)).unwrap()
    }

    /// Steps 1 s at 100 Hz with the ball rolling from `from` at `v`; the entries made.
    fn watch(d: &mut Defender, from: Point2<World>, v: Vector2<World>) -> Vec<GlobalEntry> {
        (1..=100)
            .filter_map(|i| {
                let t = f64::from(i) * 0.01;
                let stamp = Timestamp::from_duration(Duration::from_secs_f64(t));
                d.step(t, stamp, from + v * t, v)
            })
            .collect()
    }

    #[test]
    fn it_tells_a_delayed_noisy_ball_with_its_spread_and_velocity() {
        let c = DefenderConfig::default();
        let mut d = defender(c);
        let v = Vector2::new(0.0, -2.0);
        let out = watch(&mut d, Point2::new(0.0, 5.0), v);
        // Captured at 30 Hz from a seeded phase, delivered 50 ms later: 28 or 29 in 1 s.
        assert!((28..=29).contains(&out.len()), "{}", out.len());
        let last = out.last().unwrap();
        assert_eq!(
            (last.robot, last.role, last.behaviour),
            (2, Role::Defender, None)
        );
        let b = last.ball.unwrap();
        // At most one frame period plus the delay old.
        assert!(
            b.age_s >= c.camera.latency_s - 1e-9
                && b.age_s <= c.camera.latency_s + 1.0 / 30.0 + 0.011
        );
        let seen_at = 1.0 - b.age_s;
        let truth = Point2::new(0.0, 5.0 - 2.0 * seen_at);
        assert!(
            b.position.distance(truth) < 0.3,
            "{:?} vs {truth:?}",
            b.position
        );
        let spread = b.spread_m.unwrap();
        assert!((spread - (0.03 + 0.01 * truth.distance(Point2::new(1.5, 2.0)))).abs() < 0.01);
        let vel = b.velocity_mps.unwrap();
        assert!((vel - v).norm() < 5.0, "{vel:?}");
    }

    #[test]
    fn a_ball_outside_its_view_is_not_told() {
        let mut d = defender(DefenderConfig::default());
        // Behind it (y < 2 m, it faces +y) and rolling away from its view.
        let out = watch(&mut d, Point2::new(1.5, 0.5), Vector2::new(0.3, 0.0));
        assert!(!out.is_empty() && out.iter().all(|e| e.ball.is_none()));
        // Too far.
        let far = DefenderConfig {
            range_m: 1.0,
            ..DefenderConfig::default()
        };
        let mut d = defender(far);
        assert!(
            watch(&mut d, Point2::new(1.5, 5.0), Vector2::zeros())
                .iter()
                .all(|e| e.ball.is_none())
        );
    }

    #[test]
    fn its_camera_noise_grows_from_where_it_stands_on_the_real_field() {
        // The field's own transform (not the identity): a ball 1 m in front of
        // its post has noise 0.03 + 0.01 m per axis, not that of a ball seen
        // from its goal-frame coordinates taken as world ones (5 m away).
        let field = field::Field::new(field::FieldConfig::default()).unwrap();
        let c = DefenderConfig::default();
        let mut d = Defender::new(c, field.world_to_goal()).unwrap();
        let to_world = field.goal_to_world();
        let ball = to_world.point(Point2::new(c.x_m, c.y_m + 1.0));
        let mut errors = Vec::new();
        for i in 1..=600 {
            let t = f64::from(i) * 0.01;
            let stamp = Timestamp::from_duration(Duration::from_secs_f64(t));
            if let Some(b) = d
                .step(t, stamp, ball, Vector2::zeros())
                .and_then(|e| e.ball)
                && b.age_s < 0.06
            {
                errors.push(b.position.distance(ball).powi(2));
            }
        }
        let rms = (errors.iter().sum::<f64>() / errors.len() as f64).sqrt();
        // Per axis 0.04 m: 0.057 m radial; from 5 m away it would be 0.11 m.
        assert!(
            errors.len() > 100 && rms < 0.08,
            "{} sightings, rms {rms}",
            errors.len()
        );
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = |c: DefenderConfig| c.validate().unwrap_err().to_string();
        assert!(
            bad(DefenderConfig {
                fov_rad: 0.0,
                ..DefenderConfig::default()
            })
            .contains("fov_rad")
        );
        assert!(
            bad(DefenderConfig {
                x_m: f64::NAN,
                ..DefenderConfig::default()
            })
            .contains("x_m")
        );
        assert!(
            bad(DefenderConfig {
                range_m: 1e9,
                ..DefenderConfig::default()
            })
            .contains("range_m")
        );
    }
}
