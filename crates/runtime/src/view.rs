//! `goalkeeper --view`: each cycle's telemetry to a viewer, without slowing the
//! loop. The loop offers a [`Snapshot`] to a one-value [`Latest`] slot (never
//! waits, never queues); a publisher thread takes the newest, turns it into a
//! frame and sends it as one UDP datagram on a non-blocking socket. A viewer
//! that is slow, stalled or absent loses frames; the loop does not notice.

use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use telemetry::{Latest, Offer, Score};
use tracing::warn;

use crate::run::CycleEvent;
use recording::{Scene, Snapshot};

/// How often the publisher looks for a new snapshot (faster than any camera).
const POLL: Duration = Duration::from_millis(2);
/// At most one warning about undelivered frames per this long.
const LOG_EVERY: Duration = Duration::from_secs(10);

/// Counters of a publisher.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ViewStats {
    /// Snapshots offered by the loop (cycles, and cycles re-sent with a new score).
    pub offered: u64,
    /// Dropped because the publisher was copying the slot at that moment.
    pub busy: u64,
    /// Overwritten before the publisher took them.
    pub replaced: u64,
    /// Datagrams handed to the network (UDP: handed over, not known delivered).
    pub sent: u64,
    /// Datagrams refused: no viewer listening (reported by the next send), a
    /// full send buffer, no route.
    pub send_failures: u64,
}

struct Shared {
    slot: Latest<Option<Snapshot>>,
    stop: AtomicBool,
    offered: AtomicU64,
    sent: AtomicU64,
    send_failures: AtomicU64,
}

/// The loop's side of the telemetry link.
pub struct Publisher {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    /// The loop's own copy, reused every cycle.
    local: Option<Snapshot>,
}

impl Publisher {
    /// Starts sending to `dest`.
    ///
    /// # Errors
    /// No local socket could be made.
    pub fn start(dest: SocketAddr, scene: Scene) -> std::io::Result<Self> {
        let any: SocketAddr = match dest {
            SocketAddr::V4(_) => (Ipv4Addr::UNSPECIFIED, 0).into(),
            SocketAddr::V6(_) => (Ipv6Addr::UNSPECIFIED, 0).into(),
        };
        let socket = UdpSocket::bind(any)?;
        socket.connect(dest)?;
        // A full send buffer drops the datagram instead of stalling the publisher.
        socket.set_nonblocking(true)?;
        let shared = Arc::new(Shared {
            slot: Latest::new(None),
            stop: AtomicBool::new(false),
            offered: AtomicU64::new(0),
            sent: AtomicU64::new(0),
            send_failures: AtomicU64::new(0),
        });
        let s = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("telemetry".into())
            .spawn(move || publish(&s, &socket, &scene, dest))?;
        Ok(Self {
            shared,
            thread: Some(thread),
            local: None,
        })
    }

    /// The loop's call, once per cycle: copies the cycle into the slot unless
    /// the publisher holds it (then this one is dropped). `score`: shot outcomes
    /// so far, when the caller knows them.
    pub fn offer(&mut self, e: &CycleEvent<'_>, score: Option<Score>) -> Offer {
        match &mut self.local {
            Some(s) => e.update_snapshot(s, score),
            None => self.local = Some(e.snapshot(score)),
        }
        self.shared.offered.fetch_add(1, Ordering::Relaxed);
        self.shared.slot.offer(&self.local)
    }

    /// Re-sends the last cycle with a new score: the outcome of a game's last
    /// shot is known only after its last cycle (at the referee's end).
    pub fn rescore(&mut self, score: Score) -> Option<Offer> {
        let s = self.local.as_mut()?;
        s.score = Some(score);
        self.shared.offered.fetch_add(1, Ordering::Relaxed);
        Some(self.shared.slot.offer(&self.local))
    }

    /// Counters so far.
    #[must_use]
    pub fn stats(&self) -> ViewStats {
        let s = &self.shared;
        ViewStats {
            offered: s.offered.load(Ordering::Relaxed),
            busy: s.slot.busy_drops(),
            replaced: s.slot.replaced(),
            sent: s.sent.load(Ordering::Relaxed),
            send_failures: s.send_failures.load(Ordering::Relaxed),
        }
    }

    /// Stops the publisher thread (it sends what it holds first).
    pub fn finish(mut self) -> ViewStats {
        self.shutdown();
        self.stats()
    }

    fn shutdown(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Publisher {
    fn drop(&mut self) {
        self.shutdown();
    }
}

impl CycleEvent<'_> {
    /// The snapshot of this cycle (`score` is the caller's: the loop does not know it).
    #[must_use]
    pub fn snapshot(&self, score: Option<Score>) -> Snapshot {
        let mut s = Snapshot {
            robot: 0,
            cycle: 0,
            stamp: hardware::Timestamp::ZERO,
            estimate: None,
            teammates: Vec::new(),
            output: *self.output,
            odometry_ok: false,
            ranges_ok: false,
            dropped_frames: 0,
            watchdog_stops: None,
            command_failures: None,
            referee: None,
            score,
        };
        self.update_snapshot(&mut s, score);
        s
    }

    /// Overwrites `s` with this cycle, reusing its storage (no allocation once
    /// the teammate list has grown).
    pub fn update_snapshot(&self, s: &mut Snapshot, score: Option<Score>) {
        s.robot = self.robot;
        s.cycle = self.stats.cycles;
        s.stamp = self.sensed.now;
        s.estimate = self.estimate;
        s.teammates.clone_from(&self.sensed.teammates);
        s.output = *self.output;
        s.odometry_ok = self.sensed.odometry.is_some();
        s.ranges_ok = self.sensed.ranges.is_some();
        s.dropped_frames = self.stats.dropped_frames;
        s.watchdog_stops = Some(self.stats.watchdog_stops);
        s.command_failures = Some(self.stats.command_failures);
        s.referee = self.has_referee.then_some(telemetry::RefereeView {
            restarts: self.stats.restarts,
            restart_now: self.sensed.restart,
        });
        s.score = score;
    }
}

fn publish(s: &Shared, socket: &UdpSocket, scene: &Scene, dest: SocketAddr) {
    let mut snap: Option<Snapshot> = None;
    let mut buf = Vec::with_capacity(2048);
    // Undelivered frames not yet logged, and when the last warning was.
    let mut unlogged: u64 = 0;
    let mut last_log: Option<Instant> = None;
    loop {
        let stopping = s.stop.load(Ordering::Relaxed);
        if s.slot.take(&mut snap)
            && let Some(snapshot) = &snap
        {
            let frame = scene.view(snapshot);
            let result = frame
                .to_bytes(&mut buf)
                .map_err(|e| std::io::Error::other(e.to_string()))
                .and_then(|()| socket.send(&buf));
            match result {
                Ok(_) => {
                    s.sent.fetch_add(1, Ordering::Relaxed);
                }
                Err(e) => {
                    s.send_failures.fetch_add(1, Ordering::Relaxed);
                    unlogged += 1;
                    // An absent viewer makes every other send fail (the refusal
                    // comes back with the next one): warn at a bounded rate.
                    if last_log.is_none_or(|t| t.elapsed() >= LOG_EVERY) {
                        warn!(dest = %dest, undelivered = unlogged, "telemetry: frames not delivered ({e}); dropped, the loop is not affected");
                        unlogged = 0;
                        last_log = Some(Instant::now());
                    }
                }
            }
        }
        if stopping {
            return;
        }
        std::thread::sleep(POLL);
    }
}
