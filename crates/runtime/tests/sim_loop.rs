//! The control loop on the simulated robot: recording and replay, the
//! watchdog, a dropped frame, Ctrl-C, the kidnapping test.

mod common;

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use field::{Goal, Point2, Pose2};
use hardware::Timestamp;
use kinematics::Twist;
use runtime::backend;
use runtime::config::Config;
use runtime::recording::{Recorder, Recording, replay};
use runtime::run::{self, EndReason};
use simrobot::Script;

#[test]
fn record_then_replay_reproduces_every_output_bit_for_bit() {
    // Defaults: slipping odometry, camera noise, the stand-in localization on.
    let c = common::config(&["shots.limit=40"]);
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(c.robot.shots.shots().unwrap()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    let stats = common::run(&c, &mut dev, &mut core, Some(&mut rec));
    assert_eq!(rec.finish().unwrap(), stats.cycles);
    assert_eq!(robot.results().len(), 40);

    let recording = Recording::read(&path).unwrap();
    assert_eq!(recording.cycles.len() as u64, stats.cycles);
    assert_eq!(recording.trailing_bytes, 0);
    assert_eq!(replay(&recording).unwrap(), None);

    // The check can fail: one changed bit in one recorded output is found.
    let mut tampered = Recording::read(&path).unwrap();
    let k = tampered.cycles.len() / 2;
    let t = tampered.cycles[k].output.twist;
    tampered.cycles[k].output.twist =
        Twist::new(f64::from_bits(t.linear_mps.to_bits() ^ 1), t.angular_radps);
    assert_eq!(replay(&tampered).unwrap().map(|m| m.cycle), Some(k));

    // A run cut short leaves a readable prefix.
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.gkrec");
    std::fs::write(&cut, &bytes[..bytes.len() - 10]).unwrap();
    let prefix = Recording::read(&cut).unwrap();
    assert_eq!(prefix.cycles.len(), recording.cycles.len() - 1);
    assert!(prefix.trailing_bytes > 0);
    assert_eq!(replay(&prefix).unwrap(), None);
    // Garbage is refused, not a panic.
    std::fs::write(&cut, b"not a recording at all").unwrap();
    assert!(Recording::read(&cut).is_err());
}

/// A ball lying 5 m out in front of the goal, the keeper placed at `keeper`.
fn placed(c: &Config, keeper: Pose2<Goal>) -> Script {
    let to_world = c.keeper.field.goal_to_world();
    Script::PlacedBall {
        ball: to_world.point(Point2::new(0.6, 5.0)),
        keeper: to_world.pose(keeper),
    }
}

fn ms(t: f64) -> Timestamp {
    Timestamp::from_duration(Duration::from_secs_f64(t))
}

#[test]
fn a_camera_outage_stops_the_motors_after_the_watchdog_timeout_and_the_keeper_resumes() {
    let c = common::config(&["max_time_s=3.0"]);
    // Placed off its spot, so it is driving when the camera goes.
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(1.2, 0.6, 0.0)));
    robot.vision_outage(ms(0.5), ms(1.5));
    let stats = common::run(&c, &mut dev, &mut core, None);
    assert_eq!(stats.watchdog_stops, 1, "{stats:?}");
    let delay = Duration::from_nanos(stats.watchdog_delays_ns[0]);
    // Stopped 200 ms after the last valid command, to the physics step (10 ms).
    assert!(
        delay >= Duration::from_millis(200) && delay <= Duration::from_millis(210),
        "{delay:?}"
    );
    assert!(stats.vision_failures > 0);
    // Frames came back: cycles resumed (30 Hz over ~2 s of 3 s).
    assert!(stats.cycles > 50, "{}", stats.cycles);
    assert_eq!(stats.ended_by, Some(EndReason::TimeLimit));
}

#[test]
fn dropped_frames_are_counted_and_the_keeper_carries_on() {
    let c = common::config(&["max_cycles=40"]);
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(1.0, 0.8, 0.0)));
    robot.drop_frames(ms(0.5), 3);
    let stats = common::run(&c, &mut dev, &mut core, None);
    assert_eq!(stats.dropped_frames, 3);
    assert_eq!(stats.cycles, 40);
    // 3 frames at 30 Hz is a 133 ms gap: shorter than the watchdog.
    assert_eq!(stats.watchdog_stops, 0);
}

