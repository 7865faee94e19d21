//! The scripted scenarios, run by the cycle's core in the kinematic
//! loop of the test support.

mod common;

use behaviour::{GoalkeeperConfig, Preset};
use common::Seeded;
use common::scenarios::{self, NoNoise, Run};
use field::{Field, Point2};
use field::{Pose2, Vector2};
use messages::{Behaviour, KickCommand, Predicate, Task, VisionMode};
use proptest::prelude::*;

fn keeper(preset: Preset) -> GoalkeeperConfig {
    GoalkeeperConfig::preset(preset)
}

fn run(preset: Preset, s: &scenarios::Scenario) -> Run {
    scenarios::run(keeper(preset), s, &mut NoNoise)
}

fn goal_frame(p: Point2<field::World>) -> Point2<field::Goal> {
    Field::default().world_to_goal().point(p)
}

#[test]
fn fast_ball_switches_to_intercept_in_the_same_cycle() {
    let field = Field::default();
    let s = scenarios::fast_approach(&field);
    let shot = |f: &scenarios::RunFrame| {
        let p = f.output.trace.predicates;
        p.has(Predicate::BallInDangerzone) && p.has(Predicate::BallMovingTowardsGoal)
    };
    let r = run(Preset::Ours, &s);
    let first = r
        .frames
        .iter()
        .find(|f| shot(f))
        .expect("the shot is recognised");
    assert_eq!(
        first.output.trace.behaviour,
        Behaviour::InterceptBall,
        "t = {}",
        first.time_s
    );
    assert_eq!(first.output.trace.switches_this_cycle, 1);
    assert!(
        first.time_s <= 0.8,
        "shot at 0.5 s recognised only at {}",
        first.time_s
    );
    // The report's keeper waits two cycles for the blackboard, standing still.
    let r = run(Preset::ReportOriginal, &s);
    let k = r
        .frames
        .iter()
        .position(shot)
        .expect("the shot is recognised");
    for f in &r.frames[k..k + 2] {
        assert_eq!(f.output.trace.behaviour, Behaviour::FollowBall);
        assert_eq!(
            f.output.trace.switch_pending,
            Some(Behaviour::InterceptBall)
        );
        assert_eq!(f.output.twist, kinematics::Twist::ZERO);
    }
    assert_eq!(
        r.frames[k + 2].output.trace.behaviour,
        Behaviour::InterceptBall
    );
    // The report's implementation switches on the danger zone alone.
    let r = run(Preset::Chapter6, &s);
    let first = r
        .frames
        .iter()
        .find(|f| f.output.trace.predicates.has(Predicate::BallInDangerzone))
        .expect("the ball is in the danger zone");
    assert_eq!(first.output.trace.behaviour, Behaviour::InterceptBall);
}

#[test]
fn lost_ball_means_find_ball_then_the_safe_spot() {
    let field = Field::default();
    let r = run(Preset::Ours, &scenarios::ball_lost(&field));
    let after: Vec<_> = r.frames.iter().filter(|f| f.time_s >= 1.0).collect();
    let find = after
        .iter()
        .position(|f| f.output.trace.task == Task::FindBall)
        .expect("FIND_BALL while the ball is unseen");
    let wait = after
        .iter()
        .position(|f| f.output.trace.behaviour == Behaviour::Wait4Ball)
        .expect("Wait4Ball once the ball is lost");
    assert!(
        find < wait,
        "FIND_BALL ({find}) comes before Wait4Ball ({wait})"
    );
    assert!(
        after[find].output.twist.linear_mps == 0.0,
        "FIND_BALL stands still"
    );
    let end = goal_frame(r.final_keeper.position);
    let safe = GoalkeeperConfig::ours().tasks.safe_spot_y_m;
    assert!(
        end.distance(Point2::new(0.0, safe)) < 0.1,
        "keeper ends at {end:?}, safe spot (0, {safe})"
    );
    // The report's implementation has no Wait4Ball: it stands in FIND_BALL (or
    // in SelfLocalize, every goLocalize cycles).
    let r = run(Preset::Report, &scenarios::ball_lost(&field));
    for f in r.frames.iter().filter(|f| f.time_s > 1.3) {
        let task = f.output.trace.task;
        assert!(
            matches!(task, Task::FindBall | Task::SelfLocalize),
            "t = {}: {task:?}",
            f.time_s
        );
        assert_eq!(f.output.twist, kinematics::Twist::ZERO);
    }
}

