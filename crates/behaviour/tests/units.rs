//! Unit-level checks of the tracker, predicates, configuration, geometry and faults.

use approx::assert_abs_diff_eq;
use behaviour::improvements::{
    Meeting, axis_intercept, coverage_point, exposed_fraction, feasible_intercept,
    nearest_path_point, reach_time_s,
};
use behaviour::predicates::{self, BallView, PredicateConfig};
use behaviour::tracker::{KalmanConfig, KalmanTracker, ReportTracker, ReportTrackerConfig};
use behaviour::{Goalkeeper, GoalkeeperConfig, Preset};
use field::{Goal, Point2, Pose2, Vector2, World};
use messages::{
    BallDetection, Behaviour, CycleInput, InputFault, PoseEstimate, Predicate, PredicateSet,
    TrackStatus,
};

/// A detection at (x, y) captured at `t` (these tests feed it the same cycle).
fn det(t: f64, x: f64, y: f64) -> Option<BallDetection> {
    Some(BallDetection::at(Point2::new(x, y), t))
}

#[test]
fn kalman_ignores_a_single_ghost_while_tracking() {
    let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
    let mut est = t.update(0.0, det(0.0, 1.0, 1.0), None);
    for k in 1..10 {
        est = t.update(k as f64 * 0.1, det(k as f64 * 0.1, 1.0, 1.0), None);
    }
    assert_eq!(est.status, TrackStatus::Tracking);
    let ghost = t.update(1.0, det(1.0, 3.0, 0.0), None);
    assert!(!ghost.accepted_detection);
    assert_eq!(ghost.status, TrackStatus::Coasting);
    assert!(
        ghost.position.distance(Point2::new(1.0, 1.0)) < 0.01,
        "{:?}",
        ghost.position
    );
}

#[test]
fn kalman_declares_a_vanished_ball_lost_after_the_timeout() {
    let c = KalmanConfig::default();
    let mut t = KalmanTracker::new(c).unwrap();
    for k in 0..10 {
        t.update(
            k as f64 * 0.1,
            det(k as f64 * 0.1, -1.0 + 0.1 * k as f64, 0.0),
            None,
        );
    }
    let mut k = 10;
    let mut last = t.update(1.0, None, None);
    while last.status == TrackStatus::Coasting {
        k += 1;
        last = t.update(k as f64 * 0.1, None, None);
    }
    assert_eq!(last.status, TrackStatus::Lost);
    let lost_after = (k - 9) as f64 * 0.1;
    assert!(
        (lost_after - c.lost_after_s).abs() <= 0.1 + 1e-9,
        "lost after {lost_after} s"
    );
}

#[test]
fn kalman_velocity_converges_with_shrinking_uncertainty() {
    let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
    let mut stds = Vec::new();
    let mut est = t.update(0.0, det(0.0, 2.0, 1.0), None);
    for k in 1..30 {
        let s = k as f64 * 0.1;
        est = t.update(s, det(s, 2.0 - 3.0 * s, 1.0 - 0.5 * s), None);
        if let Some(v) = est.velocity {
            stds.push(v.std_mps.unwrap());
        }
    }
    let v = est.velocity.unwrap().velocity_mps;
    assert_abs_diff_eq!(v.x, -3.0, epsilon = 0.02);
    assert_abs_diff_eq!(v.y, -0.5, epsilon = 0.02);
    assert!(stds.first().unwrap() > stds.last().unwrap());
}

#[test]
fn kalman_follows_a_deflection_through_the_challenger() {
    let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
    for k in 0..10 {
        let s = k as f64 * 0.1;
        t.update(s, det(s, -1.0 - 2.0 * s, 0.0), None);
    }
    // At t = 1.0 s the ball at (−3, 0) bounces off a robot and rolls sideways at 2 m/s.
    let mut followed = None;
    for k in 10..20 {
        let s = k as f64 * 0.1;
        let e = t.update(s, det(s, -3.0, 2.0 * (s - 0.95)), None);
        if e.accepted_detection && e.position.distance(Point2::new(-3.0, 2.0 * (s - 0.95))) < 0.1 {
            followed = Some(k - 10 + 1);
            break;
        }
    }
    let frames = followed.expect("the tracker follows the new motion");
    assert!(frames <= 4, "{frames} frames");
}

