//! The geometry behind the improvements: coverage-optimal positioning, the
//! keeper's reach time, and interception points on the ball's predicted path.
//! Everything is in the own-goal frame and allocation-free except
//! [`exposed_fraction`], which is for evaluation (tests, the simulator).

use control::{BodyReach, DriveModel, MeetingPlanner, MeetingSetup, PathSample, Plan};
use field::{ExposedGoal, Goal, Obstacle, Point2, Pose2, Vector2, angle_difference};
use kinematics::Twist;

use crate::config::BodyConfig;

/// The body's extent across the line of sight whose direction (angle) is `los_rad`:
/// the footprint rectangle projected onto the normal of that line.
#[must_use]
pub fn effective_width_m(body: &BodyConfig, heading_rad: f64, los_rad: f64) -> f64 {
    let rel = angle_difference(heading_rad, los_rad);
    // Along the heading the body is `length`; across it `width`. Projected onto
    // the normal of the line of sight.
    body.length_m * rel.sin().abs() + body.width_m * rel.cos().abs()
}

/// The footprint corners of a keeper at `pose`.
#[must_use]
pub fn footprint(body: &BodyConfig, pose: Pose2<Goal>) -> [Point2<Goal>; 4] {
    let (s, c) = pose.heading().sin_cos();
    let (hl, hw) = (body.length_m / 2.0, body.width_m / 2.0);
    let at = |a: f64, b: f64| {
        Point2::new(
            pose.position.x + a * c - b * s,
            pose.position.y + a * s + b * c,
        )
    };
    [at(hl, hw), at(-hl, hw), at(-hl, -hw), at(hl, -hw)]
}

/// The share of the goal mouth a ball at `ball` still sees past a keeper at `pose`
/// (field::ExposedGoal with the keeper's footprint). Allocates: not for the step.
#[must_use]
pub fn exposed_fraction(
    ball: Point2<Goal>,
    pose: Pose2<Goal>,
    body: &BodyConfig,
    mouth_width_m: f64,
) -> f64 {
    let obstacle = Obstacle::ConvexPolygon(footprint(body, pose).to_vec());
    ExposedGoal::compute(ball, mouth_width_m, &[obstacle]).exposed_fraction()
}

/// Limits on where coverage positioning may put the keeper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoverageLimits {
    /// Not closer to the goal line than this, m.
    pub min_depth_m: f64,
    /// Not farther from the goal centre than this, m.
    pub max_radius_m: f64,
    /// Not closer to the ball than this, m.
    pub min_ball_gap_m: f64,
}

/// The coverage-optimal position for a ball: on the bisector of the angle the
/// mouth subtends at the ball, at the distance from the ball where the cone is as
/// wide as the keeper's body in its current orientation (the deepest point that
/// still hides the whole mouth), clamped to `limits`. A ball on or behind the
/// goal line gives the point at the minimum depth in front of it.
#[must_use]
pub fn coverage_point(
    ball: Point2<Goal>,
    heading_rad: f64,
    body: &BodyConfig,
    mouth_width_m: f64,
    limits: &CoverageLimits,
) -> Point2<Goal> {
    let half = mouth_width_m / 2.0;
    let clamp_out = |p: Point2<Goal>| {
        let p = Point2::new(p.x, p.y.max(limits.min_depth_m));
        let r = p.coords().norm();
        if r > limits.max_radius_m {
            Point2::new(p.x * limits.max_radius_m / r, p.y * limits.max_radius_m / r)
        } else {
            p
        }
    };
    if ball.y <= limits.min_depth_m {
        return clamp_out(Point2::new(ball.x.clamp(-half, half), limits.min_depth_m));
    }
    let to_left = Point2::<Goal>::new(-half, 0.0) - ball;
    let to_right = Point2::<Goal>::new(half, 0.0) - ball;
    let (ul, ur) = (
        to_left * (1.0 / to_left.norm()),
        to_right * (1.0 / to_right.norm()),
    );
    let bis = ul + ur;
    let bis = bis * (1.0 / bis.norm());
    let half_angle = 0.5 * ul.dot(ur).clamp(-1.0, 1.0).acos();
    let w = effective_width_m(body, heading_rad, bis.angle());
    let s_full = 0.5 * w / half_angle.tan().max(1e-9);
    // Farthest along the bisector before the minimum depth / maximum radius.
    let s_depth = if bis.y < 0.0 {
        (ball.y - limits.min_depth_m) / -bis.y
    } else {
        f64::INFINITY
    };
    let s = s_full.min(s_depth).max(limits.min_ball_gap_m);
    clamp_out(ball + bis * s)
}

