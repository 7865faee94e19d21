//! Upper bounds no keeper of the same plant can beat.
//!
//! [`OracleKeeper`] is a holonomic disc with the radius of the keeper body's
//! circumscribed circle, at rest at the keeper's start, that knows the whole shot
//! from `knowledge_s` on and dashes in a straight line with the best 1-D profile
//! (full acceleration, then full speed). It saves a shot when at some time t before
//! the ball's centre crosses the goal line it can have its disc touch the ball:
//! reach(dist(t)) ≤ t − knowledge_s, with dist the gap between the discs.
//!
//! [`DriveOracle`] is tighter: the body's own footprint, which can only turn at the
//! differential drive's limits, and a centre that moves only along the heading.
//! Both proofs are in docs/simulation.md ("The oracles"). The ball rolls by the
//! one rolling-ball model, `kinematics::Rolling`.
use field::{Goal, Point2, Pose2, angle_difference};
use kinematics::{Rolling, Twist};
use serde::{Deserialize, Serialize};

use behaviour::GoalkeeperConfig;
use sim::{BodyShape, Sensing, Sensor, Shot, SimSetup};

use crate::body_start::{BodyStart, head_start_s};
use crate::{ExperimentConfig, ExperimentError, ModelKind};

/// The oracle's limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OracleKeeper {
    /// Radius of the disc (the body's circumscribed circle), m.
    pub radius_m: f64,
    /// Top speed, m/s.
    pub max_speed_mps: f64,
    /// Acceleration, m/s².
    pub max_accel_mps2: f64,
}

/// Fewest seconds to move `distance_m` from rest under the speed and acceleration
/// limits: √(2s/a) while accelerating (s ≤ v²/2a), s/v + v/2a beyond.
#[must_use]
pub fn reach_time_s(distance_m: f64, max_speed_mps: f64, max_accel_mps2: f64) -> f64 {
    let s = distance_m.max(0.0);
    let (v, a) = (max_speed_mps, max_accel_mps2);
    if s <= v * v / (2.0 * a) {
        (2.0 * s / a).sqrt()
    } else {
        s / v + v / (2.0 * a)
    }
}

/// How far the 1-D profile of [`reach_time_s`] gets in `time_s` from rest, m.
fn reach_m(time_s: f64, max_speed_mps: f64, max_accel_mps2: f64) -> f64 {
    let (v, a) = (max_speed_mps, max_accel_mps2);
    if time_s <= v / a {
        0.5 * a * time_s * time_s
    } else {
        v * time_s - 0.5 * v * v / a
    }
}

/// Where the ball's centre is `t_s` after the kick (straight line, rolling friction).
fn ball_at(shot: &Shot, friction_mps2: f64, t_s: f64) -> Point2<Goal> {
    let v = shot.speed_mps;
    let travelled = Rolling::new(friction_mps2).distance_m(v, t_s);
    let dir = shot.velocity() * (1.0 / v);
    shot.start + dir * travelled
}

/// Time until the ball's centre reaches the goal line, or `None` if friction stops it first.
#[must_use]
pub fn goal_line_time_s(shot: &Shot, friction_mps2: f64) -> Option<f64> {
    let d = (Point2::new(shot.aim_x_m, 0.0) - shot.start).norm();
    Rolling::new(friction_mps2).time_to_cover_s(shot.speed_mps, d)
}

/// What a bound is asked about a shot: the shot, the ball, and from when the
/// keeper may know it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotQuery<'a> {
    /// The shot.
    pub shot: &'a Shot,
    /// The ball's radius, m.
    pub ball_radius_m: f64,
    /// Its rolling deceleration, m/s².
    pub friction_mps2: f64,
    /// The keeper knows the shot from this time on (after the kick), s.
    pub knowledge_s: f64,
}

impl<'a> ShotQuery<'a> {
    /// The query for `shot` with this ball, known from `knowledge_s`.
    #[must_use]
    pub const fn new(
        shot: &'a Shot,
        ball_radius_m: f64,
        friction_mps2: f64,
        knowledge_s: f64,
    ) -> Self {
        Self {
            shot,
            ball_radius_m,
            friction_mps2,
            knowledge_s,
        }
    }
}

/// Samples per shot of the gap function; the gap changes by at most
/// (ball speed + keeper speed)·Δt between samples, so with ≥ 2000 samples the
/// verdict can only differ from the exact one within about a millimetre of contact.
const SAMPLES: usize = 2000;

impl OracleKeeper {
    /// Could the oracle, starting at rest at `start` and knowing the shot from
    /// `knowledge_s` on, touch the ball before it crosses the goal line? A ball
    /// that never reaches the line is no threat: `None`.
    #[must_use]
    pub fn can_save(&self, q: &ShotQuery<'_>, start: Point2<Goal>) -> Option<bool> {
        self.can_save_from(q, &BodyStart::at_rest(Pose2::new(start, 0.0)))
    }