#[test]
fn report_tracker_behaves_as_the_report_describes() {
    let mut t = ReportTracker::new(ReportTrackerConfig::default()).unwrap();
    assert_eq!(t.update(0.0, det(0.0, 1.0, 1.0)).status, TrackStatus::Lost);
    let second = t.update(0.1, det(0.1, 1.05, 1.0));
    assert_eq!(
        second.status,
        TrackStatus::Tracking,
        "two close detections are accepted"
    );
    assert!(
        second.velocity.is_none(),
        "no velocity before three measurements"
    );
    let third = t.update(0.2, det(0.2, 1.1, 1.0));
    let v = third.velocity.expect("velocity from the third measurement");
    assert_abs_diff_eq!(v.velocity_mps.x, 0.5, epsilon = 1e-9);
    assert!(
        v.std_mps.is_none(),
        "the report's method gives no uncertainty"
    );
    // While tracking, a ghost is believed (the report's second drawback).
    let ghost = t.update(0.3, det(0.3, -3.0, 2.0));
    assert!(ghost.accepted_detection);
    assert_eq!(ghost.position, Point2::new(-3.0, 2.0));
    // One missed frame loses the ball; a fast ball is then never accepted again.
    assert_eq!(t.update(0.4, None).status, TrackStatus::Lost);
    for k in 5..15 {
        let s = k as f64 * 0.1;
        assert_eq!(t.update(s, det(s, 4.0 * s, 0.0)).status, TrackStatus::Lost);
    }
}

#[test]
fn nonfinite_detections_count_as_none() {
    let mut gk = Goalkeeper::new(GoalkeeperConfig::ours()).unwrap();
    let out = gk.step(&CycleInput {
        ball: det(0.0, f64::NAN, 0.0),
        keeper: PoseEstimate::default(),
        ..CycleInput::default()
    });
    assert_eq!(out.trace.fault, Some(InputFault::NonFiniteDetection));
    assert!(!out.trace.ball.accepted_detection);
}

fn view(x: f64, y: f64, v: Option<(f64, f64, f64)>) -> BallView {
    BallView {
        position_std_m: 0.0,
        position: Point2::new(x, y),
        velocity: v.map(|(vx, vy, s)| (Vector2::new(vx, vy), s)),
    }
}

#[test]
fn predicates_have_hysteresis_at_their_boundaries() {
    let c = PredicateConfig::default();
    let edge = view(0.0, c.danger_zone.depth_m + 0.05, None);
    assert!(!predicates::ball_in_dangerzone(
        Some(&edge),
        &c.danger_zone,
        c.danger_hysteresis_m,
        false
    ));
    assert!(predicates::ball_in_dangerzone(
        Some(&edge),
        &c.danger_zone,
        c.danger_hysteresis_m,
        true
    ));
    let inner = view(0.0, c.danger_zone.depth_m - 0.05, None);
    assert!(!predicates::ball_in_dangerzone(
        Some(&inner),
        &c.danger_zone,
        c.danger_hysteresis_m,
        false
    ));
    // Approach speed 0.7 m/s: below the 0.8 m/s start, above the 0.5 m/s release.
    let slow = view(0.0, 3.0, Some((0.0, -0.7, 0.0)));
    assert!(!predicates::ball_moving_towards_goal(
        Some(&slow),
        &c,
        2.0,
        false
    ));
    assert!(predicates::ball_moving_towards_goal(
        Some(&slow),
        &c,
        2.0,
        true
    ));
    // Fast but uncertain: 0.9 − 1σ(0.2) = 0.7 does not start it.
    let unsure = view(0.0, 3.0, Some((0.0, -0.9, 0.2)));
    assert!(!predicates::ball_moving_towards_goal(
        Some(&unsure),
        &c,
        2.0,
        false
    ));
    // The report ignores the uncertainty and the aim.
    assert!(predicates::ball_moving_towards_goal(
        Some(&unsure),
        &PredicateConfig::report(),
        2.0,
        false
    ));
    let wide = view(0.0, 3.0, Some((3.0, -1.5, 0.0)));
    assert!(
        !predicates::ball_moving_towards_goal(Some(&wide), &c, 2.0, false),
        "aimed 6 m wide"
    );
    assert!(predicates::ball_moving_towards_goal(
        Some(&wide),
        &PredicateConfig::report(),
        2.0,
        false
    ));
    let at = |r: f64| Pose2::<Goal>::from_xy_heading(0.0, r, 0.0);
    assert!(!predicates::gk_far_goal(at(c.far_m - 0.1), &c, false));
    assert!(predicates::gk_far_goal(at(c.far_m - 0.1), &c, true));
    assert!(!predicates::gk_far_goal(
        at(c.far_m - c.far_hysteresis_m - 0.01),
        &c,
        true
    ));
    assert!(predicates::gk_near_goal(at(c.near_m - 0.01), &c));
}

