//! What a robot accepts from the team: every envelope checked (size, layout,
//! tag, sender, epoch, sequence, age, payload), each rejection counted. Pure:
//! the caller passes the wall-clock time of arrival.
//!
//! The checks come in two parts so a transport can run the costly one (the
//! HMAC) outside any lock: [`Checker::verify`] needs no state; the
//! [`Inbox`] holds each sender's epoch and sequence window, and the counters.

use std::collections::BTreeMap;
use std::time::Duration;

use blackboard::{GlobalEntry, RobotId};

use crate::envelope::{Header, Rejection, TeamKey, open};

/// How many sequence numbers behind the newest are remembered, to tell a
/// replay from a late message.
const WINDOW: u64 = 64;
/// How many of a sender's replaced epochs are remembered (and refused).
const RETIRED: usize = 4;

/// Counts of accepted and rejected envelopes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Accepted.
    pub accepted: u64,
    /// Longer than the largest envelope.
    pub oversized: u64,
    /// Not an envelope, or a payload that is not an entry.
    pub undecodable: u64,
    /// Wrong tag, or sender and entry disagree.
    pub forged: u64,
    /// A sequence number already accepted.
    pub replayed: u64,
    /// Older than the newest accepted from its sender.
    pub out_of_order: u64,
    /// Older than the staleness limit on arrival.
    pub stale: u64,
    /// From further in the future than the staleness limit.
    pub future: u64,
    /// From a run of the sender that a newer one replaced.
    pub old_epoch: u64,
}

impl Counters {
    fn count(&mut self, r: Rejection) {
        let c = match r {
            Rejection::Oversized => &mut self.oversized,
            Rejection::Undecodable => &mut self.undecodable,
            Rejection::Forged => &mut self.forged,
            Rejection::Replayed => &mut self.replayed,
            Rejection::OutOfOrder => &mut self.out_of_order,
            Rejection::Stale => &mut self.stale,
            Rejection::Future => &mut self.future,
            Rejection::OldEpoch => &mut self.old_epoch,
        };
        *c = c.saturating_add(1);
    }

    /// How many envelopes were refused for `r`.
    #[must_use]
    pub const fn of(&self, r: Rejection) -> u64 {
        match r {
            Rejection::Oversized => self.oversized,
            Rejection::Undecodable => self.undecodable,
            Rejection::Forged => self.forged,
            Rejection::Replayed => self.replayed,
            Rejection::OutOfOrder => self.out_of_order,
            Rejection::Stale => self.stale,
            Rejection::Future => self.future,
            Rejection::OldEpoch => self.old_epoch,
        }
    }

    /// All rejections.
    #[must_use]
    pub const fn rejected(&self) -> u64 {
        self.oversized
            + self.undecodable
            + self.forged
            + self.replayed
            + self.out_of_order
            + self.stale
            + self.future
            + self.old_epoch
    }
}

/// `accepted=N forged=N …`: the form the tools print and the tests parse.
impl std::fmt::Display for Counters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "accepted={} forged={} replayed={} out_of_order={} stale={} future={} old_epoch={} oversized={} undecodable={}",
            self.accepted,
            self.forged,
            self.replayed,
            self.out_of_order,
            self.stale,
            self.future,
            self.old_epoch,
            self.oversized,
            self.undecodable
        )
    }
}

/// The sequence numbers accepted from one sender: the newest and a bitmap of
/// the [`WINDOW`] before it (bit i: newest − 1 − i).
#[derive(Clone, Copy, Debug)]
struct SeqWindow {
    newest: u64,
    seen: u64,
}

impl SeqWindow {
    const fn starting_at(seq: u64) -> Self {
        Self {
            newest: seq,
            seen: 0,
        }
    }

    fn check(&self, seq: u64) -> Result<(), Rejection> {
        if seq > self.newest {
            return Ok(());
        }
        let back = self.newest - seq;
        if back == 0 || (back <= WINDOW && self.seen & (1 << (back - 1)) != 0) {
            Err(Rejection::Replayed)
        } else {
            Err(Rejection::OutOfOrder)
        }
    }

    fn advance(&mut self, seq: u64) {
        let shift = seq - self.newest;
        self.seen = if shift > WINDOW {
            0
        } else {
            // The old newest becomes bit shift − 1.
            (self.seen << 1 | 1)
                .checked_shl((shift - 1) as u32)
                .unwrap_or(0)
        };
        self.newest = seq;
    }
}

