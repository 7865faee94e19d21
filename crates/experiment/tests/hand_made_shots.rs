//! Shots with known answers, run through the simulator's physics (`ShotRun`)
//! with test keepers that see the true state.

use control::{PostureLaw, PostureLawConfig};
use experiment::{OracleKeeper, ShotQuery};
use field::{Goal, Point2, Pose2};
use kinematics::Twist;
use proptest::prelude::*;
use sim::{
    BallModel, BodyShape, ContactConfig, ContactModel, Outcome, PlantModel, ScoutDynamics, Sensing,
    Shot, ShotResult, ShotRun, SimSetup,
};

/// `shot` from `keeper` to its end, `command` (given the body's true pose)
/// held from one control cycle of the perfect sensor to the next.
fn play(
    s: &SimSetup,
    shot: &Shot,
    keeper: Pose2<Goal>,
    mut command: impl FnMut(Pose2<Goal>) -> Twist,
) -> ShotResult {
    let mut run = ShotRun::new(s, shot, keeper, 1);
    let mut twist = Twist::ZERO;
    loop {
        if run.poll(s).is_some() {
            twist = command(run.plant().pose);
        }
        if let Some(result) = run.step(s, twist) {
            return result;
        }
    }
}

/// A keeper that never moves.
fn statue(_: Pose2<Goal>) -> Twist {
    Twist::ZERO
}

/// A straight shot from `start` to `aim_x` on the goal line at `speed` against a
/// keeper standing still at `keeper`.
fn at_statue(
    s: &SimSetup,
    start: (f64, f64),
    aim_x: f64,
    speed: f64,
    keeper: Pose2<Goal>,
) -> sim::ShotResult {
    let shot = Shot {
        start: Point2::new(start.0, start.1),
        aim_x_m: aim_x,
        speed_mps: speed,
    };
    play(s, &shot, keeper, statue)
}

fn setup(dt_s: f64, plant: PlantModel) -> SimSetup {
    SimSetup {
        ball: BallModel {
            half_width_m: 2.5,
            length_m: 10.0,
            radius_m: 0.11,
            friction_mps2: 0.0,
        },
        plant,
        contact: ContactModel::new(&BodyShape::scout(), 0.11).unwrap(),
        response: ContactConfig::default(),
        sensing: Sensing::Perfect {
            control_rate_hz: 100.0,
        },
        half_mouth_m: 1.0,
        dt_s,
        max_time_s: 10.0,
    }
}

#[test]
fn ball_at_a_standing_keeper_is_saved() {
    let s = setup(0.01, PlantModel::Kinematic);
    let r = at_statue(
        &s,
        (0.0, 4.0),
        0.0,
        4.0,
        Pose2::from_xy_heading(0.0, 1.0, 0.0),
    );
    assert_eq!(r.outcome, Outcome::Save);
    // The body's edge is 0.205 m in front of its centre: the ball's centre stops at
    // y = 1.315 and touches at y = 1.205, after 0.671 s. It bounces back at half
    // its speed (restitution 0.5) and is cleared 3 m from the goal centre, after
    // (3 − 1.315) / 2 s more.
    let c = r.contact.unwrap();
    assert!((c.y - 1.205).abs() < 0.01, "{c:?}");
    let cleared = (4.0 - 1.315) / 4.0 + (3.0 - 1.315) / 2.0;
    assert!((r.time_s - cleared).abs() < 0.02, "{}", r.time_s);
}

#[test]
fn a_graze_that_still_rolls_in_is_a_goal() {
    let s = setup(0.01, PlantModel::Kinematic);
    // The ball's edge catches the end of the stadium (cap centre at x = 0.09, radius
    // 0.21): deflected to about (1.4, −3.6) m/s it still crosses at x ≈ 0.8.
    let shot = Shot {
        start: Point2::new(0.40, 4.0),
        aim_x_m: 0.40,
        speed_mps: 4.0,
    };
    let keeper = Pose2::from_xy_heading(0.0, 1.0, 0.0);
    let r = play(&s, &shot, keeper, statue);
    assert_eq!(r.outcome, Outcome::Goal, "{r:?}");
    assert!(r.contact.is_some(), "the keeper touched it");
    let x = r.crossing_x_m.unwrap();
    assert!((0.6..0.95).contains(&x), "crossed at {x}");
    // With a perfectly dead bumper (restitution 0) the ball keeps more of its
    // course: it still goes in.
    let dead = SimSetup {
        response: ContactConfig {
            keeper_restitution: 0.0,
            ..ContactConfig::default()
        },
        ..setup(0.01, PlantModel::Kinematic)
    };
    assert_eq!(play(&dead, &shot, keeper, statue).outcome, Outcome::Goal);
}

#[test]
fn a_ball_on_the_post_bounces_out_and_is_not_a_goal() {
    let s = setup(0.01, PlantModel::Kinematic);
    // Straight at the post's centre (x = 1.05).
    let r = at_statue(
        &s,
        (1.05, 2.0),
        1.05,
        4.0,
        Pose2::from_xy_heading(-0.8, 0.3, 0.0),
    );
    assert_eq!(r.outcome, Outcome::Wide, "{r:?}");
    assert_eq!(r.crossing_x_m, None, "it never crossed the line");
}