    /// [`Self::can_save`] for a body that starts as `start` says: until it may
    /// know the shot on its braked path, then from there with the head start
    /// of the speeds it still has (the disc reaches with |u| in any direction).
    #[must_use]
    pub fn can_save_from(&self, q: &ShotQuery<'_>, start: &BodyStart) -> Option<bool> {
        let ShotQuery {
            shot,
            ball_radius_m,
            friction_mps2,
            knowledge_s,
        } = *q;
        let t_end = goal_line_time_s(shot, friction_mps2)?;
        let touch = self.radius_m + ball_radius_m;
        let (v, a) = (self.max_speed_mps, self.max_accel_mps2);
        // The speed it has is the rest profile's t0 in; from there it covers
        // reach(τ + t0) − reach(t0).
        let t0 = start.residual().linear_mps.abs().min(v) / a;
        let (acting_s, acting) = (start.acting_from_s(knowledge_s), start.acting_pose());
        let sweep = start.step_sweep_m(0.0);
        // Samples that cannot pass are skipped: the gap shrinks by at most the
        // ball's travel and the reach grows by at most the top speed per sample,
        // so a sample short by m is followed by m / ((ball + keeper speed) Δt)
        // that fail too (same verdicts as testing every sample, faster); a
        // moving body's samples before it may act are all tested (the head
        // start comes in after them).
        let dt = t_end / SAMPLES as f64;
        let closing = (shot.speed_mps + v) * dt;
        let mut i = 0;
        while i <= SAMPLES {
            let t = t_end * i as f64 / SAMPLES as f64;
            let ball = ball_at(shot, friction_mps2, t);
            let acts = t > acting_s;
            let centre = if acts { acting } else { start.pose_at(t) };
            let gap = ball.distance(centre.position) - touch - sweep;
            if gap <= 0.0
                || (acts && reach_time_s(gap + reach_m(t0, v, a), v, a) - t0 <= t - acting_s)
            {
                return Some(true);
            }
            let reach = if acts {
                reach_m(t - acting_s + t0, v, a) - reach_m(t0, v, a)
            } else {
                0.0
            };
            let short = gap - reach - 1e-9;
            i += 1;
            if acts || start.is_at_rest() {
                i += (short.max(0.0) / closing) as usize;
            }
        }
        Some(false)
    }
}

/// When a keeper sensing through `sensing`, with the frame phase and misses of
/// `seed` (the shot's own), can know a shot that starts at t = 0 at the
/// earliest: the delivery of the `frames`-th frame showing the ball captured at
/// or after the kick (a frame right at the kick counts, as in
/// [`Sensor::earliest_knowledge_s`], which assumes one). Never earlier than that
/// best case; infinite when no such frame comes within 10 s.
#[must_use]
pub fn frame_knowledge_s(sensing: Sensing, seed: u64, frames: u32, step_s: f64) -> f64 {
    let best = Sensor::earliest_knowledge_s(sensing, frames);
    if matches!(sensing, Sensing::Perfect { .. }) || frames == 0 {
        return best;
    }
    let mut sensor = Sensor::new(sensing, seed);
    let (ball, keeper) = (Point2::new(0.0, 1.0), Pose2::default());
    let mut seen = 0;
    let steps = (10.0 / step_s.max(1e-3)).ceil() as u32;
    for k in 0..steps {
        let now = f64::from(k) * step_s;
        if let Some(m) = sensor.poll(now, ball, field::Vector2::zeros(), keeper)
            && m.position.is_some()
        {
            seen += 1;
            if seen == frames {
                return m.delivered_s.max(best);
            }
        }
    }
    f64::INFINITY
}

/// The differential drive's limits a [`DriveOracle`] reaches with. Each is a
/// bound the plant provably keeps (docs/simulation.md): the curvature-keeping
/// wheel saturation, the motor lag and the acceleration limiter only ever move a
/// speed between its last value and a saturated command, at most at the rate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriveLimits {
    /// |u| bound, m/s (a wheel speed limit v bounds |u| = |v_R + v_L|/2 by v).
    pub max_speed_mps: f64,
    /// |u̇| bound, m/s².
    pub max_accel_mps2: f64,
    /// |ω| bound, rad/s (|ω| = |v_R − v_L|/b ≤ 2v/b on a track b).
    pub max_turn_radps: f64,
    /// |ω̇| bound, rad/s².
    pub max_turn_accel_radps2: f64,
    /// The plant's step, s: its twist is constant over a step and changes by at
    /// most rate × step between steps, so in the k-th step after it starts moving
    /// a speed is at most k × rate × step.
    pub step_s: f64,
}

