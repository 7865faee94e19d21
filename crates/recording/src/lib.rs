//! The keeper's cycles kept for afterwards: recording every cycle's inputs and
//! outputs, replaying them bit for bit, and drawing a cycle (recorded or live)
//! as the telemetry view a viewer shows ([`scene`]). Below the runtime, so a
//! viewer reads recordings without building the robot program.
//!
//! File format (all postcard): a [`Header`], then one [`CycleRecord`] per
//! cycle, each as a little-endian `u32` byte length followed by the postcard
//! bytes. A run cut short (a crash, a full disk) leaves a readable prefix: the
//! reader stops at the first incomplete record and says so.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::Path;

use behaviour::GoalkeeperConfig;
use messages::CycleOutput;
use serde::{Deserialize, Serialize};

use cycle::{CoreConfig, CoreError, CycleCore, Sensed};

pub mod scene;
pub use scene::{Scene, Snapshot, recording_views};

const MAGIC: [u8; 8] = *b"GKREC\0\0\x04";

/// What replay needs to rebuild the core.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Format identifier and version.
    pub magic: [u8; 8],
    /// The behaviour configuration, as TOML (the keeper's own serde form).
    pub keeper_toml: String,
    /// The core's parameters.
    pub core: CoreConfig,
}

/// One cycle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleRecord {
    /// The inputs.
    pub sensed: Sensed,
    /// The outputs.
    pub output: CycleOutput,
}

/// Recording or replay failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// File I/O.
    #[error("recording file: {0}")]
    Io(#[from] std::io::Error),
    /// Encoding or decoding.
    #[error("recording format: {0}")]
    Format(#[from] postcard::Error),
    /// Not a recording of this version.
    #[error("not a goalkeeper recording (or another version)")]
    Magic,
    /// One record does not fit the format's 32-bit length prefix.
    #[error("a record of {len} bytes exceeds the format's limit of 4 GiB")]
    TooLarge {
        /// The record's encoded size.
        len: usize,
    },
    /// The recorded keeper configuration does not load.
    #[error("recorded configuration: {0}")]
    Config(String),
    /// The core cannot be rebuilt.
    #[error("recorded core: {0}")]
    Core(#[from] CoreError),
}

/// The length prefix of a record of `len` bytes.
fn record_len(len: usize) -> Result<u32, RecordError> {
    u32::try_from(len).map_err(|_| RecordError::TooLarge { len })
}

/// Writes a recording.
pub struct Recorder {
    out: BufWriter<File>,
    buf: Vec<u8>,
    cycles: u64,
}

impl Recorder {
    /// Creates `path` and writes the header for `core`.
    ///
    /// # Errors
    /// I/O, or a configuration that does not serialize.
    pub fn create(path: &Path, core: &CycleCore) -> Result<Self, RecordError> {
        let keeper_toml = toml::to_string(core.keeper_config())
            .map_err(|e| RecordError::Config(e.to_string()))?;
        let header = Header {
            magic: MAGIC,
            keeper_toml,
            core: *core.config(),
        };
        let mut r = Self {
            out: BufWriter::new(File::create(path)?),
            buf: Vec::with_capacity(1024),
            cycles: 0,
        };
        r.write(&header)?;
        Ok(r)
    }

    fn write<T: Serialize>(&mut self, value: &T) -> Result<(), RecordError> {
        self.buf.clear();
        let bytes = postcard::to_extend(value, std::mem::take(&mut self.buf))?;
        let len = record_len(bytes.len())?;
        self.out.write_all(&len.to_le_bytes())?;
        self.out.write_all(&bytes)?;
        self.buf = bytes;
        Ok(())
    }

    /// Appends one cycle.
    ///
    /// # Errors
    /// I/O or encoding.
    pub fn cycle(&mut self, sensed: &Sensed, output: &CycleOutput) -> Result<(), RecordError> {
        self.write(&(sensed, output))?;
        self.cycles += 1;
        Ok(())
    }

    /// Cycles written.
    #[must_use]
    pub const fn cycles(&self) -> u64 {
        self.cycles
    }

    /// Flushes to disk.
    ///
    /// # Errors
    /// I/O.
    pub fn finish(mut self) -> Result<u64, RecordError> {
        self.out.flush()?;
        Ok(self.cycles)
    }
}

/// A recording read back.
#[derive(Debug)]
pub struct Recording {
    /// The header.
    pub header: Header,
    /// The complete cycles.
    pub cycles: Vec<CycleRecord>,
    /// Bytes after the last complete cycle (a run cut short).
    pub trailing_bytes: usize,
}

fn take(bytes: &[u8]) -> Option<(&[u8], &[u8])> {
    let len = u32::from_le_bytes(bytes.get(..4)?.try_into().ok()?) as usize;
    let body = bytes.get(4..4 + len)?;
    Some((body, &bytes[4 + len..]))
}

impl Recording {
    /// Reads a recording.
    ///
    /// # Errors
    /// I/O, a bad header, or a corrupt (not merely truncated) record.
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let mut bytes = Vec::new();
        File::open(path)?.read_to_end(&mut bytes)?;
        let (head, mut rest) = take(&bytes).ok_or(RecordError::Magic)?;
        let header: Header = postcard::from_bytes(head).map_err(|_| RecordError::Magic)?;
        if header.magic != MAGIC {
            return Err(RecordError::Magic);
        }
        let mut cycles = Vec::new();
        while let Some((body, next)) = take(rest) {
            let (sensed, output): (Sensed, CycleOutput) = postcard::from_bytes(body)?;
            cycles.push(CycleRecord { sensed, output });
            rest = next;
        }
        Ok(Self {
            header,
            cycles,
            trailing_bytes: rest.len(),
        })
    }

    /// A fresh core as recorded.
    ///
    /// # Errors
    /// When the recorded configuration no longer loads.
    pub fn core(&self) -> Result<CycleCore, RecordError> {
        let keeper = GoalkeeperConfig::from_toml_str(&self.header.keeper_toml)
            .map_err(|e| RecordError::Config(e.to_string()))?;
        Ok(CycleCore::new(keeper, self.header.core)?)
    }
}

/// The first cycle whose replayed output differs from the recorded one.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// Cycle index.
    pub cycle: usize,
    /// What was recorded.
    pub recorded: CycleOutput,
    /// What replay gave.
    pub replayed: CycleOutput,
}

/// Reruns the recorded inputs through a fresh core; compares each output with
/// the recorded one **bit for bit** (their postcard bytes, so −0.0 ≠ 0.0 and a
/// NaN equals only the same NaN).
///
/// # Errors
/// When the core cannot be rebuilt or an output does not encode.
pub fn replay(rec: &Recording) -> Result<Option<Mismatch>, RecordError> {
    let mut core = rec.core()?;
    let mut a = Vec::new();
    let mut b = Vec::new();
    for (i, c) in rec.cycles.iter().enumerate() {
        let out = core.step(&c.sensed);
        a.clear();
        b.clear();
        a = postcard::to_extend(&out, a)?;
        b = postcard::to_extend(&c.output, b)?;
        if a != b {
            return Ok(Some(Mismatch {
                cycle: i,
                recorded: c.output,
                replayed: out,
            }));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_oversized_record_is_named_as_such() {
        assert_eq!(record_len(12).unwrap(), 12);
        let Err(e) = record_len(usize::MAX) else {
            panic!("usize::MAX bytes fit a u32")
        };
        assert!(matches!(e, RecordError::TooLarge { len: usize::MAX }));
        assert!(e.to_string().contains("exceeds"), "{e}");
    }
}