/// Time for the keeper to put its body centre within `reach_m` of `target`:
/// turn to face it (or its back, whichever is nearer) at the top turn rate, then
/// a straight trapezoidal run from the current speed along that line.
#[must_use]
pub fn reach_time_s(
    pose: Pose2<Goal>,
    speed_mps: f64,
    target: Point2<Goal>,
    reach_m: f64,
    body: &BodyConfig,
) -> f64 {
    let d = target - pose.position;
    let dist = (d.norm() - reach_m).max(0.0);
    if dist <= 0.0 {
        return 0.0;
    }
    let rel = angle_difference(d.angle(), pose.heading());
    let backwards = rel.abs() > std::f64::consts::FRAC_PI_2;
    let turn = if backwards {
        std::f64::consts::PI - rel.abs()
    } else {
        rel.abs()
    };
    let turn_s = turn / body.max_turn_radps;
    // Speed already along the run (negative: must brake first).
    let v0 = if backwards { -speed_mps } else { speed_mps } * rel.cos().abs();
    let (a, vmax) = (body.acceleration.linear_mps2, body.max_speed_mps);
    let v0 = v0.clamp(-vmax, vmax);
    // Brake a wrong-way speed, then accelerate from 0.
    let (brake_s, back_m, v_start) = if v0 < 0.0 {
        (-v0 / a, v0 * v0 / (2.0 * a), 0.0)
    } else {
        (0.0, 0.0, v0)
    };
    let run = dist + back_m;
    let accel_m = (vmax * vmax - v_start * v_start) / (2.0 * a);
    let run_s = if run <= accel_m {
        ((v_start * v_start + 2.0 * a * run).sqrt() - v_start) / a
    } else {
        (vmax - v_start) / a + (run - accel_m) / vmax
    };
    turn_s + brake_s + run_s
}

/// A point of the ball's predicted path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Where, goal frame.
    pub position: Point2<Goal>,
    /// When, s from now.
    pub time_s: f64,
}

/// The ball's path until it crosses the goal line (or `horizon_s`), sampled every
/// `step_s`; calls `visit` for each point in time order and stops when it returns
/// true. Rolling friction as in the tracker.
pub fn walk_path(
    ball: Point2<Goal>,
    velocity: Vector2<Goal>,
    friction_mps2: f64,
    step_s: f64,
    horizon_s: f64,
    mut visit: impl FnMut(PathPoint) -> bool,
) {
    let speed = velocity.norm();
    let steps = (horizon_s / step_s).ceil() as usize;
    for k in 0..=steps {
        let t = k as f64 * step_s;
        let travelled = kinematics::Rolling::new(friction_mps2).distance_m(speed, t);
        let p = if speed > 0.0 {
            ball + velocity * (travelled / speed)
        } else {
            ball
        };
        if p.y < 0.0
            || visit(PathPoint {
                position: p,
                time_s: t,
            })
        {
            return;
        }
    }
}

