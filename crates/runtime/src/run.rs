//! The control loop: one cycle per frame, devices read and commanded in the
//! loop's own thread (the only blocking call is waiting for the frame).

use kinematics::Twist;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use blackboard::{
    BallBelief, Blackboard, GlobalEntry, Health, LocalEntry, PoseBelief, Role, SensorHealth,
};
use field::{Pose2, World};
use hardware::{Clock, DriveBase, HardwareError, Kicker, RangeSensors, Timestamp};
use messages::{Behaviour, GameEvent, PoseTrackStatus};
use messages::{CycleOutput, KickCommand, TeamBall, VisionMode};
use perception::{OdometryNews, Referee, Vision};
use tracing::{debug, error, info, warn};

use crate::safe_start::{Hold, StartGate};
use crate::watchdog::{Outage, STOP_RETRY, Watchdog};
use cycle::{CycleCore, INITIAL_VISION_MODE, PoseSourceKind, Sensed};
use recording::{RecordError, Recorder};

/// A drive base with its range sensors (one device on the Scout).
pub trait Base: DriveBase + RangeSensors {}
impl<T: DriveBase + RangeSensors> Base for T {}

/// The devices of one backend.
pub struct Devices {
    /// Drive base, sonars, bumpers.
    pub base: Box<dyn Base>,
    /// Vision (ball, self-localization).
    pub vision: Box<dyn Vision>,
    /// The kicker, if the backend has one.
    pub kicker: Option<Box<dyn Kicker>>,
    /// Game events, if any.
    pub referee: Option<Box<dyn Referee>>,
    /// The backend's clock.
    pub clock: Arc<dyn Clock>,
    /// The safe start's state, kept across runs on these devices (`None`
    /// before the first run builds it).
    pub start_gate: Option<StartGate>,
}

/// Loop settings.
#[derive(Clone, Copy, Debug)]
pub struct LoopConfig {
    /// Motor watchdog timeout.
    pub watchdog: Duration,
    /// Longest wait for one frame.
    pub frame_timeout: Duration,
    /// Kicker valve opening.
    pub kick: Duration,
    /// Stop after this many cycles.
    pub max_cycles: Option<u64>,
    /// Stop after this much time on the backend's clock.
    pub max_time: Option<Duration>,
    /// The operator's word for where the robot stands at start-up (odometry
    /// is defined there): the safe start's pose without a fix.
    pub start_pose: Option<Pose2<World>>,
}

/// Frames by the pose tracker's status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TrackFrames {
    /// Tracked.
    pub tracking: u64,
    /// Contradicted by the frame.
    pub doubtful: u64,
    /// No pose.
    pub lost: u64,
}

/// Counters and timings of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Control cycles run.
    pub cycles: u64,
    /// Frames lost (gaps in the frame sequence).
    pub dropped_frames: u64,
    /// Waits for a frame that failed or timed out.
    pub vision_failures: u64,
    /// Odometry reads that failed.
    pub odometry_failures: u64,
    /// Motion commands the base refused.
    pub command_failures: u64,
    /// Times the watchdog stopped the motors.
    pub watchdog_stops: u64,
    /// Watchdog stops the base refused (retried every `STOP_RETRY`).
    pub stop_failures: u64,
    /// Cycles the safe start held the wheels still (no pose, no START, STOP).
    pub held_cycles: u64,
    /// For each watchdog stop: time since the last valid command, backend clock, ns.
    pub watchdog_delays_ns: Vec<u64>,
    /// Caught panics of the behaviour or the vision.
    pub panics: u64,
    /// Restarts.
    pub restarts: u64,
    /// Kicks fired.
    pub kicks: u64,
    /// Cycles whose ball detection was a teammate's (the keeper had none).
    pub team_ball_cycles: u64,
    /// Times the keeper entered SelfLocalize (stopped to look).
    pub self_localize_entries: u64,
    /// Frames whose tracked pose was tracking / doubtful / lost (all 0 from a
    /// vision without a pose tracker).
    pub track_frames: TrackFrames,
    /// Wall-clock compute per cycle (frame in hand → command handed to the base), ns.
    pub compute_ns: Vec<u64>,
    /// Backend-clock time from a frame's capture to its command reaching the base, ns.
    pub frame_to_command_ns: Vec<u64>,
    /// Why the loop ended.
    pub ended_by: Option<EndReason>,
}