impl DriveLimits {
    /// The Scout's: its wheels' top speed bounds |u| and, over its track,
    /// |ω|; its acceleration limits bound the rates; `step_s` is the plant's step.
    #[must_use]
    pub fn scout(d: &sim::ScoutDynamics, step_s: f64) -> Self {
        Self {
            max_speed_mps: d.max_wheel_mps,
            max_accel_mps2: d.acceleration.linear_mps2,
            max_turn_radps: 2.0 * d.max_wheel_mps / d.drive.track_width_m,
            max_turn_accel_radps2: d.acceleration.angular_radps2,
            step_s,
        }
    }
}

/// How far a [`DriveOracle::covering`]'s starts may lie from the one queried.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StartSpread {
    /// Centre, m.
    pub position_m: f64,
    /// Heading, rad.
    pub heading_rad: f64,
}

/// Directions (relative to the keeper's heading at the start) in which the
/// reachable set is bounded; each one alone is a valid necessary condition.
const DIRECTIONS: usize = 32;
/// Time step of the reach table, s.
const TABLE_STEP_S: f64 = 0.01;
/// Right-Riemann sub-steps per table step (the integrands only grow, so the
/// sums overestimate the integrals: the bound stays a bound).
const SUB_STEPS: usize = 10;

/// The largest speed in the plant step that contains `s` (time since it may first
/// move): k × rate × step in the k-th step, at most `max`.
fn step_speed(max: f64, rate: f64, step_s: f64, s: f64) -> f64 {
    max.min(rate * step_s * (s / step_s - 1e-9).ceil().max(1.0))
}

/// The tighter bound: the keeper's own convex footprint at rest at its start
/// pose, knowing the shot from `knowledge_s` on, with a centre that moves only
/// along the heading (|u| ≤ v, |u̇| ≤ a) and a heading that turns at most at the
/// drive's limits (|ω| ≤ Ω, |ω̇| ≤ α). The set of everything the body can cover
/// τ after it may first move is bounded by its support function in
/// [`DIRECTIONS`] directions, tabulated once; a shot is savable only if at some
/// time before the goal line the ball lies inside that bound.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveOracle {
    /// `reach[k · DIRECTIONS + j]`: the support, in direction j, of what the body
    /// can cover τ = k · [`TABLE_STEP_S`] after it may first move, m.
    reach: Vec<f64>,
    /// The largest support of each row, m.
    widest: Vec<f64>,
    /// (cos, sin) of each direction.
    directions: [(f64, f64); DIRECTIONS],
    /// Beyond the table the support grows at most at the top speed, from the
    /// last row's widest plus the circumscribed radius.
    max_speed_mps: f64,
    circumscribed_m: f64,
    /// The fastest the body's outline sweeps by turning: circumscribed radius ×
    /// top turn rate, m/s.
    turn_sweep_mps: f64,
    /// The rates and step a moving start's head start is counted in.
    max_accel_mps2: f64,
    max_turn_accel_radps2: f64,
    step_s: f64,
}

impl DriveOracle {
    /// Tabulates the reach of `body` (robot frame, +x the driving direction)
    /// under `limits` for `horizon_s` (at most 60 s; later times use a disc).
    ///
    /// # Errors
    /// A limit that is not finite and positive, a body that is not a valid
    /// convex polygon.
    pub fn new(
        body: &BodyShape,
        limits: DriveLimits,
        horizon_s: f64,
    ) -> Result<Self, sim::SimError> {
        Self::covering(body, limits, horizon_s, StartSpread::default())
    }

