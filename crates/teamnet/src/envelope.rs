//! The wire format of one team message: a [`GlobalEntry`] sealed with the
//! team's key. Pure: no clock, no socket — times come in as arguments.
//!
//! ```text
//! magic "SRTB" | version u8 | sender u8 | seq u64 LE | sent_unix_ns u64 LE | payload | tag[32]
//! ```
//!
//! `payload` is the entry's postcard bytes ([`GlobalEntry::to_bytes`]), at most
//! [`MAX_PAYLOAD`] bytes. `tag` is HMAC-SHA256 over the key expression the
//! message is published on, a zero byte, then every byte before the tag: a
//! message copied to another robot's key, with its sender byte changed, or
//! with one bit flipped, fails the tag.

use blackboard::{GlobalEntry, RobotId};
use hmac::{Hmac, Mac};
use sha2::Sha256;

/// First bytes of every envelope.
pub const MAGIC: [u8; 4] = *b"SRTB";
/// Bumped on any change of the layout or of [`GlobalEntry`]'s encoding.
pub const VERSION: u8 = 1;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 4 + 1 + 1 + 8 + 8;
/// Bytes of the tag.
pub const TAG_LEN: usize = 32;
/// Largest payload accepted (an entry is under 100 bytes).
pub const MAX_PAYLOAD: usize = 256;
/// Largest envelope accepted.
pub const MAX_ENVELOPE: usize = HEADER_LEN + MAX_PAYLOAD + TAG_LEN;
/// Shortest key accepted, bytes.
pub const MIN_KEY_LEN: usize = 16;

type HmacSha256 = Hmac<Sha256>;

/// The team's shared secret, kept as a keyed HMAC. Its `Debug` does not show it.
#[derive(Clone)]
pub struct TeamKey {
    mac: HmacSha256,
    len: usize,
}

impl std::fmt::Debug for TeamKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TeamKey({} bytes)", self.len)
    }
}

/// A key that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// Too short to be a secret.
    #[error("team key is {0} bytes; at least {MIN_KEY_LEN} are needed")]
    TooShort(usize),
    /// The key file cannot be read.
    #[error("team key file {path}: {source}")]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The environment variable is not set or not text.
    #[error("team key variable {0} is not set (or not UTF-8)")]
    Env(String),
}

impl TeamKey {
    /// A key from its bytes (surrounding ASCII whitespace trimmed, so a key
    /// file written by `head -c 32 /dev/urandom | base64 > key` works).
    ///
    /// # Errors
    /// [`KeyError::TooShort`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, KeyError> {
        let k = bytes.trim_ascii();
        if k.len() < MIN_KEY_LEN {
            return Err(KeyError::TooShort(k.len()));
        }
        let mac = HmacSha256::new_from_slice(k).map_err(|_| KeyError::TooShort(k.len()))?;
        Ok(Self { mac, len: k.len() })
    }

    /// The key in file `path`.
    ///
    /// # Errors
    /// [`KeyError::Read`] or [`KeyError::TooShort`].
    pub fn from_file(path: &std::path::Path) -> Result<Self, KeyError> {
        let bytes = std::fs::read(path).map_err(|source| KeyError::Read {
            path: path.into(),
            source,
        })?;
        Self::from_bytes(&bytes)
    }

    /// The key in environment variable `var`.
    ///
    /// # Errors
    /// [`KeyError::Env`] or [`KeyError::TooShort`].
    pub fn from_env(var: &str) -> Result<Self, KeyError> {
        let v = std::env::var(var).map_err(|_| KeyError::Env(var.into()))?;
        Self::from_bytes(v.as_bytes())
    }

    pub(crate) fn mac(&self, key_expr: &str) -> HmacSha256 {
        let mut m = self.mac.clone();
        m.update(key_expr.as_bytes());
        m.update(&[0]);
        m
    }
}

/// Why an envelope was turned away.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Rejection {
    /// Longer than [`MAX_ENVELOPE`].
    #[error("oversized")]
    Oversized,
    /// Not an envelope: too short, wrong magic or version, or a payload that
    /// is not a valid entry although its tag is right.
    #[error("undecodable")]
    Undecodable,
    /// The tag is wrong (another key, a changed byte, another key expression),
    /// or the entry names another robot than the envelope.
    #[error("forged")]
    Forged,
    /// A sequence number already accepted from this sender.
    #[error("replayed")]
    Replayed,
    /// Older than the newest accepted from this sender (newest wins).
    #[error("out of order")]
    OutOfOrder,
    /// Sent longer ago than the staleness limit.
    #[error("stale")]
    Stale,
    /// Sent later than now by more than the staleness limit (a clock off, or a
    /// message prepared for a later replay).
    #[error("from the future")]
    Future,
}

/// The header fields of an authentic envelope.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    /// The sending robot.
    pub sender: RobotId,
    /// Its sequence number (increasing per sender, across its restarts).
    pub seq: u64,
    /// Its wall-clock time at sending, ns since the UNIX epoch.
    pub sent_unix_ns: u64,
}

/// Seals entries of one robot.
#[derive(Debug)]
pub struct Sealer {
    key: TeamKey,
    key_expr: String,
    robot: RobotId,
    next_seq: u64,
}

/// An entry that cannot be sealed.
#[derive(Debug, thiserror::Error)]
pub enum SealError {
    /// The entry is another robot's.
    #[error("entry of robot {entry} handed to the sealer of robot {sealer}")]
    WrongRobot {
        /// The entry's robot.
        entry: RobotId,
        /// The sealer's.
        sealer: RobotId,
    },
    /// The entry does not encode, or encodes too long.
    #[error("entry does not encode within {MAX_PAYLOAD} bytes")]
    Encode,
}