/// What is known of one sender: its current run and the runs it replaced.
#[derive(Clone, Copy, Debug)]
struct Sender {
    epoch: u64,
    window: SeqWindow,
    retired: [Option<u64>; RETIRED],
    next_retired: usize,
}

impl Sender {
    const fn new(h: &Header) -> Self {
        Self {
            epoch: h.epoch,
            window: SeqWindow::starting_at(h.seq),
            retired: [None; RETIRED],
            next_retired: 0,
        }
    }

    fn check(&self, h: &Header) -> Result<(), Rejection> {
        if h.epoch == self.epoch {
            self.window.check(h.seq)
        } else if self.retired.contains(&Some(h.epoch)) {
            Err(Rejection::OldEpoch)
        } else {
            Ok(())
        }
    }

    /// Takes `h`, which passed [`Self::check`] and the age check.
    fn take(&mut self, h: &Header) {
        if h.epoch == self.epoch {
            self.window.advance(h.seq);
        } else {
            // A new run: the old one is over, its window forgotten.
            self.retired[self.next_retired] = Some(self.epoch);
            self.next_retired = (self.next_retired + 1) % RETIRED;
            self.epoch = h.epoch;
            self.window = SeqWindow::starting_at(h.seq);
        }
    }
}

/// An accepted entry with what the transport knows about it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accepted {
    /// The entry.
    pub entry: GlobalEntry,
    /// Its sequence number.
    pub seq: u64,
    /// Time from sending to arrival (sender's and receiver's wall clocks).
    pub age_on_arrival: Duration,
}

/// An authentic envelope of a teammate holding a valid entry, not yet
/// checked against the sender's history or the clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verified {
    /// Its header.
    pub header: Header,
    /// Its entry (of the sender).
    pub entry: GlobalEntry,
}

/// The checks that need no state: size, layout, tag, sender, payload. Cheap
/// to clone; run it outside any lock.
#[derive(Clone, Debug)]
pub struct Checker {
    key: TeamKey,
    prefix: String,
    own: RobotId,
}

impl Checker {
    /// A checker for robot `own` of the team whose key expressions start with
    /// `prefix` (`<team>/robot/`).
    #[must_use]
    pub const fn new(key: TeamKey, prefix: String, own: RobotId) -> Self {
        Self { key, prefix, own }
    }

    /// Checks the envelope `bytes` received on `key_expr`. `Ok(None)`: this
    /// robot's own message.
    ///
    /// # Errors
    /// [`Rejection::Oversized`], [`Rejection::Undecodable`] or
    /// [`Rejection::Forged`] (not counted: see [`Inbox::refuse`]).
    pub fn verify(&self, key_expr: &str, bytes: &[u8]) -> Result<Option<Verified>, Rejection> {
        let (header, payload) = open(&self.key, key_expr, bytes)?;
        // The tag covers the key expression: it must name the sender.
        let named = key_expr
            .strip_prefix(&self.prefix)
            .and_then(|rest| rest.strip_suffix("/global"))
            .and_then(|id| id.parse::<RobotId>().ok());
        if named != Some(header.sender) {
            return Err(Rejection::Forged);
        }
        if header.sender == self.own {
            return Ok(None);
        }
        let entry = GlobalEntry::from_bytes(payload).map_err(|_| Rejection::Undecodable)?;
        if entry.robot != header.sender {
            return Err(Rejection::Forged);
        }
        Ok(Some(Verified { header, entry }))
    }
}

/// The per-sender state of one receiving robot (epoch, sequence window) and
/// the counters.
#[derive(Debug)]
pub struct Inbox {
    checker: Checker,
    stale: Duration,
    senders: BTreeMap<RobotId, Sender>,
    counters: Counters,
}

impl Inbox {
    /// An inbox for robot `own` of the team whose key expressions start with
    /// `prefix` (`<team>/robot/`); entries older than `stale` are refused.
    #[must_use]
    pub const fn new(key: TeamKey, prefix: String, own: RobotId, stale: Duration) -> Self {
        Self {
            checker: Checker::new(key, prefix, own),
            stale,
            senders: BTreeMap::new(),
            counters: Counters {
                accepted: 0,
                oversized: 0,
                undecodable: 0,
                forged: 0,
                replayed: 0,
                out_of_order: 0,
                stale: 0,
                future: 0,
                old_epoch: 0,
            },
        }
    }

    /// Its stateless checks, to run elsewhere (outside the lock).
    #[must_use]
    pub const fn checker(&self) -> &Checker {
        &self.checker
    }

