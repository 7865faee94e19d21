//! What a robot accepts from the team: every envelope checked (size, layout,
//! tag, sender, sequence, age, payload), each rejection counted. Pure: the
//! caller passes the wall-clock time of arrival.

use std::collections::BTreeMap;
use std::time::Duration;

use blackboard::{GlobalEntry, RobotId};

use crate::envelope::{Rejection, TeamKey, open};

/// How many sequence numbers behind the newest are remembered, to tell a
/// replay from a late message.
const WINDOW: u64 = 64;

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
        };
        *c = c.saturating_add(1);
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
    }
}

/// `accepted=N forged=N …`: the form the tools print and the tests parse.
impl std::fmt::Display for Counters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "accepted={} forged={} replayed={} out_of_order={} stale={} future={} oversized={} undecodable={}",
            self.accepted,
            self.forged,
            self.replayed,
            self.out_of_order,
            self.stale,
            self.future,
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

/// The checks and the per-sender sequence state of one receiving robot.
#[derive(Debug)]
pub struct Inbox {
    key: TeamKey,
    prefix: String,
    own: RobotId,
    stale: Duration,
    windows: BTreeMap<RobotId, SeqWindow>,
    counters: Counters,
}

impl Inbox {
    /// An inbox for robot `own` of the team whose key expressions start with
    /// `prefix` (`<team>/robot/`); entries older than `stale` are refused.
    #[must_use]
    pub fn new(key: TeamKey, prefix: String, own: RobotId, stale: Duration) -> Self {
        Self {
            key,
            prefix,
            own,
            stale,
            windows: BTreeMap::new(),
            counters: Counters::default(),
        }
    }

    /// The counts so far.
    #[must_use]
    pub const fn counters(&self) -> Counters {
        self.counters
    }

    /// Checks the envelope `bytes` received on `key_expr` at `now_unix_ns`.
    /// `Ok(None)`: this robot's own message (not counted).
    ///
    /// # Errors
    /// Why it was refused (also counted).
    pub fn accept(
        &mut self,
        key_expr: &str,
        bytes: &[u8],
        now_unix_ns: u64,
    ) -> Result<Option<Accepted>, Rejection> {
        let r = self.check(key_expr, bytes, now_unix_ns);
        match r {
            Ok(Some(_)) => self.counters.accepted = self.counters.accepted.saturating_add(1),
            Ok(None) => {}
            Err(e) => self.counters.count(e),
        }
        r
    }

    fn check(
        &mut self,
        key_expr: &str,
        bytes: &[u8],
        now_unix_ns: u64,
    ) -> Result<Option<Accepted>, Rejection> {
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
        if let Some(w) = self.windows.get(&header.sender) {
            w.check(header.seq)?;
        }
        let stale_ns = u64::try_from(self.stale.as_nanos()).unwrap_or(u64::MAX);
        let age_ns = match now_unix_ns.checked_sub(header.sent_unix_ns) {
            Some(age) if age > stale_ns => return Err(Rejection::Stale),
            Some(age) => age,
            None if header.sent_unix_ns - now_unix_ns > stale_ns => {
                return Err(Rejection::Future);
            }
            // A little ahead: clocks a few ms apart.
            None => 0,
        };
        let entry = GlobalEntry::from_bytes(payload).map_err(|_| Rejection::Undecodable)?;
        if entry.robot != header.sender {
            return Err(Rejection::Forged);
        }
        match self.windows.get_mut(&header.sender) {
            Some(w) => w.advance(header.seq),
            None => {
                self.windows.insert(
                    header.sender,
                    SeqWindow {
                        newest: header.seq,
                        seen: 0,
                    },
                );
            }
        }
        Ok(Some(Accepted {
            entry,
            seq: header.seq,
            age_on_arrival: Duration::from_nanos(age_ns),
        }))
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
            assert_eq!(a.seq, 1000 + i as u64);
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
