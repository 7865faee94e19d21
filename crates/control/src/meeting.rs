//! Time-optimal meeting of a rolling ball by a differential-drive keeper.
//!
//! A differential drive moves only along its heading, so a manoeuvre to a point
//! is a turn, then a dash (forwards or backwards) — or a dash along the axis it
//! already has, with no turn at all. Each phase is a bang-bang profile under a
//! rate limit and an acceleration limit ([`time_to_reach`]). For each sample of
//! the ball's predicted path the [`MeetingPlanner`] asks when each manoeuvre
//! first has the keeper's body touching the ball there, with the body's real
//! extent (long along the axis, narrow across it) shrunk by the ball's
//! uncertainty, and keeps the earliest meeting it reaches with a time margin;
//! failing that, the earliest it reaches with the margin on the path's mean
//! (the uncertainty ignored: too uncertain to meet with margin, the best guess
//! is still better than none); failing that, the one it misses by the least. [`steer`] turns the chosen
//! plan into the command for one control period: set-points that still stop
//! on the target when held for the period (docs/control.md "Meeting a shot").
//!
//! Allocation-free: the planner is fed the path one sample at a time.

use std::f64::consts::{FRAC_PI_2, PI};

use field::{Goal, Point2, Pose2, Vector2, angle_difference};
use kinematics::Twist;

/// What the keeper's drive can do, as far as planning is concerned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveModel {
    /// Top linear speed, m/s.
    pub max_speed_mps: f64,
    /// Linear acceleration limit, m/s².
    pub accel_mps2: f64,
    /// Top turn rate, rad/s.
    pub max_turn_radps: f64,
    /// Angular acceleration limit, rad/s².
    pub turn_accel_radps2: f64,
    /// Motor lag, s: a turn comes to rest this much later than its profile.
    pub lag_s: f64,
    /// How long each command is held, s: a dash after a turn starts on the first
    /// command after the turn ends, half a period later on average.
    pub period_s: f64,
}

/// The keeper body's reach: a stadium (a segment along the driving axis
/// thickened by a disc), plus the ball's radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyReach {
    /// Half the body's extent along the driving axis, m.
    pub half_length_m: f64,
    /// Half its extent across, m.
    pub half_width_m: f64,
    /// The ball's radius, m.
    pub ball_radius_m: f64,
    /// The body centre is never planned closer to the goal line than this, m.
    pub min_depth_m: f64,
}

impl BodyReach {
    /// Contact distance across the axis (from the axis segment), m.
    fn across_m(&self) -> f64 {
        self.half_width_m + self.ball_radius_m
    }

    /// Half the axis segment the stadium is built on, m.
    fn segment_m(&self) -> f64 {
        (self.half_length_m - self.half_width_m).max(0.0)
    }
}

/// Fewest seconds for a 1-D double integrator (|v| ≤ `vmax`, |v̇| ≤ `amax`) at
/// position 0 with speed `v0` (positive: towards the target) to first reach
/// `at`, on the time-optimal profile that comes to rest at `stop`
/// (0 ≤ `at` ≤ `stop`). A start moving away brakes first; a start too fast to
/// stop by `stop` brakes all the way (it overshoots, but reaches `at` first).
#[must_use]
pub fn time_to_reach(stop: f64, at: f64, v0: f64, vmax: f64, amax: f64) -> f64 {
    let (stop, at) = (stop.max(0.0), at.clamp(0.0, stop.max(0.0)));
    if at <= 0.0 {
        return 0.0;
    }
    let v0 = v0.clamp(-vmax, vmax);
    if v0 < 0.0 {
        let (t, back) = (-v0 / amax, v0 * v0 / (2.0 * amax));
        return t + time_to_reach(stop + back, at + back, 0.0, vmax, amax);
    }
    let braking = v0 * v0 / (2.0 * amax);
    if braking >= stop {
        let disc = (v0 * v0 - 2.0 * amax * at).max(0.0);
        return (v0 - disc.sqrt()) / amax;
    }
    let peak = vmax.min((amax * stop + 0.5 * v0 * v0).sqrt());
    let (t1, x1) = ((peak - v0) / amax, (peak * peak - v0 * v0) / (2.0 * amax));
    let x2 = (stop - x1 - peak * peak / (2.0 * amax)).max(0.0);
    if at <= x1 {
        ((v0 * v0 + 2.0 * amax * at).sqrt() - v0) / amax
    } else if at <= x1 + x2 {
        t1 + (at - x1) / peak
    } else {
        let r = at - x1 - x2;
        let disc = (peak * peak - 2.0 * amax * r).max(0.0);
        t1 + x2 / peak + (peak - disc.sqrt()) / amax
    }
}

