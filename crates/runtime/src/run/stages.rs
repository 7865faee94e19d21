//! The loop's stages over one loop state: each iteration checks the limits,
//! takes the referee's events, then, when a frame comes, reads the devices,
//! runs the brain, acts, records and publishes; last the watchdog. A stage
//! that catches a panic ends the iteration at once (motors stopped, no
//! watchdog check until the next frame), as the loop always did.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use blackboard::{Blackboard, GlobalEntry, Health, LocalEntry, SensorHealth};
use field::{Odometry, Pose2};
use halt::HaltReport;
use hardware::{HardwareError, Kicker, OdometrySample, Timestamp};
use kinematics::Twist;
use messages::{
    Behaviour, CycleOutput, GameEvent, KickCommand, PoseTrackStatus, TeamBall, VisionFrame,
    VisionMode,
};
use perception::OdometryNews;
use tracing::{debug, error, info, warn};

use super::{CycleEvent, Devices, EndReason, LoopConfig, LoopEvent, RunStats};
use crate::kicker::{CloseReason, ValveGuard};
use crate::safe_start::{Hold, StartGate};
use crate::watchdog::{Outage, STOP_RETRY, Watchdog};
use cycle::{INITIAL_VISION_MODE, RoleBrain, Sensed};
use recording::{RecordError, Recorder};

/// What one run borrows.
pub(super) struct Loop<'a> {
    pub(super) dev: &'a mut Devices,
    pub(super) brain: &'a mut dyn RoleBrain,
    pub(super) config: &'a LoopConfig,
    pub(super) recorder: Option<&'a mut Recorder>,
    pub(super) board: &'a mut dyn Blackboard,
    pub(super) on_event: &'a mut dyn FnMut(LoopEvent<'_>),
}

/// What the loop carries from one iteration to the next.
struct LoopState {
    stats: RunStats,
    dog: Watchdog,
    /// Failed watchdog stops, retried at a bounded rate.
    stop_fail: Outage,
    /// The kicker's valve, closed on every stop.
    valve: ValveGuard,
    gate: StartGate,
    /// The safe start's hold last logged (`None`: nothing logged yet).
    shown_hold: Option<Option<Hold>>,
    /// The vision mode the last cycle asked for.
    mode: VisionMode,
    /// A restart came since the last cycle.
    restart: bool,
    last_sequence: Option<u64>,
    /// The behaviour of the last cycle (counts entries into SelfLocalize).
    behaviour: Option<Behaviour>,
    /// The teammates' entries, a buffer reused every cycle.
    teammates: Vec<GlobalEntry>,
    health: SensorHealth,
    /// The end of `max_time` on the backend's clock.
    deadline: Option<Timestamp>,
    /// The odometry's pose at the last cycle, for Halt's step (`None` after a
    /// placement or a redefinition: a jump no wheel made).
    last_odometry: Option<Pose2<Odometry>>,
    /// The floor mouse's reads are failing (logged once per outage).
    mouse_failing: bool,
}

impl LoopState {
    /// Closes the kicker's valve (if there is a kicker) for `why`, counted.
    fn close_valve(&mut self, kicker: Option<&mut Box<dyn Kicker>>, why: CloseReason) {
        if self.valve.close(kicker, why) {
            self.stats.valve_closes += 1;
        }
    }
}

/// How waiting for a frame ended.
#[expect(
    clippy::large_enum_variant,
    reason = "moved once per cycle on the stack; boxing would allocate every frame"
)]
enum Wait {
    Frame(VisionFrame),
    /// A failure or a timeout: no cycle, the watchdog still looks.
    Nothing,
    /// The vision panicked: the iteration ends here.
    Panicked,
}

