//! `improvements.return_to_arc`: a keeper left off its arc and turned (after a
//! save, in a game) gets back onto it, facing along it, on the Scout plant at
//! 5 Hz, and a keeper waiting for the ball goes to its safe spot; the
//! posture law they replace spins the keeper in place there.
//! `improvements.cover_from_arc`: while a rebound rolls in the danger zone
//! the keeper covers from its arc, not from the defending line.
//! `improvements.return_either_way` and `return_dash_heading_rad`: the
//! return takes the arc's heading the nearer way round, and dashes while it
//! turns.

use behaviour::{Goalkeeper, GoalkeeperConfig, WorldSnapshot};
use field::{Field, Goal, Point2, Pose2, Vector2, angle_difference};
use kinematics::Twist;
use messages::{
    BallDetection, BallEstimate, CycleInput, PoseEstimate, PoseSource, TrackStatus,
    VelocityEstimate,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{BodyShape, PlantModel, ScoutDynamics, Sensing, ShotRun, SimSetup};

/// The Scout plant (its default dynamics) on the default field, stepped every
/// 10 ms, no friction.
fn setup() -> SimSetup {
    SimSetup::new(
        &Field::default(),
        &BodyShape::scout(),
        PlantModel::scout(ScoutDynamics::default()).unwrap(),
        Sensing::Perfect {
            control_rate_hz: 5.0,
        },
        0.0,
        0.01,
    )
    .unwrap()
}

/// Where the keeper (our design, `return_to_arc` as given) stands after
/// `seconds` of a still ball at `ball` (goal frame), starting at rest at
/// `start`, fed the true ball and pose every 0.2 s; and how far it turned in
/// all, rad.
fn after(
    return_to_arc: bool,
    start: Pose2<Goal>,
    ball: Point2<Goal>,
    seconds: f64,
) -> (Pose2<Goal>, f64) {
    after_seen(return_to_arc, start, ball, seconds, f64::INFINITY)
}

/// [`after`], the ball seen only for the first `seen_s` seconds (then the
/// camera shows none: the keeper loses it and waits for it, WAIT4BALL).
fn after_seen(
    return_to_arc: bool,
    start: Pose2<Goal>,
    ball: Point2<Goal>,
    seconds: f64,
    seen_s: f64,
) -> (Pose2<Goal>, f64) {
    after_configured(ours(return_to_arc), start, ball, seconds, seen_s, 0.0)
}

/// Our design with `return_to_arc` as given.
fn ours(return_to_arc: bool) -> GoalkeeperConfig {
    let mut config = GoalkeeperConfig::ours();
    config.improvements.return_to_arc = return_to_arc;
    config
}

/// [`after_seen`] for the keeper `config`, its pose reported with a
/// localizer's jitter: the true position offset by up to `jitter_m` along
/// each axis, uniformly and anew every cycle (seeded), as a vision pose
/// tracker's estimate.
fn after_configured(
    config: GoalkeeperConfig,
    start: Pose2<Goal>,
    ball: Point2<Goal>,
    seconds: f64,
    seen_s: f64,
    jitter_m: f64,
) -> (Pose2<Goal>, f64) {
    let s = setup();
    let mut rng = ChaCha8Rng::seed_from_u64(2003);
    let mut gk = Goalkeeper::new(config).unwrap();
    let to_world = Field::default().goal_to_world();
    let mut run = ShotRun::placed_ball(&s, ball, start, 1);
    let mut twist = Twist::ZERO;
    let mut turned = 0.0;
    let steps = (seconds / s.dt_s).round() as usize;
    for k in 0..steps {
        let now = k as f64 * s.dt_s;
        if k % 20 == 0 {
            let truth = run.plant().pose;
            let mut jitter = || jitter_m * rng.random_range(-1.0..=1.0);
            let reported = Pose2::new(
                truth.position + field::Vector2::new(jitter(), jitter()),
                truth.heading(),
            );
            let out = gk.step(&CycleInput {
                time_s: now,
                ball: (now < seen_s).then(|| BallDetection::at(to_world.point(ball), now)),
                keeper: PoseEstimate {
                    pose: to_world.pose(reported),
                    source: if jitter_m > 0.0 {
                        PoseSource::Tracking
                    } else {
                        PoseSource::Truth
                    },
                    age_s: 0.0,
                    suspect: false,
                },
                keeper_twist: Some(run.plant().twist),
                ..CycleInput::default()
            });
            twist = out.twist;
        }
        let before = run.plant().pose.heading();
        run.step(&s, twist);
        turned += angle_difference(run.plant().pose.heading(), before).abs();
    }
    (run.plant().pose, turned)
}

/// The 1.2 m arc for `ball`: its bearing, the arc point there and the arc's
/// heading (kicker outward).
fn arc_for(ball: Point2<Goal>) -> (f64, Point2<Goal>, f64) {
    let bearing = ball.y.atan2(ball.x);
    let on_arc = Point2::<Goal>::new(1.2 * bearing.cos(), 1.2 * bearing.sin());
    (bearing, on_arc, bearing - std::f64::consts::FRAC_PI_2)
}

/// How far the axis at `heading` is turned from the line at `line`, either
/// way round, rad.
fn axis_error(heading: f64, line: f64) -> f64 {
    let e = angle_difference(heading, line).abs();
    e.min(std::f64::consts::PI - e)
}

/// `pose` is within 0.1 m of the 1.2 m arc's point at `ball`'s bearing and
/// its axis within 0.3 rad of the arc's there (either way round:
/// `return_either_way`), having turned less than 4 rad in all on the way.
fn assert_back_on_arc(pose: Pose2<Goal>, ball: Point2<Goal>, turned: f64) {
    let (_, on_arc, heading) = arc_for(ball);
    let off_m = pose.position.distance(on_arc);
    let heading_error = axis_error(pose.heading(), heading);
    assert!(off_m < 0.1, "{off_m} m from the arc point: {pose:?}");
    assert!(
        heading_error < 0.3,
        "{heading_error} rad off the arc's heading"
    );
    assert!(turned < 4.0, "turned {turned} rad in all");
}

#[test]
fn a_keeper_left_off_its_arc_and_turned_goes_back_and_faces_along_it() {
    // The ball lies at (−1.25, 5): on the 1.2 m arc at its bearing, with the
    // kicker outward, the keeper heads along the arc. It starts 0.5 m outside
    // the arc, 1.2 rad off that heading (as a save leaves it).
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let (bearing, on_arc, heading) = arc_for(ball);
    let start = Pose2::new(
        Point2::new(1.7 * bearing.cos() + 0.1, 1.7 * bearing.sin()),
        heading + 1.2,
    );
    let (back, turned) = after(true, start, ball, 3.0);
    // Turn to face the point, dash, turn back: little more than the two turns.
    assert_back_on_arc(back, ball, turned);
    // The posture-law finish (return_to_arc off) from the same start: after
    // 3 s it is still off (when written: 0.16 m from the point, 1.0 rad off
    // the heading, having turned 5.6 rad to and fro).
    let (posture, spun) = after(false, start, ball, 3.0);
    let posture_heading = angle_difference(posture.heading(), heading).abs();
    assert!(
        posture.position.distance(on_arc) > 0.1 || posture_heading > 0.3,
        "posture finish: {posture:?} after turning {spun} rad"
    );
}

#[test]
fn a_keeper_turned_the_long_way_round_on_its_arc_takes_the_arc_the_other_way() {
    // On its arc point for the ball at (−1.25, 5), turned 2.2 rad from the
    // arc's heading (kicker outward): facing along the arc the other way
    // round is 0.94 rad away. With `return_either_way` it turns that way and
    // stays (the arc law for the kicker on the other side); without it, it
    // turns the long way round, through the heading that faces the shooter.
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let (_, on_arc, heading) = arc_for(ball);
    let start = Pose2::new(on_arc, heading + 2.2);
    let run = |either_way: bool| {
        let mut config = GoalkeeperConfig::ours();
        config.improvements.return_either_way = either_way;
        after_configured(config, start, ball, 3.0, f64::INFINITY, 0.0)
    };
    let (back, turned) = run(true);
    assert!(back.position.distance(on_arc) < 0.1, "{back:?}");
    assert!(axis_error(back.heading(), heading) < 0.1, "{back:?}");
    assert!(turned < 1.3, "turned {turned} rad in all: {back:?}");
    let (long_way, turned) = run(false);
    assert!(
        angle_difference(long_way.heading(), heading).abs() < 0.3,
        "{long_way:?}"
    );
    assert!(turned > 1.8, "turned {turned} rad in all: {long_way:?}");
}

#[test]
fn a_keeper_off_its_arc_dashes_while_it_turns_to_face_its_point() {
    // 0.35 m outside its arc point for the ball at (−1.25, 5), its axis
    // 0.6 rad from the line to the point (as a save leaves it): within
    // `return_dash_heading_rad` (45°) it dashes towards the point's foot on
    // its axis from the first cycle, turning on as it goes; turning first and
    // dashing only within 0.3 rad of facing the point (the return before)
    // gives the turn's time away.
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let (bearing, on_arc, _) = arc_for(ball);
    let out = Vector2::<Goal>::from_angle(bearing);
    let start = Pose2::new(on_arc + out * 0.35, bearing + std::f64::consts::PI + 0.6);
    let run = |dash_heading_rad: f64, seconds: f64| {
        let mut config = GoalkeeperConfig::ours();
        config.improvements.return_dash_heading_rad = dash_heading_rad;
        after_configured(config, start, ball, seconds, f64::INFINITY, 0.0)
    };
    let dash = std::f64::consts::FRAC_PI_4;
    // When written, after 1.2 s: 0.11 m from the point against 0.27 m.
    let (early, _) = run(dash, 1.2);
    let (late, _) = run(0.3, 1.2);
    let (e, l) = (
        early.position.distance(on_arc),
        late.position.distance(on_arc),
    );
    assert!(
        e < 0.15,
        "dashing while it turns: {e} m from the point: {early:?}"
    );
    assert!(l > 0.2, "turning first: {l} m from the point: {late:?}");
    let (back, turned) = run(dash, 3.0);
    assert_back_on_arc(back, ball, turned);
}

#[test]
fn a_keeper_near_its_arc_point_turns_to_the_arc_before_closing_the_last_of_it() {
    // 0.13 m outside its arc point for the ball at (−1.25, 5), facing the
    // point (as a return on its way leaves it), a right angle from the arc's
    // heading: with `return_arc_arrive_m` at 0.15 (the default) it has arrived
    // and turns to the arc's heading at once, dashing to the point's foot on its
    // axis as it turns; at 0.05 (before the option) it first dashes to within 5 cm, and a kick
    // in the meantime finds it turned across the arc.
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let (bearing, on_arc, heading) = arc_for(ball);
    let out = Vector2::<Goal>::from_angle(bearing);
    let start = Pose2::new(on_arc + out * 0.13, bearing + std::f64::consts::PI);
    let run = |arrive_m: f64, seconds: f64| {
        let mut config = GoalkeeperConfig::ours();
        config.improvements.return_arc_arrive_m = arrive_m;
        after_configured(config, start, ball, seconds, f64::INFINITY, 0.0)
    };
    let (wide, _) = run(0.15, 1.4);
    let (narrow, _) = run(0.05, 1.4);
    let (w, n) = (
        axis_error(wide.heading(), heading),
        axis_error(narrow.heading(), heading),
    );
    // When written, after 1.4 s (the ball confirmed after 0.4 s, the
    // dash to the point's foot on the axis under way in both): 0.16 rad off
    // the arc's heading and 0.05 m from the point, against 0.62 rad and 0.01 m.
    assert!(
        w < 0.3,
        "arrived wide: {w} rad off the arc's heading: {wide:?}"
    );
    assert!(n > 0.5, "arrived narrow: {n} rad off: {narrow:?}");
    let off_m = wide.position.distance(on_arc);
    assert!(off_m < 0.1, "{off_m} m from the arc point: {wide:?}");
}

#[test]
fn a_keeper_waiting_for_the_ball_walks_to_its_spot_with_the_narrow_dash_whatever_the_option() {
    // 0.5 m beside the safe spot (0, 0.6), its axis 0.6 rad from facing it,
    // and no ball seen (an occluded kick: WAIT4BALL): within 45° of facing
    // the spot, yet the walk turns on the spot first, as at 0.3 rad — there is
    // no ball to hurry for, and a keeper placed for a ball it cannot see left
    // its place sooner with the wider dash (docs/simulation.md In-game item 9).
    let spot = Point2::<Goal>::new(0.0, 0.6);
    let from = Point2::<Goal>::new(0.5, 0.6);
    let start = Pose2::new(from, (spot - from).angle() + 0.6);
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let run = |dash_heading_rad: f64| {
        let mut config = GoalkeeperConfig::ours();
        config.improvements.return_dash_heading_rad = dash_heading_rad;
        after_configured(config, start, ball, 0.4, 0.0, 0.0)
    };
    let (wide, _) = run(std::f64::consts::FRAC_PI_4);
    let (narrow, _) = run(0.3);
    assert!(
        wide.position.distance(from) < 0.02,
        "it drove off while turned: {wide:?}"
    );
    assert_eq!(wide, narrow);
}

#[test]
fn a_keeper_waiting_for_the_ball_goes_to_its_safe_spot_without_spinning() {
    // Turned 2 rad off the goal line and 0.3 m beside the safe spot (0, 0.6),
    // as a save leaves it, the keeper sees the ball for 0.4 s, then loses it
    // and waits for it (WAIT4BALL): it goes to the safe spot and faces along
    // the goal line (heading 0, the line law's).
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let start = Pose2::from_xy_heading(0.3, 0.5, 2.0);
    let spot = Point2::<Goal>::new(0.0, 0.6);
    let (back, turned) = after_seen(true, start, ball, 4.0, 0.4);
    // Along the line either way round (`return_either_way`).
    let heading_error = axis_error(back.heading(), 0.0);
    assert!(back.position.distance(spot) < 0.05, "{back:?}");
    assert!(heading_error < 0.1, "{heading_error} rad off: {back:?}");
    assert!(turned < 4.5, "turned {turned} rad in all");
    // With the posture law (return_to_arc off) it spins to and fro there
    // (when written: 1.2 rad off the heading after 4 s, having turned 9.4 rad).
    let (posture, spun) = after_seen(false, start, ball, 4.0, 0.4);
    let posture_heading = angle_difference(posture.heading(), 0.0).abs();
    assert!(
        posture_heading > 0.3 && spun > 6.0,
        "posture law: {posture:?} after turning {spun} rad"
    );
}

#[test]
fn a_keeper_waiting_at_its_safe_spot_on_a_jittery_pose_does_not_turn_to_and_fro() {
    // At the safe spot (0, 0.6), facing along the goal line, the keeper loses
    // the ball and waits (WAIT4BALL) while its pose is reported up to 4 cm off
    // along each axis, anew every cycle: a reading beyond the 5 cm arrival
    // distance must not turn it to face the spot (a quarter turn either way
    // from a point a few cm beside it), only one beyond the whole 10 cm band.
    let ball = Point2::<Goal>::new(-1.25, 5.0);
    let start = Pose2::from_xy_heading(0.0, 0.6, 0.0);
    let spot = Point2::<Goal>::new(0.0, 0.6);
    let (back, turned) = after_configured(ours(true), start, ball, 6.0, 0.4, 0.04);
    let heading_error = angle_difference(back.heading(), 0.0).abs();
    assert!(back.position.distance(spot) < 0.1, "{back:?}");
    assert!(heading_error < 0.1, "{heading_error} rad off: {back:?}");
    // When written: not at all, 2 cm from the spot; without the band, where
    // the arrival distance alone decided, 1.6 rad to and fro.
    assert!(turned < 0.5, "turned {turned} rad in all: {back:?}");
}

/// Where the keeper (our design, `cover_from_arc` as given) stands after a
/// shot seen for one cycle and then `seconds` of its rebound, on the Scout
/// plant, starting at rest at `start`; the ball is given to the keeper as a
/// tracked estimate (the tracker is not under test), `ball(t)` its position
/// and velocity (goal frame) `t` s after the first rebound cycle (0.2 s after
/// the shot's), so the last cycle sees `ball(seconds - 0.2)`. And how far it turned.
fn after_rebound(
    cover_from_arc: bool,
    start: Pose2<Goal>,
    shot: (Point2<Goal>, Vector2<Goal>),
    ball: impl Fn(f64) -> (Point2<Goal>, Vector2<Goal>),
    seconds: f64,
) -> (Pose2<Goal>, f64, Vec<messages::Behaviour>) {
    let s = setup();
    let mut config = GoalkeeperConfig::ours();
    config.improvements.cover_from_arc = cover_from_arc;
    let mut gk = Goalkeeper::new(config).unwrap();
    let to_world = Field::default().goal_to_world();
    let mut run = ShotRun::placed_ball(&s, shot.0, start, 1);
    let (mut twist, mut turned, mut behaviours) = (Twist::ZERO, 0.0, Vec::new());
    let steps = ((seconds + 0.2) / s.dt_s).round() as usize;
    for k in 0..steps {
        let now = k as f64 * s.dt_s;
        if k % 20 == 0 {
            let (p, v) = if k == 0 { shot } else { ball(now - 0.2) };
            let out = gk.step_world(&WorldSnapshot {
                time_s: now,
                keeper: PoseEstimate::truth(to_world.pose(run.plant().pose)),
                keeper_twist: Some(run.plant().twist),
                ball: BallEstimate {
                    status: TrackStatus::Tracking,
                    position: to_world.point(p),
                    position_std_m: Some(0.02),
                    velocity: Some(VelocityEstimate {
                        velocity_mps: to_world.vector(v),
                        std_mps: Some(0.05),
                    }),
                    age_s: 0.0,
                    accepted_detection: true,
                },
                ..WorldSnapshot::default()
            });
            twist = out.twist;
            behaviours.push(out.trace.behaviour);
        }
        let before = run.plant().pose.heading();
        run.step(&s, twist);
        turned += angle_difference(run.plant().pose.heading(), before).abs();
    }
    (run.plant().pose, turned, behaviours)
}

#[test]
fn a_keeper_covers_from_its_arc_while_the_rebound_rolls_in_the_danger_zone() {
    // A save leaves the keeper 0.4 m inside its arc, turned 1.2 rad off the
    // arc's heading; the shot (from (−1, 3) at the goal) is seen for one
    // cycle, then the rebound rolls slowly across the danger zone (neither at
    // the goal nor away from it: the keeper stays in InterceptBall).
    let start = Pose2::from_xy_heading(-0.6, 0.5, 1.2);
    let shot = (Point2::<Goal>::new(-1.0, 3.0), Vector2::new(0.3, -2.0));
    let rebound = |t: f64| {
        let v = Vector2::<Goal>::new(-0.15, 0.05);
        (Point2::new(-1.2, 2.0) + v * t, v)
    };
    let (pose, turned, behaviours) = after_rebound(true, start, shot, rebound, 4.0);
    assert!(
        behaviours
            .iter()
            .all(|b| *b == messages::Behaviour::InterceptBall),
        "{behaviours:?}"
    );
    // The arc point for the ball the last cycle saw.
    assert_back_on_arc(pose, rebound(4.0 - 0.2).0, turned);
    // (When written: 4 cm from the arc point, 0.02 rad off, 2.2 rad turned.)
    // Without it, the line law holds the defending line through where the
    // keeper entered InterceptBall (y = 0.5 m), off the arc (when written:
    // 0.56 m inside it, at (−0.35, 0.54), having turned 8.5 rad to and fro).
    let (line, spun, _) = after_rebound(false, start, shot, rebound, 4.0);
    let radial_m = (line.position.coords().norm() - 1.2).abs();
    assert!(
        radial_m > 0.3,
        "line law: {line:?} after turning {spun} rad"
    );
}
