//! The Scout's base in its own thread: the serial link blocks (a reply takes
//! ~12 ms at 38 400 baud, a missing one the full reply wait of 1 s), so the
//! control loop never talks to it directly. The loop leaves its commands in
//! slots where the newest replaces an older one not yet sent (the freshest
//! command wins; nothing stale is replayed), and reads the latest odometry and
//! ranges from a shared slot.
//!
//! A motion command counts as delivered only when the robot answered it: the
//! thread's own [`Watchdog`] is fed by those replies, and the loop's calls
//! return `Ok` only while the base answers (its last reply to a motion command
//! is younger than `max_age`), so the loop's watchdog is fed by replies too.
//! If no motion command is answered for the timeout (the loop stalled, vision
//! hung, the link died), the thread stops the motors, retrying a failed stop
//! every [`STOP_RETRY`] and logging once per outage; if the link itself is dead,
//! the Scout's CONF_TM timeout (set at every connect) stops the robot by itself.

use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use field::{Pose2, World};
use hardware::{
    Clock, DriveBase, HardwareError, OdometrySample, RangeSample, RangeSensors, Timestamp,
};
use kinematics::{AccelerationLimits, DiffDrive, Twist, WheelSpeeds};
use tracing::{info, warn};

use crate::watchdog::{Outage, STOP_RETRY, Watchdog};

/// What the wheels should do; the newest one is sent.
#[derive(Clone, Copy, Debug)]
enum Drive {
    /// With the time it was handed over, for the latency figures.
    Velocity(Twist, Timestamp),
    Wheels(WheelSpeeds),
    Stop,
    Limp,
}

impl Drive {
    const fn is_motion(self) -> bool {
        matches!(self, Self::Velocity(..) | Self::Wheels(_))
    }
}

/// Commands waiting for the thread: one slot each, newest wins.
#[derive(Default)]
struct Slots {
    drive: Option<Drive>,
    accel: Option<AccelerationLimits>,
    odometry: Option<Pose2<World>>,
    closed: bool,
    /// Drive commands replaced by a newer one before they were sent.
    superseded: u64,
}

impl Slots {
    const fn is_empty(&self) -> bool {
        self.drive.is_none() && self.accel.is_none() && self.odometry.is_none()
    }
}

#[derive(Default)]
struct Latest {
    odometry: Option<OdometrySample>,
    ranges: Option<RangeSample>,
    /// When the robot last answered a motion or stop command.
    last_ack: Option<Timestamp>,
    /// The current failure, while the link fails.
    last_error: Option<String>,
    watchdog_stops: u64,
    commands_sent: u64,
    ack_ns: Vec<u64>,
}

/// Counters of the base thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BaseStats {
    /// Times the thread's watchdog stopped the motors.
    pub watchdog_stops: u64,
    /// Motion commands the robot answered.
    pub commands_sent: u64,
    /// Commands replaced by a newer one before they were sent.
    pub superseded: u64,
}

