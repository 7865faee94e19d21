//! One shot stepped at a time ([`ShotRun`]): the physics every driver of shots
//! builds on (the simulated robot's world, `simrobot::SimWorld`, is the one).

use field::{Field, Goal, Point2, Pose2, Vector2};
use kinematics::{Twist, integrate_exact};
use serde::{Deserialize, Serialize};

use crate::bounce::{post_hit, reflect};
use crate::{
    BallEvent, BallModel, BallState, BodyShape, ContactConfig, ContactModel, KeeperPlant,
    Measurement, PlantModel, Sensing, Sensor, Shot, SimError,
};

/// What a test keeper or the series mode's brain is told at a control cycle
/// ([`simulate_shot`], [`ShotRun::observation`]). The experiments and the
/// simulated game do not use it: they read `simrobot::SimWorld` as the robot
/// reads its devices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Simulated time, s.
    pub time_s: f64,
    /// The ball measurement delivered at this cycle.
    pub ball: Measurement,
    /// The keeper's true pose (odometry is perfect over a single shot).
    pub keeper_pose: Pose2<Goal>,
    /// The keeper's actual twist.
    pub keeper_twist: Twist,
    /// The body touched the ball, a post or the boundary since the last
    /// observation (what the bumpers felt).
    pub bumped: bool,
}

/// A keeper's decisions handed in per control cycle by [`simulate_shot`] (test
/// keepers; `experiment::series`); the simulator has no keeper logic of its own.
pub trait Brain {
    /// One control cycle; the command is held until the next cycle.
    fn cycle(&mut self, observation: &Observation) -> Twist;
}

/// Everything that stays fixed over a set of shots.
#[derive(Debug)]
pub struct SimSetup {
    /// Ball dynamics and field bounds.
    pub ball: BallModel,
    /// Keeper body dynamics.
    pub plant: PlantModel,
    /// Ball–body contact.
    pub contact: ContactModel,
    /// What a contact does (restitution, posts, clearing).
    pub response: ContactConfig,
    /// How the keeper senses the ball.
    pub sensing: Sensing,
    /// Half the goal mouth width, m.
    pub half_mouth_m: f64,
    /// Physics step, s.
    pub dt_s: f64,
    /// A shot still running after this long ends as `Timeout`, s.
    pub max_time_s: f64,
}

/// A shot still running after this long ends as `Timeout`, s.
pub const MAX_SHOT_TIME_S: f64 = 12.0;

impl SimSetup {
    /// The physics of shots on `field` against a keeper with footprint `body`,
    /// moved by `plant` and seeing by `sensing`; the ball rolls with deceleration
    /// `friction_mps2`, the physics steps by `dt_s`, a shot lasts at most
    /// [`MAX_SHOT_TIME_S`]. Every driver of shots builds its physics here.
    ///
    /// # Errors
    /// A non-positive step, a negative or non-finite friction, a body the
    /// contact model cannot use.
    pub fn new(
        field: &Field,
        body: &BodyShape,
        plant: PlantModel,
        sensing: Sensing,
        friction_mps2: f64,
        dt_s: f64,
    ) -> Result<Self, SimError> {
        let fc = field.config();
        let dt_s = bounds::positive("dt_s", dt_s)?;
        let friction_mps2 = bounds::non_negative("friction_mps2", friction_mps2)?;
        Ok(Self {
            ball: BallModel {
                half_width_m: field.half_width_m(),
                length_m: fc.length_m,
                radius_m: fc.ball_radius_m,
                friction_mps2,
            },
            plant,
            contact: ContactModel::new(body, fc.ball_radius_m)?,
            response: ContactConfig::default(),
            sensing,
            half_mouth_m: fc.goal.width_m / 2.0,
            dt_s,
            max_time_s: MAX_SHOT_TIME_S,
        })
    }

    /// The same physics with another contact response.
    ///
    /// # Errors
    /// A restitution outside [0, 1], a bad post radius or clearing distance.
    pub fn with_contact(self, response: ContactConfig) -> Result<Self, SimError> {
        Ok(Self {
            response: response.validate()?,
            ..self
        })
    }
}

