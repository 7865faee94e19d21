//! The Scout's base in its own thread: the serial link blocks (a reply takes
//! ~12 ms at 38 400 baud, a lost one up to the resend bound), so the control
//! loop never talks to it directly. The loop hands commands over a bounded
//! channel and reads the latest odometry and ranges from a shared slot.
//!
//! The thread runs its own [`Watchdog`] in real time: if no valid motion command
//! arrives for the timeout (the loop stalled, vision hung, a panic), it stops
//! the motors; if the link itself is dead, the Scout's CONF_TM timeout (set at
//! every connect) stops the robot by itself.

use kinematics::{AccelerationLimits, DiffDrive, Twist, WheelSpeeds};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use field::{Pose2, World};
use hardware::{Clock, DriveBase, HardwareError, OdometrySample, RangeSample, RangeSensors};

use crate::watchdog::Watchdog;

enum Cmd {
    /// With the time it was handed over, for the latency figures.
    Velocity(Twist, hardware::Timestamp),
    Wheels(WheelSpeeds),
    Stop,
    Limp,
    Accel(AccelerationLimits),
    SetOdometry(Pose2<World>),
}

#[derive(Default)]
struct Latest {
    odometry: Option<OdometrySample>,
    ranges: Option<RangeSample>,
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
    /// Motion commands the link accepted.
    pub commands_sent: u64,
    /// Commands dropped because the thread was behind.
    pub dropped: u64,
}

/// Reads the base thread's figures.
#[derive(Clone)]
pub struct BaseMonitor {
    latest: Arc<Mutex<Latest>>,
}

impl BaseMonitor {
    /// For each motion command the link accepted: time from its hand-over by
    /// the loop to the robot's reply, ns (the first 100 000).
    #[must_use]
    pub fn ack_latencies_ns(&self) -> Vec<u64> {
        lock(&self.latest).ack_ns.clone()
    }
}

/// Most latency samples kept.
const MAX_SAMPLES: usize = 100_000;

/// The loop's handle on the base thread; implements `DriveBase` and
/// `RangeSensors` without blocking.
pub struct ThreadedBase {
    tx: Option<SyncSender<Cmd>>,
    latest: Arc<Mutex<Latest>>,
    geometry: DiffDrive,
    clock: Arc<dyn Clock>,
    max_age: Duration,
    dropped: u64,
    thread: Option<JoinHandle<()>>,
}

fn lock(l: &Mutex<Latest>) -> std::sync::MutexGuard<'_, Latest> {
    l.lock().unwrap_or_else(PoisonError::into_inner)
}

impl ThreadedBase {
    /// Starts the thread owning `base`. Readings older than `max_age` count as
    /// failed.
    ///
    /// # Errors
    /// When the thread cannot be spawned.
    pub fn spawn<B: DriveBase + RangeSensors + 'static>(
        base: B,
        clock: Arc<dyn Clock>,
        watchdog: Duration,
        max_age: Duration,
    ) -> std::io::Result<Self> {
        let (tx, rx) = sync_channel(8);
        let latest = Arc::new(Mutex::new(Latest::default()));
        let geometry = base.geometry();
        let thread = {
            let latest = Arc::clone(&latest);
            let clock = Arc::clone(&clock);
            std::thread::Builder::new()
                .name("scout-base".into())
                .spawn(move || serve(base, &rx, &latest, clock.as_ref(), watchdog))?
        };
        Ok(Self {
            tx: Some(tx),
            latest,
            geometry,
            clock,
            max_age,
            dropped: 0,
            thread: Some(thread),
        })
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> BaseStats {
        let l = lock(&self.latest);
        BaseStats {
            watchdog_stops: l.watchdog_stops,
            commands_sent: l.commands_sent,
            dropped: self.dropped,
        }
    }

    fn send(&mut self, cmd: Cmd) -> Result<(), HardwareError> {
        let tx = self.tx.as_ref().ok_or(HardwareError::Disconnected {
            reason: "base thread stopped".into(),
        })?;
        match tx.try_send(cmd) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => {
                self.dropped += 1;
                return Err(HardwareError::Timeout {
                    operation: "base thread queue",
                    after: Duration::ZERO,
                });
            }
            Err(TrySendError::Disconnected(_)) => {
                return Err(HardwareError::Disconnected {
                    reason: "base thread stopped".into(),
                });
            }
        }
        match lock(&self.latest).last_error.take() {
            Some(reason) => Err(HardwareError::Disconnected { reason }),
            None => Ok(()),
        }
    }

    fn fresh<T: Copy>(
        &self,
        get: impl Fn(&Latest) -> Option<(T, hardware::Timestamp)>,
    ) -> Result<T, HardwareError> {
        let now = self.clock.now();
        match get(&lock(&self.latest)) {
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
            latest: Arc::clone(&self.latest),
        }
    }

    /// Stops the motors, then ends the thread and waits for it.
    pub fn shutdown(&mut self) {
        if let Some(tx) = self.tx.take() {
            // Blocking send: the stop must not be dropped on a full queue.
            let _ = tx.send(Cmd::Stop);
        }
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
        self.send(Cmd::Wheels(wheels.validate()?))
    }
    fn set_velocity(&mut self, velocity: Twist) -> Result<(), HardwareError> {
        let now = self.clock.now();
        self.send(Cmd::Velocity(velocity.validate()?, now))
    }
    fn stop(&mut self) -> Result<(), HardwareError> {
        self.send(Cmd::Stop)
    }
    fn limp(&mut self) -> Result<(), HardwareError> {
        self.send(Cmd::Limp)
    }
    fn set_acceleration_limits(&mut self, limits: AccelerationLimits) -> Result<(), HardwareError> {
        self.send(Cmd::Accel(limits))
    }
    fn odometry(&mut self) -> Result<OdometrySample, HardwareError> {
        self.fresh(|l| l.odometry.map(|o| (o, o.measured_at)))
    }
    fn set_odometry(&mut self, pose: Pose2<World>) -> Result<(), HardwareError> {
        self.send(Cmd::SetOdometry(pose))
    }
}

