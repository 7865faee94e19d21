//! The scripted scenarios, run through the kinematic loop.

mod common;

use behaviour::scenarios::{self, NoNoise, Run};
use behaviour::{
    Behaviour, Goalkeeper, GoalkeeperConfig, KickCommand, Predicate, Preset, Task, VisionMode,
};
use common::Seeded;
use field::{Field, Point2};

fn keeper(preset: Preset) -> Goalkeeper {
    Goalkeeper::new(GoalkeeperConfig::preset(preset)).expect("presets are valid")
}

fn run(preset: Preset, s: &scenarios::Scenario) -> Run {
    scenarios::run(&mut keeper(preset), s, &mut NoNoise)
}

fn goal_frame(p: Point2<field::World>) -> Point2<field::Goal> {
    Field::default().world_to_goal().point(p)
}

#[test]
fn fast_ball_switches_to_intercept_in_the_same_cycle() {
    let field = Field::default();
    let s = scenarios::fast_approach(&field);
    for preset in [Preset::Ours, Preset::ReportOriginal] {
        let r = run(preset, &s);
        let first = r
            .frames
            .iter()
            .find(|f| {
                let p = f.output.trace.predicates;
                p.has(Predicate::BallInDangerzone) && p.has(Predicate::BallMovingTowardsGoal)
            })
            .unwrap_or_else(|| panic!("{preset:?}: the shot is never recognised"));
        assert_eq!(
            first.output.trace.behaviour,
            Behaviour::InterceptBall,
            "{preset:?} at t = {}",
            first.time_s
        );
        assert_eq!(first.output.trace.switches_this_cycle, 1);
        assert!(
            first.time_s <= 0.8,
            "{preset:?}: shot at 0.5 s recognised only at {}",
            first.time_s
        );
    }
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
    // The report's implementation has no Wait4Ball: it stays in FIND_BALL, standing.
    let r = run(Preset::Report, &scenarios::ball_lost(&field));
    let last = r.frames.last().expect("frames");
    assert_eq!(last.output.trace.task, Task::FindBall);
}

#[test]
fn ghost_blobs_do_not_move_a_keeper_with_a_lost_ball() {
    let field = Field::default();
    let s = scenarios::ghosts_while_lost(&field);
    for seed in 0..5 {
        let r = scenarios::run(&mut keeper(Preset::Ours), &s, &mut Seeded::new(seed));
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
        let r = scenarios::run(&mut keeper(Preset::Ours), &s, &mut Seeded::new(seed));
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
    let r = scenarios::run(&mut keeper(Preset::Report), &s, &mut NoNoise);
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
    assert_eq!(kick.output.vision, VisionMode::Front);
    let mount = GoalkeeperConfig::ours().predicates.kicker_mount_rad;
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