/// SplitMix64 of (seed, index): independent, reproducible per-shot streams
/// (frame phase, noise). Every driver of a shot set seeds shot `index` with
/// it, so they all draw the same.
#[must_use]
pub fn shot_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// How a shot ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The ball touched the keeper and the shot did not end in the goal (it
    /// stopped, left the field, was cleared, or crossed the line outside the posts).
    Save,
    /// The ball's centre crossed the goal line between the posts (|x| < w/2),
    /// touched or not.
    Goal,
    /// It crossed the goal line outside the posts, or a post deflected it out of
    /// play, without the keeper touching it.
    Wide,
    /// It stopped rolling on the field (friction) without the keeper touching it.
    Stopped,
    /// Nothing happened within the time limit.
    Timeout,
}

/// The result of one shot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotResult {
    /// How it ended.
    pub outcome: Outcome,
    /// When, s after the kick.
    pub time_s: f64,
    /// Where the ball first touched the keeper, if it did, goal frame.
    pub contact: Option<Point2<Goal>>,
    /// Where the ball's centre crossed the goal line (goals and wides), m.
    pub crossing_x_m: Option<f64>,
}

/// The keeper's start for a shot: on the arc of `radius_m` on the line from the goal
/// centre to the ball, at rest, heading along the arc with the kicker outward
/// (`alpha_star_rad` from the radial direction), as if it had been following the ball.
#[must_use]
pub fn start_on_arc(shot: &Shot, radius_m: f64, alpha_star_rad: f64) -> Pose2<Goal> {
    let bearing = shot.start.y.atan2(shot.start.x);
    Pose2::from_xy_heading(
        radius_m * bearing.cos(),
        radius_m * bearing.sin(),
        bearing + alpha_star_rad,
    )
}

/// Where every shot finds the keeper: on the arc of `radius_m` about the goal
/// centre, heading `alpha_star_rad` off the radial direction ([`start_on_arc`]),
/// but never within `ball_gap_m` of the ball's kick point: a ball lying on or
/// inside the arc has the keeper on its bearing just short of it (a keeper
/// cannot stand on the ball; the sweep's 2 m arc put it there for balls kicked
/// from 2 m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArcStart {
    /// Arc radius, m.
    pub radius_m: f64,
    /// Heading relative to the radial direction, rad.
    pub alpha_star_rad: f64,
    /// The keeper's centre stays this far from the ball's kick point, m (0: on
    /// the arc whatever the ball).
    #[serde(default)]
    pub ball_gap_m: f64,
}

/// The keeper is never started closer to the goal centre than this, m.
const MIN_START_RADIUS_M: f64 = 0.3;

impl ArcStart {
    /// The keeper's start for `shot`.
    #[must_use]
    pub fn for_shot(&self, shot: &Shot) -> Pose2<Goal> {
        let short_of_ball = shot.start.coords().norm() - self.ball_gap_m;
        let radius = self
            .radius_m
            .min(short_of_ball)
            .max(MIN_START_RADIUS_M.min(self.radius_m));
        start_on_arc(shot, radius, self.alpha_star_rad)
    }
}

/// One shot in progress, stepped by its driver (`simrobot::SimWorld`, which
/// both the simulated game and the shot experiments run). It holds the moving
/// state only; every call takes the fixed [`SimSetup`].
///
/// Per physics step the driver calls [`Self::poll`] (a measurement delivered at
/// this step's start, to run a control cycle on) and then [`Self::step`] with the
/// command held over the step.
#[derive(Debug)]
pub struct ShotRun {
    ball: BallState,
    plant: KeeperPlant,
    sensor: Sensor,
    step: usize,
    steps: usize,
    placed_ball: bool,
    /// The first keeper touch.
    touched: Option<Point2<Goal>>,
    /// The keeper or a post has changed the ball's course.
    deflected: bool,
    /// Where the body touched the ball, a post or the boundary in the last step.
    bump: Option<Point2<Goal>>,
    /// A bump since the last observation.
    felt_bump: bool,
}

/// Contacts resolved within one physics step at most (more: the rest of the step
/// runs without contact; only a ball wedged against a moving body gets there).
const MAX_CONTACTS_PER_STEP: usize = 8;
/// A bounced ball is set this far off the surface so the next cast starts apart, m.
const SEPARATION_M: f64 = 1e-6;

/// What ends a step's ball flight.
enum BallEnd {
    Crossed(f64),
    Stopped,
    LeftField,
    Cleared,
}