/// The speed set-point to hold for the next `period_s` that gets soonest to
/// `distance` (signed, ahead positive) while it can still stop there: the largest
/// v₁ ∈ [−vmax, vmax] such that ramping from `v0` towards v₁ at `amax` for the
/// period and braking after it ends at or before `distance`.
#[must_use]
pub fn stop_setpoint(distance: f64, v0: f64, vmax: f64, amax: f64, period_s: f64) -> f64 {
    let ends_at = |v1: f64| {
        let ramp = (v1 - v0).abs().min(amax * period_s) / amax;
        let v_end = v0 + (v1 - v0).signum() * amax * ramp;
        let held = 0.5 * (v0 + v_end) * ramp + v_end * (period_s - ramp);
        held + v_end * v_end.abs() / (2.0 * amax)
    };
    if ends_at(vmax) <= distance {
        return vmax;
    }
    if ends_at(-vmax) >= distance {
        return -vmax;
    }
    let (mut lo, mut hi) = (-vmax, vmax);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if ends_at(mid) <= distance {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A sample of the ball's predicted path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSample {
    /// The ball's centre, goal frame.
    pub position: Point2<Goal>,
    /// When, s from now.
    pub time_s: f64,
    /// Standard deviation of the ball's position across its path there, m.
    pub lateral_std_m: f64,
}

/// How the keeper gets there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Manoeuvre {
    /// Dash along the axis it has, no turn; `reverse` drives backwards.
    Axis {
        /// Backwards.
        reverse: bool,
        /// The run stops at the minimum depth, short of straddling the ball:
        /// the body's end takes it near the goal line, and the body turns on
        /// the way towards lying along the goal line.
        level: bool,
    },
    /// Turn to `heading_rad` (the driving direction), then dash; `reverse`
    /// dashes backwards (the heading then points away from the target).
    TurnDash {
        /// The heading to turn to, rad.
        heading_rad: f64,
        /// Backwards.
        reverse: bool,
    },
}

/// A chosen meeting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// How.
    pub manoeuvre: Manoeuvre,
    /// Where the body centre is driven to, goal frame.
    pub target: Point2<Goal>,
    /// The ball sample it meets.
    pub meet: PathSample,
    /// When the body first touches the ball there, s from now.
    pub reach_s: f64,
}

impl Plan {
    /// Ball time minus reach time, s: > 0 when the keeper is early.
    #[must_use]
    pub fn slack_s(&self) -> f64 {
        self.meet.time_s - self.reach_s
    }
}

/// What a meeting is planned for: the keeper now, its drive and body, and how
/// sure a meeting must be.
#[derive(Clone, Copy, Debug)]
pub struct MeetingSetup<'a> {
    /// The keeper's pose, goal frame.
    pub keeper: Pose2<Goal>,
    /// Its velocity now.
    pub twist: Twist,
    /// Its drive.
    pub drive: &'a DriveModel,
    /// Its body's reach.
    pub body: &'a BodyReach,
    /// A meeting counts with the body's reach shrunk by this many lateral
    /// standard deviations of the ball's path.
    pub uncertainty_sigmas: f64,
    /// … and reached this long before the ball, s.
    pub margin_s: f64,
}