#[test]
fn ghost_blobs_do_not_move_a_keeper_with_a_lost_ball() {
    let field = Field::default();
    let s = scenarios::ghosts_while_lost(&field);
    for seed in 0..5 {
        let r = scenarios::run(keeper(Preset::Ours), &s, &mut Seeded::new(seed));
        assert!(
            r.ghosts() > 20,
            "seed {seed}: the scenario must produce ghosts"
        );
        assert_eq!(r.false_acceptances(), 0, "seed {seed}");
        assert!(
            r.frames.iter().all(|f| !f.output.trace.ball.is_valid()),
            "seed {seed}"
        );
        assert!(
            r.max_keeper_excursion_m() < 0.05,
            "seed {seed}: moved {} m",
            r.max_keeper_excursion_m()
        );
    }
}

#[test]
fn a_four_metre_per_second_shot_is_locked_within_three_frames() {
    let field = Field::default();
    let s = scenarios::shot_entering_view(&field, 4.0);
    for seed in 0..10 {
        let r = scenarios::run(keeper(Preset::Ours), &s, &mut Seeded::new(seed));
        let lock = r.frames_to_lock().expect("locked");
        assert!(lock <= 3, "seed {seed}: {lock} frames");
        // The velocity is known with its uncertainty once locked.
        let f = r
            .frames
            .iter()
            .find(|f| f.output.trace.ball.is_valid())
            .expect("valid");
        let v = f
            .output
            .trace
            .ball
            .velocity
            .expect("velocity once confirmed");
        assert!(v.std_mps.is_some());
        assert!(
            v.velocity_mps.x < -2.0,
            "moving towards the own goal: {v:?}"
        );
    }
    // checkBallMovement never accepts it (0.4 m between frames > 0.15 m).
    let r = scenarios::run(keeper(Preset::Report), &s, &mut NoNoise);
    assert_eq!(r.frames_to_lock(), None);
}

#[test]
fn ball_at_the_kicker_is_kicked_away_from_the_goal() {
    let field = Field::default();
    let s = scenarios::ball_at_kicker(&field);
    let r = run(Preset::Ours, &s);
    let kick = r
        .frames
        .iter()
        .find(|f| f.output.kick == KickCommand::Kick)
        .expect("a kick");
    assert_eq!(kick.output.trace.behaviour, Behaviour::KickBall);
    assert_eq!(kick.output.vision, VisionMode::Up);
    let mount = GoalkeeperConfig::ours().kicker.mount_rad();
    let dir = kick.keeper.heading() + mount;
    assert!(
        dir.cos() > 0.3,
        "kick direction {dir} rad must point away from the own goal"
    );
    // The opponent stands straight ahead: the kick avoids it.
    let opp = s.opponents[0] - kick.ball;
    assert!(
        field::angle_difference(opp.angle(), dir).abs() > 0.3,
        "kick at the opponent"
    );
    // After the kick the keeper goes back to defending.
    assert!(
        r.frames
            .iter()
            .skip_while(|f| f.output.kick != KickCommand::Kick)
            .any(|f| f.output.trace.behaviour == Behaviour::FollowBall)
    );
}

#[test]
fn pushed_out_keeper_goes_back_inside_r_min() {
    let field = Field::default();
    let r = run(Preset::Ours, &scenarios::keeper_pushed_out(&field));
    let go = r
        .frames
        .iter()
        .position(|f| f.output.trace.behaviour == Behaviour::Go2Area)
        .expect("Go2Area after the push");
    let near = GoalkeeperConfig::ours().predicates.near_m;
    let back = r.frames[go..]
        .iter()
        .position(|f| goal_frame(f.keeper.position).coords().norm() < near)
        .expect("back inside r_min");
    assert!(
        r.frames[go + back..]
            .iter()
            .any(|f| f.output.trace.behaviour == Behaviour::FollowBall)
    );
    assert!(
        r.frames[go].time_s <= 0.6,
        "Go2Area in the cycle after the push"
    );
}