/// The nearest point of the straight path (ball → goal line) to `keeper`; `None`
/// for a ball not approaching, or already behind the goal line.
#[must_use]
pub fn nearest_path_point(
    ball: Point2<Goal>,
    velocity: Vector2<Goal>,
    keeper: Point2<Goal>,
) -> Option<PathPoint> {
    if velocity.y >= 0.0 || ball.y <= 0.0 {
        return None;
    }
    let t_line = -ball.y / velocity.y;
    let vv = velocity.dot(velocity);
    let t = ((keeper - ball).dot(velocity) / vv).clamp(0.0, t_line);
    Some(PathPoint {
        position: ball + velocity * t,
        time_s: t,
    })
}

/// How far ahead the intercept choices look along the ball's path, s.
const PATH_HORIZON_S: f64 = 3.0;

/// A shot and the keeper that is to meet it: what the intercept choices share.
#[derive(Clone, Copy, Debug)]
pub struct Meeting<'a> {
    /// The ball now, goal frame.
    pub ball: Point2<Goal>,
    /// Its velocity, m/s.
    pub velocity: Vector2<Goal>,
    /// The rolling deceleration the tracker assumes, m/s².
    pub friction_mps2: f64,
    /// The keeper now.
    pub keeper: Pose2<Goal>,
    /// Its signed forward speed, m/s.
    pub keeper_speed_mps: f64,
    /// Its body and drive limits.
    pub body: &'a BodyConfig,
}

impl Meeting<'_> {
    /// Walks the predicted path every `step_s` for at most [`PATH_HORIZON_S`] (see [`walk_path`]).
    fn walk(&self, step_s: f64, visit: impl FnMut(PathPoint) -> bool) {
        walk_path(
            self.ball,
            self.velocity,
            self.friction_mps2,
            step_s,
            PATH_HORIZON_S,
            visit,
        );
    }

    /// How long the keeper needs to get within `reach_m` of `point`, s.
    fn reach_time_s(&self, point: Point2<Goal>, reach_m: f64) -> f64 {
        reach_time_s(
            self.keeper,
            self.keeper_speed_mps,
            point,
            reach_m,
            self.body,
        )
    }
}

/// Among the path points before the goal line, the first the keeper reaches
/// (within `reach_m`) at least `margin_s` before the ball; if none, the one it
/// misses by the least time.
#[must_use]
pub fn feasible_intercept(m: &Meeting<'_>, reach_m: f64, margin_s: f64) -> Option<PathPoint> {
    let mut first: Option<PathPoint> = None;
    let mut best: Option<(f64, PathPoint)> = None;
    m.walk(0.05, |p| {
        let slack = m.reach_time_s(p.position, reach_m) + margin_s - p.time_s;
        if slack <= 0.0 {
            first = Some(p);
            return true;
        }
        if best.is_none_or(|(s, _)| slack < s) {
            best = Some((slack, p));
        }
        false
    });
    first.or(best.map(|(_, p)| p))
}

/// Where the ball's predicted path crosses the keeper's driving axis (the line
/// through it along its heading), if the keeper gets within `reach_m` of that
/// point in time by driving straight along the axis, forwards or backwards —
/// no turn, so a differential-drive keeper facing across the shot loses none of
/// its 0.2–0.5 s to turning on the spot. `None` if the path does not cross the
/// axis before the goal line or the keeper is too late there.
#[must_use]
pub fn axis_intercept(m: &Meeting<'_>, reach_m: f64) -> Option<PathPoint> {
    let keeper = m.keeper;
    let (s, c) = keeper.heading().sin_cos();
    let side = |p: Point2<Goal>| (p.y - keeper.position.y) * c - (p.x - keeper.position.x) * s;
    let mut last: Option<(f64, PathPoint)> = None;
    let mut crossing = None;
    m.walk(0.02, |p| {
        let l = side(p.position);
        if let Some((l0, p0)) = last
            && (l0 > 0.0) != (l > 0.0)
        {
            // Linear between the two samples around the sign change.
            let f = l0 / (l0 - l);
            crossing = Some(PathPoint {
                position: p0.position + (p.position - p0.position) * f,
                time_s: p0.time_s + f * (p.time_s - p0.time_s),
            });
            return true;
        }
        last = Some((l, p));
        false
    });
    let point = crossing?;
    (m.reach_time_s(point.position, reach_m) <= point.time_s).then_some(point)
}