/// Finds the meeting, fed one path sample at a time ([`Self::offer`]).
#[derive(Clone, Copy, Debug)]
pub struct MeetingPlanner<'a> {
    setup: MeetingSetup<'a>,
    best_late: Option<Plan>,
    first: Option<Plan>,
    first_on_mean: Option<Plan>,
    /// The driving axis (unit), the centre after braking the current speed
    /// (turning on the spot carries it on a little), and that braking's time.
    axis: Vector2<Goal>,
    braked: Point2<Goal>,
    brake_s: f64,
}

impl<'a> MeetingPlanner<'a> {
    /// A planner for `setup`.
    #[must_use]
    pub fn new(setup: MeetingSetup<'a>) -> Self {
        let keeper = setup.keeper;
        let axis = Vector2::from_angle(keeper.heading());
        let u = setup.twist.linear_mps;
        let accel = setup.drive.accel_mps2;
        Self {
            axis,
            braked: keeper.position + axis * (u * u.abs() / (2.0 * accel)),
            brake_s: u.abs() / accel,
            setup,
            best_late: None,
            first: None,
            first_on_mean: None,
        }
    }

    /// Considers one path sample (in time order); true once a meeting with the
    /// margin is found (later samples cannot be earlier).
    pub fn offer(&mut self, s: PathSample) -> bool {
        if self.first.is_some() {
            return true;
        }
        if !(s.position.is_finite() && s.time_s.is_finite()) {
            return false;
        }
        // A bound on every manoeuvre's slack (the centre must come within the
        // tip's reach, less the braking drift, at full acceleration from the
        // current speed, no turn) rules samples out without evaluating them.
        let bound = self.slack_bound(s);
        let can_be_on_time = bound >= self.setup.margin_s;
        let can_be_least_late =
            self.first_on_mean.is_none() && self.best_late.is_none_or(|b| bound > b.slack_s());
        if !(can_be_on_time || can_be_least_late) {
            return false;
        }
        let on_time = |p: &Plan| p.slack_s() >= self.setup.margin_s;
        let earlier = |p: &Plan, q: Option<Plan>| q.is_none_or(|q| p.reach_s < q.reach_s);
        let shrink = self.setup.uncertainty_sigmas * s.lateral_std_m.max(0.0);
        if can_be_on_time && shrink > 0.0 {
            for plan in [self.axis(s, shrink), self.turn_dash(s, shrink)]
                .into_iter()
                .flatten()
            {
                if on_time(&plan) && earlier(&plan, self.first) {
                    self.first = Some(plan);
                }
            }
        }
        if self.first.is_none() && self.first_on_mean.is_none() {
            for plan in [self.axis(s, 0.0), self.turn_dash(s, 0.0)]
                .into_iter()
                .flatten()
            {
                if on_time(&plan) {
                    // Without uncertainty this is also the margin's meeting.
                    if shrink <= 0.0 && earlier(&plan, self.first) {
                        self.first = Some(plan);
                    } else if earlier(&plan, self.first_on_mean) {
                        self.first_on_mean = Some(plan);
                    }
                } else if self.best_late.is_none_or(|b| plan.slack_s() > b.slack_s()) {
                    self.best_late = Some(plan);
                }
            }
        }
        self.first.is_some()
    }

    /// The largest slack any manoeuvre could have for `s` (see [`Self::offer`]).
    fn slack_bound(&self, s: PathSample) -> f64 {
        let u = self.setup.twist.linear_mps;
        let drift = u * u / (2.0 * self.setup.drive.accel_mps2);
        let tip = self.setup.body.half_length_m + self.setup.body.ball_radius_m;
        let needed = (s.position.distance(self.setup.keeper.position) - tip - drift).max(0.0);
        let (a, v) = (self.setup.drive.accel_mps2, self.setup.drive.max_speed_mps);
        let u0 = u.abs().min(v);
        // Full acceleration from |u| to the top speed, then cruising.
        let ramp = (v * v - u0 * u0) / (2.0 * a);
        let t = if needed <= ramp {
            ((u0 * u0 + 2.0 * a * needed).sqrt() - u0) / a
        } else {
            (v - u0) / a + (needed - ramp) / v
        };
        s.time_s - t
    }