#[test]
fn doubtful_pose_while_still_means_self_localize() {
    let field = Field::default();
    let r = run(Preset::Ours, &scenarios::doubtful_pose(&field));
    let loc = r
        .frames
        .iter()
        .position(|f| f.output.trace.behaviour == Behaviour::SelfLocalize)
        .expect("SelfLocalize");
    assert_eq!(r.frames[loc].output.vision, VisionMode::SelfLocalization);
    assert_eq!(r.frames[loc].output.twist.linear_mps, 0.0);
    let fixed = r.frames[loc..]
        .iter()
        .position(|f| f.output.pose_correction.is_some())
        .expect("the fix is accepted");
    assert!(
        r.frames[loc + fixed + 1..]
            .iter()
            .all(|f| f.output.trace.behaviour != Behaviour::SelfLocalize),
        "a fixed pose is no longer doubtful"
    );
    // With a fresh pose our keeper never stops to localize.
    let s = scenarios::Scenario {
        pose_age_s: 0.0,
        ..scenarios::doubtful_pose(&field)
    };
    let r = run(Preset::Ours, &s);
    assert!(
        r.frames
            .iter()
            .all(|f| f.output.trace.behaviour != Behaviour::SelfLocalize)
    );
    // The report's keeper stops every goLocalize cycles regardless.
    let r = run(Preset::Report, &s);
    let stops = r
        .frames
        .windows(2)
        .filter(|w| {
            w[1].output.trace.behaviour == Behaviour::SelfLocalize
                && w[0].output.trace.behaviour != Behaviour::SelfLocalize
        })
        .count();
    assert!(stops >= 2, "{stops}");
}

/// A lost track (the pose may be anywhere) stops a keeper that is moving, with
/// a shot coming: no goal-frame event can be trusted, so it looks first and
/// defends once the fix is in. The same shot with a tracked pose is intercepted
/// at once and the keeper never stops to look.
#[test]
fn lost_track_stops_a_moving_keeper_to_look_before_anything_else() {
    let field = Field::default();
    let lost = scenarios::Scenario {
        pose_source: messages::PoseSource::Lost,
        ..scenarios::fast_approach(&field)
    };
    let r = run(Preset::Ours, &lost);
    let first = &r.frames[0].output;
    assert_eq!(first.trace.behaviour, Behaviour::SelfLocalize);
    assert!(first.trace.predicates.has(Predicate::PoseLost));
    let fixed = r
        .frames
        .iter()
        .position(|f| f.output.pose_correction.is_some())
        .expect("the fix is accepted");
    for f in &r.frames[..=fixed] {
        assert_eq!(
            f.output.trace.behaviour,
            Behaviour::SelfLocalize,
            "t = {}",
            f.time_s
        );
        assert_eq!(f.output.twist, kinematics::Twist::ZERO, "t = {}", f.time_s);
        let p = f.output.trace.predicates;
        assert!(p.is_consistent(), "{p:?}");
        assert!(!p.has(Predicate::BallInDangerzone) && !p.has(Predicate::BallMovingTowardsGoal));
    }
    assert!(
        r.frames[fixed..]
            .iter()
            .any(|f| f.output.trace.behaviour == Behaviour::InterceptBall),
        "after the fix the shot is defended"
    );
    let tracked = scenarios::Scenario {
        pose_source: messages::PoseSource::Tracking,
        ..lost
    };
    let r = run(Preset::Ours, &tracked);
    assert!(
        r.frames
            .iter()
            .all(|f| f.output.trace.behaviour != Behaviour::SelfLocalize)
    );
    assert!(
        r.frames
            .iter()
            .any(|f| f.output.trace.behaviour == Behaviour::InterceptBall)
    );
}

#[test]
fn kicks_from_any_heading_stay_in_the_allowed_fan() {
    // The ball at the kicker of a keeper facing anywhere: it orbits the ball to an
    // open direction and kicks, within 3 s unless it must orbit more than ~1.4 rad.
    let field = Field::default();
    let c = GoalkeeperConfig::ours();
    let mount = c.kicker.mount_rad();
    let (mut kicked, mut total) = (0, 0);
    for i in 0..24 {
        let h = -3.1 + f64::from(i) * 0.26;
        let keeper = field::Pose2::from_xy_heading(-4.0, 0.3, h);
        let ball = keeper.position + field::Vector2::from_angle(h + mount) * 0.33;
        let s = scenarios::Scenario {
            keeper_start: keeper,
            ball: scenarios::BallPath::still(ball),
            opponents: vec![Point2::new(-2.0, 0.0)],
            ..scenarios::ball_at_kicker(&field)
        };
        let r = run(Preset::Ours, &s);
        total += 1;
        let kicks: Vec<_> = r
            .frames
            .iter()
            .filter(|f| f.output.kick == KickCommand::Kick)
            .collect();
        if let Some(k) = kicks.first() {
            kicked += 1;
            let dir = k.keeper.heading() + mount;
            assert!(
                field::angle_difference(dir, 0.0).abs() <= c.tasks.kick_max_angle_rad + 0.2,
                "heading {h}: kick at {dir}"
            );
        }
    }
    assert!(kicked >= 18, "{kicked}/{total} kicked");
}