struct Shared {
    slots: Mutex<Slots>,
    wake: Condvar,
    latest: Mutex<Latest>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Reads the base thread's figures.
#[derive(Clone)]
pub struct BaseMonitor {
    shared: Arc<Shared>,
}

impl BaseMonitor {
    /// For each motion command the robot answered: time from its hand-over by
    /// the loop to the robot's reply, ns (the first 100 000).
    #[must_use]
    pub fn ack_latencies_ns(&self) -> Vec<u64> {
        lock(&self.shared.latest).ack_ns.clone()
    }
}

/// Most latency samples kept.
const MAX_SAMPLES: usize = 100_000;

/// The loop's handle on the base thread; implements `DriveBase` and
/// `RangeSensors` without blocking.
pub struct ThreadedBase {
    shared: Arc<Shared>,
    geometry: DiffDrive,
    clock: Arc<dyn Clock>,
    max_age: Duration,
    thread: Option<JoinHandle<()>>,
}

impl ThreadedBase {
    /// Starts the thread owning `base`. Readings (and replies) older than
    /// `max_age` count as failed. The thread logs to the caller's tracing
    /// subscriber.
    ///
    /// # Errors
    /// When the thread cannot be spawned.
    pub fn spawn<B: DriveBase + RangeSensors + 'static>(
        base: B,
        clock: Arc<dyn Clock>,
        watchdog: Duration,
        max_age: Duration,
    ) -> std::io::Result<Self> {
        let shared = Arc::new(Shared {
            slots: Mutex::new(Slots::default()),
            wake: Condvar::new(),
            latest: Mutex::new(Latest::default()),
        });
        let geometry = base.geometry();
        let dispatch = tracing::dispatcher::get_default(Clone::clone);
        let thread = {
            let shared = Arc::clone(&shared);
            let clock = Arc::clone(&clock);
            std::thread::Builder::new()
                .name("scout-base".into())
                .spawn(move || {
                    tracing::dispatcher::with_default(&dispatch, || {
                        serve(base, &shared, clock.as_ref(), watchdog);
                    });
                })?
        };
        Ok(Self {
            shared,
            geometry,
            clock,
            max_age,
            thread: Some(thread),
        })
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> BaseStats {
        let superseded = lock(&self.shared.slots).superseded;
        let l = lock(&self.shared.latest);
        BaseStats {
            watchdog_stops: l.watchdog_stops,
            commands_sent: l.commands_sent,
            superseded,
        }
    }

    fn post(&self, f: impl FnOnce(&mut Slots)) -> Result<(), HardwareError> {
        let mut s = lock(&self.shared.slots);
        if s.closed {
            return Err(HardwareError::Disconnected {
                reason: "base thread stopped".into(),
            });
        }
        f(&mut s);
        drop(s);
        self.shared.wake.notify_one();
        Ok(())
    }

    /// Leaves `drive` for the thread; `Ok` while the robot answers.
    fn drive(&self, drive: Drive) -> Result<(), HardwareError> {
        self.post(|s| {
            if s.drive.replace(drive).is_some() {
                s.superseded += 1;
            }
        })?;
        self.answering()
    }

    /// `Ok` if the robot answered a motion or stop command within `max_age`.
    fn answering(&self) -> Result<(), HardwareError> {
        let now = self.clock.now();
        let l = lock(&self.shared.latest);
        match l.last_ack {
            Some(at) if now.saturating_since(at) <= self.max_age => Ok(()),
            _ => Err(HardwareError::Disconnected {
                reason: l.last_error.clone().unwrap_or_else(|| {
                    format!(
                        "the base has not answered a command for {} ms",
                        self.max_age.as_millis()
                    )
                }),
            }),
        }
    }

    fn fresh<T: Copy>(
        &self,
        get: impl Fn(&Latest) -> Option<(T, Timestamp)>,
    ) -> Result<T, HardwareError> {
        let now = self.clock.now();
        match get(&lock(&self.shared.latest)) {
            Some((v, at)) if now.saturating_since(at) <= self.max_age => Ok(v),
            _ => Err(HardwareError::Timeout {
                operation: "base reading",
                after: self.max_age,
            }),
        }
    }

    /// A handle that reads the thread's figures after the base has been handed
    /// to the loop.
    #[must_use]
    pub fn monitor(&self) -> BaseMonitor {
        BaseMonitor {
            shared: Arc::clone(&self.shared),
        }
    }

    /// Stops the motors, then ends the thread and waits for it.
    pub fn shutdown(&mut self) {
        {
            let mut s = lock(&self.shared.slots);
            s.drive = Some(Drive::Stop);
            s.closed = true;
        }
        self.shared.wake.notify_one();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for ThreadedBase {
    fn drop(&mut self) {
        self.shutdown();
    }
}

impl DriveBase for ThreadedBase {
    fn geometry(&self) -> DiffDrive {
        self.geometry
    }
    fn set_wheel_speeds(&mut self, wheels: WheelSpeeds) -> Result<(), HardwareError> {
        self.drive(Drive::Wheels(wheels.validate()?))
    }
    fn set_velocity(&mut self, velocity: Twist) -> Result<(), HardwareError> {
        let now = self.clock.now();
        self.drive(Drive::Velocity(velocity.validate()?, now))
    }
    fn stop(&mut self) -> Result<(), HardwareError> {
        self.drive(Drive::Stop)
    }
    fn limp(&mut self) -> Result<(), HardwareError> {
        self.drive(Drive::Limp)
    }
    /// Queued; sent before the next drive command.
    fn set_acceleration_limits(&mut self, limits: AccelerationLimits) -> Result<(), HardwareError> {
        self.post(|s| s.accel = Some(limits))
    }
    fn odometry(&mut self) -> Result<OdometrySample, HardwareError> {
        self.fresh(|l| l.odometry.map(|o| (o, o.measured_at)))
    }
    /// Queued; sent before the next drive command.
    fn set_odometry(&mut self, pose: Pose2<World>) -> Result<(), HardwareError> {
        self.post(|s| s.odometry = Some(pose))
    }
}

impl RangeSensors for ThreadedBase {
    fn ranges(&mut self) -> Result<RangeSample, HardwareError> {
        self.fresh(|l| l.ranges.map(|r| (r, r.measured_at)))
    }
}

/// How often the thread reads the sensors when no command comes.
const IDLE_POLL: Duration = Duration::from_millis(20);

/// The thread's view of the link: one outage log for every exchange.
struct LinkLog {
    outage: Outage,
}

impl LinkLog {
    fn note<T>(&mut self, latest: &Mutex<Latest>, now: Timestamp, r: &Result<T, HardwareError>) {
        match r {
            Ok(_) => {
                if let Some((failures, lasted)) = self.outage.recovered(now) {
                    info!(
                        failures,
                        lasted_s = lasted.as_secs_f64(),
                        "scout base answering again"
                    );
                }
                lock(latest).last_error = None;
            }
            Err(e) => {
                if self.outage.failed(now, STOP_RETRY) {
                    warn!("scout base: {e} (logged once per outage; the robot's CONF_TM stops it)");
                }
                lock(latest).last_error = Some(e.to_string());
            }
        }
    }
}

fn ns_since(now: Timestamp, at: Timestamp) -> u64 {
    u64::try_from(now.saturating_since(at).as_nanos()).unwrap_or(u64::MAX)
}

/// The thread's own state: its watchdog and the stop it owes.
struct Server<'a, B> {
    base: B,
    shared: &'a Shared,
    clock: &'a dyn Clock,
    dog: Watchdog,
    /// A stop owed (by the watchdog or a failed stop command), retried at a
    /// bounded rate until the robot answers it: `Some(by_watchdog)`.
    stop_owed: Option<bool>,
    stop_tries: Outage,
    log: LinkLog,
}

/// What the loop left in the slots.
struct Taken {
    drive: Option<Drive>,
    accel: Option<AccelerationLimits>,
    odometry: Option<Pose2<World>>,
    closed: bool,
}

fn serve<B: DriveBase + RangeSensors>(
    base: B,
    shared: &Shared,
    clock: &dyn Clock,
    timeout: Duration,
) {
    let mut server = Server {
        base,
        shared,
        clock,
        dog: Watchdog::new(timeout),
        stop_owed: None,
        stop_tries: Outage::default(),
        log: LinkLog {
            outage: Outage::default(),
        },
    };
    loop {
        let taken = server.wait();
        server.send_settings(&taken);
        if let Some(d) = taken.drive {
            server.drive(d);
        }
        if taken.closed {
            // The shutdown's stop was sent above; once more if it failed.
            if server.stop_owed.is_some() {
                let _ = server.base.stop();
            }
            return;
        }
        server.pay_stop();
        server.read_sensors();
    }
}

impl<B: DriveBase + RangeSensors> Server<'_, B> {
    /// Waits for a command, the watchdog, the next stop retry or the idle poll.
    fn wait(&self) -> Taken {
        let now = self.clock.now();
        let wait = self
            .dog
            .remaining(now)
            .min(IDLE_POLL)
            .min(if self.stop_owed.is_some() {
                self.stop_tries.until_next_try(now)
            } else {
                IDLE_POLL
            });
        let mut s = lock(&self.shared.slots);
        if s.is_empty() && !s.closed && !wait.is_zero() {
            s = self
                .shared
                .wake
                .wait_timeout(s, wait)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        Taken {
            drive: s.drive.take(),
            accel: s.accel.take(),
            odometry: s.odometry.take(),
            closed: s.closed,
        }
    }

    /// An odometry reset and acceleration limits, before the drive command.
    fn send_settings(&mut self, taken: &Taken) {
        if let Some(p) = taken.odometry {
            let r = self.base.set_odometry(p);
            self.log.note(&self.shared.latest, self.clock.now(), &r);
        }
        if let Some(a) = taken.accel {
            let r = self.base.set_acceleration_limits(a);
            self.log.note(&self.shared.latest, self.clock.now(), &r);
        }
    }

    /// Sends the newest drive command; an answered one feeds the watchdog.
    fn drive(&mut self, d: Drive) {
        let r = match d {
            Drive::Velocity(v, _) => self.base.set_velocity(v),
            Drive::Wheels(w) => self.base.set_wheel_speeds(w),
            Drive::Stop => self.base.stop(),
            Drive::Limp => self.base.limp(),
        };
        let now = self.clock.now();
        self.log.note(&self.shared.latest, now, &r);
        if r.is_err() {
            if matches!(d, Drive::Stop) {
                self.stop_owed.get_or_insert(false);
            }
            return;
        }
        let mut l = lock(&self.shared.latest);
        l.last_ack = Some(now);
        // A newer answered command supersedes a stop still owed.
        self.stop_owed = None;
        if d.is_motion() {
            self.dog.fed(now);
            l.commands_sent += 1;
            if let Drive::Velocity(_, at) = d
                && l.ack_ns.len() < MAX_SAMPLES
            {
                l.ack_ns.push(ns_since(now, at));
            }
        } else {
            // Stopped (or limp) on purpose: nothing for the watchdog to stop.
            self.dog.stopped();
        }
    }

    /// The watchdog's stop, and any stop still owed, at a bounded rate.
    fn pay_stop(&mut self) {
        let now = self.clock.now();
        if self.dog.due(now) {
            self.dog.stopped();
            self.stop_owed = Some(true);
        }
        let Some(by_watchdog) = self.stop_owed else {
            return;
        };
        if !self.stop_tries.may_try(now) {
            return;
        }
        let r = self.base.stop();
        let now = self.clock.now();
        self.log.note(&self.shared.latest, now, &r);
        if r.is_ok() {
            self.stop_tries.recovered(now);
            self.stop_owed = None;
            let mut l = lock(&self.shared.latest);
            l.last_ack = Some(now);
            if by_watchdog {
                l.watchdog_stops += 1;
            }
        } else {
            self.stop_tries.failed(now, STOP_RETRY);
        }
    }

    /// The latest odometry and ranges into the shared slot.
    fn read_sensors(&mut self) {
        let odometry = self.base.odometry();
        let ranges = self.base.ranges();
        let mut l = lock(&self.shared.latest);
        if let Ok(o) = odometry {
            l.odometry = Some(o);
        }
        if let Ok(r) = ranges {
            l.ranges = Some(r);
        }
    }
}
