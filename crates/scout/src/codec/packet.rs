//! Packet framing: `0x01`, u16 LE length (type + payload + checksum), type,
//! payload, checksum (sum of all preceding packet bytes mod 256), `0x5C`.

use super::CodecError;

/// First byte of every packet.
pub const START: u8 = 0x01;
/// Last byte of every packet.
pub const END: u8 = 0x5C;
/// Largest payload this implementation sends or accepts. The Scout's longest
/// packet (a state packet) carries 42 bytes; the bound keeps a garbage length
/// field from making the decoder wait for kilobytes.
pub const MAX_PAYLOAD: usize = 250;
/// Bytes around the payload: start, 2 length, type, checksum, end.
pub const OVERHEAD: usize = 6;

/// One packet: a type byte and its payload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Packet {
    /// The type byte (a command code, or NAK).
    pub kind: u8,
    /// The payload, without framing.
    pub payload: Vec<u8>,
}

fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0u8, |sum, &b| sum.wrapping_add(b))
}

impl Packet {
    /// A packet of type `kind`.
    #[must_use]
    pub const fn new(kind: u8, payload: Vec<u8>) -> Self {
        Self { kind, payload }
    }

    /// The packet's bytes on the wire.
    ///
    /// # Errors
    /// [`CodecError::PayloadTooLong`] beyond [`MAX_PAYLOAD`].
    pub fn encode(&self) -> Result<Vec<u8>, CodecError> {
        let len = self.payload.len();
        if len > MAX_PAYLOAD {
            return Err(CodecError::PayloadTooLong {
                len,
                max: MAX_PAYLOAD,
            });
        }
        // len + 2 ≤ MAX_PAYLOAD + 2 fits a u16.
        let length_field = u16::try_from(len + 2)
            .map_err(|_| CodecError::PayloadTooLong {
                len,
                max: MAX_PAYLOAD,
            })?
            .to_le_bytes();
        let mut out = Vec::with_capacity(len + OVERHEAD);
        out.push(START);
        out.extend_from_slice(&length_field);
        out.push(self.kind);
        out.extend_from_slice(&self.payload);
        out.push(checksum(&out));
        out.push(END);
        Ok(out)
    }
}

/// What the bytes at a `0x01` turned out to be.
enum Candidate {
    /// A whole packet of this many bytes.
    Valid(usize, Packet),
    /// Not a packet (bad length, checksum or trailer).
    Invalid,
    /// Could be a packet; more bytes needed to tell.
    Incomplete,
}

fn candidate(bytes: &[u8]) -> Candidate {
    let [_, lo, hi, ..] = *bytes else {
        return Candidate::Incomplete;
    };
    let length = usize::from(u16::from_le_bytes([lo, hi]));
    if !(2..=MAX_PAYLOAD + 2).contains(&length) {
        return Candidate::Invalid;
    }
    let total = length + 4;
    let Some(packet) = bytes.get(..total) else {
        return Candidate::Incomplete;
    };
    let sum_at = total - 2;
    if packet[sum_at] != checksum(&packet[..sum_at]) || packet[total - 1] != END {
        return Candidate::Invalid;
    }
    Candidate::Valid(total, Packet::new(packet[3], packet[4..sum_at].to_vec()))
}

/// A streaming packet decoder that never fails: bytes that are not part of a
/// valid packet are skipped (and counted).
///
/// Resynchronization: every `0x01` is a candidate start. A candidate is accepted
/// only with a plausible length, a matching checksum and the `0x5C` trailer; else
/// the decoder moves on to the next `0x01`. While an early candidate still waits
/// for bytes, a complete valid packet found after it wins, so a stray `0x01` with
/// a large garbage length cannot hold back a reply that has fully arrived.
#[derive(Clone, Debug, Default)]
pub struct Decoder {
    buf: Vec<u8>,
    skipped: u64,
}

impl Decoder {
    /// An empty decoder.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// The next complete packet, if one has arrived.
    pub fn next_packet(&mut self) -> Option<Packet> {
        let mut first_incomplete = None;
        let mut from = 0;
        while let Some(offset) = self.buf[from..].iter().position(|&b| b == START) {
            let start = from + offset;
            match candidate(&self.buf[start..]) {
                Candidate::Valid(total, packet) => {
                    self.skip(start);
                    self.buf.drain(..total);
                    return Some(packet);
                }
                Candidate::Invalid => {}
                Candidate::Incomplete => {
                    first_incomplete.get_or_insert(start);
                }
            }
            from = start + 1;
        }
        self.skip(first_incomplete.unwrap_or(self.buf.len()));
        None
    }

    /// Total bytes discarded as garbage so far.
    #[must_use]
    pub const fn skipped_bytes(&self) -> u64 {
        self.skipped
    }