/// The drive the keeper plans with: its configured limits, each command held
/// for `period_s`.
#[must_use]
pub fn drive_model(body: &BodyConfig, period_s: f64) -> DriveModel {
    DriveModel {
        max_speed_mps: body.max_speed_mps,
        accel_mps2: body.acceleration.linear_mps2,
        max_turn_radps: body.max_turn_radps,
        turn_accel_radps2: body.acceleration.angular_radps2,
        lag_s: body.motor_lag_s,
        period_s,
    }
}

/// What the planned meeting needs beyond the [`Meeting`].
#[derive(Clone, Copy, Debug)]
pub struct PlanInputs {
    /// The keeper's turn rate now, rad/s.
    pub keeper_turn_radps: f64,
    /// The ball's position standard deviation now, m.
    pub position_std_m: f64,
    /// Its velocity standard deviation, m/s.
    pub velocity_std_mps: f64,
    /// The ball's radius, m.
    pub ball_radius_m: f64,
    /// Reached this long before the ball, s.
    pub margin_s: f64,
    /// Reach shrunk by this many lateral standard deviations.
    pub sigmas: f64,
    /// How long each command is held, s.
    pub period_s: f64,
}

/// The time-optimal meeting (`control::meeting`) on the ball's predicted path,
/// sampled every 40 ms for at most 3 s, with the position uncertainty growing
/// as σ(t) = √(σ_p² + (σ_v t)²) along the path.
/// `None` when the ball does not reach the goal line within the horizon.
#[must_use]
pub fn planned_meeting(m: &Meeting<'_>, p: &PlanInputs) -> Option<Plan> {
    if goal_line_time_s(m.ball, m.velocity, m.friction_mps2)? > PATH_HORIZON_S {
        return None;
    }
    let drive = drive_model(m.body, p.period_s);
    let reach = BodyReach {
        half_length_m: 0.5 * m.body.length_m,
        half_width_m: 0.5 * m.body.width_m,
        ball_radius_m: p.ball_radius_m,
        // The body may not be planned into the goal line (it is a wall).
        min_depth_m: 0.5 * m.body.width_m + PLAN_DEPTH_CLEARANCE_M,
    };
    let mut planner = MeetingPlanner::new(MeetingSetup {
        keeper: m.keeper,
        twist: Twist::new(m.keeper_speed_mps, p.keeper_turn_radps),
        drive: &drive,
        body: &reach,
        uncertainty_sigmas: p.sigmas,
        margin_s: p.margin_s,
    });
    m.walk(0.04, |q| {
        let spread = p.velocity_std_mps * q.time_s;
        planner.offer(PathSample {
            position: q.position,
            time_s: q.time_s,
            lateral_std_m: p.position_std_m.hypot(spread),
        })
    });
    planner.finish()
}

/// When a ball at `ball` rolling at `velocity` (decelerating at `friction_mps2`)
/// reaches the goal line; `None` if it moves away or stops first.
fn goal_line_time_s(
    ball: Point2<Goal>,
    velocity: Vector2<Goal>,
    friction_mps2: f64,
) -> Option<f64> {
    let speed = velocity.norm();
    if velocity.y >= 0.0 || speed <= 0.0 {
        return None;
    }
    let distance = ball.y.max(0.0) * speed / -velocity.y;
    if friction_mps2 <= 0.0 {
        return Some(distance / speed);
    }
    let disc = speed * speed - 2.0 * friction_mps2 * distance;
    (disc >= 0.0).then(|| (speed - disc.sqrt()) / friction_mps2)
}

/// How far the planned body side stays off the goal line, m.
const PLAN_DEPTH_CLEARANCE_M: f64 = 0.04;