    /// [`Self::new`] for every start within `spread` of the one it is asked
    /// about: the heading may already be turned by up to the spread's angle
    /// and the centre off by up to its distance, so one query bounds a whole
    /// cell of starts.
    ///
    /// # Errors
    /// As [`Self::new`]; a spread that is not finite and non-negative.
    pub fn covering(
        body: &BodyShape,
        limits: DriveLimits,
        horizon_s: f64,
        spread: StartSpread,
    ) -> Result<Self, sim::SimError> {
        body.validate()?;
        for (name, v) in [
            ("spread.position_m", spread.position_m),
            ("spread.heading_rad", spread.heading_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(sim::SimError::Config {
                    name,
                    reason: "must be finite and non-negative",
                });
            }
        }
        for (name, v) in [
            ("oracle.max_speed_mps", limits.max_speed_mps),
            ("oracle.max_accel_mps2", limits.max_accel_mps2),
            ("oracle.max_turn_radps", limits.max_turn_radps),
            ("oracle.max_turn_accel_radps2", limits.max_turn_accel_radps2),
            ("oracle.step_s", limits.step_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(sim::SimError::Config {
                    name,
                    reason: "must be finite and positive",
                });
            }
        }
        let rows = (horizon_s.clamp(0.0, 60.0) / TABLE_STEP_S).ceil() as usize + 1;
        let mut directions = [(1.0, 0.0); DIRECTIONS];
        let mut off_axis = [0.0; DIRECTIONS];
        for (j, d) in directions.iter_mut().enumerate() {
            let psi = std::f64::consts::TAU * j as f64 / DIRECTIONS as f64;
            *d = (psi.cos(), psi.sin());
            // Distance to the driving axis (either way): a reversing centre moves along ψ + π.
            let m = psi.rem_euclid(std::f64::consts::PI);
            off_axis[j] = m.min(std::f64::consts::PI - m);
        }
        let vertices: Vec<(f64, f64)> = body
            .vertices_m
            .iter()
            .map(|&[x, y]| (x.hypot(y), y.atan2(x)))
            .collect();
        let circumscribed = body.circumscribed_radius_m();
        let body_support = |psi: f64, turned: f64| {
            if turned >= std::f64::consts::PI {
                // Turned any way at all: every vertex can point anywhere.
                return circumscribed;
            }
            vertices
                .iter()
                .map(|&(rho, gamma)| {
                    rho * (angle_difference(psi, gamma).abs() - turned).max(0.0).cos()
                })
                .fold(0.0, f64::max)
        };
        let (v, a, dt) = (limits.max_speed_mps, limits.max_accel_mps2, limits.step_s);
        let (w, alpha) = (limits.max_turn_radps, limits.max_turn_accel_radps2);
        let h = TABLE_STEP_S / SUB_STEPS as f64;
        let mut travelled = [0.0; DIRECTIONS];
        // How far the heading can have turned by the end of the current sub-step.
        let mut turned = spread.heading_rad;
        let mut reach = Vec::with_capacity(rows * DIRECTIONS);
        let mut widest = Vec::with_capacity(rows);
        for k in 0..rows {
            if k > 0 {
                for i in 1..=SUB_STEPS {
                    // The right end of each sub-step: speed and heading spread only grow.
                    let s = ((k - 1) * SUB_STEPS + i) as f64 * h;
                    let speed = step_speed(v, a, dt, s);
                    turned += step_speed(w, alpha, dt, s) * h;
                    for (d, off) in travelled.iter_mut().zip(off_axis) {
                        let reach = if turned >= off {
                            1.0
                        } else {
                            (off - turned).cos()
                        };
                        *d += speed * reach * h;
                    }
                }
            }
            let mut row_max: f64 = 0.0;
            for (j, d) in travelled.iter().enumerate() {
                let psi = std::f64::consts::TAU * j as f64 / DIRECTIONS as f64;
                let r = d + body_support(psi, turned) + spread.position_m;
                row_max = row_max.max(r);
                reach.push(r);
            }
            widest.push(row_max);
        }
        Ok(Self {
            reach,
            widest,
            directions,
            max_speed_mps: v,
            circumscribed_m: circumscribed,
            turn_sweep_mps: circumscribed * w,
            max_accel_mps2: a,
            max_turn_accel_radps2: alpha,
            step_s: dt,
        })
    }

    /// Could the body, at rest at `start` and knowing the shot from `knowledge_s`
    /// on, touch the ball before it crosses the goal line? `None`: no threat.
    /// Each sample is tested with the reach of the next sample's time and the
    /// ball's travel over one sample added, so a touch between samples is not
    /// missed either.
    #[must_use]
    pub fn can_save(&self, q: &ShotQuery<'_>, start: Pose2<Goal>) -> Option<bool> {
        self.can_save_from(q, &BodyStart::at_rest(start))
    }