    /// Bytes held back waiting for the rest of a possible packet.
    #[must_use]
    pub fn pending_bytes(&self) -> usize {
        self.buf.len()
    }

    /// Forgets pending bytes (e.g. after a reconnect); they count as skipped.
    pub fn clear(&mut self) {
        self.skip(self.buf.len());
    }

    fn skip(&mut self, n: usize) {
        self.buf.drain(..n);
        self.skipped = self.skipped.saturating_add(n as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn decode_all(bytes: &[u8]) -> Vec<Packet> {
        let mut d = Decoder::new();
        d.push(bytes);
        std::iter::from_fn(|| d.next_packet()).collect()
    }

    #[test]
    fn known_bytes() {
        let wire = Packet::new(7, vec![]).encode().unwrap();
        // 0x01 + 0x02 + 0x00 + 0x07 = 0x0A
        assert_eq!(wire, vec![0x01, 0x02, 0x00, 0x07, 0x0A, 0x5C]);
        let wire = Packet::new(5, vec![0xFF, 0x80]).encode().unwrap();
        assert_eq!(wire[1..3], [0x04, 0x00]);
        let sum: u32 = wire[..wire.len() - 2].iter().map(|&b| u32::from(b)).sum();
        assert_eq!(wire[wire.len() - 2], (sum % 256) as u8);
    }

    #[test]
    fn too_long_payload_is_refused() {
        assert!(Packet::new(1, vec![0; MAX_PAYLOAD + 1]).encode().is_err());
        assert!(Packet::new(1, vec![0; MAX_PAYLOAD]).encode().is_ok());
    }

    #[test]
    fn corrupted_checksum_or_trailer_is_skipped() {
        let good = Packet::new(9, vec![1, 2, 3]).encode().unwrap();
        let mut bad_sum = good.clone();
        bad_sum[7] ^= 0x10;
        let mut bad_end = good.clone();
        *bad_end.last_mut().unwrap() = 0x00;
        let stream: Vec<u8> = [bad_sum, bad_end, good.clone()].concat();
        let out = decode_all(&stream);
        assert_eq!(out, vec![Packet::new(9, vec![1, 2, 3])]);
    }

    #[test]
    fn stray_start_with_huge_length_does_not_hold_back_a_complete_packet() {
        let good = Packet::new(7, vec![]).encode().unwrap();
        let mut stream = vec![START, 200, 0, 9, 9];
        stream.extend_from_slice(&good);
        let mut d = Decoder::new();
        d.push(&stream);
        assert_eq!(d.next_packet(), Some(Packet::new(7, vec![])));
        assert_eq!(d.skipped_bytes(), 5);
    }

    #[test]
    fn bytes_arriving_one_at_a_time() {
        let good = Packet::new(3, vec![0x01, 0x5C, 0x01]).encode().unwrap();
        let mut d = Decoder::new();
        let mut got = Vec::new();
        for &b in &good {
            d.push(&[b]);
            got.extend(d.next_packet());
        }
        assert_eq!(got, vec![Packet::new(3, vec![0x01, 0x5C, 0x01])]);
        assert_eq!(d.skipped_bytes(), 0);
        assert_eq!(d.pending_bytes(), 0);
    }

    fn packet() -> impl Strategy<Value = Packet> {
        (any::<u8>(), proptest::collection::vec(any::<u8>(), 0..=60))
            .prop_map(|(k, p)| Packet::new(k, p))
    }

    proptest! {
        #[test]
        fn packets_round_trip_in_any_chunking(packets in proptest::collection::vec(packet(), 1..6),
                                              chunk in 1usize..20) {
            let wire: Vec<u8> = packets.iter().flat_map(|p| p.encode().unwrap()).collect();
            let mut d = Decoder::new();
            let mut out = Vec::new();
            for c in wire.chunks(chunk) {
                d.push(c);
                while let Some(p) = d.next_packet() { out.push(p); }
            }
            prop_assert_eq!(out, packets);
            prop_assert_eq!(d.skipped_bytes(), 0);
        }

        #[test]
        fn never_panics_and_stays_bounded(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
            let mut d = Decoder::new();
            d.push(&bytes);
            while d.next_packet().is_some() {}
            prop_assert!(d.pending_bytes() < MAX_PAYLOAD + OVERHEAD);
        }

        #[test]
        fn garbage_prefix_is_skipped(garbage in proptest::collection::vec(any::<u8>(), 0..80),
                                     p in packet()) {
            let mut stream = garbage;
            stream.extend(p.encode().unwrap());
            let out = decode_all(&stream);
            prop_assert_eq!(out.last(), Some(&p));
        }
    }
}
