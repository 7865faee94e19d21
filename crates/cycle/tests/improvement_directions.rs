//! Each of the improvement flags, alone on the report's keeper
//! (`Improvements::NONE` plus the flag), moves what it is meant to move the
//! way it is meant to: a test that only saw that a flag changes *something*
//! would pass with a flag that made the keeper worse.

mod common;

use behaviour::{Goalkeeper, GoalkeeperConfig, Improvements};
use field::{Field, Goal, GoalSide, Point2, Pose2, Vector2, World};
use kinematics::Twist;
use messages::{
    BallDetection, BallSource, Behaviour, CycleInput, CycleOutput, PoseEstimate, TeamBall,
};

use common::scenarios::{self, BallPath, NoNoise, Run, Scenario, Visibility};

fn keeper(imp: Improvements) -> Goalkeeper {
    Goalkeeper::new(config(imp)).unwrap()
}

/// `Improvements::NONE` with `set` applied.
fn with(set: impl Fn(&mut Improvements)) -> Improvements {
    let mut i = Improvements::NONE;
    set(&mut i);
    i
}

fn config(imp: Improvements) -> GoalkeeperConfig {
    let mut c = GoalkeeperConfig::ours();
    c.improvements = imp;
    c
}

fn run(imp: Improvements, s: &Scenario) -> Run {
    scenarios::run(config(imp), s, &mut NoNoise)
}

fn to_goal(p: Point2<World>) -> Point2<Goal> {
    Field::default().world_to_goal().point(p)
}

/// The InterceptBall frames of a run.
fn intercepting(r: &Run) -> Vec<&scenarios::RunFrame> {
    r.frames
        .iter()
        .filter(|f| f.output.trace.behaviour == Behaviour::InterceptBall)
        .collect()
}

#[test]
fn defending_line_at_entry_defends_where_the_keeper_stands() {
    let s = scenarios::fast_approach(&Field::default());
    // How far across the goal (goal-frame y) the target is from where the
    // keeper stood when it began to intercept.
    let offset = |imp| {
        let r = run(imp, &s);
        let frames = intercepting(&r);
        let entry_y = to_goal(frames[0].keeper.position).y;
        let target_y = to_goal(frames[0].output.trace.target.unwrap()).y;
        (target_y - entry_y).abs()
    };
    let on = offset(with(|i| i.defending_line_at_entry = true));
    let off = offset(Improvements::NONE);
    assert!(
        on < 0.05,
        "with the flag the line is 5 cm or less from the keeper: {on}"
    );
    assert!(
        off > on + 0.2,
        "without it the fixed line is further: {off} vs {on}"
    );
}

#[test]
fn shortest_path_interception_meets_the_ball_nearer_the_keeper() {
    let s = scenarios::fast_approach(&Field::default());
    let reach = |imp| {
        let r = run(imp, &s);
        let f = intercepting(&r)[0];
        f.output.trace.target.unwrap().distance(f.keeper.position)
    };
    let on = reach(with(|i| i.shortest_path_interception = true));
    let off = reach(Improvements::NONE);
    assert!(
        on < off - 0.05,
        "distance to the target: {on} with, {off} without"
    );
}

/// The part of the goal mouth (radians, as seen from `ball`) that a keeper
/// body of radius `r` at `keeper` leaves open.
fn open_mouth_rad(ball: Point2<World>, keeper: Point2<World>, r: f64) -> f64 {
    let field = Field::default();
    let g = field.goal_centre(GoalSide::Own);
    let half = field.config().goal.width_m / 2.0;
    let angle = |p: Point2<World>| (p - ball).angle();
    let (a, b) = {
        let (p, q) = (
            angle(Point2::new(g.x, g.y - half)),
            angle(Point2::new(g.x, g.y + half)),
        );
        (p.min(q), p.max(q))
    };
    let d = keeper.distance(ball);
    let c = angle(keeper);
    let w = (r / d).clamp(-1.0, 1.0).asin();
    let (lo, hi) = ((c - w).max(a), (c + w).min(b));
    (b - a) - (hi - lo).max(0.0)
}

#[test]
fn coverage_positioning_leaves_less_of_the_mouth_open() {
    let field = Field::default();
    let ball = Point2::new(-field.half_length_m() + 2.5, 1.4);
    let s = Scenario {
        name: "ball_lying_off_centre",
        duration_s: 6.0,
        ball: BallPath::still(ball),
        ..scenarios::ball_lost(&field)
    };
    let s = Scenario {
        visibility: Visibility::Always,
        ..s
    };
    let r_body = GoalkeeperConfig::ours().body.width_m / 2.0;
    let open = |imp| open_mouth_rad(ball, run(imp, &s).final_keeper.position, r_body);
    let on = open(with(|i| i.coverage_positioning = true));
    let off = open(Improvements::NONE);
    assert!(
        on < off - 0.01,
        "open mouth: {on} rad with, {off} rad without"
    );
}