    /// The earliest meeting with the margin and the uncertainty, else the
    /// earliest with the margin on the mean path, else the one missed by the least.
    #[must_use]
    pub fn finish(self) -> Option<Plan> {
        self.first.or(self.first_on_mean).or(self.best_late)
    }

    /// Straight along the axis to where the body straddles the ball's sample.
    fn axis(&self, s: PathSample, shrink: f64) -> Option<Plan> {
        let (k, axis) = (self.setup.keeper, self.axis);
        let d = s.position - k.position;
        let (along, across) = (d.dot(axis), axis.x * d.y - axis.y * d.x);
        let reach = self.setup.body.across_m() - shrink;
        if reach <= 0.0 || across.abs() > reach {
            return None;
        }
        let sign = along.signum();
        // How far the centre may go this way before the minimum depth: the run
        // stops there, short of straddling the ball, if the body's end still
        // covers it (on a close arc the goal line is a body length away).
        let down = -sign * axis.y;
        let room = if down > 1e-9 {
            ((k.position.y - self.setup.body.min_depth_m) / down).max(0.0)
        } else {
            f64::INFINITY
        };
        let cover = self.setup.body.segment_m() + (reach * reach - across * across).sqrt();
        let (stop, need) = (along.abs().min(room), (along.abs() - cover).max(0.0));
        if need > stop {
            return None;
        }
        let target = k.position + axis * (sign * stop);
        let drive = self.setup.drive;
        let reach_s = time_to_reach(
            stop,
            need,
            sign * self.setup.twist.linear_mps,
            drive.max_speed_mps,
            drive.accel_mps2,
        );
        Some(Plan {
            manoeuvre: Manoeuvre::Axis {
                reverse: sign < 0.0,
                level: room < along.abs(),
            },
            target,
            meet: s,
            reach_s,
        })
    }

    /// Turn to face the sample (or put the back to it), then dash to it.
    fn turn_dash(&self, s: PathSample, shrink: f64) -> Option<Plan> {
        let (k, drive, axis) = (self.setup.keeper, self.setup.drive, self.axis);
        let target = Point2::new(s.position.x, s.position.y.max(self.setup.body.min_depth_m));
        let d = target - self.braked;
        let dist = d.norm();
        if dist < 1e-6 {
            return None;
        }
        // The turn to face the target, or to put the back to it if smaller.
        let ahead = (axis.x * d.y - axis.y * d.x).atan2(axis.dot(d));
        let reverse = ahead.abs() > FRAC_PI_2;
        let turn = if reverse {
            ahead - PI.copysign(ahead)
        } else {
            ahead
        };
        let turn_s = if turn.abs() < 1e-3 {
            0.0
        } else {
            time_to_reach(
                turn.abs(),
                turn.abs(),
                turn.signum() * self.setup.twist.angular_radps,
                drive.max_turn_radps,
                drive.turn_accel_radps2,
            ) + drive.lag_s
                + 0.5 * drive.period_s
        };
        let brake_s = self.brake_s;
        let tip = self.setup.body.half_length_m + self.setup.body.ball_radius_m - shrink;
        // What is left of the distance once the tip touches the ball's sample.
        let lifted = target.distance(s.position);
        let cover = (tip - lifted).max(0.0);
        let dash_s = time_to_reach(
            dist,
            (dist - cover).max(0.0),
            0.0,
            drive.max_speed_mps,
            drive.accel_mps2,
        );
        Some(Plan {
            manoeuvre: Manoeuvre::TurnDash {
                heading_rad: k.heading() + turn,
                reverse,
            },
            target,
            meet: s,
            reach_s: turn_s.max(brake_s) + dash_s,
        })
    }
}