#[test]
fn a_stop_request_stops_the_motors_before_the_loop_returns() {
    let c = common::config(&[]);
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(0.0, 1.0, 0.0)));
    dev.base.set_velocity(Twist::new(0.5, 0.2)).unwrap();
    assert_ne!(robot.command(), Twist::ZERO);
    let stop = AtomicBool::new(true);
    let stats =
        run::run_alone_until(&mut dev, &mut core, &backend::loop_config(&c), None, &stop).unwrap();
    assert_eq!(stats.ended_by, Some(EndReason::StopRequested));
    assert_eq!(robot.command(), Twist::ZERO);
}

/// The report's kidnapping test (§7): the keeper, lifted and put down away from
/// its place, returns there after self-localizing — with the stand-in
/// localization (true pose + noise) or, `rendered`, the real goal-post localizer
/// on omni frames rendered from the true scene.
fn kidnapping(localization: bool, rendered: bool, record: Option<&std::path::Path>) -> (f64, f64) {
    // Our machine self-localizes when the pose is doubtful and the keeper
    // still; a fix older than 2 s counts as doubtful here (default 30 s).
    let c = common::config(&[
        "max_time_s=4.0",
        "keeper.predicates.max_pose_age_s=2.0",
        if localization {
            "sim.localization.enabled=true"
        } else {
            "sim.localization.enabled=false"
        },
        if rendered {
            "sim_vision=rendered"
        } else {
            "sim_vision=measured"
        },
    ]);
    let start = Pose2::from_xy_heading(0.0, 1.0, 0.0);
    let (robot, mut dev, mut core) = common::sim(&c, placed(&c, start));
    let mut rec = record.map(|p| Recorder::create(p, &core).unwrap());
    common::run(&c, &mut dev, &mut core, rec.as_mut());
    let home = robot.true_pose().unwrap();
    let to_world = c.keeper.field.goal_to_world();
    robot.kidnap(to_world.pose(Pose2::from_xy_heading(-1.2, 1.8, 1.0)));
    let moved = robot.true_pose().unwrap().position.distance(home.position);
    // 10 s after the kidnap. The keeper decides to self-localize just as it is
    // lifted, so its first fix comes from a frame captured *before* the kidnap
    // (0.1 s latency): it re-anchors at its old place, and believes that for ~6 s
    // until it is still again; the second fix (~6 s after the kidnap) brings it
    // home. Before frames were measured at capture time the first fix already
    // showed the new place, and 4 s sufficed.
    let c = Config {
        robot: runtime::config::RobotConfig {
            max_time_s: Some(14.0),
            ..c.robot
        },
        ..c
    };
    common::run(&c, &mut dev, &mut core, rec.as_mut());
    if let Some(r) = rec {
        r.finish().unwrap();
    }
    let back = robot.true_pose().unwrap().position.distance(home.position);
    (moved, back)
}

#[test]
fn kidnapped_keeper_returns_to_its_place_after_self_localization() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("kidnap.gkrec");
    let (moved, back) = kidnapping(true, false, Some(&path));
    assert!(moved > 1.0, "kidnapped only {moved} m");
    assert!(back < 0.25, "still {back} m from its place");
    eprintln!("kidnapped {moved:.2} m; back within {back:.3} m with the stand-in localization");
    // The recording holds the fixes, and replays bit for bit across the two runs
    // (the second run continues the same core).
    let recording = Recording::read(&path).unwrap();
    let fixes = recording
        .cycles
        .iter()
        .filter(|c| c.output.pose_correction.is_some())
        .count();
    assert!(fixes >= 2, "{fixes} fixes");
    assert_eq!(replay(&recording).unwrap(), None);
    // Without a fix it believes its odometry: it follows the ball as seen
    // through its wrong pose and ends up somewhere else.
    let (moved, lost) = kidnapping(false, false, None);
    eprintln!("without localization it ends {lost:.3} m from its place");
    assert!(moved > 1.0);
    assert!(
        lost > 2.0 * back.max(0.15),
        "returned without localization? {lost} m"
    );
}

/// The same with real vision: omni frames rendered from the true scene, the ball
/// found by blob detection and the pose by the goal-post localizer.
#[test]
fn kidnapped_keeper_returns_after_real_self_localization_on_rendered_frames() {
    let (moved, back) = kidnapping(true, true, None);
    eprintln!("kidnapped {moved:.2} m; back within {back:.3} m with vision on rendered frames");
    assert!(moved > 1.0, "kidnapped only {moved} m");
    assert!(back < 0.25, "still {back} m from its place");
}