impl ShotRun {
    /// `shot` starting now, the keeper at rest at `keeper_start`, frame phase and
    /// noise from `seed`.
    #[must_use]
    pub fn new(setup: &SimSetup, shot: &Shot, keeper_start: Pose2<Goal>, seed: u64) -> Self {
        Self {
            ball: BallState {
                position: shot.start,
                velocity: shot.velocity(),
            },
            plant: KeeperPlant::at_rest(keeper_start, setup.plant),
            sensor: Sensor::new(setup.sensing, seed).with_ball_radius(setup.ball.radius_m),
            step: 0,
            steps: (setup.max_time_s / setup.dt_s).ceil() as usize,
            placed_ball: false,
            touched: None,
            deflected: false,
            bump: None,
            felt_bump: false,
        }
    }

    /// A ball lying still at `ball` and no time limit: the keeper moves, is
    /// seen and sees, but the run never ends (for tests of the keeper alone).
    #[must_use]
    pub fn placed_ball(
        setup: &SimSetup,
        ball: Point2<Goal>,
        keeper_start: Pose2<Goal>,
        seed: u64,
    ) -> Self {
        Self {
            ball: BallState {
                position: ball,
                velocity: Vector2::zeros(),
            },
            plant: KeeperPlant::at_rest(keeper_start, setup.plant),
            sensor: Sensor::new(setup.sensing, seed).with_ball_radius(setup.ball.radius_m),
            step: 0,
            steps: usize::MAX,
            placed_ball: true,
            touched: None,
            deflected: false,
            bump: None,
            felt_bump: false,
        }
    }

    /// Time since the shot started, s.
    #[must_use]
    pub fn time_s(&self, setup: &SimSetup) -> f64 {
        self.step as f64 * setup.dt_s
    }

    /// Physics steps done so far.
    #[must_use]
    pub const fn steps_done(&self) -> usize {
        self.step
    }

    /// The ball.
    #[must_use]
    pub const fn ball(&self) -> &BallState {
        &self.ball
    }

    /// The keeper's body.
    #[must_use]
    pub const fn plant(&self) -> &KeeperPlant {
        &self.plant
    }

    /// Moves the keeper's body to `pose` with its wheels turning on as they
    /// did (a push, a slip, a robot carried): the motion no wheel made.
    pub const fn move_keeper(&mut self, pose: Pose2<Goal>) {
        self.plant.pose = pose;
    }

    /// Puts the ball of a placed-ball run (`Self::placed_ball`) at `position`,
    /// moving at `velocity`: a ball its driver brings back into play between
    /// shots (a shot's ball moves by its own physics; this does nothing there).
    pub fn carry_ball(&mut self, position: Point2<Goal>, velocity: Vector2<Goal>) {
        if self.placed_ball {
            self.ball = BallState { position, velocity };
        }
    }

    /// The keeper's body moving on at `twist` (its actual speeds, as a body
    /// carried on from an earlier run moves), instead of at rest.
    #[must_use]
    pub fn with_keeper_twist(mut self, twist: Twist) -> Self {
        self.plant.twist = if twist.validate().is_ok() {
            twist
        } else {
            Twist::ZERO
        };
        self
    }

    /// Moves the keeper to `pose` at rest (a robot lifted and put down elsewhere).
    pub fn teleport_keeper(&mut self, pose: Pose2<Goal>, setup: &SimSetup) {
        self.plant = KeeperPlant::at_rest(pose, setup.plant);
    }

    /// The measurement delivered at the start of the current step, if any. Call
    /// once per step, before [`Self::step`].
    pub fn poll(&mut self, setup: &SimSetup) -> Option<Measurement> {
        let t = self.time_s(setup);
        self.sensor
            .poll(t, self.ball.position, self.ball.velocity, self.plant.pose)
    }

    /// What the keeper is told with measurement `m` (clears the bump latch).
    pub fn observation(&mut self, setup: &SimSetup, m: Measurement) -> Observation {
        let bumped = std::mem::take(&mut self.felt_bump);
        Observation {
            bumped,
            time_s: self.time_s(setup),
            ball: m,
            keeper_pose: self.plant.pose,
            keeper_twist: self.plant.twist,
        }
    }

    /// Where the keeper's body touched the ball, a post or the field boundary in
    /// the last step (goal frame): what its bumpers feel.
    #[must_use]
    pub const fn bump(&self) -> Option<Point2<Goal>> {
        self.bump
    }