/// The command for the next `period_s` that carries out `plan` from `keeper`
/// moving at `twist`: speed and turn set-points that still stop on the target
/// (and on the heading) when held for the period ([`stop_setpoint`]).
#[must_use]
pub fn steer(
    plan: &Plan,
    keeper: Pose2<Goal>,
    twist: Twist,
    drive: &DriveModel,
    period_s: f64,
) -> Twist {
    let d = plan.target - keeper.position;
    let heading = keeper.heading();
    let along = d.dot(Vector2::from_angle(heading));
    // Every manoeuvre dashes towards the target's foot on the axis as it is
    // now (the nearest point of the axis to the target, so every step brings
    // the body closer); they differ in the heading they turn to on the way.
    let turn_to = match plan.manoeuvre {
        Manoeuvre::Axis { level: false, .. } => None,
        // The nearest heading along the goal line lifts the end that points
        // at it towards the ball coming in.
        Manoeuvre::Axis { level: true, .. } => {
            Some(if heading.abs() <= FRAC_PI_2 { 0.0 } else { PI })
        }
        // The turn (at most a right angle) swings the axis onto the target,
        // so the foot lies on the driving side; holding the place until the
        // heading was near gave away the turn's time.
        Manoeuvre::TurnDash { heading_rad, .. } => Some(heading_rad),
    };
    let omega = turn_to.map_or(0.0, |h| {
        turn_setpoint(angle_difference(h, heading), twist, drive, period_s)
    });
    Twist::new(dash_setpoint(along, twist, drive, period_s), omega)
}

/// The speed set-point to hold for `period_s` that gets soonest to `distance`
/// (signed, along the axis) and can still stop there, from the current speed.
fn dash_setpoint(distance: f64, twist: Twist, drive: &DriveModel, period_s: f64) -> f64 {
    stop_setpoint(
        distance,
        twist.linear_mps,
        drive.max_speed_mps,
        drive.accel_mps2,
        period_s,
    )
}

/// The turn-rate set-point to hold for `period_s` that turns soonest through
/// `error_rad` (signed) and can still stop there, from the current turn rate.
fn turn_setpoint(error_rad: f64, twist: Twist, drive: &DriveModel, period_s: f64) -> f64 {
    stop_setpoint(
        error_rad.abs(),
        error_rad.signum() * twist.angular_radps,
        drive.max_turn_radps,
        drive.turn_accel_radps2,
        period_s,
    ) * error_rad.signum()
}

/// Where [`return_to`] counts the keeper as arrived at its posture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrival {
    /// Within this distance of the target the keeper has arrived, m.
    pub arrive_m: f64,
    /// It stays arrived out to this distance while it is turned to within
    /// `hold_heading_rad` of the target's heading, m: a hysteresis band, so
    /// a pose that jitters by a few cm about `arrive_m` (a localizer's) does
    /// not flip the turn from the target's heading to facing a point a few
    /// cm away, anywhere round the keeper, from cycle to cycle.
    pub hold_m: f64,
    /// The heading error within which the band holds, rad. No state is kept:
    /// the band holds because an arrived keeper turns to the target's heading.
    pub hold_heading_rad: f64,
}

impl Arrival {
    /// Whether a keeper `distance_m` from the target and `heading_error_rad`
    /// off its heading has arrived.
    fn arrived(&self, distance_m: f64, heading_error_rad: f64) -> bool {
        distance_m <= self.arrive_m
            || (distance_m <= self.hold_m && heading_error_rad.abs() <= self.hold_heading_rad)
    }
}

