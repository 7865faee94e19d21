//! [`ZenohBoard`]: the blackboard over a zenoh peer-mode session.
//!
//! Publishing seals the entry and hands it to zenoh with congestion control
//! `Drop` (the control loop never waits for the network). zenoh delivers
//! teammates' envelopes on its own threads; each is measured before it is
//! copied (an oversized sample is counted, never copied), its tag checked by
//! the [`Checker`] outside any lock, and only then taken into the [`Inbox`]
//! under the lock the control loop also takes — held for the sequence check
//! and one copy, never for the HMAC.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use blackboard::{Blackboard, GlobalEntry, InProcess, LocalEntry, LocalKey, RobotId};
use tracing::{debug, info, warn};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

use crate::envelope::{MAX_ENVELOPE, Rejection, Sealer, TeamKey, random_epoch};
use crate::inbox::{Accepted, Checker, Counters, Inbox};
use crate::settings::{SettingsError, TeamSettings};
use crate::unix_now_ns;

/// Largest message zenoh reassembles for us, bytes (its default is 1 GiB).
const MAX_MESSAGE_BYTES: usize = 65_536;

/// The transport cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum TeamNetError {
    /// A bad setting.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// zenoh refused the configuration or the session.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// No boot id: the system's random source failed.
    #[error("no random boot id for the team envelopes: {0}")]
    Random(getrandom::Error),
}

fn zerr(e: impl std::fmt::Display) -> TeamNetError {
    TeamNetError::Zenoh(e.to_string())
}

/// Called with every accepted teammate entry (on a zenoh thread; keep it short).
pub type Observer = Box<dyn Fn(&Accepted) + Send + Sync>;

#[derive(Clone, Copy, Debug)]
struct Heard {
    entry: GlobalEntry,
    age_on_arrival: Duration,
    received: Instant,
}

struct Shared {
    inbox: Inbox,
    heard: BTreeMap<RobotId, Heard>,
}

/// Rejections are logged at the 1st, 2nd, 4th, 8th … of each kind: a flood
/// of forged messages costs a few log lines, each with the count.
fn log_rejection(r: Rejection, counters: &Counters, key_expr: &str) {
    let n = counters.of(r);
    if n.is_power_of_two() {
        warn!(%key_expr, count = n, "team message rejected: {r}");
    } else {
        debug!(%key_expr, count = n, "team message rejected: {r}");
    }
}

/// The blackboard of one robot on the team network: local entries stay in
/// this process; the global entry goes to every teammate, theirs come back.
///
/// Entries read back ([`Blackboard::global`], [`Blackboard::teammates`]) are
/// those younger than the staleness limit, with their pose and ball ages
/// brought up to the time of reading (age on arrival + time since).
pub struct ZenohBoard {
    settings: TeamSettings,
    local: InProcess,
    own: Option<GlobalEntry>,
    sealer: Sealer,
    shared: Arc<Mutex<Shared>>,
    publisher: zenoh::pubsub::Publisher<'static>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
    _session: zenoh::Session,
    failed_puts: u64,
}

impl std::fmt::Debug for ZenohBoard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ZenohBoard")
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

impl ZenohBoard {
    /// Joins the team network.
    ///
    /// # Errors
    /// Bad settings, or zenoh cannot open the session (e.g. a listen port in use).
    pub fn open(settings: TeamSettings, key: TeamKey) -> Result<Self, TeamNetError> {
        Self::open_observed(settings, key, None)
    }

    /// As [`Self::open`], calling `observer` with every accepted entry
    /// (measurement tools use it for latency).
    ///
    /// # Errors
    /// As [`Self::open`].
    pub fn open_observed(
        settings: TeamSettings,
        key: TeamKey,
        observer: Option<Observer>,
    ) -> Result<Self, TeamNetError> {
        settings.validate()?;
        let session = zenoh::open(zenoh_config(&settings)?).wait().map_err(zerr)?;
        let own_key = settings.key_expr(settings.robot);
        let publisher = session
            .declare_publisher(own_key.clone())
            .congestion_control(CongestionControl::Drop)
            .express(true)
            .wait()
            .map_err(zerr)?;
        let shared = Arc::new(Mutex::new(Shared {
            inbox: Inbox::new(
                key.clone(),
                settings.prefix(),
                settings.robot,
                settings.stale,
            ),
            heard: BTreeMap::new(),
        }));
        let sink = Arc::clone(&shared);
        let checker = key_checker(&shared);
        let subscriber = session
            .declare_subscriber(settings.subscription())
            .callback(move |sample| {
                let key_expr = sample.key_expr().as_str();
                // Measured before any copy: `to_bytes` copies a fragmented payload.
                let verified = if sample.payload().len() > MAX_ENVELOPE {
                    Err(Rejection::Oversized)
                } else {
                    checker.verify(key_expr, &sample.payload().to_bytes())
                };
                let now = unix_now_ns();
                let mut s = sink.lock().unwrap_or_else(PoisonError::into_inner);
                let admitted = match verified {
                    Ok(Some(v)) => s.inbox.admit(&v, now).map(Some),
                    Ok(None) => Ok(None),
                    Err(r) => {
                        s.inbox.refuse(r);
                        Err(r)
                    }
                };
                match admitted {
                    Ok(Some(a)) => {
                        s.heard.insert(
                            a.entry.robot,
                            Heard {
                                entry: a.entry,
                                age_on_arrival: a.age_on_arrival,
                                received: Instant::now(),
                            },
                        );
                        drop(s);
                        if let Some(o) = &observer {
                            o(&a);
                        }
                    }
                    Ok(None) => {}
                    Err(r) => {
                        let c = s.inbox.counters();
                        drop(s);
                        log_rejection(r, &c, key_expr);
                    }
                }
            })
            .wait()
            .map_err(zerr)?;
        // A random boot id: teammates take this run's entries from its first
        // one, and refuse the last run's from then on.
        let epoch = random_epoch().map_err(TeamNetError::Random)?;
        Ok(Self {
            local: InProcess::alone(settings.robot),
            own: None,
            sealer: Sealer::new(key, own_key, settings.robot, epoch),
            shared,
            publisher,
            _subscriber: subscriber,
            _session: session,
            settings,
            failed_puts: 0,
        })
    }

