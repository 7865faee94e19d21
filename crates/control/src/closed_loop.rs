//! A kinematic closed loop: a law sampled at a fixed rate, its command held over
//! each period and integrated exactly. This is the report's control simulation
//! (§4.2.2, §4.3.2); the shot simulator adds dynamics, delays and the body.

use field::{Goal, Point2, Pose2, Vector2};
use kinematics::integrate_exact;
use serde::Serialize;

use crate::arc_law::front_bearing;
use crate::{ArcLaw, ControlError, FinalApproach, Interception, LineLaw, Tracking};

/// Which path law closes the loop.
#[derive(Clone, Copy, Debug)]
pub enum Law {
    /// FollowBall's arc law, aiming at the ball's bearing.
    Arc(ArcLaw),
    /// InterceptBall's line law, aiming at the predicted crossing of a shot, or at
    /// the ball's bearing when the ball is not approaching.
    Line(LineLaw, Interception),
}

/// A ball moving at constant velocity, goal frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallMotion {
    /// Position at t = 0, m.
    pub start: Point2<Goal>,
    /// Constant velocity, m/s.
    pub velocity_mps: Vector2<Goal>,
}

impl BallMotion {
    /// A ball lying still.
    #[must_use]
    pub const fn still(at: Point2<Goal>) -> Self {
        Self {
            start: at,
            velocity_mps: Vector2::new(0.0, 0.0),
        }
    }

    /// Position at time `t_s`.
    #[must_use]
    pub fn at(&self, t_s: f64) -> Point2<Goal> {
        self.start + self.velocity_mps * t_s
    }
}

/// When the keeper counts as settled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// |e₁| bound (distance from the arc or line), m.
    pub path_m: f64,
    /// |ψ − θ| bound (keeper bearing versus ball bearing from the goal centre), rad.
    pub bearing_rad: f64,
}

impl Default for Tolerance {
    /// 2 cm and 1°.
    fn default() -> Self {
        Self {
            path_m: 0.02,
            bearing_rad: 1.0_f64.to_radians(),
        }
    }
}

/// One control period.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Keeper x, m.
    pub x_m: f64,
    /// Keeper y, m.
    pub y_m: f64,
    /// Keeper heading φ, rad.
    pub phi_rad: f64,
    /// Commanded u, m/s.
    pub u_mps: f64,
    /// Commanded ω, rad/s.
    pub omega_radps: f64,
    /// Distance from the goal centre, m.
    pub r_m: f64,
    /// Keeper bearing θ, rad.
    pub theta_rad: f64,
    /// Ball bearing ψ (clamped as the law uses it), rad.
    pub psi_rad: f64,
    /// Lyapunov function V.
    pub lyapunov: f64,
    /// Path error e₁, m.
    pub e1_m: f64,
    /// Which law produced the command.
    pub tracking: Tracking,
}

/// A closed-loop run.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// One sample per control period, plus the final state (with a zero command).
    pub samples: Vec<Sample>,
    /// First time from which the keeper stays within tolerance to the end of the run.
    pub settling_time_s: Option<f64>,
}

impl Trajectory {
    /// The last sample.
    #[must_use]
    pub fn last(&self) -> Option<&Sample> {
        self.samples.last()
    }
}

/// Runs `law` from `start` at `rate_hz` for `duration_s`; with `final_approach`,
/// the posture law finishes what a stalled path law leaves.
pub fn run(
    law: &Law,
    final_approach: Option<&FinalApproach>,
    start: Pose2<Goal>,
    ball: BallMotion,
    rate_hz: f64,
    duration_s: f64,
    tolerance: Tolerance,
) -> Result<Trajectory, ControlError> {
    let rate = bounds::positive("rate_hz", rate_hz)?;
    let duration = bounds::finite_in("duration_s", duration_s, 0.0..=3600.0)?;
    bounds::finite("ball vx_mps", ball.velocity_mps.x)?;
    bounds::finite("ball vy_mps", ball.velocity_mps.y)?;
    let dt = 1.0 / rate;
    let steps = (duration * rate).round() as usize;
    let mut pose = start;
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let b = ball.at(t);
        let mut sample = evaluate(law, final_approach, pose, b, ball.velocity_mps, t)?;
        if k == steps {
            sample.u_mps = 0.0;
            sample.omega_radps = 0.0;
            samples.push(sample);
            break;
        }
        let twist = kinematics::Twist::new(sample.u_mps, sample.omega_radps);
        samples.push(sample);
        pose = integrate_exact(pose, twist, dt);
    }
    let within = |s: &Sample| {
        s.e1_m.abs() < tolerance.path_m && (s.psi_rad - s.theta_rad).abs() < tolerance.bearing_rad
    };
    let settling_time_s = match samples.iter().rposition(|s| !within(s)) {
        None => samples.first().map(|s| s.t_s),
        Some(i) if i + 1 < samples.len() => Some(samples[i + 1].t_s),
        Some(_) => None,
    };
    Ok(Trajectory {
        samples,
        settling_time_s,
    })
}

fn evaluate(
    law: &Law,
    final_approach: Option<&FinalApproach>,
    pose: Pose2<Goal>,
    ball: Point2<Goal>,
    ball_velocity: Vector2<Goal>,
    t_s: f64,
) -> Result<Sample, ControlError> {
    let r = pose.position.x.hypot(pose.position.y);
    let theta = front_bearing(pose.position);
    let (twist, tracking, psi, v, e1) = match law {
        Law::Arc(arc) => {
            let psi = arc.psi_for_ball(ball)?;
            let radius = arc.config().radius_m;
            let (twist, tracking, out) = match final_approach {
                Some(f) => f.arc(arc, pose, psi, radius)?,
                None => {
                    let out = arc.command(pose, psi, radius)?;
                    (out.twist, Tracking::Path, out)
                }
            };
            (twist, tracking, out.psi_rad, out.lyapunov, out.e1_m)
        }
        Law::Line(line, interception) => {
            let d = line.config().line_y_m;
            let target = match interception.crossing(ball, ball_velocity, d)? {
                Some(crossing) => crossing.x_m,
                None => line.target_for_ball(ball, d)?,
            };
            let (twist, tracking, out) = match final_approach {
                Some(f) => f.line(line, pose, target, d)?,
                None => {
                    let out = line.command(pose, target, d)?;
                    (out.twist, Tracking::Path, out)
                }
            };
            let psi = front_bearing(Point2::new(out.target_x_m, d));
            (twist, tracking, psi, out.lyapunov, out.e1_m)
        }
    };
    Ok(Sample {
        t_s,
        x_m: pose.position.x,
        y_m: pose.position.y,
        phi_rad: pose.heading(),
        u_mps: twist.linear_mps,
        omega_radps: twist.angular_radps,
        r_m: r,
        theta_rad: theta,
        psi_rad: psi,
        lyapunov: v,
        e1_m: e1,
        tracking,
    })
}