/// Why the loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndReason {
    /// The referee ended the game.
    GameOver,
    /// `max_cycles` reached.
    CycleLimit,
    /// `max_time` reached.
    TimeLimit,
    /// Ctrl-C or another stop request.
    StopRequested,
}

/// Something the caller may want to show.
#[derive(Clone, Copy, Debug)]
pub enum LoopEvent<'a> {
    /// A referee event was taken.
    Game(GameEvent),
    /// A cycle ran (after its commands were applied and recorded).
    Cycle(CycleEvent<'a>),
}

/// One finished cycle, borrowed from the loop: a caller that shows it copies
/// what it needs (see `recording::Snapshot`), one that does not pays nothing.
#[derive(Clone, Copy, Debug)]
pub struct CycleEvent<'a> {
    /// Blackboard id of this robot.
    pub robot: u8,
    /// What the cycle read.
    pub sensed: &'a Sensed,
    /// What it produced.
    pub output: &'a CycleOutput,
    /// The pose estimate the keeper was given.
    pub estimate: Option<messages::PoseEstimate>,
    /// Device health this cycle.
    pub health: SensorHealth,
    /// Counters so far (this cycle not yet counted in `cycles`).
    pub stats: &'a RunStats,
    /// The backend has a referee.
    pub has_referee: bool,
}

fn ts_ns(a: Timestamp, b: Timestamp) -> u64 {
    u64::try_from(a.saturating_since(b).as_nanos()).unwrap_or(u64::MAX)
}

