//! The Nomadic direct serial protocol as bytes, in the robot's own units.
//!
//! Pure: no I/O, no clock, no SI. Three layers:
//! - [`packet`]: packet framing, checksums and a resynchronizing stream [`Decoder`];
//! - [`command`]: the host's commands and their type codes;
//! - [`state`]: the robot's replies (state packets, NAK).
//!
//! Integers on the wire are [`Sm16`]: 16-bit little-endian sign-magnitude.

pub mod command;
pub mod packet;
pub mod state;

pub use command::{Command, CommandType};
pub use packet::{Decoder, Packet};
pub use state::{RawState, Reply};

use thiserror::Error;

/// Why bytes or values could not be encoded or decoded.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum CodecError {
    /// A value does not fit the 16-bit sign-magnitude range ±32767.
    #[error("{value} does not fit a 16-bit sign-magnitude integer (±32767)")]
    Sm16Range {
        /// The value.
        value: i64,
    },
    /// A payload is longer than a packet can carry.
    #[error("payload of {len} bytes exceeds the maximum of {max}")]
    PayloadTooLong {
        /// Payload length.
        len: usize,
        /// Largest allowed.
        max: usize,
    },
    /// The type byte names no known packet.
    #[error("unknown packet type {0}")]
    UnknownType(u8),
    /// The payload length does not match what the packet type needs.
    #[error("packet type {kind}: payload of {got} bytes, expected {expected}")]
    PayloadLength {
        /// Packet type byte.
        kind: u8,
        /// Bytes received.
        got: usize,
        /// Bytes the type needs.
        expected: usize,
    },
    /// A field holds a value the protocol does not allow.
    #[error("packet type {kind}: invalid {field} = {value}")]
    InvalidField {
        /// Packet type byte.
        kind: u8,
        /// Field name.
        field: &'static str,
        /// The raw value.
        value: i64,
    },
}

/// `payload` if it has exactly `expected` bytes (the size Ndirect uses for
/// packet type `kind`).
///
/// # Errors
/// [`CodecError::PayloadLength`] otherwise.
pub(crate) fn exact(kind: u8, payload: &[u8], expected: usize) -> Result<&[u8], CodecError> {
    if payload.len() == expected {
        Ok(payload)
    } else {
        Err(CodecError::PayloadLength {
            kind,
            got: payload.len(),
            expected,
        })
    }
}

/// A 16-bit sign-magnitude integer: bit 15 is the sign, bits 0–14 the magnitude,
/// sent little-endian. Holds −32767..=32767 (both encodings of zero decode to 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Sm16(i16);

impl Sm16 {
    /// Largest magnitude.
    pub const MAX: i16 = 0x7FFF;
    /// Zero.
    pub const ZERO: Self = Self(0);

    /// `value` if it fits ±32767.
    ///
    /// # Errors
    /// [`CodecError::Sm16Range`] otherwise.
    pub fn new(value: i64) -> Result<Self, CodecError> {
        if value.abs() <= i64::from(Self::MAX) {
            // The range check above makes the conversion lossless.
            i16::try_from(value)
                .map(Self)
                .map_err(|_| CodecError::Sm16Range { value })
        } else {
            Err(CodecError::Sm16Range { value })
        }
    }

    /// The value.
    #[must_use]
    pub const fn get(self) -> i16 {
        self.0
    }

    /// Wire bytes, little-endian.
    #[must_use]
    pub const fn to_le_bytes(self) -> [u8; 2] {
        let magnitude = self.0.unsigned_abs();
        let word = if self.0 < 0 {
            magnitude | 0x8000
        } else {
            magnitude
        };
        word.to_le_bytes()
    }

    /// Decodes wire bytes; every 16-bit pattern is valid.
    #[must_use]
    pub const fn from_le_bytes(bytes: [u8; 2]) -> Self {
        let word = u16::from_le_bytes(bytes);
        // The mask keeps 15 bits, so the magnitude always fits an i16.
        let magnitude = (word & 0x7FFF) as i16;
        if word & 0x8000 != 0 {
            Self(-magnitude)
        } else {
            Self(magnitude)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn sign_magnitude_is_not_twos_complement() {
        assert_eq!(Sm16::new(-1).unwrap().to_le_bytes(), [0x01, 0x80]);
        assert_eq!(Sm16::new(300).unwrap().to_le_bytes(), [0x2C, 0x01]);
        assert_eq!(Sm16::new(-300).unwrap().to_le_bytes(), [0x2C, 0x81]);
        assert_eq!(Sm16::from_le_bytes([0x00, 0x80]).get(), 0, "negative zero");
        assert_eq!(Sm16::from_le_bytes([0xFF, 0xFF]).get(), -32767);
        assert!(Sm16::new(32768).is_err());
        assert!(Sm16::new(-32768).is_err());
        assert!(Sm16::new(32767).is_ok());
    }

    proptest! {
        #[test]
        fn sm16_round_trips(v in -32767i64..=32767) {
            let s = Sm16::new(v).unwrap();
            prop_assert_eq!(i64::from(Sm16::from_le_bytes(s.to_le_bytes()).get()), v);
        }
    }
}