#[test]
fn the_body_is_stopped_by_the_goal_line_and_its_bumpers_feel_it() {
    let s = setup(0.01, PlantModel::Kinematic);
    let setup_keeper = Pose2::from_xy_heading(0.0, 0.5, -std::f64::consts::FRAC_PI_2);
    let mut run = ShotRun::placed_ball(&s, Point2::new(0.0, 5.0), setup_keeper, 1);
    let mut bumped = 0;
    for _ in 0..100 {
        run.step(&s, Twist::new(1.0, 0.0));
        if let Some(p) = run.bump() {
            bumped += 1;
            assert!(p.y.abs() < 1e-9, "{p:?}");
        }
    }
    // Front 0.30 m ahead of the centre: it stops with the centre at y = 0.30.
    assert!(
        (run.plant().pose.position.y - 0.30).abs() < 1e-6,
        "{:?}",
        run.plant().pose
    );
    assert!(bumped > 50, "{bumped}");
}

#[test]
fn far_post_with_keeper_at_the_other_post_is_a_goal_and_wide_is_wide() {
    let s = setup(0.01, PlantModel::Kinematic);
    let r = at_statue(
        &s,
        (1.0, 2.0),
        0.85,
        4.0,
        Pose2::from_xy_heading(-0.8, 0.3, 0.0),
    );
    assert_eq!(r.outcome, Outcome::Goal);
    assert!((r.crossing_x_m.unwrap() - 0.85).abs() < 1e-9);
    let keeper = Pose2::from_xy_heading(-0.8, 0.3, 0.0);
    let wide = at_statue(&s, (1.0, 2.0), 1.5, 4.0, keeper);
    assert_eq!(wide.outcome, Outcome::Wide);
}

#[test]
fn no_tunnelling_at_ten_metres_per_second_with_a_coarse_step() {
    // 10 m/s, 0.1 s step: the ball moves 1 m per step, the body is 0.41 m across.
    let s = setup(0.1, PlantModel::Kinematic);
    for offset in [-0.25, -0.1, 0.0, 0.1, 0.25] {
        let r = at_statue(
            &s,
            (offset, 6.0),
            offset,
            10.0,
            Pose2::from_xy_heading(0.0, 1.0, 0.0),
        );
        assert_eq!(r.outcome, Outcome::Save, "offset {offset}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The oracle finds every save a straight dash achieves: put the keeper where a
    /// dash of reach-time ≤ the ball's arrival reaches a point of the path.
    #[test]
    fn oracle_finds_every_straight_dash(
        sx in -2.5f64..2.5, sy in 2.0f64..8.0, aim in -0.8f64..0.8, speed in 2.0f64..6.0,
        frac in 0.2f64..0.95, side in -1.0f64..1.0, slack in 0.0f64..0.9,
    ) {
        let shot = Shot { start: Point2::new(sx, sy), aim_x_m: aim, speed_mps: speed };
        let total = (Point2::new(aim, 0.0) - shot.start).norm();
        let t_meet = frac * total / speed;
        let meet = shot.start + shot.velocity() * t_meet;
        // A dash distance the oracle covers in (1 − slack)·t_meet, beyond touching range.
        let oracle = OracleKeeper { radius_m: 0.30, max_speed_mps: 1.0, max_accel_mps2: 1.0 };
        let budget = (1.0 - slack) * t_meet;
        let dist = if budget <= 1.0 { 0.5 * budget * budget } else { budget - 0.5 };
        let normal = field::Vector2::<Goal>::new(-shot.velocity().y, shot.velocity().x) * (side.signum() / speed);
        let start = meet + normal * (dist + 0.41);
        prop_assert_eq!(oracle.can_save(&ShotQuery::new(&shot, 0.11, 0.0, 0.0), start), Some(true));
    }
}

/// The oracle bounds the Scout: whenever a (test) keeper on the Scout plant with full
/// knowledge saves a shot, the oracle says the shot was savable. 300 seeded shots;
/// the test keeper must save a fair share, or the check would prove nothing.
#[test]
fn oracle_never_misses_a_save_the_scout_makes() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let s = setup(0.01, PlantModel::scout(ScoutDynamics::default()).unwrap());
    let oracle = OracleKeeper {
        radius_m: 0.30,
        max_speed_mps: 1.0,
        max_accel_mps2: 1.0,
    };
    let mut saves = 0;
    for _ in 0..300 {
        let shot = Shot {
            start: Point2::new(rng.random_range(-2.5..2.5), rng.random_range(2.0..8.0)),
            aim_x_m: rng.random_range(-0.8..0.8),
            speed_mps: rng.random_range(2.0..4.0),
        };
        let start = Pose2::<Goal>::from_xy_heading(
            rng.random_range(-1.0..1.0),
            rng.random_range(0.3..1.5),
            rng.random_range(-3.1..3.1),
        );
        // Nearest point of the ball's path to the keeper's start.
        let v = shot.velocity() * (1.0 / shot.speed_mps);
        let p = shot.start + v * (start.position - shot.start).dot(v).max(0.0);
        let target = Pose2::new(p, v.angle() + std::f64::consts::FRAC_PI_2);
        // A test-only keeper that knows the shot and drives (posture law) to the
        // point of the ball's path nearest to its start.
        let law = PostureLaw::new(PostureLawConfig::default()).unwrap();
        let dash = |pose| law.command(pose, target, 1.0).unwrap_or(Twist::ZERO);
        if play(&s, &shot, start, dash).outcome == Outcome::Save {
            saves += 1;
            assert_eq!(
                oracle.can_save(&ShotQuery::new(&shot, 0.11, 0.0, 0.0), start.position),
                Some(true),
                "{shot:?} from {start:?}"
            );
        }
    }
    assert!(
        saves >= 30,
        "only {saves} saves: the bound was barely exercised"
    );
}
