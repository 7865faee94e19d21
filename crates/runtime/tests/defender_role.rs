//! A second role on the same runtime: the defender's brain
//! (`defender::DefenderBrain`, a `cycle::RoleBrain`) run by `runtime::run::run`
//! on a simulated robot of its own — the loop, watchdog, safe start and team
//! wiring the keeper runs on — with a teammate reading what it publishes.

mod common;

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use blackboard::{Blackboard, GlobalEntry, Role, Team};
use defender::{DefenderBrain, DefenderConfig};
use field::{Goal, Point2, Pose2, Vector2, World};
use hardware::Timestamp;
use runtime::backend;
use runtime::config::Config;
use runtime::run::{self, Devices, EndReason, LoopEvent, RunStats};
use sim::ArcStart;
use simrobot::{Arena, Script, SimRobot, Spectator};

/// The defender's simulated robot: the keeper's field and footprint, placed
/// for each shot on the circle through its post.
fn defender_robot(c: &Config, d: &DefenderConfig, script: Script) -> (SimRobot, Devices) {
    let arena = Arena {
        field: c.keeper.field,
        footprint: experiment::scout_footprint(&c.keeper),
        start: ArcStart {
            radius_m: d.pose().position.distance(Point2::new(0.0, 0.0)),
            alpha_star_rad: 0.0,
            ball_gap_m: 0.0,
        },
    };
    backend::simulated_in(c, arena, script).unwrap()
}

/// Runs the defender (robot 2) with a teammate (robot 1) on one in-process
/// team; every entry the teammate read from it, with the cycle it read it in.
fn play(
    c: &Config,
    d: DefenderConfig,
    robot: &SimRobot,
    dev: &mut Devices,
) -> (RunStats, Vec<GlobalEntry>) {
    let team = Team::with_clock(robot.clock(), Duration::from_millis(500));
    let mut board = team.join(2);
    let mate = team.join(1);
    let mut brain = DefenderBrain::new(d, c.keeper.field.world_to_goal()).unwrap();
    let mut heard = Vec::new();
    let stop = AtomicBool::new(false);
    let stats = run::run(
        dev,
        &mut brain,
        &backend::loop_config(c),
        None,
        &mut board,
        &stop,
        &mut |e| {
            if let LoopEvent::Cycle(_) = e
                && let Some(g) = mate.global(2)
            {
                heard.push(g);
            }
        },
    )
    .unwrap();
    (stats, heard)
}

#[test]
fn the_defender_drives_to_its_post_and_tells_the_team_the_ball_in_its_view() {
    let c = common::config(&["max_time_s=8"]);
    let d = DefenderConfig::default();
    let to_world = c.keeper.field.goal_to_world();
    let ball = to_world.point(Point2::<Goal>::new(0.5, 4.0));
    // 1 m off its post, facing along the goal line: the ball is 125° off its
    // axis, outside its 120° view, until it has turned towards its post.
    let placed = to_world.pose(Pose2::<Goal>::from_xy_heading(2.3, 1.4, 0.0));
    let script = Script::PlacedBall {
        ball,
        keeper: placed,
    };
    let (robot, mut dev) = defender_robot(&c, &d, script);
    let (stats, heard) = play(&c, d, &robot, &mut dev);

    assert_eq!(stats.ended_by, Some(EndReason::TimeLimit));
    // 8 s of 30 Hz frames.
    assert!((230..=241).contains(&stats.cycles), "{}", stats.cycles);
    assert_eq!(stats.watchdog_stops, 0);
    let post = to_world.pose(d.pose());
    let end = robot.true_pose().unwrap();
    assert!(
        end.position.distance(post.position) < 0.1,
        "ended at {end:?}, post {post:?}"
    );
    assert!(heard.len() as u64 >= stats.cycles - 1, "{}", heard.len());
    assert!(
        heard
            .iter()
            .all(|e| e.role == Role::Defender && e.behaviour.is_none())
    );
    assert!(
        heard.first().is_some_and(|e| e.ball.is_none()),
        "out of its view at the start"
    );
    let last = heard.last().unwrap();
    let told = last.ball.expect("the ball in view from its post");
    assert!(told.position.distance(ball) < 0.15, "{told:?} vs {ball:?}");
    assert!(told.spread_m.is_some_and(|s| s > 0.0 && s < 0.2));
    let pose = last.pose.unwrap().pose;
    assert!(pose.position.distance(post.position) < 0.15, "{pose:?}");
}

/// The true ball of every physics step.
type BallLog = Arc<Mutex<Vec<(Timestamp, Point2<World>)>>>;

/// Writes the [`BallLog`] shared with the test.
struct Truth(BallLog);

impl Spectator for Truth {
    fn watch(
        &mut self,
        now: Timestamp,
        _shot: Option<usize>,
        ball: Option<(Point2<World>, Vector2<World>)>,
    ) {
        if let (Some((p, _)), Ok(mut v)) = (ball, self.0.lock()) {
            v.push((now, p));
        }
    }
}

#[test]
fn over_shots_the_ball_it_tells_is_where_the_ball_was_when_it_saw_it() {
    let c = common::config(&["shots.limit=12"]);
    let d = DefenderConfig::default();
    let shots = c.robot.shots.shots().unwrap();
    let (robot, mut dev) = defender_robot(&c, &d, Script::Shots(shots));
    let truth = Arc::new(Mutex::new(Vec::new()));
    robot.add_spectator(Box::new(Truth(Arc::clone(&truth))));
    let (stats, heard) = play(&c, d, &robot, &mut dev);

    assert_eq!(stats.ended_by, Some(EndReason::GameOver));
    assert_eq!(stats.restarts, 12);
    let truth = truth.lock().unwrap();
    let at = |t: Timestamp| {
        truth
            .iter()
            .min_by_key(|(s, _)| s.saturating_since(t).max(t.saturating_since(*s)))
            .map(|&(_, p)| p)
    };
    let mut checked = 0;
    let mut worst = 0.0_f64;
    for e in &heard {
        let Some(b) = e.ball else { continue };
        let seen_at = e
            .stamp
            .saturating_since(Timestamp::ZERO)
            .saturating_sub(Duration::from_secs_f64(b.age_s));
        let true_ball = at(Timestamp::from_duration(seen_at)).unwrap();
        // Young tracks are told too: at 30 Hz a first pair's velocity is
        // σ√2/Δt ≈ 1.5 m/s uncertain, and carried over the 0.1 s latency it
        // puts the told ball up to 0.26 m off in a track's first frames (seen
        // after issue 24's contact fix, which changed the rebounds off the
        // defender and so the frame phases the shots start at; 0.15 m had
        // held on the old rebounds). A stale ball, the defender's own
        // position or another shot's ball are metres off.
        assert!(
            b.position.distance(true_ball) < 0.3,
            "told {:?}, the ball was at {true_ball:?}",
            b.position
        );
        worst = worst.max(b.position.distance(true_ball));
        checked += 1;
    }
    eprintln!("{checked} entries with a ball, worst error {worst:.3} m");
    assert!(checked >= 10, "{checked} entries with a ball");
}
