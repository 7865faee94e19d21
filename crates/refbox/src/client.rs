//! The connection to the referee box, in its own thread.
//!
//! The base station is the TCP client; the RefBox listens (port 28097 in its
//! configuration). The thread reads commands with a short timeout, so it never
//! blocks the control loop and notices a stop request quickly, sends the newest
//! worldstate every period, and on any failure closes the socket and connects
//! again after `reconnect_period_ms` — never faster, whatever the failure. An
//! outage is logged once when it starts and once when it ends, with the count
//! of failed attempts.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use messages::GameEvent;
use perception::Referee;
use serde::{Deserialize, Serialize};
use tracing::{info, warn};

use crate::protocol::{Decoder, TeamColour};
use crate::worldstate::Worldstate;

/// How to reach the RefBox and who we are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefboxConfig {
    /// `HOST:PORT` of the RefBox's base-station server.
    pub address: String,
    /// Our colour (picks the team commands meant for us). Default cyan.
    #[serde(default = "default_team")]
    pub team: TeamColour,
    /// Our multicast address, as the newer RefBox names teams in its JSON
    /// commands; unset: JSON team commands are taken as the other team's.
    #[serde(default)]
    pub team_address: Option<String>,
    /// Our team name in the worldstate. Default `SocRob`.
    #[serde(default = "default_team_name")]
    pub team_name: String,
    /// Period of the worldstate messages, ms (default 100: 10 Hz).
    #[serde(default = "default_worldstate_period_ms")]
    pub worldstate_period_ms: u64,
    /// Wait between connection attempts, ms (default 1000).
    #[serde(default = "default_reconnect_period_ms")]
    pub reconnect_period_ms: u64,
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
    /// Worldstate messages sent.
    pub worldstates_sent: u64,
}

struct Shared {
    stop: AtomicBool,
    worldstate: Mutex<Option<(Worldstate, Instant)>>,
    stats: Mutex<RefboxStats>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Only plain data is behind these locks: a panic elsewhere leaves it usable.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The control loop's side: referee events (a [`Referee`]) and the counters.
/// Dropping it stops the thread.
pub struct RefboxReferee {
    events: Receiver<GameEvent>,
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
}

impl Referee for RefboxReferee {
    fn poll(&mut self) -> Option<GameEvent> {
        self.events.try_recv().ok()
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
    });
    let (tx, rx) = channel();
    let thread = {
        let shared = Arc::clone(&shared);
        std::thread::Builder::new()
            .name("refbox".into())
            .spawn(move || run(&config, &shared, &tx))?
    };
    Ok((
        RefboxReferee {
            events: rx,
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

fn run(config: &RefboxConfig, shared: &Shared, tx: &Sender<GameEvent>) {
    let mut decoder = Decoder::new(config.team, config.team_address.clone());
    let reconnect = Duration::from_millis(config.reconnect_period_ms);
    // Failed attempts in the current outage, `None` while connected or before
    // the first attempt.
    let mut outage: Option<u64> = None;
    while !shared.stop.load(Ordering::Relaxed) {
        match open(&config.address) {
            Ok(stream) => {
                lock(&shared.stats).connects += 1;
                match outage.take() {
                    Some(n) if n > 0 => {
                        info!(address = %config.address, failed_attempts = n, "refbox connected");
                    }
                    _ => info!(address = %config.address, "refbox connected"),
                }
                decoder.reset();
                let why = serve(stream, config, shared, tx, &mut decoder);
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

fn open(address: &str) -> std::io::Result<TcpStream> {
    let addrs: Vec<SocketAddr> = address.to_socket_addrs()?.collect();
    let mut last = std::io::Error::new(ErrorKind::NotFound, "no address");
    for a in addrs {
        match TcpStream::connect_timeout(&a, IO_TIMEOUT) {
            Ok(s) => {
                s.set_read_timeout(Some(READ_TIMEOUT))?;
                s.set_write_timeout(Some(IO_TIMEOUT))?;
                s.set_nodelay(true)?;
                return Ok(s);
            }
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// Serves one connection until it fails or a stop is requested; returns why.
fn serve(
    mut stream: TcpStream,
    config: &RefboxConfig,
    shared: &Shared,
    tx: &Sender<GameEvent>,
    decoder: &mut Decoder,
) -> String {
    let period = Duration::from_millis(config.worldstate_period_ms);
    let mut next_worldstate = Instant::now();
    let mut buf = [0_u8; 1024];
    let mut commands = Vec::new();
    let empty = Worldstate {
        team_name: config.team_name.clone(),
        ..Worldstate::default()
    };
    while !shared.stop.load(Ordering::Relaxed) {
        match stream.read(&mut buf) {
            Ok(0) => return "closed by the refbox".into(),
            Ok(n) => {
                let before = decoder.counts();
                decoder.feed(&buf[..n], &mut commands);
                let after = decoder.counts();
                if after.unknown_bytes > before.unknown_bytes && before.unknown_bytes == 0 {
                    warn!("refbox sent bytes that are no command: counted and ignored");
                }
                {
                    let mut s = lock(&shared.stats);
                    s.commands = after.commands;
                    s.unknown_bytes = after.unknown_bytes;
                    s.bad_messages = after.bad_messages;
                }
                for c in commands.drain(..) {
                    info!(?c, "refbox command");
                    if let Some(e) = c.event()
                        && tx.send(e).is_err()
                    {
                        return "control loop gone".into();
                    }
                }
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return e.to_string(),
        }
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
                return e.to_string();
            }
            lock(&shared.stats).worldstates_sent += 1;
            next_worldstate += period;
            if next_worldstate < now {
                next_worldstate = now + period;
            }
        }
    }
    "stopped".into()
}
