//! The drive-limited oracle bounds the Scout plant: whatever a keeper on it
//! commands, every save it makes the oracle calls savable. Three families of
//! test keepers, all knowing the shot from the kick, on seeded shots and starts;
//! each family must save a fair share, or the check would prove nothing.

use std::f64::consts::PI;

use experiment::{DriveLimits, DriveOracle, ShotQuery};
use field::{Goal, Point2, Pose2, angle_difference};
use kinematics::Twist;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{
    BallModel, BodyShape, Brain, ContactConfig, ContactModel, Observation, Outcome, PlantModel,
    ScoutDynamics, Sensing, Shot, SimSetup, simulate_shot,
};

const BALL_RADIUS_M: f64 = 0.11;

fn body() -> BodyShape {
    BodyShape::stadium(0.6, 0.42, 13)
}

fn setup(friction_mps2: f64, rate_hz: f64) -> SimSetup {
    SimSetup {
        ball: BallModel {
            half_width_m: 4.0,
            length_m: 12.0,
            radius_m: BALL_RADIUS_M,
            friction_mps2,
        },
        plant: PlantModel::scout(ScoutDynamics::default()).unwrap(),
        contact: ContactModel::new(&body(), BALL_RADIUS_M).unwrap(),
        response: ContactConfig::default(),
        sensing: Sensing::Perfect {
            control_rate_hz: rate_hz,
        },
        half_mouth_m: 1.0,
        dt_s: 0.01,
        max_time_s: 10.0,
    }
}

fn oracle() -> DriveOracle {
    DriveOracle::new(
        &body(),
        DriveLimits::scout(&ScoutDynamics::default(), 0.01),
        12.0,
    )
    .unwrap()
}

/// Drives along its axis (no turn) to where the ball's path crosses it, as
/// fast as it can still stop there.
struct AxisDash {
    shot: Shot,
}

impl Brain for AxisDash {
    fn cycle(&mut self, o: &Observation) -> Twist {
        let k = o.keeper_pose;
        let axis = field::Vector2::<Goal>::from_angle(k.heading());
        let v = self.shot.velocity();
        // Solve start + v t = k + axis s for s.
        let det = axis.x * (-v.y) - axis.y * (-v.x);
        if det.abs() < 1e-9 {
            return Twist::ZERO;
        }
        let d = self.shot.start - k.position;
        let s = (d.x * (-v.y) - d.y * (-v.x)) / det;
        let stop = (2.0 * s.abs()).sqrt().min(1.0);
        Twist::new(stop.copysign(s), 0.0)
    }
}

/// Turns towards a chosen heading, then dashes at full speed (forwards or back).
struct TurnDash {
    heading: f64,
    reverse: bool,
}

impl Brain for TurnDash {
    fn cycle(&mut self, o: &Observation) -> Twist {
        let e = angle_difference(self.heading, o.keeper_pose.heading());
        if e.abs() > 0.05 {
            Twist::new(0.0, (3.0 * e).clamp(-6.0, 6.0))
        } else {
            Twist::new(if self.reverse { -1.0 } else { 1.0 }, 3.0 * e)
        }
    }
}

/// Random bang-bang set-points, one pair per cycle.
struct Random {
    rng: ChaCha8Rng,
}

impl Brain for Random {
    fn cycle(&mut self, _: &Observation) -> Twist {
        let pick = |r: &mut ChaCha8Rng, m: f64| [-m, 0.0, m][r.random_range(0..3usize)];
        Twist::new(pick(&mut self.rng, 1.0), pick(&mut self.rng, 6.0))
    }
}

fn random_case(rng: &mut ChaCha8Rng) -> (Shot, Pose2<Goal>) {
    let shot = Shot {
        start: Point2::new(rng.random_range(-2.5..2.5), rng.random_range(2.0..6.0)),
        aim_x_m: rng.random_range(-0.9..0.9),
        speed_mps: rng.random_range(1.5..5.0),
    };
    // Start near the path so that the keepers get saves to check.
    let t = rng.random_range(0.3..0.9);
    let on_path = shot.start + (Point2::new(shot.aim_x_m, 0.0) - shot.start) * t;
    let keeper = Pose2::from_xy_heading(
        on_path.x + rng.random_range(-1.0..1.0),
        (on_path.y + rng.random_range(-0.5..0.5)).max(0.35),
        rng.random_range(-PI..PI),
    );
    (shot, keeper)
}

