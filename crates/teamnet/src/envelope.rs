//! The wire format of one team message: a [`GlobalEntry`] sealed with the
//! team's key. Pure: no clock, no socket — times come in as arguments.
//!
//! ```text
//! magic "SRTB" | version u8 | sender u8 | epoch u64 LE | seq u64 LE | sent_unix_ns u64 LE | payload | tag[32]
//! ```
//!
//! `epoch` is the sender's boot id, drawn at random when it starts: its
//! sequence numbers count from 0 within one epoch, so a receiver tells a
//! restarted teammate (a new epoch) from a replay (an epoch or a number it
//! has seen) without trusting anybody's clock to order runs.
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
/// Bumped on any change of the layout or of [`GlobalEntry`]'s encoding
/// (2: the epoch).
pub const VERSION: u8 = 2;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 4 + 1 + 1 + 8 + 8 + 8;
/// Bytes of the tag.
pub const TAG_LEN: usize = 32;
/// Largest payload accepted (an entry is under 100 bytes).
pub const MAX_PAYLOAD: usize = 256;
/// Largest envelope accepted.
pub const MAX_ENVELOPE: usize = HEADER_LEN + MAX_PAYLOAD + TAG_LEN;
/// Shortest key accepted, bytes.
pub const MIN_KEY_LEN: usize = 16;
/// Largest key file read, bytes (a key is a few dozen).
pub const MAX_KEY_FILE: u64 = 4096;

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
    /// The key file is not a regular file (a device, a pipe, a directory).
    #[error("team key file {0} is not a regular file")]
    NotAFile(std::path::PathBuf),
    /// The key file is longer than [`MAX_KEY_FILE`].
    #[error("team key file {path} has {len} bytes; a key file has at most {MAX_KEY_FILE}")]
    TooLarge {
        /// The file.
        path: std::path::PathBuf,
        /// Its length.
        len: u64,
    },
    /// Others than its owner may read the key file (as ssh refuses a private
    /// key file).
    #[error(
        "team key file {path} has mode {mode:03o}: others than its owner may read it (chmod 600 {path})"
    )]
    Readable {
        /// The file.
        path: std::path::PathBuf,
        /// Its permission bits.
        mode: u32,
    },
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

    /// The key in file `path`: a regular file of at most [`MAX_KEY_FILE`]
    /// bytes that only its owner may read (on Unix; the checks are made on
    /// the opened file, so the file cannot be swapped between check and read).
    ///
    /// # Errors
    /// [`KeyError::Read`], [`KeyError::NotAFile`], [`KeyError::TooLarge`],
    /// [`KeyError::Readable`] or [`KeyError::TooShort`].
    pub fn from_file(path: &std::path::Path) -> Result<Self, KeyError> {
        use std::io::Read;
        let read_err = |source| KeyError::Read {
            path: path.into(),
            source,
        };
        let file = std::fs::File::open(path).map_err(read_err)?;
        let meta = file.metadata().map_err(read_err)?;
        if !meta.is_file() {
            return Err(KeyError::NotAFile(path.into()));
        }
        if meta.len() > MAX_KEY_FILE {
            return Err(KeyError::TooLarge {
                path: path.into(),
                len: meta.len(),
            });
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = meta.permissions().mode() & 0o777;
            if mode & 0o077 != 0 {
                return Err(KeyError::Readable {
                    path: path.into(),
                    mode,
                });
            }
        }
        // Bounded even if the file grows after the check.
        let mut bytes = Vec::new();
        file.take(MAX_KEY_FILE + 1)
            .read_to_end(&mut bytes)
            .map_err(read_err)?;
        if bytes.len() as u64 > MAX_KEY_FILE {
            return Err(KeyError::TooLarge {
                path: path.into(),
                len: bytes.len() as u64,
            });
        }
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
    /// From a run of the sender that a newer run has replaced (a replay, or a
    /// message that was still on its way when the sender restarted).
    #[error("from an old epoch")]
    OldEpoch,
}

