//! The connection to the referee box, in its own thread.
//!
//! The base station is the TCP client; the RefBox listens (port 28097 in its
//! configuration). The thread reads commands with a short timeout, so it never
//! blocks the control loop and notices a stop request quickly, sends the newest
//! worldstate every period, and on any failure closes the socket and connects
//! again after `reconnect_period_ms` — never faster, whatever the failure. An
//! outage is logged once when it starts and once when it ends, with the count
//! of failed attempts.
//!
//! The loop's side is bounded: events wait in a queue of [`EVENT_QUEUE`] (the
//! oldest is dropped, counted, when the loop does not keep up: the newest, the
//! state of play, is always kept), and the per-command log lines are limited
//! to [`LOG_LINES_PER_S`] a second with a count of those left out. The link's
//! state ([`RefboxReferee::link_lost_for`]) is what the loop needs to hold the
//! keeper still when the referee is gone: a connection is lost when the RefBox
//! closes it, on any socket error, and — on Linux — when the worldstates we
//! send have gone unacknowledged for `ack_timeout_ms` (`TCP_USER_TIMEOUT`: a
//! pulled cable or a dead RefBox host, which a read alone never notices).

use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use messages::GameEvent;
use perception::Referee;
use serde::{Deserialize, Serialize};
use tracing::{info, warn};

use crate::decoder::Decoder;
use crate::log_budget::LogBudget;
use crate::protocol::{Command, TeamColour};
use crate::worldstate::Worldstate;

/// Events kept for the control loop; beyond, the oldest is dropped.
pub const EVENT_QUEUE: usize = 64;
/// Per-command log lines a second; beyond, counted and summed up later.
pub const LOG_LINES_PER_S: u32 = 10;

/// How to reach the RefBox and who we are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefboxConfig {
    /// `HOST:PORT` of the RefBox's base-station server. Default: `"127.0.0.1:28097"`.
    pub address: String,
    /// Our colour (picks the team commands meant for us). Default cyan. Default: `cyan`.
    #[serde(default = "default_team")]
    pub team: TeamColour,
    /// Our multicast address, as the newer RefBox names teams in its JSON
    /// commands; unset: JSON team commands are taken as the other team's. Default: none.
    #[serde(default)]
    pub team_address: Option<String>,
    /// Our team name in the worldstate. Default `SocRob`. Default: `SocRob`.
    #[serde(default = "default_team_name")]
    pub team_name: String,
    /// Period of the worldstate messages, ms (default 100: 10 Hz). Default: 100.
    #[serde(default = "default_worldstate_period_ms")]
    pub worldstate_period_ms: u64,
    /// Wait between connection attempts, ms (default 1000). Default: 1000.
    #[serde(default = "default_reconnect_period_ms")]
    pub reconnect_period_ms: u64,
    /// The link counts as lost when data we sent (the worldstate, 10 Hz) has
    /// gone unacknowledged this long, ms (`TCP_USER_TIMEOUT`, Linux only;
    /// default 1000). Default: 1000.
    #[serde(default = "default_ack_timeout_ms")]
    pub ack_timeout_ms: u64,
}

const fn default_team() -> TeamColour {
    TeamColour::Cyan
}
fn default_team_name() -> String {
    "SocRob".into()
}
const fn default_worldstate_period_ms() -> u64 {
    100
}
const fn default_reconnect_period_ms() -> u64 {
    1000
}
const fn default_ack_timeout_ms() -> u64 {
    1000
}