#[test]
fn predicate_names_are_the_reports() {
    let s = PredicateSet::EMPTY
        .with(Predicate::BallLost, true)
        .with(Predicate::GkNearGoal, true);
    assert_eq!(s.to_string(), "ball_lost gk_near_goal");
    let names: Vec<_> = Predicate::ALL[..8].iter().map(|p| p.name()).collect();
    assert_eq!(
        names,
        [
            "ball_lost",
            "ball_in_dangerzone",
            "ball_in_front",
            "ball_moving_away_goal",
            "ball_moving_towards_goal",
            "gk_far_goal",
            "gk_near_goal",
            "success"
        ]
    );
}

#[test]
fn configuration_loads_from_toml_with_presets_and_clear_errors() {
    for p in Preset::ALL {
        let c = GoalkeeperConfig::preset(p).validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(
            GoalkeeperConfig::from_toml_str(&text).unwrap(),
            c,
            "{p:?} round trip"
        );
    }
    let c = GoalkeeperConfig::from_toml_str(
        "preset = \"report\"\n[improvements]\nlatency_compensation = true\n",
    )
    .unwrap();
    assert_eq!(c.machine, behaviour::MachineKind::ReportImplemented);
    assert!(c.improvements.latency_compensation && !c.improvements.feasible_intercept);
    let e = GoalkeeperConfig::from_toml_str("[tracker]\nknd = \"kalman\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("knd"), "{e}");
    let e = GoalkeeperConfig::from_toml_str("[tasks]\nblock_distance_m = -1.0")
        .unwrap_err()
        .to_string();
    assert!(e.contains("tasks.block_distance_m"), "{e}");
    // A duration is bounded, not only finite: 1e300 s is an error, not a setting.
    for key in [
        "[improvements]\nlookahead_s",
        "[improvements]\nhold_max_s",
        "[predicates]\nmax_pose_age_s",
        "[tracker.kalman]\nlost_after_s",
    ] {
        let e = GoalkeeperConfig::from_toml_str(&format!("{key} = 1e300"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("3600"), "{key}: {e}");
        assert!(
            GoalkeeperConfig::from_toml_str(&format!("{key} = 0.5")).is_ok(),
            "{key}"
        );
    }
    // The tracker's pass and still-pair limits are bounded and named.
    for (toml, key) in [
        (
            "[tracker.kalman]\nmax_deceleration_mps2 = 1e300",
            "tracker.kalman.max_deceleration_mps2",
        ),
        (
            "[tracker.kalman]\nstill_pair_max_speed_mps = 0.0",
            "tracker.kalman.still_pair_max_speed_mps",
        ),
        (
            "[tracker.kalman]\nstill_pair_max_speed_mps = 0.3",
            "still_speed_mps",
        ),
    ] {
        let e = GoalkeeperConfig::from_toml_str(toml)
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{toml}: {e}");
    }
    // A keeper on its own arc must not count as far from the goal.
    let e = GoalkeeperConfig::from_toml_str("[arc]\nradius_m = 2.0")
        .unwrap_err()
        .to_string();
    assert!(e.contains("predicates.far_m"), "{e}");
    assert!(
        GoalkeeperConfig::from_toml_str("[arc]\nradius_m = 2.0\n[predicates]\nfar_m = 2.8").is_ok()
    );
    let e = GoalkeeperConfig::from_toml_str(
        "[tasks]\nradius_adaptation = true\n[radius]\nr_max_m = 2.1",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("predicates.far_m"), "{e}");
    let e = GoalkeeperConfig::from_toml_str("preset = \"best\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("best"), "{e}");
    assert!(Goalkeeper::from_toml_str("machine = \"report_original\"").is_ok());
}

fn body() -> behaviour::config::BodyConfig {
    GoalkeeperConfig::ours().body
}

#[test]
fn coverage_positioning_hides_more_goal_than_the_arc() {
    let b = body();
    let limits = behaviour::improvements::CoverageLimits {
        min_depth_m: 0.35,
        max_radius_m: 1.5,
        min_ball_gap_m: 0.5,
    };
    let (mut arc_sum, mut cov_sum, mut n) = (0.0, 0.0, 0.0);
    for i in -4..=4 {
        for j in 1..=8 {
            let ball = Point2::<Goal>::new(i as f64 * 0.5, j as f64 * 0.5 + 0.5);
            // Arc keeper: r = 1.2 at the ball's bearing, kicker radially out (heading θ − π/2).
            let theta = ball.y.atan2(ball.x);
            let arc = Pose2::from_xy_heading(
                1.2 * theta.cos(),
                1.2 * theta.sin(),
                theta - std::f64::consts::FRAC_PI_2,
            );
            if ball.distance(arc.position) < 0.5 {
                continue;
            }
            let p = coverage_point(ball, arc.heading(), &b, 2.0, &limits);
            let cov = Pose2::new(p, arc.heading());
            let (ea, ec) = (
                exposed_fraction(ball, arc, &b, 2.0),
                exposed_fraction(ball, cov, &b, 2.0),
            );
            assert!(
                ec <= ea + 0.02,
                "ball {ball:?}: coverage {ec:.3} vs arc {ea:.3}"
            );
            arc_sum += ea;
            cov_sum += ec;
            n += 1.0;
        }
    }
    assert!(
        cov_sum / n < arc_sum / n,
        "mean exposed: coverage {} vs arc {}",
        cov_sum / n,
        arc_sum / n
    );
}

#[test]
fn reach_time_is_the_trapezoid() {
    let b = body();
    let pose = Pose2::<Goal>::from_xy_heading(0.0, 0.5, 0.0);
    assert_eq!(reach_time_s(pose, 0.0, Point2::new(0.1, 0.5), 0.2, &b), 0.0);
    // From rest, 1 m ahead, a = 1 m/s², v_max = 1 m/s: 1 s accelerating over 0.5 m, 0.5 s cruising.
    assert_abs_diff_eq!(
        reach_time_s(pose, 0.0, Point2::new(1.0, 0.5), 0.0, &b),
        1.5,
        epsilon = 1e-12
    );
    // Behind: drives backwards, same time.
    assert_abs_diff_eq!(
        reach_time_s(pose, 0.0, Point2::new(-1.0, 0.5), 0.0, &b),
        1.5,
        epsilon = 1e-12
    );
    // Sideways: a quarter turn first.
    let side = reach_time_s(pose, 0.0, Point2::new(0.0, 1.5), 0.0, &b);
    assert_abs_diff_eq!(
        side,
        1.5 + std::f64::consts::FRAC_PI_2 / b.max_turn_radps,
        epsilon = 1e-12
    );
}

/// A shot without friction met by a keeper at rest.
fn meet<'a>(
    ball: Point2<Goal>,
    velocity: Vector2<Goal>,
    keeper: Pose2<Goal>,
    body: &'a behaviour::config::BodyConfig,
) -> Meeting<'a> {
    Meeting {
        ball,
        velocity,
        friction_mps2: 0.0,
        keeper,
        keeper_speed_mps: 0.0,
        body,
    }
}

/// The axis intercept is where the path crosses the keeper's driving axis,
/// forwards or backwards, and only when the keeper can drive there in time.
#[test]
fn axis_intercept_meets_the_path_on_the_driving_axis_or_not_at_all() {
    let b = body();
    let ball = Point2::<Goal>::new(2.0, 3.0);
    // Towards (-0.5, 0) at 3 m/s: crosses y = 1 at x = 1/3 after 0.87 s.
    let v = Vector2::<Goal>::new(-2.5, -3.0) * (3.0 / 3.905_124_837_953_327);
    let across = Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0);
    let p = axis_intercept(&meet(ball, v, across, &b), 0.3).unwrap();
    assert_abs_diff_eq!(p.position.y, 1.0, epsilon = 1e-9);
    assert_abs_diff_eq!(p.position.x, 1.0 / 3.0, epsilon = 1e-9);
    assert_abs_diff_eq!(
        p.time_s,
        2.0 / 3.0 * 3.905_124_837_953_327 / 3.0,
        epsilon = 1e-9
    );
    // Facing the goal line, the axis is x = 0: the path crosses it at y = 0.6,
    // 0.4 m behind the keeper.
    let facing = Pose2::<Goal>::from_xy_heading(0.0, 1.0, std::f64::consts::FRAC_PI_2);
    let q = axis_intercept(&meet(ball, v, facing, &b), 0.3).unwrap();
    assert_abs_diff_eq!(q.position.x, 0.0, epsilon = 1e-9);
    assert_abs_diff_eq!(q.position.y, 0.6, epsilon = 1e-9);
    // 3.3 m along the axis in 0.87 s is out of reach at 1 m/s.
    let far = Pose2::<Goal>::from_xy_heading(-3.0, 1.0, 0.0);
    assert!(axis_intercept(&meet(ball, v, far, &b), 0.3).is_none());
    // A path that never crosses the axis before the goal line.
    let low = Pose2::<Goal>::from_xy_heading(0.0, -0.5, 0.0);
    assert!(axis_intercept(&meet(ball, v, low, &b), 0.3).is_none());
}