fn check(family: &str, make: impl Fn(&Shot, &mut ChaCha8Rng) -> Box<dyn Brain>) {
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let oracle = oracle();
    let (mut saves, mut tight) = (0, 0);
    for i in 0..400 {
        let friction = if i % 2 == 0 { 0.0 } else { 0.3 };
        let rate = [5.0, 10.0, 30.0][i % 3];
        let s = setup(friction, rate);
        let (shot, keeper) = random_case(&mut rng);
        let mut brain = make(&shot, &mut rng);
        let result = simulate_shot(&s, brain.as_mut(), &shot, keeper, i as u64);
        let verdict = oracle.can_save(&ShotQuery::new(&shot, BALL_RADIUS_M, friction, 0.0), keeper);
        if verdict.is_none() {
            // Friction stops it before the line: no threat, nothing to bound.
            continue;
        }
        if result.outcome == Outcome::Save {
            saves += 1;
            assert_eq!(verdict, Some(true), "{family}: {shot:?} from {keeper:?}");
        } else if verdict == Some(false) {
            tight += 1;
        }
    }
    assert!(saves >= 40, "{family}: only {saves} saves checked");
    // The bound must also say no to something, or it proves nothing either.
    assert!(tight >= 40, "{family}: only {tight} shots called unsavable");
}

#[test]
fn every_axis_dash_save_is_called_savable() {
    check("axis dash", |shot, _| Box::new(AxisDash { shot: *shot }));
}

#[test]
fn every_turn_then_dash_save_is_called_savable() {
    check("turn then dash", |_, rng| {
        Box::new(TurnDash {
            heading: rng.random_range(-PI..PI),
            reverse: rng.random_bool(0.5),
        })
    });
}

#[test]
fn every_random_bang_bang_save_is_called_savable() {
    check("random", |_, rng| {
        Box::new(Random {
            rng: ChaCha8Rng::seed_from_u64(rng.random()),
        })
    });
}

/// Turns as fast as the drive allows (braking in time), then dashes.
struct FastTurnDash {
    heading: f64,
}

impl Brain for FastTurnDash {
    fn cycle(&mut self, o: &Observation) -> Twist {
        let e = angle_difference(self.heading, o.keeper_pose.heading());
        let brake = (2.0 * 6.0 * (e.abs() - 0.02).max(0.0)).sqrt();
        let w = brake.min(6.0).copysign(e);
        if e.abs() > 0.15 {
            Twist::new(0.0, w)
        } else {
            Twist::new(1.0, w)
        }
    }
}

/// At the edge: a point 0.3 m across the driving axis beyond the body's side
/// (it must turn, then dash). Among balls arriving there ever later, the first
/// the keeper saves is called savable (sound where the turn matters), and the
/// first 0.3 s of arrivals are not. The bound is loose here: it calls a ball
/// arriving at 0.65 s savable, this turn-then-dash saves from 1.75 s (the bound
/// lets the centre run at full speed while the heading turns at full rate, and
/// the ball may also be met lower down, backing towards the goal).
#[test]
fn across_the_axis_the_bound_is_sound() {
    let s = setup(0.0, 50.0);
    let oracle = oracle();
    let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, PI / 2.0);
    let shot_arriving = |t: f64| Shot {
        start: Point2::new(0.62, 1.0 + 2.0 * t),
        aim_x_m: 0.62,
        speed_mps: 2.0,
    };
    let times = || (4..120).map(|k| f64::from(k) * 0.025);
    let first_save = times()
        .find(|&t| {
            let mut brain = FastTurnDash { heading: 0.0 };
            simulate_shot(&s, &mut brain, &shot_arriving(t), keeper, 1).outcome == Outcome::Save
        })
        .expect("the keeper saves a late enough ball");
    let first_savable = times()
        .find(|&t| {
            oracle.can_save(
                &ShotQuery::new(&shot_arriving(t), BALL_RADIUS_M, 0.0, 0.0),
                keeper,
            ) == Some(true)
        })
        .expect("the bound calls some ball savable");
    assert!(
        first_savable <= first_save && first_savable >= 0.3,
        "first save {first_save} s, first called savable {first_savable} s"
    );
}