impl RefboxConfig {
    /// The RefBox at `address` with every other setting at its default.
    #[must_use]
    pub fn new(address: impl Into<String>) -> Self {
        Self {
            address: address.into(),
            team: default_team(),
            team_address: None,
            team_name: default_team_name(),
            worldstate_period_ms: default_worldstate_period_ms(),
            reconnect_period_ms: default_reconnect_period_ms(),
            ack_timeout_ms: default_ack_timeout_ms(),
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// The first setting that is not usable.
    pub fn validate(&self) -> Result<(), RefboxError> {
        let bad = |field: &'static str, why: &str| {
            Err(RefboxError::Config {
                field,
                why: why.into(),
            })
        };
        if self
            .address
            .rsplit_once(':')
            .is_none_or(|(h, p)| h.is_empty() || p.parse::<u16>().is_err())
        {
            return bad("address", "must be HOST:PORT");
        }
        bounds::count_in(
            "refbox.worldstate_period_ms",
            self.worldstate_period_ms,
            10..=10_000,
        )?;
        bounds::count_in(
            "refbox.reconnect_period_ms",
            self.reconnect_period_ms,
            10..=60_000,
        )?;
        bounds::count_in("refbox.ack_timeout_ms", self.ack_timeout_ms, 100..=10_000)?;
        if self.team_name.is_empty() || self.team_name.len() > 64 {
            return bad("team_name", "must have 1 to 64 characters");
        }
        Ok(())
    }
}

/// A RefBox client that cannot start.
#[derive(Debug, thiserror::Error)]
pub enum RefboxError {
    /// A bad setting.
    #[error("refbox.{field}: {why}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong.
        why: String,
    },
    /// A number out of its bound.
    #[error(transparent)]
    Bound(#[from] bounds::BoundError),
    /// The thread could not be started.
    #[error("starting the refbox thread: {0}")]
    Thread(#[from] std::io::Error),
}

/// Counters of the connection, for the log and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RefboxStats {
    /// Connections made.
    pub connects: u64,
    /// Connection attempts that failed.
    pub failed_connects: u64,
    /// Connections lost (closed by the RefBox or broken).
    pub disconnects: u64,
    /// Commands decoded.
    pub commands: u64,
    /// Bytes that were no command, counted and ignored.
    pub unknown_bytes: u64,
    /// JSON messages that were no command we know, counted and ignored.
    pub bad_messages: u64,
    /// JSON frames that broke (never parsed) and were read as characters.
    pub broken_frames: u64,
    /// Events dropped because the control loop did not take them in time
    /// (the oldest go first).
    pub dropped_events: u64,
    /// Command log lines left out by the rate limit.
    pub unlogged_lines: u64,
    /// Worldstate messages sent.
    pub worldstates_sent: u64,
}

/// Whether the RefBox is connected, and since when.
#[derive(Clone, Copy, Debug)]
struct Link {
    up: bool,
    since: Instant,
}

struct Shared {
    stop: AtomicBool,
    worldstate: Mutex<Option<(Worldstate, Instant)>>,
    stats: Mutex<RefboxStats>,
    events: Mutex<VecDeque<GameEvent>>,
    link: Mutex<Link>,
}

impl Shared {
    fn set_link(&self, up: bool) {
        *lock(&self.link) = Link {
            up,
            since: Instant::now(),
        };
    }