/// Runs the loop until the game ends, `max_cycles`, or `stop` is set; the
/// motors are stopped before it returns, whatever the reason (also on an error).
///
/// # Errors
/// A recording that cannot be written (the motors are stopped first).
#[allow(clippy::too_many_lines)]
pub fn run(
    dev: &mut Devices,
    core: &mut CycleCore,
    config: &LoopConfig,
    mut recorder: Option<&mut Recorder>,
    board: &mut dyn Blackboard,
    stop: &AtomicBool,
    on_event: &mut dyn FnMut(LoopEvent<'_>),
) -> Result<RunStats, RecordError> {
    let result = run_inner(dev, core, config, &mut recorder, board, stop, on_event);
    // Whatever happened: motors off before returning.
    if let Err(e) = dev.base.stop() {
        error!("final motor stop failed: {e}");
    }
    result
}

/// [`run`] for a robot alone (its own blackboard, no teammates) that nobody
/// stops: the loop ends with the game, `max_cycles` or `max_time`.
///
/// # Errors
/// As [`run`].
pub fn run_alone(
    dev: &mut Devices,
    core: &mut CycleCore,
    config: &LoopConfig,
    recorder: Option<&mut Recorder>,
) -> Result<RunStats, RecordError> {
    let mut board = blackboard::InProcess::alone(1);
    let stop = AtomicBool::new(false);
    run(dev, core, config, recorder, &mut board, &stop, &mut |_| {})
}

fn run_inner(
    dev: &mut Devices,
    core: &mut CycleCore,
    config: &LoopConfig,
    recorder: &mut Option<&mut Recorder>,
    board: &mut dyn Blackboard,
    stop: &AtomicBool,
    on_event: &mut dyn FnMut(LoopEvent<'_>),
) -> Result<RunStats, RecordError> {
    let mut stats = RunStats::default();
    let mut dog = Watchdog::new(config.watchdog);
    let mut stop_fail = Outage::default();
    let mut gate = match dev.start_gate {
        Some(g) => g,
        None => {
            let mut g = StartGate::new(
                dev.referee.is_some(),
                core.config().pose_source == PoseSourceKind::Truth,
            );
            if let Some(p) = config.start_pose {
                match dev.base.set_odometry(p) {
                    Ok(()) => {
                        dev.vision.odometry(OdometryNews::Placed {
                            at: dev.clock.now(),
                            pose: p,
                        });
                        g.on_fix();
                    }
                    Err(e) => warn!("robot.start_pose not set, the pose stays unknown: {e}"),
                }
            }
            g
        }
    };
    let mut shown_hold: Option<Option<Hold>> = None;
    let mut mode = INITIAL_VISION_MODE;
    let mut restart = false;
    let mut last_sequence: Option<u64> = None;
    let mut behaviour: Option<Behaviour> = None;
    let mut teammates = Vec::new();
    let mut health = SensorHealth::default();
    let deadline = config.max_time.map(|d| dev.clock.now().saturating_add(d));
    loop {
        if deadline.is_some_and(|d| dev.clock.now() >= d) {
            stats.ended_by = Some(EndReason::TimeLimit);
            break;
        }
        if stop.load(Ordering::Relaxed) {
            stats.ended_by = Some(EndReason::StopRequested);
            break;
        }
        if config.max_cycles.is_some_and(|m| stats.cycles >= m) {
            stats.ended_by = Some(EndReason::CycleLimit);
            break;
        }
        if let Some(referee) = dev.referee.as_mut() {
            let mut over = false;
            while let Some(ev) = referee.poll() {
                on_event(LoopEvent::Game(ev));
                gate.on_event(&ev);
                match ev {
                    GameEvent::Restart { number, placed_at } => {
                        debug!(number, "restart");
                        dev.vision.odometry(OdometryNews::Placed {
                            at: dev.clock.now(),
                            pose: placed_at,
                        });
                        restart = true;
                        mode = INITIAL_VISION_MODE;
                        stats.restarts += 1;
                        // A placed robot stands: stopped on purpose, nothing
                        // for the watchdog to stop until the next command.
                        if dev.base.stop().is_ok() {
                            dog.stopped();
                        }
                    }
                    GameEvent::Start => debug!("referee: START"),
                    GameEvent::Stop(cause) => debug!(?cause, "referee: play stopped"),
                    GameEvent::End => over = true,
                }
            }
            if over {
                stats.ended_by = Some(EndReason::GameOver);
                break;
            }
        }
        // Wake for the watchdog, or for the next stop attempt while one fails.
        let now = dev.clock.now();
        let until = if dog.due(now) {
            stop_fail.until_next_try(now)
        } else {
            dog.remaining(now)
        };
        let timeout = config
            .frame_timeout
            .min(until)
            .max(Duration::from_millis(1));
        // A panicking vision driver is caught like a panicking behaviour: motors
        // stopped, the loop goes on with the next frame.
        let Ok(next) = catch_unwind(AssertUnwindSafe(|| dev.vision.next_frame(mode, timeout)))
        else {
            stats.panics += 1;
            error!("vision panicked: motors stopped");
            let _ = dev.base.stop();
            continue;
        };
        match next {
            Ok(frame) => {
                let t_frame = Instant::now();
                if let Some(last) = last_sequence
                    && frame.sequence > last + 1
                {
                    let lost = frame.sequence - last - 1;
                    stats.dropped_frames += lost;
                    warn!(lost, "frames dropped");
                }
                last_sequence = Some(frame.sequence);
                health.vision = Health::Ok;
                let odometry = match dev.base.odometry() {
                    Ok(o) => {
                        health.odometry = Health::Ok;
                        dev.vision.odometry(OdometryNews::Reading(o));
                        board.put_local(LocalEntry::Odometry(o));
                        Some(o)
                    }
                    Err(e) => {
                        stats.odometry_failures += 1;
                        if health.odometry == Health::Ok {
                            warn!("odometry failed, pose flagged suspect until it answers: {e}");
                        }
                        health.odometry = Health::Failed;
                        None
                    }
                };
                let ranges = match dev.base.ranges() {
                    Ok(r) => {
                        health.ranges = Health::Ok;
                        board.put_local(LocalEntry::Ranges(r));
                        Some(r)
                    }
                    Err(e) => {
                        health.ranges = Health::Failed;
                        debug!("ranges failed: {e}");
                        None
                    }
                };
                board.teammates(&mut teammates);
                let sensed = Sensed {
                    now: dev.clock.now(),
                    restart: std::mem::take(&mut restart),
                    frame,
                    odometry,
                    ranges,
                    teammates: teammates
                        .iter()
                        .filter_map(|e| e.pose.map(|p| p.pose.position))
                        .collect(),
                    team_balls: teammates.iter().filter_map(team_ball).collect(),
                };
                let out = match catch_unwind(AssertUnwindSafe(|| core.step(&sensed))) {
                    Ok(out) => out,
                    Err(_) => {
                        stats.panics += 1;
                        error!("behaviour panicked: motors stopped, keeper restarted");
                        let _ = dev.base.stop();
                        core.reset(sensed.now);
                        continue;
                    }
                };
                if let messages::BallSource::Team { robot } = out.trace.ball_source {
                    if stats.team_ball_cycles == 0 {
                        info!(robot, "using a teammate's ball (the keeper sees none)");
                    }
                    stats.team_ball_cycles += 1;
                }
                if out.pose_correction.is_some() {
                    gate.on_fix();
                }
                if out.trace.behaviour == Behaviour::SelfLocalize
                    && behaviour != Some(Behaviour::SelfLocalize)
                {
                    stats.self_localize_entries += 1;
                }
                behaviour = Some(out.trace.behaviour);
                match sensed.frame.tracked.map(|t| t.status) {
                    Some(PoseTrackStatus::Tracking) => stats.track_frames.tracking += 1,
                    Some(PoseTrackStatus::Doubtful) => stats.track_frames.doubtful += 1,
                    Some(PoseTrackStatus::Lost) => stats.track_frames.lost += 1,
                    None => {}
                }
                let hold = gate.hold();
                if shown_hold != Some(hold) {
                    match hold {
                        Some(h) => warn!("safe start: holding still, {}", h.reason()),
                        None if shown_hold.is_some() => info!("safe start: the keeper plays"),
                        None => {}
                    }
                    shown_hold = Some(hold);
                }
                let applied = match hold {
                    None => out,
                    Some(h) => {
                        stats.held_cycles += 1;
                        held(&out, h)
                    }
                };
                apply(
                    dev,
                    &applied,
                    sensed.odometry.map(|o| o.measured_at),
                    config,
                    &mut dog,
                    &mut stop_fail,
                    &mut stats,
                );
                stats
                    .compute_ns
                    .push(u64::try_from(t_frame.elapsed().as_nanos()).unwrap_or(u64::MAX));
                stats
                    .frame_to_command_ns
                    .push(ts_ns(dev.clock.now(), sensed.frame.captured_at));
                mode = applied.vision;
                board.put_local(LocalEntry::VisionMode(mode));
                board.put_local(LocalEntry::Health(health));
                board.put_local(LocalEntry::Trace(out.trace));
                board.put_local(LocalEntry::Opponents(core.opponents()));
                board.publish(global_entry(board.robot(), &sensed, core, &out));
                if let Some(r) = recorder.as_deref_mut() {
                    r.cycle(&sensed, &out)?;
                }
                on_event(LoopEvent::Cycle(CycleEvent {
                    robot: board.robot(),
                    sensed: &sensed,
                    output: &out,
                    estimate: core.pose_estimate(),
                    health,
                    stats: &stats,
                    has_referee: dev.referee.is_some(),
                }));
                stats.cycles += 1;
            }
            Err(e) => {
                stats.vision_failures += 1;
                if health.vision == Health::Ok && !matches!(e, HardwareError::Timeout { .. }) {
                    warn!("vision failed, no cycle until frames come back: {e}");
                }
                if !matches!(e, HardwareError::Timeout { .. }) {
                    health.vision = Health::Failed;
                }
            }
        }
        let now = dev.clock.now();
        if dog.due(now) && stop_fail.may_try(now) {
            match dev.base.stop() {
                Ok(()) => {
                    dog.stopped();
                    stats.watchdog_stops += 1;
                    stats.watchdog_delays_ns.push(ts_ns(now, dog.last_valid()));
                    warn!(
                        since_s = now.saturating_since(dog.last_valid()).as_secs_f64(),
                        "watchdog: no valid command, motors stopped"
                    );
                    log_recovery(&mut stop_fail, now);
                }
                Err(e) => {
                    stats.stop_failures += 1;
                    if stop_fail.failed(now, STOP_RETRY) {
                        error!(
                            "watchdog could not stop the motors: {e} (retrying every {} ms; logged once per outage)",
                            STOP_RETRY.as_millis()
                        );
                    }
                }
            }
        }
    }
    dev.start_gate = Some(gate);
    info!(cycles = stats.cycles, "control loop ended");
    Ok(stats)
}

/// The cycle's output with the wheels held still (and no kick); without a pose
/// the camera is asked for self-localization.
fn held(out: &CycleOutput, hold: Hold) -> CycleOutput {
    CycleOutput {
        twist: Twist::ZERO,
        kick: KickCommand::Hold,
        vision: match hold {
            Hold::NoPose => VisionMode::SelfLocalization,
            Hold::AwaitingStart => out.vision,
        },
        ..*out
    }
}

/// Logs the end of a run of failed stops, once, with its count.
fn log_recovery(stop_fail: &mut Outage, now: Timestamp) {
    if let Some((failures, lasted)) = stop_fail.recovered(now) {
        warn!(
            failures,
            lasted_s = lasted.as_secs_f64(),
            "watchdog: the base answers again after failed stops"
        );
    }
}

/// Hands the cycle's commands to the hardware, in this cycle.
fn apply(
    dev: &mut Devices,
    out: &CycleOutput,
    odometry_at: Option<Timestamp>,
    config: &LoopConfig,
    dog: &mut Watchdog,
    stop_fail: &mut Outage,
    stats: &mut RunStats,
) {
    let v = Twist::new(out.twist.linear_mps, out.twist.angular_radps);
    match dev.base.set_velocity(v) {
        Ok(()) => {
            let now = dev.clock.now();
            dog.fed(now);
            log_recovery(stop_fail, now);
        }
        Err(e) => {
            stats.command_failures += 1;
            debug!("motion command failed: {e}");
        }
    }
    if let Some(p) = out.pose_correction {
        match dev.base.set_odometry(p) {
            // The reset pose is the present of the odometry reading it came from.
            Ok(()) => dev.vision.odometry(OdometryNews::Redefined {
                at: odometry_at.unwrap_or_else(|| dev.clock.now()),
                pose: p,
            }),
            Err(e) => warn!("odometry reset to the self-localization fix failed: {e}"),
        }
    }
    if out.kick == KickCommand::Kick
        && let Some(k) = dev.kicker.as_mut()
    {
        match k.fire(config.kick) {
            Ok(()) => stats.kicks += 1,
            Err(e) => debug!("kick not fired: {e}"),
        }
    }
    if out.trace.switches_this_cycle > 0
        && let Some(s) = out.trace.last_switch
    {
        debug!(from = ?s.from, to = ?s.to, reason = s.reason(), "behaviour switch");
    }
    if out.vision == VisionMode::SelfLocalization {
        debug!("self-localization requested");
    }
}

/// A teammate's ball belief as the cycle takes it.
fn team_ball(e: &GlobalEntry) -> Option<TeamBall> {
    e.ball.map(|b| TeamBall {
        robot: e.robot,
        position: b.position,
        velocity_mps: b.velocity_mps,
        age_s: b.age_s,
        spread_m: b.spread_m,
    })
}

fn global_entry(robot: u8, s: &Sensed, core: &CycleCore, out: &CycleOutput) -> GlobalEntry {
    let b = out.trace.ball;
    GlobalEntry {
        robot,
        stamp: s.now,
        pose: core.pose_estimate().map(|e| PoseBelief {
            pose: e.pose,
            source: e.source,
            age_s: e.age_s,
        }),
        ball: b.is_valid().then_some(BallBelief {
            position: b.position,
            velocity_mps: b.velocity.map(|v| v.velocity_mps),
            age_s: b.age_s,
            spread_m: b.position_std_m,
        }),
        role: Role::Goalkeeper,
        behaviour: Some(out.trace.behaviour),
    }
}

/// Median of nanosecond samples (`None` when empty).
#[must_use]
pub fn median_ns(samples: &[u64]) -> Option<u64> {
    let mut v = samples.to_vec();
    v.sort_unstable();
    v.get(v.len() / 2).copied()
}