    /// [`Self::can_save`] for a body that starts as `start` says: until it may
    /// know the shot on its braked path with the body's own outline, then
    /// from there with the head start of the speeds it still has.
    #[must_use]
    pub fn can_save_from(&self, q: &ShotQuery<'_>, start: &BodyStart) -> Option<bool> {
        let t_end = goal_line_time_s(q.shot, q.friction_mps2)?;
        let (shot, friction_mps2) = (q.shot, q.friction_mps2);
        let ball_radius_m = q.ball_radius_m;
        let dt = t_end / SAMPLES as f64;
        let slack = ball_radius_m + shot.speed_mps * dt + start.step_sweep_m(self.circumscribed_m);
        let (acting_s, acting) = (start.acting_from_s(q.knowledge_s), start.acting_pose());
        let head_start = head_start_s(
            start.residual(),
            self.max_accel_mps2,
            self.max_turn_accel_radps2,
            self.step_s,
        );
        let (sin, cos) = acting.heading().sin_cos();
        let cos_half_step = (std::f64::consts::PI / DIRECTIONS as f64).cos();
        let rows = self.widest.len();
        // How much the prefilter's margin can shrink per sample: the ball's
        // travel plus the reach's growth (the centre at the top speed, the body
        // turning at the top rate), less one table step of growth for the rows'
        // rounding up.
        let growth_mps = self.max_speed_mps + self.turn_sweep_mps;
        let closing = (shot.speed_mps + growth_mps) * dt;
        let rounding = growth_mps * TABLE_STEP_S;
        let mut i = 0;
        while i <= SAMPLES {
            let t = t_end * i as f64 / SAMPLES as f64;
            let acts = t + dt - acting_s > 0.0;
            // Before it may act a moving body is where its braking took it,
            // its outline as it stands (the table's first row); every such
            // sample is tested.
            let (centre, (sin, cos), tau) = if acts {
                (acting, (sin, cos), t + dt - acting_s + head_start)
            } else {
                let p = start.pose_at(t);
                let sc = if start.is_at_rest() {
                    (sin, cos)
                } else {
                    p.heading().sin_cos()
                };
                (p, sc, 0.0)
            };
            let skips = acts || start.is_at_rest();
            let q = ball_at(shot, friction_mps2, t) - centre.position;
            let (qx, qy) = (q.x * cos + q.y * sin, -q.x * sin + q.y * cos);
            let k = (tau / TABLE_STEP_S).ceil() as usize;
            let norm = qx.hypot(qy);
            if k >= rows {
                // Past the table: a disc growing at the top speed.
                let last = (rows - 1) as f64 * TABLE_STEP_S;
                if norm
                    <= self.widest[rows - 1]
                        + self.circumscribed_m
                        + self.max_speed_mps * (tau - last)
                        + slack
                {
                    return Some(true);
                }
                i += 1;
                continue;
            }
            let excess = norm * cos_half_step - (self.widest[k] + slack);
            if excess > 0.0 {
                // The direction nearest the ball's already fails, and keeps
                // failing for as many samples as the excess lasts.
                i += 1;
                if skips {
                    i += ((excess - rounding).max(0.0) / closing) as usize;
                }
                continue;
            }
            let row = &self.reach[k * DIRECTIONS..(k + 1) * DIRECTIONS];
            if self
                .directions
                .iter()
                .zip(row)
                .all(|(&(c, s), r)| qx * c + qy * s <= r + slack)
            {
                return Some(true);
            }
            i += 1;
        }
        Some(false)
    }
}

/// The three bounds next to every shot of an experiment: the disc with
/// knowledge at the kick (body), the disc with knowledge after the sensing delay
/// (sensor), and the body-shaped, drive-limited oracle with knowledge from the
/// shot's own frames (drive).
#[derive(Clone, Debug)]
pub struct Bounds {
    disc: OracleKeeper,
    drive: DriveOracle,
    /// What the drive oracle was built from, for [`Self::drive_covering`].
    body: BodyShape,
    limits: DriveLimits,
    knowledge_s: f64,
    /// Frames the keeper's tracker needs before it can know a shot.
    frames: u32,
}

impl Bounds {
    /// The bounds of `config`'s model for `keeper` (validated) with footprint
    /// `body`, on the physics `setup`.
    ///
    /// # Errors
    /// A drive limit or body the drive oracle cannot use.
    pub fn new(
        config: &ExperimentConfig,
        keeper: &GoalkeeperConfig,
        body: &BodyShape,
        setup: &SimSetup,
    ) -> Result<Self, ExperimentError> {
        let circumscribed = body.circumscribed_radius_m();
        let (disc, limits) = match config.model {
            // No acceleration limit in the report's model: the speed limit alone
            // binds, and the keeper turns at once.
            ModelKind::Seed => {
                let v = keeper.arc.u_max_mps.max(keeper.line.u_max_mps);
                (
                    OracleKeeper {
                        radius_m: circumscribed,
                        max_speed_mps: v,
                        max_accel_mps2: 1e3,
                    },
                    DriveLimits {
                        max_speed_mps: v,
                        max_accel_mps2: 1e3,
                        max_turn_radps: 1e3,
                        max_turn_accel_radps2: 1e6,
                        step_s: config.dt_s,
                    },
                )
            }
            ModelKind::Scout => {
                let d = &config.dynamics;
                (
                    OracleKeeper {
                        radius_m: circumscribed,
                        max_speed_mps: d.max_wheel_mps,
                        max_accel_mps2: d.acceleration.linear_mps2,
                    },
                    DriveLimits::scout(d, config.dt_s),
                )
            }
        };
        // A keeper that watched the ball lie still has its rest position: the
        // first frame after the kick may be enough for a velocity, so the bound
        // counts at most that frame and the one at the kick (measured: the
        // report's tracker beat its blind 3-frame bound after a warm-up).
        let frames = keeper.tracker.kind.frames_to_velocity();
        let frames = if config.pre_kick_s > 0.0 {
            frames.min(2)
        } else {
            frames
        };
        Ok(Self {
            disc,
            drive: DriveOracle::new(body, limits, setup.max_time_s)?,
            body: body.clone(),
            limits,
            knowledge_s: Sensor::earliest_knowledge_s(setup.sensing, frames),
            frames,
        })
    }