    /// Queues `event` for the loop, dropping the oldest when full.
    fn push_event(&self, event: GameEvent) {
        let mut q = lock(&self.events);
        if q.len() >= EVENT_QUEUE {
            q.pop_front();
            drop(q);
            lock(&self.stats).dropped_events += 1;
            lock(&self.events).push_back(event);
        } else {
            q.push_back(event);
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Only plain data is behind these locks: a panic elsewhere leaves it usable.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The control loop's side: referee events (a [`Referee`]) and the counters.
/// Dropping it stops the thread.
pub struct RefboxReferee {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

/// Where the control loop puts the newest worldstate; the thread sends it.
#[derive(Clone)]
pub struct WorldstateSink {
    shared: Arc<Shared>,
}

impl WorldstateSink {
    /// Replaces the worldstate to send; `measured_at` is when its data was
    /// valid (the RefBox is told its age).
    pub fn publish(&self, worldstate: Worldstate, measured_at: Instant) {
        *lock(&self.shared.worldstate) = Some((worldstate, measured_at));
    }
}

impl RefboxReferee {
    /// The counters so far.
    #[must_use]
    pub fn stats(&self) -> RefboxStats {
        *lock(&self.shared.stats)
    }

    /// How long the RefBox has been unreachable (since the client started,
    /// when it never was); `None` while connected.
    #[must_use]
    pub fn link_lost_for(&self) -> Option<Duration> {
        let l = *lock(&self.shared.link);
        (!l.up).then(|| l.since.elapsed())
    }
}

impl Referee for RefboxReferee {
    fn poll(&mut self) -> Option<GameEvent> {
        lock(&self.shared.events).pop_front()
    }

    fn link_lost_for(&self) -> Option<Duration> {
        Self::link_lost_for(self)
    }
}

impl Drop for RefboxReferee {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Starts the client thread. It connects in the background: a RefBox that is
/// not up yet is picked up when it is.
///
/// # Errors
/// A bad setting, or the thread cannot start.
pub fn connect(config: RefboxConfig) -> Result<(RefboxReferee, WorldstateSink), RefboxError> {
    config.validate()?;
    let shared = Arc::new(Shared {
        stop: AtomicBool::new(false),
        worldstate: Mutex::new(None),
        stats: Mutex::new(RefboxStats::default()),
        events: Mutex::new(VecDeque::with_capacity(EVENT_QUEUE)),
        link: Mutex::new(Link {
            up: false,
            since: Instant::now(),
        }),
    });
    let thread = {
        let shared = Arc::clone(&shared);
        std::thread::Builder::new()
            .name("refbox".into())
            .spawn(move || run(&config, &shared))?
    };
    Ok((
        RefboxReferee {
            shared: Arc::clone(&shared),
            thread: Some(thread),
        },
        WorldstateSink { shared },
    ))
}

/// Longest wait for one read; bounds how late a stop request is noticed.
const READ_TIMEOUT: Duration = Duration::from_millis(20);
/// Longest wait for a connection or a write.
const IO_TIMEOUT: Duration = Duration::from_millis(500);

fn run(config: &RefboxConfig, shared: &Shared) {
    let mut decoder = Decoder::new(config.team, config.team_address.clone());
    let mut log = LogBudget::new(LOG_LINES_PER_S);
    let reconnect = Duration::from_millis(config.reconnect_period_ms);
    // Failed attempts in the current outage, `None` while connected or before
    // the first attempt.
    let mut outage: Option<u64> = None;
    while !shared.stop.load(Ordering::Relaxed) {
        match open(config) {
            Ok(stream) => {
                lock(&shared.stats).connects += 1;
                shared.set_link(true);
                match outage.take() {
                    Some(n) if n > 0 => {
                        info!(address = %config.address, failed_attempts = n, "refbox connected");
                    }
                    _ => info!(address = %config.address, "refbox connected"),
                }
                let why = serve(stream, config, shared, &mut decoder, &mut log);
                shared.set_link(false);
                if shared.stop.load(Ordering::Relaxed) {
                    break;
                }
                lock(&shared.stats).disconnects += 1;
                warn!(address = %config.address, "refbox connection lost: {why}; reconnecting every {reconnect:?}");
                outage = Some(0);
            }
            Err(e) => {
                lock(&shared.stats).failed_connects += 1;
                let n = outage.get_or_insert(0);
                if *n == 0 {
                    warn!(address = %config.address, "refbox not reachable: {e}; retrying every {reconnect:?}");
                }
                *n += 1;
            }
        }
        sleep_unless_stopped(shared, reconnect);
    }
}

fn sleep_unless_stopped(shared: &Shared, d: Duration) {
    let until = Instant::now() + d;
    while !shared.stop.load(Ordering::Relaxed) {
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return;
        }
        std::thread::sleep(left.min(READ_TIMEOUT));
    }
}

fn open(config: &RefboxConfig) -> std::io::Result<TcpStream> {
    let addrs: Vec<SocketAddr> = config.address.to_socket_addrs()?.collect();
    let mut last = std::io::Error::new(ErrorKind::NotFound, "no address");
    for a in addrs {
        match TcpStream::connect_timeout(&a, IO_TIMEOUT) {
            Ok(s) => {
                s.set_read_timeout(Some(READ_TIMEOUT))?;
                s.set_write_timeout(Some(IO_TIMEOUT))?;
                s.set_nodelay(true)?;
                #[cfg(target_os = "linux")]
                rustix::net::sockopt::set_tcp_user_timeout(
                    &s,
                    u32::try_from(config.ack_timeout_ms).unwrap_or(u32::MAX),
                )?;
                return Ok(s);
            }
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// Hands decoded commands to the loop, logging within the budget.
fn deliver(commands: &mut Vec<Command>, shared: &Shared, log: &mut LogBudget) {
    for c in commands.drain(..) {
        if let Some(skipped) = log.admit(Instant::now()) {
            if skipped > 0 {
                info!(?c, unlogged_before = skipped, "refbox command");
            } else {
                info!(?c, "refbox command");
            }
        }
        if let Some(e) = c.event() {
            shared.push_event(e);
        }
    }
    lock(&shared.stats).unlogged_lines = log.skipped_total();
}

/// Serves one connection until it fails or a stop is requested; returns why.
fn serve(
    mut stream: TcpStream,
    config: &RefboxConfig,
    shared: &Shared,
    decoder: &mut Decoder,
    log: &mut LogBudget,
) -> String {
    let period = Duration::from_millis(config.worldstate_period_ms);
    let mut next_worldstate = Instant::now();
    let mut buf = [0_u8; 1024];
    let mut commands = Vec::new();
    let mut read_timeout = READ_TIMEOUT;
    let empty = Worldstate {
        team_name: config.team_name.clone(),
        ..Worldstate::default()
    };
    let why = loop {
        if shared.stop.load(Ordering::Relaxed) {
            break "stopped".to_owned();
        }
        // Wake for an open frame's deadline, so a STOP behind half a message
        // is read on time.
        let wait = decoder
            .deadline()
            .map_or(READ_TIMEOUT, |d| {
                d.saturating_duration_since(Instant::now())
            })
            .clamp(Duration::from_millis(1), READ_TIMEOUT);
        if wait != read_timeout {
            if let Err(e) = stream.set_read_timeout(Some(wait)) {
                break e.to_string();
            }
            read_timeout = wait;
        }
        let before = decoder.counts();
        match stream.read(&mut buf) {
            Ok(0) => break "closed by the refbox".into(),
            Ok(n) => decoder.feed(&buf[..n], Instant::now(), &mut commands),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                decoder.expire(Instant::now(), &mut commands);
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => break e.to_string(),
        }
        let after = decoder.counts();
        if after.unknown_bytes > before.unknown_bytes && before.unknown_bytes == 0 {
            warn!("refbox sent bytes that are no command: counted and ignored");
        }
        if after.broken_frames > before.broken_frames && before.broken_frames == 0 {
            warn!("refbox sent a JSON frame that does not parse: its bytes read as commands");
        }
        // Delivered first: counters that say N commands mean N were queued.
        deliver(&mut commands, shared, log);
        update_counts(shared, decoder);
        let now = Instant::now();
        if now >= next_worldstate {
            let bytes = match &*lock(&shared.worldstate) {
                Some((ws, at)) => {
                    let age_ms = u64::try_from(now.saturating_duration_since(*at).as_millis())
                        .unwrap_or(u64::MAX);
                    ws.encode(age_ms)
                }
                None => empty.encode(0),
            };
            if let Err(e) = stream.write_all(&bytes) {
                break e.to_string();
            }
            lock(&shared.stats).worldstates_sent += 1;
            next_worldstate += period;
            if next_worldstate < now {
                next_worldstate = now + period;
            }
        }
    };
    // What the RefBox sent before the end still counts.
    decoder.flush(&mut commands);
    deliver(&mut commands, shared, log);
    update_counts(shared, decoder);
    why
}

fn update_counts(shared: &Shared, decoder: &Decoder) {
    let c = decoder.counts();
    let mut s = lock(&shared.stats);
    s.commands = c.commands;
    s.unknown_bytes = c.unknown_bytes;
    s.bad_messages = c.bad_messages;
    s.broken_frames = c.broken_frames;
}