impl Sealer {
    /// A sealer for `robot` publishing on `key_expr`; its first sequence number
    /// is `first_seq` (the wall clock in µs at start, so that numbers keep
    /// increasing across restarts without stored state).
    #[must_use]
    pub fn new(key: TeamKey, key_expr: String, robot: RobotId, first_seq: u64) -> Self {
        Self {
            key,
            key_expr,
            robot,
            next_seq: first_seq,
        }
    }

    /// The key expression it seals for.
    #[must_use]
    pub fn key_expr(&self) -> &str {
        &self.key_expr
    }

    /// The envelope of `entry`, sent at `now_unix_ns`.
    ///
    /// # Errors
    /// [`SealError`].
    pub fn seal(&mut self, entry: &GlobalEntry, now_unix_ns: u64) -> Result<Vec<u8>, SealError> {
        if entry.robot != self.robot {
            return Err(SealError::WrongRobot {
                entry: entry.robot,
                sealer: self.robot,
            });
        }
        let payload = entry.to_bytes().map_err(|_| SealError::Encode)?;
        if payload.len() > MAX_PAYLOAD {
            return Err(SealError::Encode);
        }
        let seq = self.next_seq;
        self.next_seq = self.next_seq.saturating_add(1);
        let mut out = Vec::with_capacity(HEADER_LEN + payload.len() + TAG_LEN);
        out.extend_from_slice(&MAGIC);
        out.push(VERSION);
        out.push(self.robot);
        out.extend_from_slice(&seq.to_le_bytes());
        out.extend_from_slice(&now_unix_ns.to_le_bytes());
        out.extend_from_slice(&payload);
        let mut mac = self.key.mac(&self.key_expr);
        mac.update(&out);
        out.extend_from_slice(&mac.finalize().into_bytes());
        Ok(out)
    }
}

/// Checks an envelope's size, layout and tag; returns the header and the
/// payload bytes (not yet decoded).
///
/// # Errors
/// [`Rejection::Oversized`], [`Rejection::Undecodable`] or [`Rejection::Forged`].
pub fn open<'a>(
    key: &TeamKey,
    key_expr: &str,
    bytes: &'a [u8],
) -> Result<(Header, &'a [u8]), Rejection> {
    if bytes.len() > MAX_ENVELOPE {
        return Err(Rejection::Oversized);
    }
    if bytes.len() < HEADER_LEN + TAG_LEN || bytes[..4] != MAGIC || bytes[4] != VERSION {
        return Err(Rejection::Undecodable);
    }
    let (body, tag) = bytes.split_at(bytes.len() - TAG_LEN);
    let mut mac = key.mac(key_expr);
    mac.update(body);
    // Constant-time comparison.
    mac.verify_slice(tag).map_err(|_| Rejection::Forged)?;
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&body[i..i + 8]);
        u64::from_le_bytes(b)
    };
    let header = Header {
        sender: body[5],
        seq: u64_at(6),
        sent_unix_ns: u64_at(14),
    };
    Ok((header, &body[HEADER_LEN..]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::entry;

    fn key(s: &str) -> TeamKey {
        TeamKey::from_bytes(s.as_bytes()).unwrap()
    }

    #[test]
    fn a_sealed_entry_opens_with_the_same_key_and_expression_only() {
        let k = key("0123456789abcdef-team");
        let mut s = Sealer::new(k.clone(), "t/robot/2/global".into(), 2, 7);
        let env = s.seal(&entry(2), 99).unwrap();
        let (h, payload) = open(&k, "t/robot/2/global", &env).unwrap();
        assert_eq!(
            h,
            Header {
                sender: 2,
                seq: 7,
                sent_unix_ns: 99
            }
        );
        assert_eq!(GlobalEntry::from_bytes(payload).unwrap(), entry(2));
        let env2 = s.seal(&entry(2), 100).unwrap();
        assert_eq!(open(&k, "t/robot/2/global", &env2).unwrap().0.seq, 8);
        assert_eq!(
            open(&key("another-key-0123456"), "t/robot/2/global", &env),
            Err(Rejection::Forged)
        );
        assert_eq!(open(&k, "t/robot/3/global", &env), Err(Rejection::Forged));
    }

    #[test]
    fn every_flipped_bit_is_caught() {
        let k = key("0123456789abcdef-team");
        let mut s = Sealer::new(k.clone(), "t/robot/2/global".into(), 2, 1);
        let env = s.seal(&entry(2), 5).unwrap();
        for i in 0..env.len() * 8 {
            let mut bad = env.clone();
            bad[i / 8] ^= 1 << (i % 8);
            let r = open(&k, "t/robot/2/global", &bad);
            assert!(
                matches!(r, Err(Rejection::Forged | Rejection::Undecodable)),
                "bit {i}: {r:?}"
            );
        }
    }

    #[test]
    fn sizes_and_layout_are_checked_before_the_tag() {
        let k = key("0123456789abcdef-team");
        assert_eq!(
            open(&k, "t", &vec![0; MAX_ENVELOPE + 1]),
            Err(Rejection::Oversized)
        );
        assert_eq!(open(&k, "t", &[]), Err(Rejection::Undecodable));
        assert_eq!(open(&k, "t", &[0; 60]), Err(Rejection::Undecodable));
        let mut s = Sealer::new(k, "t".into(), 2, 1);
        assert!(matches!(
            s.seal(&entry(3), 0),
            Err(SealError::WrongRobot { .. })
        ));
    }

    #[test]
    fn short_keys_are_refused_and_debug_hides_the_key() {
        assert!(matches!(
            TeamKey::from_bytes(b"  short  \n"),
            Err(KeyError::TooShort(5))
        ));
        let k = key("0123456789abcdef-secret\n");
        assert_eq!(format!("{k:?}"), "TeamKey(23 bytes)");
    }
}
