//! The control loop: one cycle per frame, devices read and commanded in the
//! loop's own thread (the only blocking call is waiting for the frame). Each
//! cycle runs in stages (`stages.rs`): read the devices, run the role's brain,
//! act (safe start, commands), record, publish (blackboard, the caller's
//! event); then the watchdog.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use blackboard::{Blackboard, SensorHealth};
use field::{Pose2, World};
use hardware::{Clock, DriveBase, Kicker, RangeSensors};
use messages::{CycleOutput, GameEvent};
use perception::{Referee, Vision};
use tracing::error;

use crate::safe_start::StartGate;
#[cfg(doc)]
use cycle::CycleCore;
use cycle::{RoleBrain, Sensed};
use recording::{RecordError, Recorder};

mod stages;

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
    /// The floor mouse and Halt's comparison, if the robot has one.
    pub mouse: Option<crate::mouse::FloorMouse>,
    /// Game events, if any.
    pub referee: Option<Box<dyn Referee>>,
    /// The backend's clock.
    pub clock: Arc<dyn Clock>,
    /// The safe start's state, kept across runs on these devices (`None`
    /// before the first run builds it).
    pub start_gate: Option<StartGate>,
}

/// Cycles by Halt's verdict (a cycle may count under several).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FloorCounts {
    /// Cycles compared (the mouse answered).
    pub cycles: u64,
    /// … the floor stood still under the keeper.
    pub still: u64,
    /// … the wheels slipped.
    pub slip: u64,
    /// … the keeper was pushed.
    pub push: u64,
    /// … the keeper was off the floor.
    pub lift: u64,
    /// Reads of the mouse that failed.
    pub failures: u64,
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
    /// What a lost referee link does to the safe start.
    pub referee_loss: crate::safe_start::LossPolicy,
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
    /// Times the loop closed the kicker's valve (referee stops, watchdog
    /// stops, caught panics; the close at the loop's end is not counted).
    pub valve_closes: u64,
    /// What Halt's comparison of the floor mouse with the odometry found.
    pub floor: FloorCounts,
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

/// Runs the loop until the game ends, `max_cycles`, or `stop` is set; the
/// motors are stopped and the kicker's valve closed before it returns,
/// whatever the reason (also on an error).
/// `brain` is the role's: the keeper's [`CycleCore`] or another role's
/// [`RoleBrain`].
///
/// # Errors
/// A recording that cannot be written (the motors are stopped first).
pub fn run(
    dev: &mut Devices,
    brain: &mut dyn RoleBrain,
    config: &LoopConfig,
    recorder: Option<&mut Recorder>,
    board: &mut dyn Blackboard,
    stop: &AtomicBool,
    on_event: &mut dyn FnMut(LoopEvent<'_>),
) -> Result<RunStats, RecordError> {
    let result = stages::Loop {
        dev: &mut *dev,
        brain,
        config,
        recorder,
        board,
        on_event,
    }
    .run(stop);
    // Whatever happened: motors off and the kicker's valve closed before returning.
    if let Err(e) = dev.base.stop() {
        error!("final motor stop failed: {e}");
    }
    if let Some(k) = dev.kicker.as_mut()
        && let Err(e) = k.close()
    {
        error!("closing the kicker's valve at the loop's end failed: {e}");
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
    brain: &mut dyn RoleBrain,
    config: &LoopConfig,
    recorder: Option<&mut Recorder>,
) -> Result<RunStats, RecordError> {
    run_alone_until(dev, brain, config, recorder, &AtomicBool::new(false))
}

/// [`run_alone`] that `stop` also ends.
///
/// # Errors
/// As [`run`].
pub fn run_alone_until(
    dev: &mut Devices,
    brain: &mut dyn RoleBrain,
    config: &LoopConfig,
    recorder: Option<&mut Recorder>,
    stop: &AtomicBool,
) -> Result<RunStats, RecordError> {
    let mut board = blackboard::InProcess::alone(1);
    run(dev, brain, config, recorder, &mut board, stop, &mut |_| {})
}

/// Median of nanosecond samples (`None` when empty).
#[must_use]
pub fn median_ns(samples: &[u64]) -> Option<u64> {
    let mut v = samples.to_vec();
    v.sort_unstable();
    v.get(v.len() / 2).copied()
}
