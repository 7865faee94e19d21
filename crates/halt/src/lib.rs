//! Halt: is the robot moving over the floor, and do its wheels agree?
//!
//! The report's Halt micro-agent read an optical mouse "to detect whether the
//! robot was in motion or not". The wheels' odometry says how the robot drove;
//! the mouse says how the floor moved under it. Compared over a short window:
//!
//! - **still**: the floor does not move under the mouse (the keeper's `gk_still`
//!   from the floor, not from wheels that may spin in place);
//! - **slip**: the wheels turn, the floor moves much less;
//! - **push**: the floor moves more than the wheels explain, or across the way
//!   they drive (another robot or a hand pushes the keeper; wheels slip only
//!   along their own direction);
//! - **lift**: the wheels turn and the mouse has reported nothing at all for a
//!   while: no surface under it, the robot is carried (a kidnap may be under way).
//!   A robot whose wheels spin against an obstacle without the floor moving at
//!   all looks the same to these two sensors; it is reported as lifted.
//!
//! The mouse measures the motion of its own point in its own, turning axes:
//! with the sensor at (x, y) in the robot frame, an arc of length `s` that
//! turns the body by `θ` sums to (s − θ·y, θ·x). Each odometry step (the later
//! pose in the earlier one's robot frame) is taken as such an arc. Both sides
//! are compared as displacements over the same cycles, not as speeds sampled
//! at the cycle: at 5 Hz the wheels' instantaneous speed says little about
//! 0.2 s of floor.
//! Pure: readings in, a verdict out.

use std::collections::VecDeque;

use field::{Point2, Pose2, Robot};
use hardware::{FloorMotion, Timestamp};
use serde::{Deserialize, Serialize};

/// Thresholds of the comparison (table `[halt]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HaltConfig {
    /// Speeds are compared over this window, s. Default: 0.25.
    pub window_s: f64,
    /// Still: the floor moves slower than this, m/s. Default: 0.03.
    pub still_mps: f64,
    /// Slip: the wheels drive the sensor at least this fast, m/s. Default: 0.15.
    pub slip_wheels_mps: f64,
    /// … and the floor moves at most this fraction of it. Default: 0.5.
    pub slip_ratio: f64,
    /// Push: the floor moves this much faster than the wheels explain (the
    /// difference of the two velocities), or this fast across the wheels'
    /// direction, m/s. Default: 0.1.
    pub push_mps: f64,
    /// Lift: the wheels turn (faster than `slip_wheels_mps`) and the mouse has
    /// reported nothing for this long, s. Default: 0.3.
    pub lift_after_s: f64,
}

impl Default for HaltConfig {
    fn default() -> Self {
        Self {
            window_s: 0.25,
            still_mps: 0.03,
            slip_wheels_mps: 0.15,
            slip_ratio: 0.5,
            push_mps: 0.1,
            lift_after_s: 0.3,
        }
    }
}

/// A threshold out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("halt.{name} = {value}: {reason}")]
pub struct HaltConfigError {
    /// The setting.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong.
    pub reason: &'static str,
}

impl HaltConfig {
    /// Checks every threshold: times in (0, 10] s, speeds in (0, 10] m/s, the
    /// ratio in (0, 1).
    ///
    /// # Errors
    /// The first setting out of range.
    pub fn validate(self) -> Result<Self, HaltConfigError> {
        let check = |name, value: f64, ok: bool, reason| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(HaltConfigError {
                    name,
                    value,
                    reason,
                })
            }
        };
        for (name, v) in [
            ("window_s", self.window_s),
            ("lift_after_s", self.lift_after_s),
        ] {
            check(name, v, v > 0.0 && v <= 10.0, "must be in (0, 10] s")?;
        }
        for (name, v) in [
            ("still_mps", self.still_mps),
            ("slip_wheels_mps", self.slip_wheels_mps),
            ("push_mps", self.push_mps),
        ] {
            check(name, v, v > 0.0 && v <= 10.0, "must be in (0, 10] m/s")?;
        }
        check(
            "slip_ratio",
            self.slip_ratio,
            self.slip_ratio > 0.0 && self.slip_ratio < 1.0,
            "must be in (0, 1)",
        )?;
        Ok(self)
    }
}

/// What one comparison found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HaltReport {
    /// The floor's speed under the mouse over the window, m/s.
    pub floor_mps: f64,
    /// The speed the wheels' twist gives the mouse's point over the window, m/s.
    pub wheels_mps: f64,
    /// The floor does not move (and the mouse is on it).
    pub still: bool,
    /// The wheels turn, the floor moves much less.
    pub slip: bool,
    /// The floor moves more than the wheels explain, or across their direction.
    pub push: bool,
    /// The wheels turn and the mouse sees no surface: carried.
    pub lift: bool,
}

/// One cycle's displacements of the mouse's point, robot frame, m.
#[derive(Clone, Copy, Debug)]
struct Step {
    at: Timestamp,
    dt_s: f64,
    floor: (f64, f64),
    wheels: (f64, f64),
}