#[test]
fn interception_points_lie_on_the_path() {
    let b = body();
    let ball = Point2::<Goal>::new(1.0, 4.0);
    let v = Vector2::<Goal>::new(-0.5, -3.0);
    let keeper = Pose2::<Goal>::from_xy_heading(0.0, 0.8, 0.0);
    let n = nearest_path_point(ball, v, keeper.position).unwrap();
    assert_abs_diff_eq!((n.position - keeper.position).dot(v), 0.0, epsilon = 1e-9);
    let f = feasible_intercept(&meet(ball, v, keeper, &b), 0.4, 0.0).unwrap();
    let on_path = ball + v * f.time_s;
    assert!(on_path.distance(f.position) < 1e-9);
    assert!(
        reach_time_s(keeper, 0.0, f.position, 0.4, &b) <= f.time_s + 1e-9,
        "reachable in time"
    );
    assert!(
        nearest_path_point(ball, Vector2::new(0.0, 1.0), keeper.position).is_none(),
        "receding ball"
    );
}

fn input(t: f64, ball: Option<BallDetection>, pose: Pose2<World>) -> CycleInput<'static> {
    CycleInput {
        time_s: t,
        ball,
        keeper: PoseEstimate::truth(pose),
        ..CycleInput::default()
    }
}

#[test]
fn bad_input_stops_the_keeper_safely() {
    let mut gk = Goalkeeper::new(GoalkeeperConfig::ours()).unwrap();
    let home = Pose2::from_xy_heading(-4.0, 0.0, -1.5);
    gk.step(&input(0.0, det(0.0, -2.0, 0.0), home));
    let out = gk.step(&input(
        0.1,
        det(0.1, -2.0, 0.0),
        Pose2::from_xy_heading(f64::NAN, 0.0, 0.0),
    ));
    assert_eq!(out.trace.fault, Some(InputFault::NonFinitePose));
    assert_eq!(out.twist, kinematics::Twist::ZERO);
    let out = gk.step(&input(f64::INFINITY, None, home));
    assert_eq!(out.trace.fault, Some(InputFault::NonFiniteTime));
    let out = gk.step(&input(0.05, None, home));
    assert_eq!(out.trace.fault, Some(InputFault::TimeWentBack));
    assert!(out.twist.linear_mps.is_finite() && out.twist.angular_radps.is_finite());
}