    /// The drive bound's oracle for every start within `spread` of the one
    /// asked about ([`DriveOracle::covering`]), on `setup`'s time limit.
    ///
    /// # Errors
    /// A spread that is not finite and non-negative.
    pub fn drive_covering(
        &self,
        setup: &SimSetup,
        spread: StartSpread,
    ) -> Result<DriveOracle, sim::SimError> {
        DriveOracle::covering(&self.body, self.limits, setup.max_time_s, spread)
    }

    /// The drive limits the drive bound reaches with.
    #[must_use]
    pub const fn drive_limits(&self) -> DriveLimits {
        self.limits
    }

    /// When the drive bound knows a shot whose frames are drawn from `seed`, s after the kick.
    #[must_use]
    pub fn frames_knowledge_s(&self, setup: &SimSetup, seed: u64) -> f64 {
        frame_knowledge_s(setup.sensing, seed, self.frames, setup.dt_s)
    }

    /// The earliest time the keeper's sensing can know a shot (a frame right at
    /// the kick), s: the sensor bound's.
    #[must_use]
    pub const fn knowledge_s(&self) -> f64 {
        self.knowledge_s
    }

    /// (body, sensor, drive) for `shot` against a keeper at `start` at the
    /// kick, at rest or moving at `twist` (then braking until it may know the
    /// shot, [`BodyStart`]), the shot's frames drawn from `seed` as the
    /// simulator draws them; `None`: no threat.
    #[must_use]
    pub fn judge(
        &self,
        setup: &SimSetup,
        shot: &Shot,
        start: Pose2<Goal>,
        twist: Twist,
        seed: u64,
    ) -> (Option<bool>, Option<bool>, Option<bool>) {
        let (r, f) = (setup.ball.radius_m, setup.ball.friction_mps2);
        let frames_s = frame_knowledge_s(setup.sensing, seed, self.frames, setup.dt_s);
        let body =
            |knowledge_s| BodyStart::braking(start, twist, setup.plant, setup.dt_s, knowledge_s);
        (
            self.disc
                .can_save_from(&ShotQuery::new(shot, r, f, 0.0), &body(0.0)),
            self.disc.can_save_from(
                &ShotQuery::new(shot, r, f, self.knowledge_s),
                &body(self.knowledge_s),
            ),
            self.drive
                .can_save_from(&ShotQuery::new(shot, r, f, frames_s), &body(frames_s)),
        )
    }