/// A keeper held still at its arc centre watching a ball roll across at
/// 1.5 m/s, 30 Hz, each frame captured `latency(k)` before cycle `k`: the
/// outputs and the true ball at each cycle.
fn rolling_ball(
    imp: Improvements,
    latency: impl Fn(usize) -> f64,
) -> Vec<(CycleOutput, Point2<World>)> {
    let field = Field::default();
    let pose = scenarios::keeper_on_arc(&field);
    let ball = |t: f64| Point2::new(-field.half_length_m() + 3.0, -1.5 + 1.5 * t);
    let mut gk = keeper(imp);
    (0..60)
        .map(|k| {
            let t = k as f64 / 30.0 + 0.5;
            let captured = t - latency(k);
            let out = gk.step(&CycleInput {
                time_s: t,
                ball: Some(BallDetection::at(ball(captured), captured)),
                keeper: PoseEstimate::truth(pose),
                keeper_twist: Some(Twist::ZERO),
                ..CycleInput::default()
            });
            (out, ball(t))
        })
        .collect()
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0), |(s, n), x| (s + x, n + 1));
    s / f64::from(n)
}

#[test]
fn latency_compensation_aims_where_the_ball_will_be() {
    // Frames 0.1 s old. The flag tracks on the capture times and looks
    // `lookahead_s` ahead: the target must be the one a keeper without latency
    // chooses `lookahead_s` later; without the flag it is the one chosen 0.1 s
    // earlier.
    let ahead = (Improvements::NONE.lookahead_s * 30.0).round() as usize;
    let ideal = rolling_ball(Improvements::NONE, |_| 0.0);
    let error = |imp| {
        let late = rolling_ball(imp, |_| 0.1);
        mean(
            late.iter()
                .zip(&ideal[ahead..])
                .skip(15)
                .map(|((o, _), (i, _))| o.trace.target.unwrap().distance(i.trace.target.unwrap())),
        )
    };
    let on = error(with(|i| i.latency_compensation = true));
    let off = error(Improvements::NONE);
    assert!(on < 0.5 * off, "target error: {on} m with, {off} m without");
}

#[test]
fn capture_times_keep_the_ball_where_it_is_when_the_latency_jitters() {
    // 0.05–0.25 s latency, changing every frame.
    let jitter = |k: usize| 0.05 + 0.2 * ((k * 7) % 11) as f64 / 10.0;
    let error = |capture_times| {
        let r = rolling_ball(
            with(|i| {
                i.latency_compensation = true;
                i.capture_times = capture_times;
            }),
            jitter,
        );
        mean(
            r.iter()
                .skip(15)
                .map(|(o, b)| o.trace.ball.position.distance(*b)),
        )
    };
    let (on, off) = (error(true), error(false));
    assert!(on < 0.5 * off, "ball error: {on} m with, {off} m without");
}

/// A hard shot (5 m/s) at the far post from 3 m, kicked at 0.5 s.
fn hard_shot(imp: Improvements) -> Run {
    let field = Field::default();
    let g = field.goal_centre(GoalSide::Own);
    let s = Scenario {
        name: "hard_shot_far_post",
        duration_s: 2.5,
        ball: BallPath::shot(
            Point2::new(g.x + 3.0, 1.0),
            Point2::new(g.x, -0.8),
            5.0,
            0.5,
        ),
        ..scenarios::fast_approach(&field)
    };
    run(imp, &s)
}

#[test]
fn feasible_intercept_meets_the_shot_further_out() {
    // The report's keeper drives for where the shot crosses its defending
    // line, which it cannot reach in time; the flag picks the first point of
    // the path it can reach: earlier, so further from the goal line.
    let depth = |imp| {
        let r = hard_shot(imp);
        to_goal(intercepting(&r)[0].output.trace.target.unwrap()).y
    };
    let on = depth(with(|i| i.feasible_intercept = true));
    let off = depth(Improvements::NONE);
    assert!(on > off + 0.2, "target {on} m out with, {off} m without");
}