/// The command for the next `period_s` that brings the keeper (at `keeper`,
/// moving at `twist`) to the posture `target` the time-optimal way a
/// differential drive can, with the same bang-bang set-points as [`steer`]:
/// not yet arrived ([`Arrival`]), turn to face it (or to put the back to it,
/// whichever turn is smaller) and, once turned to within `dash_heading_rad`
/// of that, dash forwards or backwards towards the target's foot on the axis
/// as it turns (each step brings the body closer; the turn's time is not given
/// away standing); arrived, hold the place along the axis and turn to the
/// target's heading.
/// Each set-point can still stop on its target when held for the period, so a
/// slow control loop on a drive with acceleration limits does not overshoot
/// and spin, as a continuous-time posture law commanded at 5 Hz does.
#[must_use]
pub fn return_to(
    target: Pose2<Goal>,
    keeper: Pose2<Goal>,
    twist: Twist,
    drive: &DriveModel,
    period_s: f64,
    arrival: &Arrival,
    dash_heading_rad: f64,
) -> Twist {
    let d = target.position - keeper.position;
    let heading = keeper.heading();
    let along = d.dot(Vector2::from_angle(heading));
    let linear = |distance: f64| dash_setpoint(distance, twist, drive, period_s);
    let far = !arrival.arrived(d.norm(), angle_difference(target.heading(), heading));
    let e = if far {
        // Face the target, or put the back to it if that turn is smaller.
        let ahead = angle_difference(d.y.atan2(d.x), heading);
        if ahead.abs() > FRAC_PI_2 {
            ahead - PI.copysign(ahead)
        } else {
            ahead
        }
    } else {
        angle_difference(target.heading(), heading)
    };
    let u = if !far || e.abs() < dash_heading_rad {
        linear(along)
    } else {
        linear(0.0)
    };
    Twist::new(u, turn_setpoint(e, twist, drive, period_s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn arrival_holds_out_to_its_band_only_while_turned_to_the_heading() {
        let a = Arrival {
            arrive_m: 0.05,
            hold_m: 0.1,
            hold_heading_rad: 0.3,
        };
        assert!(a.arrived(0.04, 2.0), "within arrive_m, any heading");
        assert!(a.arrived(0.07, 0.2), "in the band, turned to the heading");
        assert!(a.arrived(0.07, -0.2));
        assert!(!a.arrived(0.07, 1.0), "in the band, turned away");
        assert!(!a.arrived(0.11, 0.0), "past the band");
    }

    #[test]
    fn profiles_from_rest() {
        // Rest to rest over 2 m at 1 m/s, 1 m/s²: 1 s up, 1 s cruise, 1 s down.
        assert_abs_diff_eq!(time_to_reach(2.0, 2.0, 0.0, 1.0, 1.0), 3.0, epsilon = 1e-12);
        assert_abs_diff_eq!(time_to_reach(2.0, 0.5, 0.0, 1.0, 1.0), 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(time_to_reach(2.0, 1.5, 0.0, 1.0, 1.0), 2.0, epsilon = 1e-12);
        // A triangle: 0.5 m, peak √0.5.
        assert_abs_diff_eq!(
            time_to_reach(0.5, 0.5, 0.0, 1.0, 1.0),
            2.0 * 0.5f64.sqrt(),
            epsilon = 1e-6
        );
        // Moving away at 0.5 m/s: 0.5 s to stop, 0.125 m back, then 0.125 m + 0.5 m
        // on a triangle to rest at 0.5 m.
        assert_abs_diff_eq!(
            time_to_reach(0.5, 0.5, -0.5, 1.0, 1.0),
            0.5 + 2.0 * 0.625f64.sqrt(),
            epsilon = 1e-6
        );
        assert_eq!(time_to_reach(0.5, 0.0, -0.5, 1.0, 1.0), 0.0);
    }

    proptest! {
        /// The profile's time agrees with a fine simulation of the same bang-bang
        /// double integrator.
        #[test]
        fn profile_matches_integration(stop in 0.0f64..3.0, frac in 0.0f64..1.0, v0 in -1.0f64..1.0) {
            let at = frac * stop;
            let t = time_to_reach(stop, at, v0, 1.0, 1.0);
            // Integrate: accelerate while the stopping distance allows, else brake.
            let (mut x, mut v, mut time, dt) = (0.0f64, v0, 0.0f64, 1e-5);
            while x < at - 1e-9 && time < 20.0 {
                let braking = v * v.abs() / 2.0;
                let a = if braking < stop - x && v < 1.0 { 1.0 } else if braking >= stop - x { -1.0 } else { 0.0 };
                v = (v + a * dt).clamp(-1.0, 1.0);
                x += v * dt;
                time += dt;
            }
            prop_assert!((time - t).abs() < 2e-3, "profile {t}, integrated {time}");
        }

        /// Holding the set-point for the period and then braking never overshoots
        /// the target, and far from it the set-point is the top speed.
        #[test]
        fn setpoint_stops_in_time(distance in -3.0f64..3.0, v0 in -1.0f64..1.0, period in 0.02f64..0.3) {
            let v1 = stop_setpoint(distance, v0, 1.0, 1.0, period);
            prop_assert!(v1.abs() <= 1.0 + 1e-12);
            let (mut x, mut v, dt) = (0.0f64, v0, 1e-4);
            let mut t = 0.0;
            while t < period {
                v += (v1 - v).clamp(-dt, dt);
                x += v * dt;
                t += dt;
            }
            let end = x + v * v.abs() / 2.0;
            // Only full reverse may overshoot (nothing else could stop in time).
            if v1 > -1.0 + 1e-9 {
                prop_assert!(end <= distance + 0.01, "ends at {end} for {distance}");
            }
            if distance > 2.5 && v0 >= 0.0 {
                prop_assert!((v1 - 1.0).abs() < 1e-9);
            }
        }
    }

    fn scout() -> (DriveModel, BodyReach) {
        (
            DriveModel {
                max_speed_mps: 1.0,
                accel_mps2: 1.0,
                max_turn_radps: 3.0,
                turn_accel_radps2: 6.0,
                lag_s: 0.1,
                period_s: 0.2,
            },
            BodyReach {
                half_length_m: 0.3,
                half_width_m: 0.21,
                ball_radius_m: 0.11,
                min_depth_m: 0.25,
            },
        )
    }

    /// The plan for a ball at `path(t)` (sampled every 20 ms until it crosses
    /// the goal line), margin 0.1 s, no uncertainty.
    fn plan_along(keeper: Pose2<Goal>, path: impl Fn(f64) -> Point2<Goal>) -> Option<Plan> {
        let (drive, body) = scout();
        let mut p = MeetingPlanner::new(MeetingSetup {
            keeper,
            twist: Twist::ZERO,
            drive: &drive,
            body: &body,
            uncertainty_sigmas: 0.0,
            margin_s: 0.1,
        });
        for k in 0..300 {
            let t = f64::from(k) * 0.02;
            let position = path(t);
            if position.y < 0.0
                || p.offer(PathSample {
                    position,
                    time_s: t,
                    lateral_std_m: 0.0,
                })
            {
                break;
            }
        }
        p.finish()
    }

    /// A straight shot down x = `x` from y = 5 at `speed`.
    fn plan_for(keeper: Pose2<Goal>, x: f64, speed: f64) -> Option<Plan> {
        plan_along(keeper, |t| Point2::new(x, 5.0 - speed * t))
    }

    #[test]
    fn a_shot_across_the_axis_is_met_along_it_without_a_turn() {
        // Axis along +x at y = 1, ball 0.8 m to the right: no turn.
        let plan = plan_for(Pose2::from_xy_heading(0.0, 1.0, 0.0), 0.8, 3.0).unwrap();
        assert!(
            matches!(plan.manoeuvre, Manoeuvre::Axis { reverse: false, .. }),
            "{plan:?}"
        );
        assert!(plan.slack_s() >= 0.1);
        // The same ball to the left: backwards.
        let plan = plan_for(Pose2::from_xy_heading(0.0, 1.0, 0.0), -0.8, 3.0).unwrap();
        assert!(
            matches!(plan.manoeuvre, Manoeuvre::Axis { reverse: true, .. }),
            "{plan:?}"
        );
    }

    #[test]
    fn a_shot_along_the_axis_needs_a_turn() {
        // Axis along +y (pointing at the shooter), ball 0.8 m to the side: the
        // axis dash cannot get there; turning then dashing can, given time.
        let plan = plan_for(Pose2::from_xy_heading(0.0, 1.0, FRAC_PI_2), 0.8, 2.0).unwrap();
        assert!(
            matches!(plan.manoeuvre, Manoeuvre::TurnDash { .. }),
            "{plan:?}"
        );
        assert!(plan.slack_s() >= 0.1, "{plan:?}");
    }

    #[test]
    fn near_the_goal_line_an_axis_dash_stops_at_the_depth_limit() {
        // On a close arc, axis (0.62, 0.78): a ball crossing the axis 0.43 m
        // behind the centre, 0.17 m from the goal line. Straddling it would put
        // the centre behind the minimum depth, but reversing 2 cm lets the
        // body's rear end touch it: an axis dash that stops short, no turn.
        let keeper = Pose2::from_xy_heading(0.0, 0.5, 0.9);
        let axis = Vector2::<Goal>::from_angle(0.9);
        let cross = keeper.position + axis * -0.43;
        let dir = Vector2::<Goal>::new(axis.y, -axis.x);
        let plan = plan_along(keeper, |t| cross + dir * (2.5 * (t - 0.8))).unwrap();
        let (_, body) = scout();
        assert!(
            matches!(plan.manoeuvre, Manoeuvre::Axis { reverse: true, .. }),
            "{plan:?}"
        );
        assert!(plan.slack_s() >= 0.1, "{plan:?}");
        assert!(plan.target.y >= body.min_depth_m - 1e-9, "{plan:?}");
        // The rear end takes the ball by the goal line, and its normal there
        // points at the goal: on the way the body turns towards lying along
        // the line (clockwise, heading 0.9 → 0), lifting that end towards the
        // ball coming in.
        assert!(
            matches!(plan.manoeuvre, Manoeuvre::Axis { level: true, .. }),
            "{plan:?}"
        );
        let (drive, _) = scout();
        let t = steer(&plan, keeper, Twist::ZERO, &drive, 0.2);
        assert!(t.linear_mps < 0.0 && t.angular_radps < -1.0, "{t:?}");
        // Pointing the other way along the same axis, the front end takes it
        // and the turn is the same way round.
        let turned = Pose2::from_xy_heading(0.0, 0.5, 0.9 - PI);
        let plan = plan_along(turned, |t| cross + dir * (2.5 * (t - 0.8))).unwrap();
        assert!(
            matches!(
                plan.manoeuvre,
                Manoeuvre::Axis {
                    reverse: false,
                    level: true
                }
            ),
            "{plan:?}"
        );
        let t = steer(&plan, turned, Twist::ZERO, &drive, 0.2);
        assert!(t.linear_mps > 0.0 && t.angular_radps < -1.0, "{t:?}");
    }

    #[test]
    fn out_of_reach_the_least_late_meeting_is_kept() {
        let plan = plan_for(Pose2::from_xy_heading(0.0, 1.0, 0.0), 2.5, 8.0).unwrap();
        assert!(plan.slack_s() < 0.0, "{plan:?}");
    }

    #[test]
    fn steering_an_axis_plan_runs_at_the_target_and_does_not_turn() {
        let (drive, _) = scout();
        let keeper = Pose2::from_xy_heading(0.0, 1.0, 0.0);
        let plan = plan_for(keeper, 1.5, 2.0).unwrap();
        assert!(
            matches!(plan.manoeuvre, Manoeuvre::Axis { level: false, .. }),
            "{plan:?}"
        );
        let t = steer(&plan, keeper, Twist::ZERO, &drive, 0.2);
        assert!(t.linear_mps > 0.5 && t.angular_radps == 0.0, "{t:?}");
    }

    #[test]
    fn steering_a_turn_then_dash_dashes_while_it_turns() {
        // Axis 69 deg from the goal line, ball down x = 0.8: the plan turns
        // (its back towards the ball) by more than 0.5 rad, and from the first
        // command drives towards the target's foot on the axis as it turns.
        let (drive, _) = scout();
        let keeper = Pose2::from_xy_heading(0.0, 1.0, 1.2);
        let plan = plan_for(keeper, 0.8, 2.0).unwrap();
        let Manoeuvre::TurnDash { heading_rad, .. } = plan.manoeuvre else {
            panic!("{plan:?}");
        };
        let e = angle_difference(heading_rad, keeper.heading());
        assert!(e.abs() > 0.5, "{plan:?}");
        let along = (plan.target - keeper.position).dot(Vector2::from_angle(keeper.heading()));
        let t = steer(&plan, keeper, Twist::ZERO, &drive, 0.2);
        assert!(t.linear_mps * along.signum() > 0.1, "{t:?} {plan:?}");
        assert!(t.angular_radps * e.signum() > 1.0, "{t:?}");
    }
}