    /// The drive bound for `shot` against a keeper at rest at `start` that
    /// knows the whole shot `earlier_s` sooner than the shot's frames (drawn
    /// from `seed`) would show it: with `earlier_s` the time from a lying
    /// ball's appearance to its kick, a keeper told at once where the ball it
    /// has just seen appear will go, an upper bound for any keeper that stood
    /// at `start` then. `None`: no threat.
    ///
    /// # Errors
    /// `earlier_s` not finite or negative, or above the simulator's time limit.
    pub fn drive_knowing_earlier(
        &self,
        setup: &SimSetup,
        shot: &Shot,
        start: Pose2<Goal>,
        seed: u64,
        earlier_s: f64,
    ) -> Result<Option<bool>, bounds::BoundError> {
        let earlier_s = bounds::non_negative_at_most("earlier_s", earlier_s, setup.max_time_s)?;
        let (r, f) = (setup.ball.radius_m, setup.ball.friction_mps2);
        let frames_s = frame_knowledge_s(setup.sensing, seed, self.frames, setup.dt_s);
        let knowledge_s = frames_s - earlier_s;
        Ok(self.drive.can_save_from(
            &ShotQuery::new(shot, r, f, knowledge_s),
            &BodyStart::at_rest(start),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn reach_time_profile() {
        assert_abs_diff_eq!(reach_time_s(0.5, 1.0, 1.0), 1.0);
        assert_abs_diff_eq!(reach_time_s(2.0, 1.0, 1.0), 2.5);
        assert_eq!(reach_time_s(-1.0, 1.0, 1.0), 0.0);
    }

    fn oracle() -> OracleKeeper {
        OracleKeeper {
            radius_m: 0.3,
            max_speed_mps: 1.0,
            max_accel_mps2: 1.0,
        }
    }

    #[test]
    fn straight_at_the_keeper_is_saved_far_post_with_no_time_is_not() {
        let at_keeper = Shot {
            start: Point2::new(0.0, 3.0),
            aim_x_m: 0.0,
            speed_mps: 4.0,
        };
        assert_eq!(
            oracle().can_save(
                &ShotQuery::new(&at_keeper, 0.11, 0.0, 10.0),
                Point2::new(0.0, 1.0)
            ),
            Some(true)
        );
        // From 1.5 m at 10 m/s to the far post, keeper at the other post: 0.15 s is not
        // enough to cover the 1.6 m gap.
        let far = Shot {
            start: Point2::new(0.9, 1.5),
            aim_x_m: 0.85,
            speed_mps: 10.0,
        };
        assert_eq!(
            oracle().can_save(
                &ShotQuery::new(&far, 0.11, 0.0, 0.0),
                Point2::new(-0.9, 0.3)
            ),
            Some(false)
        );
    }

    #[test]
    fn a_straight_dash_that_works_is_found() {
        // Ball passes 1 m beside the keeper's start, 2.5 s to go: a 0.59 m dash takes ~1.1 s.
        let shot = Shot {
            start: Point2::new(1.0, 5.0),
            aim_x_m: 1.0 - 1e-9,
            speed_mps: 2.0,
        };
        assert_eq!(
            oracle().can_save(
                &ShotQuery::new(&shot, 0.11, 0.0, 0.0),
                Point2::new(0.0, 1.0)
            ),
            Some(true)
        );
        // With 2.4 s of sensing delay it is too late.
        assert_eq!(
            oracle().can_save(
                &ShotQuery::new(&shot, 0.11, 0.0, 2.4),
                Point2::new(0.0, 1.0)
            ),
            Some(false)
        );
    }

    #[test]
    fn friction_stopping_the_ball_is_no_threat() {
        let slow = Shot {
            start: Point2::new(0.0, 8.0),
            aim_x_m: 0.0,
            speed_mps: 2.0,
        };
        assert_eq!(
            oracle().can_save(
                &ShotQuery::new(&slow, 0.11, 0.3, 0.0),
                Point2::new(0.0, 1.0)
            ),
            None
        );
    }

    fn scout_drive() -> DriveOracle {
        let limits = DriveLimits {
            max_speed_mps: 1.0,
            max_accel_mps2: 1.0,
            max_turn_radps: 2.0 / 0.34,
            max_turn_accel_radps2: 6.0,
            step_s: 0.01,
        };
        DriveOracle::new(&BodyShape::stadium(0.6, 0.42, 13), limits, 12.0).unwrap()
    }

    /// A shot straight down x = `x` at 4 m/s from y = 4, against a keeper at
    /// (0, 1) with its axis along `heading`.
    fn straight_down(x: f64) -> Shot {
        Shot {
            start: Point2::new(x, 4.0),
            aim_x_m: x,
            speed_mps: 4.0,
        }
    }

    #[test]
    fn abeam_the_body_reaches_less_than_its_circumscribed_disc() {
        // 0.40 m beside the centre, across the axis: inside the disc's 0.30 + 0.11,
        // outside the body's 0.21 + 0.11; the ball passes 0.2 s after the keeper may
        // first move, too soon to turn the long axis across.
        let shot = straight_down(0.40);
        let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, std::f64::consts::FRAC_PI_2);
        let knowledge = 0.75 - 0.2;
        assert_eq!(
            oracle().can_save(
                &ShotQuery::new(&shot, 0.11, 0.0, knowledge),
                keeper.position
            ),
            Some(true)
        );
        assert_eq!(
            scout_drive().can_save(&ShotQuery::new(&shot, 0.11, 0.0, knowledge), keeper),
            Some(false)
        );
        // Given a second more it can turn and step across.
        assert_eq!(
            scout_drive().can_save(&ShotQuery::new(&shot, 0.11, 0.0, knowledge - 1.0), keeper),
            Some(true)
        );
    }

    #[test]
    fn along_the_axis_the_body_reaches_as_far_as_the_disc() {
        // 0.38 m ahead on the driving axis: touched standing still.
        let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0);
        assert_eq!(
            scout_drive().can_save(
                &ShotQuery::new(&straight_down(0.38), 0.11, 0.0, 10.0),
                keeper
            ),
            Some(true)
        );
        assert_eq!(
            scout_drive().can_save(
                &ShotQuery::new(&straight_down(0.45), 0.11, 0.0, 10.0),
                keeper
            ),
            Some(false)
        );
    }

    proptest::proptest! {
        /// A dash along the axis from rest that puts the body's tip on the ball's
        /// path in time is always found: the reach table is never short of the
        /// 1-D profile along the axis.
        #[test]
        fn finds_every_dash_along_the_axis(
            x in 0.5f64..2.5, heading_sign in proptest::bool::ANY, knowledge in 0.0f64..0.8,
            speed in 2.0f64..8.0,
        ) {
            let shot = Shot { start: Point2::new(x, 4.0), aim_x_m: x, speed_mps: speed };
            // The ball passes the keeper's line y = 1 at t = 3 / speed.
            let budget = 3.0 / speed - knowledge;
            proptest::prop_assume!(budget > 0.05);
            // Distance the 1-D profile covers in the budget, less a 1 cm margin.
            let dash = if budget <= 1.0 { 0.5 * budget * budget } else { budget - 0.5 };
            let start_x = x - (0.30 + 0.11) - dash + 0.01;
            let heading = if heading_sign { 0.0 } else { std::f64::consts::PI };
            let keeper = Pose2::<Goal>::from_xy_heading(start_x, 1.0, heading);
            proptest::prop_assert_eq!(
                scout_drive().can_save(&ShotQuery::new(&shot, 0.11, 0.0, knowledge), keeper),
                Some(true)
            );
        }
    }

    fn scout_plant() -> sim::PlantModel {
        sim::PlantModel::scout(sim::ScoutDynamics::default()).unwrap()
    }

    #[test]
    fn a_body_moving_on_reaches_what_one_at_rest_cannot_and_one_moving_away_does_not() {
        // Down x = 0.9 at 4 m/s from y = 4: past the keeper's line y = 1 at
        // 0.75 s, known at 0.55 s. Standing at (0, 1), axis along x, the tip
        // and ball reach 0.41 m: 0.49 m to go in 0.2 s from rest is too far;
        // moving along the axis at 1 m/s it brakes 0.4 m on and still has
        // 0.45 m/s. Moving away it is only farther.
        let shot = straight_down(0.9);
        let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0);
        let q = ShotQuery::new(&shot, 0.11, 0.0, 0.55);
        let moving = |u| BodyStart::braking(keeper, Twist::new(u, 0.0), scout_plant(), 0.01, 0.55);
        let drive = scout_drive();
        assert_eq!(drive.can_save(&q, keeper), Some(false));
        assert_eq!(
            drive.can_save_from(&q, &BodyStart::at_rest(keeper)),
            Some(false)
        );
        assert_eq!(drive.can_save_from(&q, &moving(1.0)), Some(true));
        assert_eq!(drive.can_save_from(&q, &moving(-1.0)), Some(false));
        assert_eq!(oracle().can_save_from(&q, &moving(1.0)), Some(true));
        assert_eq!(oracle().can_save_from(&q, &moving(-1.0)), Some(false));
    }