/// Real vision in the loop, moving: on rendered frames the pose tracker hands
/// the cycle a tracked pose on every frame, so the keeper plays its shots
/// without once stopping to look — though a pose 2 s old counts as doubtful here,
/// and odometry slips (the defaults).
#[test]
fn rendered_frames_give_a_tracked_pose_every_frame_and_the_keeper_never_stops_to_look() {
    let c = common::config(&[
        "shots.limit=6",
        "sim_vision=rendered",
        "keeper.predicates.max_pose_age_s=2.0",
    ]);
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(c.robot.shots.shots().unwrap()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tracked.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    let stats = common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    assert_eq!(robot.results().len(), 6);
    assert_eq!(stats.self_localize_entries, 0);
    assert_eq!(
        stats.track_frames.tracking, stats.cycles,
        "{:?}",
        stats.track_frames
    );
    let recording = Recording::read(&path).unwrap();
    // The keeper moved: odometry path over the run.
    let path_m: f64 = recording
        .cycles
        .windows(2)
        .filter_map(|w| Some((w[0].sensed.odometry?, w[1].sensed.odometry?)))
        .map(|(a, b)| a.pose.position.distance(b.pose.position).min(0.5))
        .sum();
    assert!(path_m > 1.0, "moved only {path_m} m");
    assert!(
        recording
            .cycles
            .iter()
            .all(|k| k.output.trace.behaviour != messages::Behaviour::SelfLocalize)
    );
    assert_eq!(replay(&recording).unwrap(), None);
}

/// Real vision in the loop, lost: carried into the opponent half, where the own
/// goal is 7 m away and the localizer searches its line postures in the own
/// half only, the tracker is contradicted until it declares the track lost; then
/// the keeper stops to look (SelfLocalize) although it sees the ball through its
/// wrong pose and was moving: `pose_lost` needs no `gk_still`.
#[test]
fn a_keeper_carried_where_it_cannot_see_its_goal_loses_the_track_and_stops_to_look() {
    let c = common::config(&["max_time_s=3.0", "sim_vision=rendered"]);
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(0.0, 1.0, 0.0)));
    let before = common::run(&c, &mut dev, &mut core, None);
    assert_eq!(before.self_localize_entries, 0);
    assert_eq!(before.track_frames.lost, 0, "{:?}", before.track_frames);
    let to_world = c.keeper.field.goal_to_world();
    robot.kidnap(to_world.pose(Pose2::from_xy_heading(0.5, 7.0, 2.0)));
    let c = Config {
        robot: runtime::config::RobotConfig {
            max_time_s: Some(10.0),
            ..c.robot
        },
        ..c
    };
    let after = common::run(&c, &mut dev, &mut core, None);
    eprintln!(
        "after the kidnap: {:?}, SelfLocalize entered {} times",
        after.track_frames, after.self_localize_entries
    );
    assert!(after.track_frames.lost > 0, "{:?}", after.track_frames);
    assert!(after.self_localize_entries > 0);
}

/// A base whose odometry never answers (a failed encoder board).
struct NoOdometry(Box<dyn runtime::run::Base>);

impl hardware::DriveBase for NoOdometry {
    fn geometry(&self) -> kinematics::DiffDrive {
        self.0.geometry()
    }
    fn set_wheel_speeds(
        &mut self,
        w: kinematics::WheelSpeeds,
    ) -> Result<(), hardware::HardwareError> {
        self.0.set_wheel_speeds(w)
    }
    fn set_velocity(&mut self, v: Twist) -> Result<(), hardware::HardwareError> {
        self.0.set_velocity(v)
    }
    fn stop(&mut self) -> Result<(), hardware::HardwareError> {
        self.0.stop()
    }
    fn limp(&mut self) -> Result<(), hardware::HardwareError> {
        self.0.limp()
    }
    fn set_acceleration_limits(
        &mut self,
        l: kinematics::AccelerationLimits,
    ) -> Result<(), hardware::HardwareError> {
        self.0.set_acceleration_limits(l)
    }
    fn odometry(&mut self) -> Result<hardware::OdometrySample, hardware::HardwareError> {
        Err(hardware::HardwareError::Disconnected {
            reason: "encoder board".into(),
        })
    }
    fn set_odometry(&mut self, p: Pose2<field::World>) -> Result<(), hardware::HardwareError> {
        self.0.set_odometry(p)
    }
}

impl hardware::RangeSensors for NoOdometry {
    fn ranges(&mut self) -> Result<hardware::RangeSample, hardware::HardwareError> {
        self.0.ranges()
    }
}