    /// One physics step with `command` held: the keeper moves (stopped by posts
    /// and the boundary), the ball rolls and bounces off the body and the posts.
    /// Returns the result when the shot ends.
    pub fn step(&mut self, setup: &SimSetup, command: Twist) -> Option<ShotResult> {
        let t = self.time_s(setup);
        self.step = self.step.saturating_add(1);
        let pose_before = self.plant.pose;
        let moved = self.plant.step(command, setup.dt_s);
        self.bump = self.stop_at_obstacles(setup);
        self.felt_bump |= self.bump.is_some();
        if self.placed_ball {
            return None;
        }
        let mut elapsed = 0.0;
        let mut contacts = 0;
        let end = loop {
            let left = setup.dt_s - elapsed;
            let mut rolled = self.ball;
            let event = if self.deflected {
                setup.ball.advance_open(&mut rolled, left)
            } else {
                setup.ball.advance(&mut rolled, left)
            };
            let event_s = match event {
                Some(
                    BallEvent::CrossedGoalLine { after_s, .. } | BallEvent::LeftField { after_s },
                ) => after_s,
                Some(BallEvent::Stopped) | None => left,
            };
            let hit = if contacts < MAX_CONTACTS_PER_STEP {
                self.first_hit(setup, pose_before, moved, elapsed, left)
                    .filter(|h| h.after_s() <= event_s)
            } else {
                None
            };
            let Some(hit) = hit else {
                self.ball = rolled;
                break match event {
                    Some(BallEvent::CrossedGoalLine { x_m, after_s }) => {
                        Some((BallEnd::Crossed(x_m), elapsed + after_s))
                    }
                    Some(BallEvent::LeftField { after_s }) => {
                        Some((BallEnd::LeftField, elapsed + after_s))
                    }
                    Some(BallEvent::Stopped) => Some((BallEnd::Stopped, setup.dt_s)),
                    None => None,
                };
            };
            contacts += 1;
            let dt = hit.after_s();
            // No event can come before the hit (it was filtered on the event time).
            let _ = setup.ball.advance(&mut self.ball, dt);
            elapsed += dt;
            self.deflected = true;
            let (normal, surface, restitution) = match hit {
                Hit::Keeper(c) => {
                    let keeper = integrate_exact(pose_before, moved, elapsed);
                    let r = c.point - keeper.position;
                    let w = moved.angular_radps;
                    let surface = Vector2::from_angle(keeper.heading()) * moved.linear_mps
                        + Vector2::new(-w * r.y, w * r.x);
                    self.touched.get_or_insert(c.point);
                    self.bump = Some(c.point);
                    (c.normal, surface, setup.response.keeper_restitution)
                }
                Hit::Post(_, centre) => {
                    let d = self.ball.position - centre;
                    let n = d * (1.0 / d.norm().max(1e-12));
                    (n, Vector2::zeros(), setup.response.post_restitution)
                }
            };
            self.felt_bump |= self.bump.is_some();
            self.ball.velocity = reflect(self.ball.velocity, surface, normal, restitution);
            self.ball.position = self.ball.position + normal * SEPARATION_M;
        };
        let end = end.or_else(|| {
            (self.deflected
                && self.ball.velocity.y > 0.0
                && self.ball.position.coords().norm() > setup.response.clear_distance_m)
                .then_some((BallEnd::Cleared, setup.dt_s))
        });
        if let Some((end, after_s)) = end {
            return Some(self.result(setup, end, t + after_s));
        }
        (self.step >= self.steps).then(|| ShotResult {
            outcome: if self.touched.is_some() {
                Outcome::Save
            } else {
                Outcome::Timeout
            },
            time_s: setup.max_time_s,
            contact: self.touched,
            crossing_x_m: None,
        })
    }

    /// The first ball contact with the body or a post within `left_s` from
    /// `elapsed_s` into the step.
    fn first_hit(
        &self,
        setup: &SimSetup,
        pose_before: Pose2<Goal>,
        moved: Twist,
        elapsed_s: f64,
        left_s: f64,
    ) -> Option<Hit> {
        let keeper = integrate_exact(pose_before, moved, elapsed_s);
        let body = setup
            .contact
            .first_contact(
                self.ball.position,
                self.ball.velocity,
                keeper,
                Vector2::from_angle(keeper.heading()) * moved.linear_mps,
                moved.angular_radps,
                left_s,
            )
            .map(Hit::Keeper);
        let r = setup.response;
        let post = r
            .posts(setup.half_mouth_m)
            .into_iter()
            .filter_map(|c| {
                post_hit(&self.ball, setup.ball.radius_m, c, r.post_radius_m, left_s)
                    .map(|t| Hit::Post(t, c))
            })
            .min_by(|a, b| a.after_s().total_cmp(&b.after_s()));
        match (body, post) {
            (Some(b), Some(p)) => Some(if p.after_s() < b.after_s() { p } else { b }),
            (b, p) => b.or(p),
        }
    }