    /// The counts so far.
    #[must_use]
    pub const fn counters(&self) -> Counters {
        self.counters
    }

    /// Counts an envelope the [`Checker`] refused.
    pub fn refuse(&mut self, r: Rejection) {
        self.counters.count(r);
    }

    /// Checks the envelope `bytes` received on `key_expr` at `now_unix_ns`:
    /// [`Checker::verify`] then [`Self::admit`]. `Ok(None)`: this robot's own
    /// message (not counted).
    ///
    /// # Errors
    /// Why it was refused (also counted).
    pub fn accept(
        &mut self,
        key_expr: &str,
        bytes: &[u8],
        now_unix_ns: u64,
    ) -> Result<Option<Accepted>, Rejection> {
        match self.checker.verify(key_expr, bytes) {
            Ok(Some(v)) => self.admit(&v, now_unix_ns).map(Some),
            Ok(None) => Ok(None),
            Err(r) => {
                self.refuse(r);
                Err(r)
            }
        }
    }

    /// Checks a verified envelope against its sender's history and the clock
    /// at `now_unix_ns`, and takes it. A new epoch of a known sender (it
    /// restarted) replaces the old one, whose entries are refused from then on;
    /// an epoch never heard of is taken only if fresh, so an old run's
    /// recorded entries are refused by their age.
    ///
    /// # Errors
    /// Why it was refused (also counted).
    pub fn admit(&mut self, v: &Verified, now_unix_ns: u64) -> Result<Accepted, Rejection> {
        let r = self.admit_inner(v, now_unix_ns);
        match r {
            Ok(_) => self.counters.accepted = self.counters.accepted.saturating_add(1),
            Err(e) => self.counters.count(e),
        }
        r
    }