#[test]
fn a_failed_odometry_degrades_the_pose_instead_of_stopping_the_keeper() {
    let c = common::config(&["max_cycles=60"]);
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(0.5, 1.0, 0.0)));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("noodo.gkrec");
    // Twenty good cycles, then the odometry dies.
    let first = common::config(&["max_cycles=20"]);
    let mut rec = Recorder::create(&path, &core).unwrap();
    common::run(&first, &mut dev, &mut core, Some(&mut rec));
    dev.base = Box::new(NoOdometry(Box::new(robot.base())));
    let stats = common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    assert_eq!(stats.cycles, 60);
    assert_eq!(stats.odometry_failures, 60);
    assert_eq!(stats.watchdog_stops, 0);
    let recording = Recording::read(&path).unwrap();
    let last = recording.cycles.last().unwrap();
    assert!(last.sensed.odometry.is_none());
    assert_eq!(last.output.trace.fault, None);
    // The keeper knows its pose is doubtful (and keeps running on the last one).
    assert!(
        last.output
            .trace
            .predicates
            .has(messages::Predicate::PoseDoubtful)
    );
    assert_eq!(replay(&recording).unwrap(), None);
}

#[test]
fn the_keeper_publishes_its_pose_ball_role_and_behaviour_to_the_team() {
    use blackboard::{Blackboard, LocalEntry, LocalKey, Role, Team};
    let c = common::config(&["max_cycles=30"]);
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(0.0, 1.0, 0.0)));
    let team = Team::new();
    let mut keeper_board = team.join(1);
    let striker = team.join(2);
    let stop = AtomicBool::new(false);
    run::run(
        &mut dev,
        &mut core,
        &backend::loop_config(&c),
        None,
        &mut keeper_board,
        &stop,
        &mut |_| {},
    )
    .unwrap();
    let mut mates = Vec::new();
    striker.teammates(&mut mates);
    assert_eq!(mates.len(), 1);
    let e = mates[0];
    assert_eq!((e.robot, e.role), (1, Role::Goalkeeper));
    let pose = e.pose.unwrap().pose;
    assert!(pose.position.distance(robot.true_pose().unwrap().position) < 0.2);
    let ball = e.ball.unwrap().position;
    let truth = c.keeper.field.goal_to_world().point(Point2::new(0.6, 5.0));
    assert!(ball.distance(truth) < 0.3, "{ball:?}");
    assert!(matches!(
        keeper_board.local(LocalKey::Trace),
        Some(LocalEntry::Trace(t)) if Some(t.behaviour) == e.behaviour
    ));
    assert_eq!(striker.local(LocalKey::Trace), None);
}

/// The commands the robot held just before and just after the panic.
type AroundPanic = std::sync::Arc<std::sync::Mutex<Option<(Option<Twist>, Twist)>>>;

/// Vision whose driver panics once, on its `at`-th frame; on the call after the
/// panic it notes the command the robot holds.
struct PanickyVision {
    inner: Box<dyn perception::Vision>,
    robot: simrobot::SimRobot,
    calls: u32,
    at: u32,
    before_panic: Option<Twist>,
    after_panic: AroundPanic,
}

impl perception::Vision for PanickyVision {
    fn next_frame(
        &mut self,
        mode: messages::VisionMode,
        timeout: Duration,
    ) -> Result<messages::VisionFrame, hardware::HardwareError> {
        self.calls += 1;
        if self.calls == self.at {
            panic!("simulated vision driver bug");
        }
        if self.calls == self.at - 1 {
            self.before_panic = Some(self.robot.command());
        }
        if self.calls == self.at + 1 {
            *self.after_panic.lock().unwrap() = Some((self.before_panic, self.robot.command()));
        }
        self.inner.next_frame(mode, timeout)
    }
}

#[test]
fn a_panicking_vision_driver_stops_the_motors_and_the_keeper_goes_on() {
    let c = common::config(&["max_cycles=80"]);
    // The ball lies off-centre, so the keeper is moving when the driver panics.
    let (robot, mut dev, mut core) =
        common::sim(&c, placed(&c, Pose2::from_xy_heading(-0.8, 0.6, 0.0)));
    let after_panic: AroundPanic = std::sync::Arc::new(std::sync::Mutex::new(None));
    dev.vision = Box::new(PanickyVision {
        inner: std::mem::replace(&mut dev.vision, Box::new(robot.vision())),
        robot: robot.clone(),
        calls: 0,
        at: 40,
        before_panic: None,
        after_panic: std::sync::Arc::clone(&after_panic),
    });
    let stats = common::run(&c, &mut dev, &mut core, None);
    assert_eq!(stats.panics, 1);
    assert_eq!(stats.cycles, 80, "the loop went on after the panic");
    let (before, after) = after_panic
        .lock()
        .unwrap()
        .expect("the loop read a frame after the panic");
    assert_ne!(
        before,
        Some(Twist::ZERO),
        "the keeper was moving before the panic"
    );
    assert_eq!(after, Twist::ZERO, "motors stopped at once");
}