/// The header fields of an authentic envelope.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    /// The sending robot.
    pub sender: RobotId,
    /// The sender's run (boot id).
    pub epoch: u64,
    /// Its sequence number (increasing within the epoch).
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
    epoch: u64,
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
    /// A sealer for `robot` publishing on `key_expr` in run `epoch` (a boot
    /// id: [`random_epoch`] on a robot); sequence numbers count from 0.
    #[must_use]
    pub const fn new(key: TeamKey, key_expr: String, robot: RobotId, epoch: u64) -> Self {
        Self {
            key,
            key_expr,
            robot,
            epoch,
            next_seq: 0,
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
        out.extend_from_slice(&self.epoch.to_le_bytes());
        out.extend_from_slice(&seq.to_le_bytes());
        out.extend_from_slice(&now_unix_ns.to_le_bytes());
        out.extend_from_slice(&payload);
        let mut mac = self.key.mac(&self.key_expr);
        mac.update(&out);
        out.extend_from_slice(&mac.finalize().into_bytes());
        Ok(out)
    }
}

/// A boot id for this run, from the operating system's random source.
///
/// # Errors
/// The system has no random source to give (`getrandom`'s error).
pub fn random_epoch() -> Result<u64, getrandom::Error> {
    getrandom::u64()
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
        epoch: u64_at(6),
        seq: u64_at(14),
        sent_unix_ns: u64_at(22),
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
        let mut s = Sealer::new(k.clone(), "t/robot/2/global".into(), 2, 0xE90C);
        let env = s.seal(&entry(2), 99).unwrap();
        let (h, payload) = open(&k, "t/robot/2/global", &env).unwrap();
        assert_eq!(
            h,
            Header {
                sender: 2,
                epoch: 0xE90C,
                seq: 0,
                sent_unix_ns: 99
            }
        );
        assert_eq!(GlobalEntry::from_bytes(payload).unwrap(), entry(2));
        let env2 = s.seal(&entry(2), 100).unwrap();
        assert_eq!(open(&k, "t/robot/2/global", &env2).unwrap().0.seq, 1);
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

    #[cfg(unix)]
    #[test]
    fn key_files_are_bounded_regular_and_private() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, bytes: &[u8], mode: u32| {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap();
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(mode)).unwrap();
            p
        };
        let good = write("good", b"0123456789abcdef-team\n", 0o600);
        assert!(TeamKey::from_file(&good).is_ok());
        assert!(TeamKey::from_file(&write("ro", b"0123456789abcdef-team", 0o400)).is_ok());
        for mode in [0o640, 0o604, 0o644, 0o660, 0o666] {
            let p = write(&format!("m{mode:o}"), b"0123456789abcdef-team", mode);
            let e = TeamKey::from_file(&p).unwrap_err();
            assert!(matches!(e, KeyError::Readable { .. }), "{mode:o}: {e}");
            assert!(e.to_string().contains("chmod 600"), "{e}");
        }
        let big = write("big", &[b'k'; MAX_KEY_FILE as usize + 1], 0o600);
        assert!(matches!(
            TeamKey::from_file(&big),
            Err(KeyError::TooLarge { len: 4097, .. })
        ));
        // Exactly at the bound is read (and is a long key).
        let at = write("at", &[b'k'; MAX_KEY_FILE as usize], 0o600);
        assert!(TeamKey::from_file(&at).is_ok());
        // A device that never ends, and a directory.
        assert!(matches!(
            TeamKey::from_file(std::path::Path::new("/dev/zero")),
            Err(KeyError::NotAFile(_))
        ));
        assert!(matches!(
            TeamKey::from_file(dir.path()),
            Err(KeyError::NotAFile(_))
        ));
        assert!(matches!(
            TeamKey::from_file(&dir.path().join("missing")),
            Err(KeyError::Read { .. })
        ));
    }
}
