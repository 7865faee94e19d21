//! The stable stand-in for the fuzz target: many seeded random byte streams
//! through the decoder, checking its invariants (the same ones the cargo-fuzz
//! target in `crates/scout/fuzz` checks).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use scout::codec::packet::{MAX_PAYLOAD, OVERHEAD, START};
use scout::codec::{Command, Decoder, Packet, Reply};

/// Bytes that steer the decoder into its framing paths far more often than
/// uniform noise does.
const INTERESTING: [u8; 8] = [0x01, 0x5C, 0x00, 0x02, 0x07, 0x2C, 0x08, 0xFF];

fn random_bytes(rng: &mut ChaCha8Rng, len: usize, biased: bool) -> Vec<u8> {
    (0..len)
        .map(|_| {
            let b = (rng.next_u32() & 0xFF) as u8;
            if biased && rng.next_u32().is_multiple_of(2) {
                INTERESTING[usize::from(b) % INTERESTING.len()]
            } else {
                b
            }
        })
        .collect()
}

fn random_packet(rng: &mut ChaCha8Rng) -> Packet {
    let len = (rng.next_u32() % 50) as usize;
    Packet::new((rng.next_u32() & 0xFF) as u8, random_bytes(rng, len, false))
}

/// Feeds `stream` in random chunks and returns the packets, checking on the way
/// that nothing is lost or invented in the byte accounting.
fn decode_chunked(rng: &mut ChaCha8Rng, stream: &[u8]) -> Vec<Packet> {
    let mut d = Decoder::new();
    let mut out = Vec::new();
    let mut at = 0;
    while at < stream.len() {
        let n = 1 + (rng.next_u32() % 40) as usize;
        let end = (at + n).min(stream.len());
        d.push(&stream[at..end]);
        at = end;
        while let Some(p) = d.next_packet() {
            // Higher layers must not panic on whatever framing lets through.
            let _ = Reply::from_packet(&p);
            let _ = Command::from_packet(&p);
            out.push(p);
        }
        assert!(d.pending_bytes() < MAX_PAYLOAD + OVERHEAD);
    }
    let consumed: usize = out.iter().map(|p| p.payload.len() + OVERHEAD).sum();
    assert_eq!(
        d.skipped_bytes() as usize + consumed + d.pending_bytes(),
        stream.len(),
        "every byte is skipped, in a packet, or pending"
    );
    out
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

#[test]
fn random_streams_never_break_the_decoder() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5C0D);
    for case in 0..3000 {
        let len = (rng.next_u32() % 512) as usize;
        let mut stream = random_bytes(&mut rng, len, case % 2 == 0);
        // Half the cases carry real packets somewhere in the noise.
        if case % 4 < 2 {
            for _ in 0..3 {
                let at = (rng.next_u32() as usize) % (stream.len() + 1);
                let wire = random_packet(&mut rng).encode().unwrap();
                stream.splice(at..at, wire);
            }
        }
        for p in decode_chunked(&mut rng, &stream) {
            // Sound: a decoded packet's frame really is in the input.
            assert!(
                contains(&stream, &p.encode().unwrap()),
                "case {case}: invented {p:?}"
            );
        }
    }
}

#[test]
fn packets_between_start_free_noise_are_all_recovered() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xB0B);
    for case in 0..1000 {
        let mut stream = Vec::new();
        let mut sent = Vec::new();
        for _ in 0..4 {
            let len = (rng.next_u32() % 30) as usize;
            stream.extend(
                random_bytes(&mut rng, len, true)
                    .into_iter()
                    .filter(|&b| b != START),
            );
            let p = random_packet(&mut rng);
            stream.extend(p.encode().unwrap());
            sent.push(p);
        }
        assert_eq!(decode_chunked(&mut rng, &stream), sent, "case {case}");
    }
}