impl RangeSensors for ThreadedBase {
    fn ranges(&mut self) -> Result<RangeSample, HardwareError> {
        self.fresh(|l| l.ranges.map(|r| (r, r.measured_at)))
    }
}

/// How often the thread reads the sensors when no command comes.
const IDLE_POLL: Duration = Duration::from_millis(20);

fn serve<B: DriveBase + RangeSensors>(
    mut base: B,
    rx: &Receiver<Cmd>,
    latest: &Mutex<Latest>,
    clock: &dyn Clock,
    timeout: Duration,
) {
    let mut dog = Watchdog::new(timeout, clock.now());
    let mut stop_pending = false;
    loop {
        let wait = dog.remaining(clock.now()).min(IDLE_POLL);
        let result = match rx.recv_timeout(wait) {
            Ok(cmd) => {
                let is_motion = matches!(cmd, Cmd::Velocity(..) | Cmd::Wheels(_));
                let issued = match cmd {
                    Cmd::Velocity(_, at) => Some(at),
                    _ => None,
                };
                let r = match cmd {
                    Cmd::Velocity(v, _) => base.set_velocity(v),
                    Cmd::Wheels(w) => base.set_wheel_speeds(w),
                    Cmd::Stop => base.stop(),
                    Cmd::Limp => base.limp(),
                    Cmd::Accel(a) => base.set_acceleration_limits(a),
                    Cmd::SetOdometry(p) => base.set_odometry(p),
                };
                if r.is_ok() && is_motion {
                    // A newer valid command supersedes a stop still owed.
                    stop_pending = false;
                    let now = clock.now();
                    dog.fed(now);
                    let mut l = lock(latest);
                    l.commands_sent += 1;
                    if let Some(at) = issued
                        && l.ack_ns.len() < MAX_SAMPLES
                    {
                        l.ack_ns.push(
                            u64::try_from(now.saturating_since(at).as_nanos()).unwrap_or(u64::MAX),
                        );
                    }
                }
                r
            }
            Err(RecvTimeoutError::Timeout) => Ok(()),
            Err(RecvTimeoutError::Disconnected) => {
                let _ = base.stop();
                return;
            }
        };
        if dog.due(clock.now()) || stop_pending {
            stop_pending = base.stop().is_err();
            if !stop_pending {
                dog.stopped();
                lock(latest).watchdog_stops += 1;
            }
        }
        let odometry = base.odometry().ok();
        let ranges = base.ranges().ok();
        let mut l = lock(latest);
        if let Err(e) = result {
            l.last_error = Some(e.to_string());
        }
        if odometry.is_some() {
            l.odometry = odometry;
        }
        if ranges.is_some() {
            l.ranges = ranges;
        }
    }
}