impl Loop<'_> {
    /// Iterates until a limit, the game's end or `stop`.
    pub(super) fn run(mut self, stop: &AtomicBool) -> Result<RunStats, RecordError> {
        let mut s = self.start();
        loop {
            if let Some(end) = self.limit(&s, stop) {
                s.stats.ended_by = Some(end);
                break;
            }
            if self.referee(&mut s) {
                s.stats.ended_by = Some(EndReason::GameOver);
                break;
            }
            match self.wait_frame(&mut s) {
                Wait::Panicked => continue,
                Wait::Nothing => {}
                Wait::Frame(frame) => {
                    let t_frame = Instant::now();
                    let sensed = self.read_devices(&mut s, frame);
                    let Some(out) = self.think(&mut s, &sensed) else {
                        continue;
                    };
                    let applied = self.act(&mut s, &sensed, out);
                    s.stats.compute_ns.push(ns(t_frame.elapsed()));
                    s.stats
                        .frame_to_command_ns
                        .push(ts_ns(self.dev.clock.now(), sensed.frame.captured_at));
                    s.mode = applied.vision;
                    self.record(&sensed, &out)?;
                    self.publish(&mut s, &sensed, &out);
                }
            }
            self.watchdog(&mut s);
        }
        self.dev.start_gate = Some(s.gate);
        info!(cycles = s.stats.cycles, "control loop ended");
        Ok(s.stats)
    }

    /// The loop's state at its start; the safe start's gate is the devices'
    /// own when an earlier run left one, else built here, and the operator's
    /// start pose (if any) defines the odometry.
    fn start(&mut self) -> LoopState {
        let gate = match self.dev.start_gate {
            Some(g) => g,
            None => self.first_gate(),
        };
        LoopState {
            stats: RunStats::default(),
            dog: Watchdog::new(self.config.watchdog),
            stop_fail: Outage::default(),
            valve: ValveGuard::default(),
            gate,
            shown_hold: None,
            mode: INITIAL_VISION_MODE,
            restart: false,
            last_sequence: None,
            behaviour: None,
            teammates: Vec::new(),
            health: SensorHealth::default(),
            deadline: self
                .config
                .max_time
                .map(|d| self.dev.clock.now().saturating_add(d)),
            last_odometry: None,
            mouse_failing: false,
        }
    }

    fn first_gate(&mut self) -> StartGate {
        let dev = &mut *self.dev;
        let mut g = StartGate::new(dev.referee.is_some(), self.brain.posed_at_start())
            .with_loss_policy(self.config.referee_loss);
        if let Some(p) = self.config.start_pose {
            match dev.base.set_odometry(p) {
                Ok(()) => {
                    dev.vision.odometry(OdometryNews::Placed {
                        at: dev.clock.now(),
                        pose: p,
                    });
                    g.on_fix();
                }
                Err(e) => warn!("start_pose not set, the pose stays unknown: {e}"),
            }
        }
        g
    }

    /// Why the loop ends before this iteration, if it does.
    fn limit(&self, s: &LoopState, stop: &AtomicBool) -> Option<EndReason> {
        if s.deadline.is_some_and(|d| self.dev.clock.now() >= d) {
            Some(EndReason::TimeLimit)
        } else if stop.load(Ordering::Relaxed) {
            Some(EndReason::StopRequested)
        } else if self.config.max_cycles.is_some_and(|m| s.stats.cycles >= m) {
            Some(EndReason::CycleLimit)
        } else {
            None
        }
    }

    /// Takes the referee's events; true when the game is over.
    fn referee(&mut self, s: &mut LoopState) -> bool {
        let dev = &mut *self.dev;
        let Some(referee) = dev.referee.as_mut() else {
            return false;
        };
        let mut over = false;
        while let Some(ev) = referee.poll() {
            (self.on_event)(LoopEvent::Game(ev));
            s.gate.on_event(&ev);
            // Every stop of play closes the valve (a pulse under way is cut).
            if !matches!(ev, GameEvent::Start) {
                s.close_valve(dev.kicker.as_mut(), CloseReason::Referee);
            }
            match ev {
                GameEvent::Restart { number, placed_at } => {
                    debug!(number, "restart");
                    dev.vision.odometry(OdometryNews::Placed {
                        at: dev.clock.now(),
                        pose: placed_at,
                    });
                    s.last_odometry = None;
                    if let Some(m) = dev.mouse.as_mut() {
                        m.halt.reset();
                    }
                    s.restart = true;
                    s.mode = INITIAL_VISION_MODE;
                    s.stats.restarts += 1;
                    // A placed robot stands: stopped on purpose, nothing for
                    // the watchdog to stop until the next command.
                    if dev.base.stop().is_ok() {
                        s.dog.stopped();
                    }
                }
                GameEvent::Start => debug!("referee: START"),
                GameEvent::Stop(cause) => debug!(?cause, "referee: play stopped"),
                GameEvent::End => over = true,
            }
        }
        let lost_for = referee.link_lost_for();
        if s.gate.on_link(lost_for) {
            s.close_valve(dev.kicker.as_mut(), CloseReason::Referee);
            warn!(
                lost_s = lost_for.map_or(0.0, |d| d.as_secs_f64()),
                "referee link lost: play stopped until the next START"
            );
        }
        over
    }

    /// Waits for the next frame, no longer than the watchdog (or the next
    /// retry of a failing stop) allows.
    fn wait_frame(&mut self, s: &mut LoopState) -> Wait {
        let now = self.dev.clock.now();
        let until = if s.dog.due(now) {
            s.stop_fail.until_next_try(now)
        } else {
            s.dog.remaining(now)
        };
        let timeout = self
            .config
            .frame_timeout
            .min(until)
            .max(Duration::from_millis(1));
        let mode = s.mode;
        let vision = &mut self.dev.vision;
        // A panicking vision driver is caught like a panicking brain: motors
        // stopped, the loop goes on with the next frame.
        let Ok(next) = catch_unwind(AssertUnwindSafe(|| vision.next_frame(mode, timeout))) else {
            s.stats.panics += 1;
            error!("vision panicked: motors stopped");
            let _ = self.dev.base.stop();
            s.close_valve(self.dev.kicker.as_mut(), CloseReason::Panic);
            return Wait::Panicked;
        };
        match next {
            Ok(frame) => Wait::Frame(frame),
            Err(e) => {
                s.stats.vision_failures += 1;
                let timeout = matches!(e, HardwareError::Timeout { .. });
                if s.health.vision == Health::Ok && !timeout {
                    warn!("vision failed, no cycle until frames come back: {e}");
                }
                if !timeout {
                    s.health.vision = Health::Failed;
                }
                Wait::Nothing
            }
        }
    }

    /// Stage 1: the frame with everything else the cycle reads — odometry,
    /// ranges, the teammates' entries.
    fn read_devices(&mut self, s: &mut LoopState, frame: VisionFrame) -> Sensed {
        if let Some(last) = s.last_sequence
            && frame.sequence > last + 1
        {
            let lost = frame.sequence - last - 1;
            s.stats.dropped_frames += lost;
            warn!(lost, "frames dropped");
        }
        s.last_sequence = Some(frame.sequence);
        s.health.vision = Health::Ok;
        let dev = &mut *self.dev;
        let odometry = match dev.base.odometry() {
            Ok(o) => {
                s.health.odometry = Health::Ok;
                dev.vision.odometry(OdometryNews::Reading(o));
                self.board.put_local(LocalEntry::Odometry(o));
                Some(o)
            }
            Err(e) => {
                s.stats.odometry_failures += 1;
                if s.health.odometry == Health::Ok {
                    warn!("odometry failed, pose flagged suspect until it answers: {e}");
                }
                s.health.odometry = Health::Failed;
                None
            }
        };
        let ranges = match dev.base.ranges() {
            Ok(r) => {
                s.health.ranges = Health::Ok;
                self.board.put_local(LocalEntry::Ranges(r));
                Some(r)
            }
            Err(e) => {
                s.health.ranges = Health::Failed;
                debug!("ranges failed: {e}");
                None
            }
        };
        let floor = self.floor(s, odometry.as_ref());
        let dev = &mut *self.dev;
        self.board.teammates(&mut s.teammates);
        Sensed {
            floor,
            now: dev.clock.now(),
            restart: std::mem::take(&mut s.restart),
            frame,
            odometry,
            ranges,
            teammates: s
                .teammates
                .iter()
                .filter_map(|e| e.pose.map(|p| p.pose.position))
                .collect(),
            team_balls: s.teammates.iter().filter_map(team_ball).collect(),
        }
    }

    /// Stage 1b: Halt — the floor mouse against the odometry's step since the
    /// last cycle. Slip, push and lift make the vision's tracker doubt the
    /// odometry over Halt's window; lift also says a kidnap may be under way.
    fn floor(
        &mut self,
        s: &mut LoopState,
        odometry: Option<&OdometrySample>,
    ) -> Option<HaltReport> {
        let dev = &mut *self.dev;
        let mouse = dev.mouse.as_mut()?;
        let now = dev.clock.now();
        let step = odometry.and_then(|o| {
            s.last_odometry
                .map(|p| p.robot_to_frame().inverse().pose(o.pose))
        });
        s.last_odometry = odometry.map(|o| o.pose);
        let motion = match mouse.sensor.motion() {
            Ok(m) => {
                if std::mem::take(&mut s.mouse_failing) {
                    info!(
                        failures = s.stats.floor.failures,
                        "floor mouse answers again"
                    );
                }
                m
            }
            Err(e) => {
                s.stats.floor.failures += 1;
                if !std::mem::replace(&mut s.mouse_failing, true) {
                    warn!("floor mouse failed, gk_still from the wheels until it answers: {e}");
                }
                mouse.halt.reset();
                return None;
            }
        };
        let r = mouse.halt.update(now, motion, step);
        let c = &mut s.stats.floor;
        c.cycles += 1;
        c.still += u64::from(r.still);
        c.slip += u64::from(r.slip);
        c.push += u64::from(r.push);
        c.lift += u64::from(r.lift);
        if r.slip || r.push || r.lift {
            let window = Duration::try_from_secs_f64(mouse.halt.window_s()).unwrap_or_default();
            dev.vision.odometry(OdometryNews::Doubted {
                from: Timestamp::from_duration(now.since_epoch().saturating_sub(window)),
                to: now,
                lifted: r.lift,
            });
        }
        Some(r)
    }

    /// Stage 2: the brain's cycle, and the counters it moves. `None` when it
    /// panicked: motors stopped, the brain started afresh.
    fn think(&mut self, s: &mut LoopState, sensed: &Sensed) -> Option<CycleOutput> {
        let brain = &mut *self.brain;
        let Ok(out) = catch_unwind(AssertUnwindSafe(|| brain.step(sensed))) else {
            s.stats.panics += 1;
            error!("brain panicked: motors stopped, brain restarted");
            let _ = self.dev.base.stop();
            s.close_valve(self.dev.kicker.as_mut(), CloseReason::Panic);
            self.brain.reset(sensed.now);
            return None;
        };
        let st = &mut s.stats;
        if let messages::BallSource::Team { robot } = out.trace.ball_source {
            if st.team_ball_cycles == 0 {
                info!(robot, "using a teammate's ball (the keeper sees none)");
            }
            st.team_ball_cycles += 1;
        }
        if out.pose_correction.is_some() {
            s.gate.on_fix();
        }
        if out.trace.behaviour == Behaviour::SelfLocalize
            && s.behaviour != Some(Behaviour::SelfLocalize)
        {
            st.self_localize_entries += 1;
        }
        s.behaviour = Some(out.trace.behaviour);
        match sensed.frame.tracked.map(|t| t.status) {
            Some(PoseTrackStatus::Tracking) => st.track_frames.tracking += 1,
            Some(PoseTrackStatus::Doubtful) => st.track_frames.doubtful += 1,
            Some(PoseTrackStatus::Lost) => st.track_frames.lost += 1,
            None => {}
        }
        Some(out)
    }

    /// Stage 3: the safe start's verdict on `out`, then the commands to the
    /// hardware in this cycle; returns what was applied.
    fn act(&mut self, s: &mut LoopState, sensed: &Sensed, out: CycleOutput) -> CycleOutput {
        let hold = s.gate.hold();
        if s.shown_hold != Some(hold) {
            match hold {
                Some(h) => warn!("safe start: holding still, {}", h.reason()),
                None if s.shown_hold.is_some() => info!("safe start: the robot plays"),
                None => {}
            }
            s.shown_hold = Some(hold);
        }
        let applied = match hold {
            None => out,
            Some(h) => {
                s.stats.held_cycles += 1;
                held(&out, h)
            }
        };
        self.apply(s, &applied, sensed.odometry.map(|o| o.measured_at));
        applied
    }

    /// Hands the cycle's commands to the hardware.
    fn apply(&mut self, s: &mut LoopState, out: &CycleOutput, odometry_at: Option<Timestamp>) {
        let dev = &mut *self.dev;
        let v = Twist::new(out.twist.linear_mps, out.twist.angular_radps);
        match dev.base.set_velocity(v) {
            Ok(()) => {
                let now = dev.clock.now();
                s.dog.fed(now);
                log_recovery(&mut s.stop_fail, now);
            }
            Err(e) => {
                s.stats.command_failures += 1;
                debug!("motion command failed: {e}");
            }
        }
        if let Some(p) = out.pose_correction {
            match dev.base.set_odometry(p) {
                // The reset pose is the present of the odometry reading it came from.
                Ok(()) => {
                    dev.vision.odometry(OdometryNews::Redefined {
                        at: odometry_at.unwrap_or_else(|| dev.clock.now()),
                        pose: p,
                    });
                    s.last_odometry = None;
                }
                Err(e) => warn!("odometry reset to the self-localization fix failed: {e}"),
            }
        }
        if out.kick == KickCommand::Kick
            && let Some(k) = dev.kicker.as_mut()
        {
            match k.fire(self.config.kick) {
                Ok(()) => s.stats.kicks += 1,
                Err(e) => debug!("kick not fired: {e}"),
            }
        }
        if out.trace.switches_this_cycle > 0
            && let Some(w) = out.trace.last_switch
        {
            debug!(from = ?w.from, to = ?w.to, reason = w.reason(), "behaviour switch");
        }
        if out.vision == VisionMode::SelfLocalization {
            debug!("self-localization requested");
        }
    }

    /// Stage 4: the cycle's inputs and outputs to the recording.
    fn record(&mut self, sensed: &Sensed, out: &CycleOutput) -> Result<(), RecordError> {
        match self.recorder.as_deref_mut() {
            Some(r) => r.cycle(sensed, out),
            None => Ok(()),
        }
    }

    /// Stage 5: the blackboard's entries and the team's, then the caller's event.
    fn publish(&mut self, s: &mut LoopState, sensed: &Sensed, out: &CycleOutput) {
        let board = &mut *self.board;
        board.put_local(LocalEntry::VisionMode(s.mode));
        board.put_local(LocalEntry::Health(s.health));
        board.put_local(LocalEntry::Trace(out.trace));
        board.put_local(LocalEntry::Opponents(self.brain.opponents()));
        board.publish(self.brain.team_entry(board.robot(), sensed, out));
        (self.on_event)(LoopEvent::Cycle(CycleEvent {
            robot: board.robot(),
            sensed,
            output: out,
            estimate: self.brain.pose_estimate(),
            health: s.health,
            stats: &s.stats,
            has_referee: self.dev.referee.is_some(),
        }));
        s.stats.cycles += 1;
    }

    /// Last: stops the motors when no valid command reached the base for the
    /// watchdog's timeout; a failing stop is retried every [`STOP_RETRY`].
    fn watchdog(&mut self, s: &mut LoopState) {
        let now = self.dev.clock.now();
        if !(s.dog.due(now) && s.stop_fail.may_try(now)) {
            return;
        }
        s.close_valve(self.dev.kicker.as_mut(), CloseReason::Watchdog);
        match self.dev.base.stop() {
            Ok(()) => {
                s.dog.stopped();
                s.stats.watchdog_stops += 1;
                s.stats
                    .watchdog_delays_ns
                    .push(ts_ns(now, s.dog.last_valid()));
                warn!(
                    since_s = now.saturating_since(s.dog.last_valid()).as_secs_f64(),
                    "watchdog: no valid command, motors stopped"
                );
                log_recovery(&mut s.stop_fail, now);
            }
            Err(e) => {
                s.stats.stop_failures += 1;
                if s.stop_fail.failed(now, STOP_RETRY) {
                    error!(
                        "watchdog could not stop the motors: {e} (retrying every {} ms; logged once per outage)",
                        STOP_RETRY.as_millis()
                    );
                }
            }
        }
    }
}

/// The cycle's output with the wheels held still (and no kick); without a pose
/// the camera is asked for self-localization.
fn held(out: &CycleOutput, hold: Hold) -> CycleOutput {
    CycleOutput {
        twist: Twist::ZERO,
        kick: KickCommand::Hold,
        vision: match hold {
            Hold::NoPose => VisionMode::SelfLocalization,
            Hold::AwaitingStart | Hold::RefereeLost => out.vision,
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

fn ns(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

fn ts_ns(a: Timestamp, b: Timestamp) -> u64 {
    ns(a.saturating_since(b))
}