#[test]
fn chapter6_model_only_switches_between_follow_and_intercept() {
    let mut gk = Goalkeeper::new(GoalkeeperConfig::preset(Preset::Chapter6)).unwrap();
    let pose = Pose2::from_xy_heading(-3.8, 0.0, -std::f64::consts::FRAC_PI_2);
    let mut seen = std::collections::BTreeSet::new();
    // A shot from the halfway line, perfect knowledge of position and velocity.
    for k in 0..40 {
        let t = k as f64 * 0.1;
        let p = Point2::new(1.0 - 2.0 * t, 1.0 - 0.2 * t);
        let d = BallDetection {
            position: p,
            velocity_mps: Some(Vector2::new(-2.0, -0.2)),
            captured_s: t,
        };
        let out = gk.step(&input(t, Some(d), pose));
        assert!(out.trace.ball.is_valid());
        seen.insert(out.trace.behaviour);
        let in_zone = out.trace.predicates.has(Predicate::BallInDangerzone);
        let expected = if in_zone {
            Behaviour::InterceptBall
        } else {
            Behaviour::FollowBall
        };
        assert_eq!(out.trace.behaviour, expected, "t = {t}");
    }
    assert_eq!(
        seen,
        [Behaviour::FollowBall, Behaviour::InterceptBall].into()
    );
}