#[test]
fn report_keeper_starts_in_go_center_and_reaches_the_arc_centre() {
    // The report's start: beside the goal on its left (Fig. 4.5), no ball in sight.
    let field = Field::default();
    let start = field::Pose2::from_xy_heading(-field.half_length_m() + 0.3, 1.3, 0.0);
    let s = scenarios::Scenario {
        duration_s: 10.0,
        keeper_start: start,
        visibility: scenarios::Visibility::Never,
        ..scenarios::ball_lost(&field)
    };
    let r = run(Preset::Report, &s);
    assert_eq!(r.frames[0].output.trace.task, Task::GoCenter);
    let end = goal_frame(r.final_keeper.position);
    let radius = GoalkeeperConfig::preset(Preset::Report).arc.radius_m;
    assert!(
        end.distance(Point2::new(0.0, radius)) < 0.15,
        "ends at {end:?}"
    );
}

// Each improvement flag's effect, and its direction: tests/improvement_directions.rs.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Whatever the keeper's heading and the opponents, a kick never points
    /// towards the own goal (more than `kick_max_angle_rad` from world +x).
    /// The keeper stands 0.6–1.4 m out and up to 1.5 m to either side of the
    /// goal centre, past the posts (1133b88 had narrowed this to ±1.0 m: a
    /// keeper that starts further than `predicates.far_m` (2 m) from the goal centre
    /// — the domain's corners — first goes back to its area (Go2Area) and
    /// never kicks; that is the machine's rule, not a wrong kick, so such
    /// starts are exempt from having to kick, not from the property).
    #[test]
    fn kicks_never_go_towards_the_own_goal(
        h in -3.1f64..3.1, ox in -4.0f64..0.0, oy in -2.0f64..2.0, kx in 0.6f64..1.4, ky in -1.5f64..1.5,
    ) {
        let field = field::Field::default();
        // In front of its goal, where the keeper plays the ball (kx m out).
        let keeper = Pose2::from_xy_heading(-field.half_length_m() + kx, ky, h);
        let mount = GoalkeeperConfig::ours().kicker.mount_rad();
        let ball = keeper.position + Vector2::from_angle(h + mount) * 0.33;
        let s = scenarios::Scenario {
            keeper_start: keeper,
            ball: scenarios::BallPath::still(ball),
            opponents: vec![Point2::new(ox, oy)],
            duration_s: 6.0,
            ..scenarios::ball_at_kicker(&field)
        };
        let run = scenarios::run(GoalkeeperConfig::ours(), &s, &mut NoNoise);
        // The kick is decided on the pose predicted `lookahead_s` ahead, with the
        // kicker within the facing tolerance of the ball.
        let c = GoalkeeperConfig::ours();
        let limit = c.tasks.kick_max_angle_rad + c.tasks.kick_facing_tolerance_rad;
        let kicks: Vec<_> = run.frames.iter().filter(|f| f.output.kick == messages::KickCommand::Kick).collect();
        // The property must be exercised: the ball lies at the kicker, the keeper
        // kicks — wherever it starts inside its area.
        let from_goal = kx.hypot(ky);
        if from_goal < c.predicates.far_m - 0.05 {
            prop_assert!(!kicks.is_empty(), "no kick in {} frames", run.frames.len());
        }
        for f in kicks {
            let dir = f.keeper.heading() + mount + f.output.twist.angular_radps * c.improvements.lookahead_s;
            prop_assert!(field::angle_difference(dir, 0.0).abs() <= limit + 0.05, "kick at {dir} rad");
        }
    }
}