    fn admit_inner(&mut self, v: &Verified, now_unix_ns: u64) -> Result<Accepted, Rejection> {
        let h = &v.header;
        if let Some(s) = self.senders.get(&h.sender) {
            s.check(h)?;
        }
        let stale_ns = u64::try_from(self.stale.as_nanos()).unwrap_or(u64::MAX);
        let age_ns = match now_unix_ns.checked_sub(h.sent_unix_ns) {
            Some(age) if age > stale_ns => return Err(Rejection::Stale),
            Some(age) => age,
            None if h.sent_unix_ns - now_unix_ns > stale_ns => {
                return Err(Rejection::Future);
            }
            // A little ahead: clocks a few ms apart.
            None => 0,
        };
        self.senders
            .entry(h.sender)
            .and_modify(|s| s.take(h))
            .or_insert_with(|| Sender::new(h));
        Ok(Accepted {
            entry: v.entry,
            seq: h.seq,
            age_on_arrival: Duration::from_nanos(age_ns),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envelope::{HEADER_LEN, MAX_ENVELOPE, Sealer, TAG_LEN};
    use crate::test_support::entry;

    const MS: u64 = 1_000_000;
    const T0: u64 = 1_700_000_000_000 * MS;

    fn key() -> TeamKey {
        TeamKey::from_bytes(b"a test key, not a team's key").unwrap()
    }

    fn inbox() -> Inbox {
        Inbox::new(key(), "t/robot/".into(), 1, Duration::from_millis(500))
    }

    fn sealer(robot: RobotId) -> Sealer {
        Sealer::new(key(), format!("t/robot/{robot}/global"), robot, 1000)
    }

    #[test]
    fn replays_late_messages_and_stale_ones_are_counted_apart() {
        let mut inbox = inbox();
        let mut s = sealer(2);
        let ke = "t/robot/2/global";
        let m: Vec<Vec<u8>> = (0..5)
            .map(|i| s.seal(&entry(2), T0 + i * 10 * MS).unwrap())
            .collect();
        // 0, 1, 3 arrive in order; 2 is late; 1 is replayed; 4 arrives 600 ms late.
        for (i, at) in [(0, 1), (1, 11), (3, 31)] {
            let a = inbox.accept(ke, &m[i], T0 + at * MS).unwrap().unwrap();
            assert_eq!(a.seq, i as u64);
            assert_eq!(a.age_on_arrival, Duration::from_millis(1));
        }
        assert_eq!(
            inbox.accept(ke, &m[2], T0 + 32 * MS),
            Err(Rejection::OutOfOrder)
        );
        assert_eq!(
            inbox.accept(ke, &m[1], T0 + 33 * MS),
            Err(Rejection::Replayed)
        );
        assert_eq!(
            inbox.accept(ke, &m[3], T0 + 34 * MS),
            Err(Rejection::Replayed)
        );
        assert_eq!(
            inbox.accept(ke, &m[4], T0 + 641 * MS),
            Err(Rejection::Stale)
        );
        assert_eq!(
            inbox.counters(),
            Counters {
                accepted: 3,
                replayed: 2,
                out_of_order: 1,
                stale: 1,
                ..Counters::default()
            }
        );
    }

    #[test]
    fn a_restarted_teammate_is_accepted_at_its_first_entry_and_its_old_run_never_again() {
        let mut inbox = inbox();
        let ke = "t/robot/2/global";
        let mut run1 = Sealer::new(key(), ke.into(), 2, 0xA);
        let old: Vec<Vec<u8>> = (0..5)
            .map(|i| run1.seal(&entry(2), T0 + i * 10 * MS).unwrap())
            .collect();
        for (i, m) in old.iter().enumerate() {
            assert!(inbox.accept(ke, m, T0 + i as u64 * 10 * MS).is_ok());
        }
        // It restarts with its clock 30 ms behind and counts from 0 again:
        // its first entry is taken (the keeper refused it for hours).
        let mut run2 = Sealer::new(key(), ke.into(), 2, 0xB);
        let new0 = run2.seal(&entry(2), T0 + 20 * MS).unwrap();
        let a = inbox.accept(ke, &new0, T0 + 50 * MS).unwrap().unwrap();
        assert_eq!(a.seq, 0);
        // The old run's entries, replayed while still fresh: refused.
        for m in &old {
            assert_eq!(inbox.accept(ke, m, T0 + 60 * MS), Err(Rejection::OldEpoch));
        }
        // The new run's, replayed: refused by its window.
        assert_eq!(
            inbox.accept(ke, &new0, T0 + 61 * MS),
            Err(Rejection::Replayed)
        );
        let new1 = run2.seal(&entry(2), T0 + 62 * MS).unwrap();
        assert!(inbox.accept(ke, &new1, T0 + 62 * MS).unwrap().is_some());
        let c = inbox.counters();
        assert_eq!((c.accepted, c.old_epoch, c.replayed), (7, 5, 1), "{c}");
    }

    #[test]
    fn a_teammate_whose_clock_was_wrong_is_taken_as_soon_as_it_is_right() {
        // Booted without NTP an hour behind: refused as stale (clocks must
        // agree), then the clock is set and the very next entry is taken.
        let mut inbox = inbox();
        let ke = "t/robot/2/global";
        let mut s = Sealer::new(key(), ke.into(), 2, 0xC);
        let hour = 3_600_000 * MS;
        for i in 0..3 {
            let m = s.seal(&entry(2), T0 - hour + i * MS).unwrap();
            assert_eq!(inbox.accept(ke, &m, T0 + i * MS), Err(Rejection::Stale));
        }
        let m = s.seal(&entry(2), T0 + 3 * MS).unwrap();
        assert!(inbox.accept(ke, &m, T0 + 4 * MS).unwrap().is_some());
    }

    #[test]
    fn an_old_runs_recorded_entries_are_refused_by_age() {
        // Recorded from a run this robot never heard, replayed 10 s later.
        let mut inbox = inbox();
        let ke = "t/robot/2/global";
        let mut old = Sealer::new(key(), ke.into(), 2, 0xD);
        let m = old.seal(&entry(2), T0).unwrap();
        assert_eq!(
            inbox.accept(ke, &m, T0 + 10_000 * MS),
            Err(Rejection::Stale)
        );
        // And a run replaced long ago stays refused even within its age.
        let mut run = |epoch, t| {
            let mut s = Sealer::new(key(), ke.into(), 2, epoch);
            let m = s.seal(&entry(2), t).unwrap();
            (inbox.accept(ke, &m, t).map(|a| a.is_some()), m)
        };
        let (first, m1) = run(1, T0);
        assert_eq!(first, Ok(true));
        for e in 2..=RETIRED as u64 + 1 {
            assert_eq!(run(e, T0 + e * MS).0, Ok(true));
        }
        assert_eq!(
            inbox.accept(ke, &m1, T0 + 100 * MS),
            Err(Rejection::OldEpoch)
        );
    }

    #[test]
    fn the_window_remembers_sixty_four_numbers() {
        let mut w = SeqWindow {
            newest: 10,
            seen: 0,
        };
        w.advance(12);
        assert_eq!(w.check(10), Err(Rejection::Replayed));
        assert_eq!(w.check(11), Err(Rejection::OutOfOrder));
        assert_eq!(w.check(12), Err(Rejection::Replayed));
        assert_eq!(w.check(13), Ok(()));
        w.advance(12 + 64);
        assert_eq!(w.check(12), Err(Rejection::Replayed));
        assert_eq!(w.check(10), Err(Rejection::OutOfOrder));
        w.advance(1000);
        assert_eq!(w.check(12 + 64), Err(Rejection::OutOfOrder));
        assert_eq!(w.check(999), Err(Rejection::OutOfOrder));
    }

    #[test]
    fn forgeries_and_garbage_are_counted_never_panicked_on() {
        let mut inbox = inbox();
        let mut s = sealer(2);
        let good = s.seal(&entry(2), T0).unwrap();
        // Re-published under robot 3's key: the tag covers the key expression.
        assert_eq!(
            inbox.accept("t/robot/3/global", &good, T0),
            Err(Rejection::Forged)
        );
        // Another team key.
        let mut other = Sealer::new(
            TeamKey::from_bytes(b"the opponent's key 0123").unwrap(),
            "t/robot/2/global".into(),
            2,
            5000,
        );
        let forged = other.seal(&entry(2), T0).unwrap();
        assert_eq!(
            inbox.accept("t/robot/2/global", &forged, T0),
            Err(Rejection::Forged)
        );
        // A key expression not of this team, a sealer on a key naming another robot.
        let mut liar = Sealer::new(key(), "t/robot/4/global".into(), 4, 1);
        let e = liar.seal(&entry(4), T0).unwrap();
        assert_eq!(
            inbox
                .accept("t/robot/4/global", &e, T0)
                .map(|a| a.is_some()),
            Ok(true)
        );
        let mut liar = Sealer::new(key(), "t/robot/5/global".into(), 4, 1);
        let e = liar.seal(&entry(4), T0).unwrap();
        assert_eq!(
            inbox.accept("t/robot/5/global", &e, T0),
            Err(Rejection::Forged)
        );
        assert_eq!(
            inbox.accept("t/robot/2/global", &vec![7; MAX_ENVELOPE + 1], T0),
            Err(Rejection::Oversized)
        );
        assert_eq!(
            inbox.accept("t/robot/2/global", b"hello", T0),
            Err(Rejection::Undecodable)
        );
        // Authentic but from far in the future.
        let ahead = s.seal(&entry(2), T0 + 10_000 * MS).unwrap();
        assert_eq!(
            inbox.accept("t/robot/2/global", &ahead, T0),
            Err(Rejection::Future)
        );
        // Own messages are skipped, not counted.
        let mut me = sealer(1);
        let mine = me.seal(&entry(1), T0).unwrap();
        assert_eq!(inbox.accept("t/robot/1/global", &mine, T0), Ok(None));
        let c = inbox.counters();
        assert_eq!(
            (c.accepted, c.forged, c.oversized, c.undecodable, c.future),
            (1, 3, 1, 1, 1)
        );
        assert_eq!(c.rejected(), 6);
        // The genuine message of robot 2 still gets in.
        assert!(
            inbox
                .accept("t/robot/2/global", &good, T0 + MS)
                .unwrap()
                .is_some()
        );
    }

    #[test]
    fn an_authentic_envelope_with_a_bad_payload_is_undecodable() {
        // Hand-built: right tag over a payload that is no entry.
        let k = key();
        let mut s = sealer(2);
        let good = s.seal(&entry(2), T0).unwrap();
        let mut body = good[..HEADER_LEN].to_vec();
        body.extend_from_slice(&[0xFF; 9]);
        let mut mac = k.mac("t/robot/2/global");
        hmac::Mac::update(&mut mac, &body);
        body.extend_from_slice(&hmac::Mac::finalize(mac).into_bytes());
        assert_eq!(body.len(), HEADER_LEN + 9 + TAG_LEN);
        let mut inbox = inbox();
        assert_eq!(
            inbox.accept("t/robot/2/global", &body, T0),
            Err(Rejection::Undecodable)
        );
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_bytes_are_rejected_without_panic(
            bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..400),
        ) {
            let mut inbox = inbox();
            proptest::prop_assert!(inbox.accept("t/robot/2/global", &bytes, T0).is_err());
        }
    }
}