    /// A body overlapping a post or the field boundary is pushed back out and
    /// stopped (a bump); returns where it touched.
    fn stop_at_obstacles(&mut self, setup: &SimSetup) -> Option<Point2<Goal>> {
        let pose = self.plant.pose;
        let mut push = Vector2::<Goal>::zeros();
        let mut at = None;
        let r = setup.response;
        for c in r.posts(setup.half_mouth_m) {
            if let Some((p, n, depth)) = setup.contact.overlap_disc(pose, c, r.post_radius_m) {
                push = push + n * depth;
                at = Some(p);
            }
        }
        let (hw, len) = (setup.ball.half_width_m, setup.ball.length_m);
        let reach = setup.contact.body_radius_m();
        let p = pose.position;
        if p.y < reach || p.y > len - reach || p.x.abs() > hw - reach {
            let mut out = [0.0f64; 4];
            let mut touch: [Option<Point2<Goal>>; 4] = [None; 4];
            setup.contact.for_each_vertex(pose, |v| {
                for (k, depth) in [-v.y, v.y - len, v.x - hw, -hw - v.x]
                    .into_iter()
                    .enumerate()
                {
                    if depth > out[k] {
                        out[k] = depth;
                        touch[k] = Some(v);
                    }
                }
            });
            let wall = Vector2::new(out[3] - out[2], out[0] - out[1]);
            push = push + wall;
            // The touching vertex, once pushed back onto the boundary.
            at = touch.into_iter().flatten().last().map(|v| v + wall).or(at);
        }
        if at.is_some() {
            self.plant.pose = Pose2::new(pose.position + push, pose.heading());
            self.plant.twist = Twist::ZERO;
        }
        at
    }

    fn result(&self, setup: &SimSetup, end: BallEnd, time_s: f64) -> ShotResult {
        let touched = self.touched.is_some();
        let (outcome, crossing_x_m) = match end {
            BallEnd::Crossed(x) if x.abs() < setup.half_mouth_m => (Outcome::Goal, Some(x)),
            BallEnd::Crossed(x) => (
                if touched {
                    Outcome::Save
                } else {
                    Outcome::Wide
                },
                Some(x),
            ),
            _ if touched => (Outcome::Save, None),
            BallEnd::Stopped => (Outcome::Stopped, None),
            BallEnd::LeftField | BallEnd::Cleared => (Outcome::Wide, None),
        };
        ShotResult {
            outcome,
            time_s,
            contact: self.touched,
            crossing_x_m,
        }
    }
}

/// A ball contact inside a step.
#[derive(Clone, Copy)]
enum Hit {
    Keeper(crate::Contact),
    Post(f64, Point2<Goal>),
}

impl Hit {
    fn after_s(&self) -> f64 {
        match self {
            Self::Keeper(c) => c.after_s,
            Self::Post(t, _) => *t,
        }
    }
}

/// Simulates `shot` with `brain` deciding, from `keeper_start`, with frame phase and
/// noise drawn from `seed`: a test keeper's driver. Deterministic: the same
/// arguments give the same result.
pub fn simulate_shot(
    setup: &SimSetup,
    brain: &mut dyn Brain,
    shot: &Shot,
    keeper_start: Pose2<Goal>,
    seed: u64,
) -> ShotResult {
    let mut run = ShotRun::new(setup, shot, keeper_start, seed);
    let mut command = Twist::ZERO;
    if run.steps == 0 {
        return ShotResult {
            outcome: Outcome::Timeout,
            time_s: setup.max_time_s,
            contact: None,
            crossing_x_m: None,
        };
    }
    loop {
        if let Some(m) = run.poll(setup) {
            command = brain.cycle(&run.observation(setup, m));
        }
        if let Some(result) = run.step(setup, command) {
            return result;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shot_seeds_differ() {
        assert_ne!(shot_seed(1, 0), shot_seed(1, 1));
        assert_ne!(shot_seed(1, 0), shot_seed(2, 0));
    }
}