/// With the keeper's view of every shot partly blocked, the defender's ball
/// reaches the keeper (and only when the keeper has none: the trace says so),
/// and it saves more of the same shots than with its own view alone.
#[test]
fn the_team_ball_fills_in_when_an_occluder_hides_the_ball() {
    use runtime::team_ball::play;
    let on = common::config(&[
        "shots.limit=200",
        "sim.occluder.fraction=0.3",
        "defender.robot_id=2",
    ]);
    let mut off = on.clone();
    off.keeper.improvements.team_ball = false;
    let with = play("team ball", &on).unwrap();
    let without = play("own view", &off).unwrap();
    assert_eq!(without.team_ball_cycles, 0);
    assert!(with.team_ball_cycles > 100, "{}", with.team_ball_cycles);
    assert!(with.team_ball_cycles < with.cycles / 2);
    let saves = |p: &runtime::team_ball::Played| p.count(sim::Outcome::Save);
    assert!(
        saves(&with) > saves(&without),
        "{} vs {}",
        saves(&with),
        saves(&without)
    );
}

#[test]
fn a_ball_hitting_the_keeper_presses_a_bumper_and_the_keeper_doubts_its_pose() {
    // The first 25 grid shots: 2 m/s from 2 m out, most of them into the keeper.
    let c = common::config(&["shots.limit=25"]);
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(c.robot.shots.shots().unwrap()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bumps.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    let touched = robot
        .results()
        .iter()
        .filter(|r| r.result.contact.is_some())
        .count();
    let recording = Recording::read(&path).unwrap();
    let bumped: Vec<_> = recording
        .cycles
        .iter()
        .filter(|k| k.sensed.ranges.is_some_and(|r| r.bumpers.any()))
        .collect();
    assert!(touched >= 5, "only {touched} shots touched the keeper");
    // A bump is felt in the cycle after it (latched until read): one run of
    // bumped cycles per contact — a single cycle for a touch, every cycle while
    // the keeper keeps pushing a ball that rests against it — and at most a few
    // per touched shot (the ball may touch twice).
    let is_bumped: Vec<bool> = recording
        .cycles
        .iter()
        .map(|k| k.sensed.ranges.is_some_and(|r| r.bumpers.any()))
        .collect();
    let runs = is_bumped
        .iter()
        .enumerate()
        .filter(|&(i, &b)| b && (i == 0 || !is_bumped[i - 1]))
        .count();
    assert!(
        runs >= touched / 2 && runs <= 3 * touched,
        "{runs} runs of bumped cycles ({} cycles) for {touched} touches",
        bumped.len()
    );
    for k in &bumped {
        assert!(
            k.output
                .trace
                .predicates
                .has(messages::Predicate::PoseDoubtful),
            "a bump must make the pose doubtful"
        );
    }
    assert_eq!(replay(&recording).unwrap(), None);
}

/// The default game once logged one watchdog stop, after shot 513 of 625:
/// shots 512–514 come straight at the keeper from 2 m at 4 m/s and end (a
/// save) 0.12 s after they start, so shot 513 ends before its first frame is
/// delivered (100 ms camera latency) and runs no cycle; the motors went
/// uncommanded across it for the 200 ms watchdog timeout. A placed robot is
/// stopped on purpose at every restart, so no stale command is left to stop.
#[test]
fn the_default_game_has_no_watchdog_stop_though_a_shot_runs_no_cycle() {
    let c = common::config(&[]);
    let mut shots = c.robot.shots.shots().unwrap();
    assert_eq!(shots.len(), 625);
    // Since the ball bounces off the keeper (issue 9) shots 512–514 no longer end
    // at the touch, so every grid shot runs a cycle; one shot from 0.25 m out at
    // 8 m/s crosses the line in ~0.03 s, before its first frame, and keeps the case.
    shots.insert(
        513,
        sim::Shot {
            start: field::Point2::new(0.6, 0.25),
            aim_x_m: 0.6,
            speed_mps: 8.0,
        },
    );
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(shots));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("game.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    let stats = common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    assert_eq!(robot.results().len(), 626);
    assert_eq!(stats.restarts, 626);
    // A shot without a cycle: fewer first-cycles-after-a-restart than shots.
    let recording = Recording::read(&path).unwrap();
    let firsts = recording.cycles.iter().filter(|c| c.sensed.restart).count();
    assert!(
        firsts < 626,
        "every shot ran a cycle: the cause is elsewhere"
    );
    assert_eq!(stats.watchdog_stops, 0, "{:?}", stats.watchdog_delays_ns);
}