/// The comparison, fed once per cycle.
#[derive(Clone, Debug)]
pub struct Halt {
    config: HaltConfig,
    /// Where the mouse sits, robot frame.
    mouse: Point2<Robot>,
    steps: VecDeque<Step>,
    last: Option<Timestamp>,
    /// When the mouse last reported anything (`None`: never).
    last_report: Option<Timestamp>,
    started: Option<Timestamp>,
}

impl Halt {
    /// A comparison with `config` (validated) for a mouse at `mouse` in the
    /// robot frame (the mouse's own setting: `evdevmouse::MouseConfig`).
    ///
    /// # Errors
    /// A threshold out of range, or a mouse that is not within 0.5 m of the
    /// robot's centre.
    pub fn new(config: HaltConfig, mouse: Point2<Robot>) -> Result<Self, HaltConfigError> {
        for (name, value) in [("mouse.x_m", mouse.x), ("mouse.y_m", mouse.y)] {
            if !(value.is_finite() && value.abs() <= 0.5) {
                return Err(HaltConfigError {
                    name,
                    value,
                    reason: "must be in [-0.5, 0.5] m",
                });
            }
        }
        Ok(Self {
            config: config.validate()?,
            mouse,
            steps: VecDeque::with_capacity(64),
            last: None,
            last_report: None,
            started: None,
        })
    }

    /// The comparison's window, s.
    #[must_use]
    pub const fn window_s(&self) -> f64 {
        self.config.window_s
    }

    /// What the mouse sums over an odometry step taken as one arc of constant
    /// twist: a mouse reports in its own, turning axes, so its sum is the arc's
    /// length ahead (less the turn times its offset) and the turn times its
    /// offset to the side — not the chord in the step's first axes.
    fn path_of_mouse(&self, step: Pose2<Robot>) -> (f64, f64) {
        let turn = step.heading();
        let chord = step
            .position
            .x
            .hypot(step.position.y)
            .copysign(step.position.x);
        let half = turn / 2.0;
        let arc = if half.abs() < 1e-6 {
            chord
        } else {
            chord * half / half.sin()
        };
        (arc - turn * self.mouse.y, turn * self.mouse.x)
    }

    /// Forgets the past (a placement, a restart).
    pub fn reset(&mut self) {
        self.steps.clear();
        self.last = None;
        self.last_report = None;
        self.started = None;
    }