    proptest::proptest! {
        /// The head start holds on the plant itself: from any speeds, any
        /// commands move the Scout's body no farther in any of the table's
        /// directions than its reach row at the time since the start plus
        /// the head start (the body's outline included).
        #[test]
        fn a_moving_start_stays_within_the_head_started_reach(
            u0 in -1.0f64..1.0, w0 in -5.0f64..5.0,
            commands in proptest::collection::vec((-2.0f64..2.0, -8.0f64..8.0), 1..40),
        ) {
            let drive = scout_drive();
            let body = BodyShape::stadium(0.6, 0.42, 13);
            let twist = Twist::new(u0, w0);
            let mut plant = sim::KeeperPlant::at_rest(Pose2::default(), scout_plant());
            plant.twist = twist;
            let head = head_start_s(twist, 1.0, 6.0, 0.01);
            let mut steps = 0usize;
            for (u, w) in commands {
                // Each command held for 0.1 s, as a 10 Hz control would.
                for _ in 0..10 {
                    plant.step(Twist::new(u, w), 0.01);
                    steps += 1;
                }
                let tau = steps as f64 * 0.01 + head;
                let k = (tau / TABLE_STEP_S - 1e-9).ceil() as usize;
                if k >= drive.widest.len() {
                    break;
                }
                let (p, h) = (plant.pose.position, plant.pose.heading());
                for (j, &(c, s)) in drive.directions.iter().enumerate() {
                    let tip = body.vertices_m.iter().map(|&[x, y]| {
                        let (vx, vy) = (x * h.cos() - y * h.sin(), x * h.sin() + y * h.cos());
                        (p.x + vx) * c + (p.y + vy) * s
                    }).fold(f64::NEG_INFINITY, f64::max);
                    proptest::prop_assert!(
                        tip <= drive.reach[k * DIRECTIONS + j] + 1e-9,
                        "direction {j} after {steps} steps: {tip} > {}",
                        drive.reach[k * DIRECTIONS + j]
                    );
                }
            }
        }
    }

    #[test]
    fn bad_limits_are_named() {
        let limits = DriveLimits {
            max_speed_mps: 1.0,
            max_accel_mps2: f64::NAN,
            max_turn_radps: 6.0,
            max_turn_accel_radps2: 6.0,
            step_s: 0.01,
        };
        let err = DriveOracle::new(&BodyShape::scout(), limits, 12.0).unwrap_err();
        assert!(err.to_string().contains("oracle.max_accel_mps2"), "{err}");
    }
}