#[test]
fn step_world_drives_the_behaviour_from_external_beliefs() {
    use messages::{BallEstimate, VelocityEstimate};
    let mut gk = Goalkeeper::new(GoalkeeperConfig::ours()).unwrap();
    let ball = BallEstimate {
        status: TrackStatus::Tracking,
        position: Point2::new(-2.0, 0.3),
        position_std_m: Some(0.02),
        velocity: Some(VelocityEstimate {
            velocity_mps: Vector2::new(-3.0, 0.0),
            std_mps: Some(0.1),
        }),
        age_s: 0.0,
        accepted_detection: true,
    };
    let out = gk.step_world(&behaviour::WorldSnapshot {
        time_s: 0.0,
        keeper: PoseEstimate::truth(Pose2::from_xy_heading(
            -3.8,
            0.0,
            -std::f64::consts::FRAC_PI_2,
        )),
        ball,
        ..behaviour::WorldSnapshot::default()
    });
    assert_eq!(
        out.trace.behaviour,
        Behaviour::InterceptBall,
        "{}",
        out.trace.predicates
    );
    assert_eq!(
        out.trace.last_switch.map(|s| s.reason()),
        Some("ball_in_dangerzone ∧ ball_moving_towards_goal")
    );
    assert_eq!(out.trace.ball, ball);
}

#[test]
fn rolling_friction_in_the_filter_predicts_where_the_ball_stops() {
    // A ball rolling out at 2 m/s, decelerating at 0.6 m/s², seen for 1 s, then hidden.
    let a = 0.6;
    let truth = |t: f64| {
        let tt = t.min(2.0 / a);
        Point2::<World>::new(2.0 * tt - 0.5 * a * tt * tt, 0.0)
    };
    let stop = truth(10.0);
    let coast_error = |friction: f64| {
        let mut t = KalmanTracker::new(KalmanConfig {
            rolling_friction_mps2: friction,
            ..KalmanConfig::default()
        })
        .unwrap();
        let mut est = t.update(0.0, Some(BallDetection::at(truth(0.0), 0.0)), None);
        for k in 1..=10 {
            est = t.update(
                k as f64 * 0.1,
                Some(BallDetection::at(truth(k as f64 * 0.1), k as f64 * 0.1)),
                None,
            );
        }
        assert!(est.is_valid());
        est.predicted_position(5.0, friction).distance(stop)
    };
    let with = coast_error(a);
    let without = coast_error(0.0);
    assert!(
        with < 0.3,
        "with friction the predicted rest point is {with} m off"
    );
    assert!(
        without > 2.0 * with,
        "without friction {without} m, with {with} m"
    );
}

#[test]
fn the_kicker_side_is_one_setting() {
    let c = GoalkeeperConfig::from_toml_str("kicker = \"right\"").unwrap();
    assert_eq!(c.kicker, control::KickerSide::Right);
    // The laws and the predicates take it from there; the old per-part keys are gone.
    for old in [
        "[arc]\nkicker = \"right\"",
        "[line]\nkicker = \"right\"",
        "[predicates]\nkicker_mount_rad = 1.0",
        "[predicates]\nmouth_width_m = 2.0",
    ] {
        assert!(GoalkeeperConfig::from_toml_str(old).is_err(), "{old}");
    }
    // A keeper with the kicker on the right sees a ball on its right as in front.
    let mut gk = Goalkeeper::new(c).unwrap();
    let pose = Pose2::from_xy_heading(-4.0, 0.0, 0.0);
    let right_of_keeper = Point2::new(-4.0, -0.3);
    let mut front = false;
    for k in 0..5 {
        let t = f64::from(k) * 0.1;
        let out = gk.step(&CycleInput {
            time_s: t,
            ball: Some(BallDetection::at(right_of_keeper, t)),
            keeper: PoseEstimate::truth(pose),
            keeper_twist: Some(kinematics::Twist::ZERO),
            ..CycleInput::default()
        });
        front |= out.trace.predicates.has(Predicate::BallInFront);
    }
    assert!(
        front,
        "a ball 0.3 m to the right is in front of a right-hand kicker"
    );
}