    /// Accepted and rejected counts so far.
    #[must_use]
    pub fn counters(&self) -> Counters {
        self.lock().inbox.counters()
    }

    /// Reads this board's counters from elsewhere (e.g. after the board has
    /// gone into a loop that owns it); the counts stay readable after the
    /// board is dropped.
    pub fn counters_probe(&self) -> impl Fn() -> Counters + Send + Sync + 'static {
        let shared = Arc::clone(&self.shared);
        move || {
            shared
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .inbox
                .counters()
        }
    }

    /// The settings it runs with.
    #[must_use]
    pub const fn settings(&self) -> &TeamSettings {
        &self.settings
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A heard entry as of now, if still fresh.
    fn fresh(&self, h: &Heard) -> Option<GlobalEntry> {
        let age = h.age_on_arrival.saturating_add(h.received.elapsed());
        if age > self.settings.stale {
            return None;
        }
        Some(h.entry.aged(age))
    }

    fn put(&mut self, bytes: Vec<u8>) {
        match self.publisher.put(bytes).wait() {
            Ok(()) if self.failed_puts > 0 => {
                info!(failed = self.failed_puts, "team publishing works again");
                self.failed_puts = 0;
            }
            Ok(()) => {}
            Err(e) => {
                if self.failed_puts == 0 {
                    warn!("team publishing failed: {e}");
                }
                self.failed_puts += 1;
            }
        }
    }
}

/// The inbox's stateless checks, for the subscriber's thread.
fn key_checker(shared: &Mutex<Shared>) -> Checker {
    shared
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .inbox
        .checker()
        .clone()
}

fn zenoh_config(s: &TeamSettings) -> Result<zenoh::Config, TeamNetError> {
    let list = |v: &[String]| {
        let quoted: Vec<String> = v.iter().map(|e| format!("{e:?}")).collect();
        format!("[{}]", quoted.join(","))
    };
    let mut c = zenoh::Config::default();
    for (k, v) in [
        ("mode", "\"peer\"".to_string()),
        ("connect/endpoints", list(&s.connect)),
        ("listen/endpoints", list(&s.listen)),
        (
            "scouting/multicast/enabled",
            s.multicast_scouting.to_string(),
        ),
        (
            "transport/link/rx/max_message_size",
            MAX_MESSAGE_BYTES.to_string(),
        ),
    ] {
        c.insert_json5(k, &v)
            .map_err(|e| TeamNetError::Zenoh(format!("config {k} = {v}: {e}")))?;
    }
    Ok(c)
}

impl Blackboard for ZenohBoard {
    fn robot(&self) -> RobotId {
        self.settings.robot
    }

    fn put_local(&mut self, entry: LocalEntry) {
        self.local.put_local(entry);
    }

    fn local(&self, key: LocalKey) -> Option<LocalEntry> {
        self.local.local(key)
    }

    fn publish(&mut self, entry: GlobalEntry) {
        if entry.robot != self.settings.robot {
            debug!(robot = entry.robot, "not publishing another robot's entry");
            return;
        }
        if self.own.is_some_and(|o| o.stamp > entry.stamp) {
            return;
        }
        self.own = Some(entry);
        match self.sealer.seal(&entry, unix_now_ns()) {
            Ok(bytes) => self.put(bytes),
            Err(e) => debug!("team entry not sealed: {e}"),
        }
    }

    fn global(&self, robot: RobotId) -> Option<GlobalEntry> {
        if robot == self.settings.robot {
            return self.own;
        }
        let h = self.lock().heard.get(&robot).copied()?;
        self.fresh(&h)
    }

    fn teammates(&self, out: &mut Vec<GlobalEntry>) {
        out.clear();
        let g = self.lock();
        out.extend(g.heard.values().filter_map(|h| self.fresh(h)));
    }
}