    /// One cycle at `now`: what the mouse reported since the last cycle and
    /// the odometry's step since then (the later pose in the earlier one's
    /// robot frame). `None` (the base did not answer, its odometry was
    /// redefined): the wheels' motion is unknown, the comparison starts again.
    /// A non-finite reading counts as none.
    pub fn update(
        &mut self,
        now: Timestamp,
        floor: FloorMotion,
        wheels: Option<Pose2<Robot>>,
    ) -> HaltReport {
        let c = self.config;
        self.started.get_or_insert(now);
        if floor.reports > 0 {
            self.last_report = Some(floor.last_at.max(self.last_report.unwrap_or(floor.last_at)));
        }
        let dt_s = self
            .last
            .map_or(0.0, |t| now.saturating_since(t).as_secs_f64());
        self.last = Some(now);
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        let Some(step) = wheels.filter(Pose2::is_finite) else {
            self.steps.clear();
            return HaltReport::default();
        };
        self.steps.push_back(Step {
            at: now,
            dt_s,
            floor: (finite(floor.dx_m), finite(floor.dy_m)),
            wheels: self.path_of_mouse(step),
        });
        while self
            .steps
            .front()
            .is_some_and(|s| now.saturating_since(s.at).as_secs_f64() > c.window_s)
        {
            self.steps.pop_front();
        }
        let span: f64 = self.steps.iter().map(|s| s.dt_s).sum();
        if span <= 0.0 {
            return HaltReport::default();
        }
        let sum = |f: fn(&Step) -> (f64, f64)| {
            self.steps
                .iter()
                .map(f)
                .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
        };
        let (fx, fy) = sum(|s| s.floor);
        let (wx, wy) = sum(|s| s.wheels);
        let floor_mps = fx.hypot(fy) / span;
        let wheels_mps = wx.hypot(wy) / span;
        let residual_mps = (fx - wx).hypot(fy - wy) / span;
        // Wheels slip along the way they drive, never across it: floor motion
        // across the wheels' is a push, whichever way the body goes.
        let w_len = wx.hypot(wy);
        let across_mps = if w_len > 0.0 {
            (fx * wy - fy * wx).abs() / w_len / span
        } else {
            floor_mps
        };
        let silent_s = now
            .saturating_since(self.last_report.or(self.started).unwrap_or(now))
            .as_secs_f64();
        let turning = wheels_mps >= c.slip_wheels_mps;
        let lift = turning && silent_s >= c.lift_after_s;
        HaltReport {
            floor_mps,
            wheels_mps,
            still: !lift && floor_mps < c.still_mps,
            slip: !lift && turning && floor_mps <= c.slip_ratio * wheels_mps,
            push: residual_mps >= c.push_mps
                && (floor_mps > wheels_mps || across_mps >= c.push_mps),
            lift,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::Twist;
    use std::time::Duration;

    /// The odometry step of 20 ms driving at (u, ω).
    fn step(u: f64, w: f64) -> Option<Pose2<Robot>> {
        Some(kinematics::integrate_exact(
            Pose2::from_xy_heading(0.0, 0.0, 0.0),
            Twist::new(u, w),
            0.02,
        ))
    }

    /// 3 s at 50 Hz: the wheels' twist and the floor's velocity (robot frame) per
    /// instant, the mouse reporting unless `silent`; the report at the end.
    fn run(wheels: Twist, floor_mps: (f64, f64), silent: bool) -> HaltReport {
        let mut h = Halt::new(HaltConfig::default(), Point2::new(0.0, 0.0)).unwrap();
        let mut last = HaltReport::default();
        for k in 0..150u64 {
            let at = Timestamp::from_duration(Duration::from_millis(20 * k));
            let motion = FloorMotion {
                dx_m: if silent { 0.0 } else { floor_mps.0 * 0.02 },
                dy_m: if silent { 0.0 } else { floor_mps.1 * 0.02 },
                reports: u32::from(!silent && (floor_mps.0 != 0.0 || floor_mps.1 != 0.0)),
                last_at: at,
            };
            last = h.update(at, motion, step(wheels.linear_mps, wheels.angular_radps));
        }
        last
    }

    #[test]
    fn driving_as_the_wheels_say_is_none_of_them() {
        let r = run(Twist::new(0.6, 0.0), (0.6, 0.0), false);
        assert!(!r.still && !r.slip && !r.push && !r.lift, "{r:?}");
        assert!((r.floor_mps - 0.6).abs() < 1e-9 && (r.wheels_mps - 0.6).abs() < 1e-9);
        let r = run(Twist::ZERO, (0.0, 0.0), false);
        assert!(r.still && !r.slip && !r.push && !r.lift, "{r:?}");
    }

    #[test]
    fn slip_push_and_lift() {
        // Wheels at 0.6 m/s, the floor at 0.1: slip.
        let r = run(Twist::new(0.6, 0.0), (0.1, 0.0), false);
        assert!(r.slip && !r.push && !r.lift && !r.still, "{r:?}");
        // Wheels still, pushed sideways at 0.3 m/s: push, not still.
        let r = run(Twist::ZERO, (0.0, 0.3), false);
        assert!(r.push && !r.still && !r.slip, "{r:?}");
        // Driving forwards and shoved sideways: push.
        let r = run(Twist::new(0.5, 0.0), (0.5, 0.3), false);
        assert!(r.push && !r.slip, "{r:?}");
        // Driving forwards, shoved back and sideways: the floor slower than
        // the wheels, but across them — a push, not a slip's doing alone.
        let r = run(Twist::new(0.5, 0.0), (0.2, 0.3), false);
        assert!(r.push, "{r:?}");
        // Wheels turning, the mouse silent: lifted, and not taken for still.
        let r = run(Twist::new(0.6, 0.0), (0.0, 0.0), true);
        assert!(r.lift && !r.still && !r.slip, "{r:?}");
        // Standing still, the mouse silent: still (a carried robot with its
        // wheels still cannot be told from one standing).
        let r = run(Twist::ZERO, (0.0, 0.0), true);
        assert!(r.still && !r.lift, "{r:?}");
    }

    #[test]
    fn a_turning_robot_moves_an_offset_mouse_and_that_is_no_push() {
        // 1 s turning on the spot at 2 rad/s, the mouse 0.1 m ahead of the
        // centre moving 0.2 m/s along +y; Halt told the mouse is at `mouse`.
        let turning = |mouse| {
            let mut h = Halt::new(HaltConfig::default(), mouse).unwrap();
            let mut r = HaltReport::default();
            for k in 0..50u64 {
                let at = Timestamp::from_duration(Duration::from_millis(20 * k));
                let m = FloorMotion {
                    dx_m: 0.0,
                    dy_m: 0.2 * 0.02,
                    reports: 1,
                    last_at: at,
                };
                r = h.update(at, m, step(0.0, 2.0));
            }
            r
        };
        let r = turning(Point2::new(0.1, 0.0));
        assert!(!r.push && !r.slip && !r.still, "{r:?}");
        // The same floor with the mouse taken for the centre: a push.
        let r = turning(Point2::new(0.0, 0.0));
        assert!(r.push, "{r:?}");
        assert!(Halt::new(HaltConfig::default(), Point2::new(0.6, 0.0)).is_err());
        assert!(
            HaltConfig {
                slip_ratio: 1.5,
                ..HaltConfig::default()
            }
            .validate()
            .is_err()
        );
    }
}