#[test]
fn planned_intercept_gets_the_body_closer_to_a_corner_shot() {
    // A 4 m/s shot from 5 m out to the corner (goal x = 0.8 m) past a keeper on
    // its arc, axis along the goal line: the report's keeper drives for the
    // crossing of its defending line and slows down as it gets there; the
    // planned meeting dashes along the axis, bang-bang, and gets its body
    // nearer the ball's path before the ball is past.
    let field = Field::default();
    let to_world = field.goal_to_world();
    let s = Scenario {
        name: "corner_shot",
        duration_s: 2.0,
        ball: BallPath::shot(
            to_world.point(Point2::new(0.0, 5.0)),
            to_world.point(Point2::new(0.8, 0.0)),
            4.0,
            0.3,
        ),
        keeper_start: to_world.pose(Pose2::from_xy_heading(0.0, 1.2, 0.0)),
        ..scenarios::fast_approach(&field)
    };
    let closest = |imp| {
        run(imp, &s)
            .frames
            .iter()
            .filter(|f| to_goal(f.ball).y > 0.0)
            .map(|f| f.ball.distance(f.keeper.position))
            .fold(f64::INFINITY, f64::min)
    };
    let on = closest(with(|i| i.planned_intercept = true));
    let off = closest(Improvements::NONE);
    assert!(
        on < off - 0.05,
        "closest approach {on} m with, {off} m without"
    );
}

#[test]
fn axis_intercept_drives_straight_without_turning() {
    // Turning while the ball is still in front of the keeper (world x above
    // its own: the own goal is at −x).
    let turned = |imp| {
        let r = hard_shot(imp);
        intercepting(&r)
            .iter()
            .filter(|f| f.ball.x > f.keeper.position.x)
            .map(|f| f.output.twist.angular_radps.abs() * 0.1)
            .sum::<f64>()
    };
    let on = turned(with(|i| i.axis_intercept = true));
    let off = turned(Improvements::NONE);
    assert!(off > 0.1, "the report's keeper turns: {off} rad");
    assert!(on < 0.25 * off, "turned: {on} rad with, {off} rad without");
}

#[test]
fn hold_for_tentative_stands_still_while_the_first_ball_is_confirmed() {
    // The keeper starts away from its safe spot and has seen no ball; a shot
    // comes into view. While its first track is tentative it walks (without
    // the flag) or stands (with it).
    let field = Field::default();
    let s = Scenario {
        keeper_start: Pose2::from_xy_heading(-field.half_length_m() + 1.5, 1.0, 0.0),
        ..scenarios::shot_entering_view(&field, 4.0)
    };
    let moved_while_tentative = |imp| {
        let r = run(imp, &s);
        r.frames
            .iter()
            .skip_while(|f| f.detection != scenarios::DetectionKind::Ball)
            .take_while(|f| !f.output.trace.ball.is_valid())
            .map(|f| f.output.twist.linear_mps.abs() + f.output.twist.angular_radps.abs())
            .sum::<f64>()
    };
    let on = moved_while_tentative(with(|i| i.hold_for_tentative = true));
    let off = moved_while_tentative(Improvements::NONE);
    assert!(on < 1e-9, "with the flag it stands: {on}");
    assert!(off > 0.1, "without it it walks: {off}");
}

#[test]
fn team_ball_gives_a_keeper_that_sees_nothing_the_teammates_ball() {
    let field = Field::default();
    let pose = scenarios::keeper_on_arc(&field);
    let ball = Point2::<World>::new(-field.half_length_m() + 3.0, 0.5);
    let result = |imp| {
        let mut gk = keeper(imp);
        let mut last = None;
        for k in 0..20 {
            let t = f64::from(k) * 0.1;
            let team = [TeamBall {
                robot: 2,
                position: ball + Vector2::new(0.0, 0.0),
                velocity_mps: None,
                age_s: 0.05,
                spread_m: Some(0.05),
            }];
            last = Some(gk.step(&CycleInput {
                time_s: t,
                ball: None,
                keeper: PoseEstimate::truth(pose),
                team_balls: &team,
                ..CycleInput::default()
            }));
        }
        last.unwrap()
    };
    let on = result(with(|i| i.team_ball = true));
    let off = result(Improvements::NONE);
    assert_eq!(on.trace.ball_source, BallSource::Team { robot: 2 });
    assert!(on.trace.ball.is_valid() && on.trace.ball.position.distance(ball) < 0.05);
    assert_eq!(off.trace.ball_source, BallSource::None);
    assert!(
        !off.trace.ball.is_valid(),
        "without the flag it has no ball"
    );
}
