//! Fuzzes the streaming decoder and the reply/command parsers above it.
//!
//! The first input byte sets the chunk size the stream is fed in, so chunk
//! boundaries are fuzzed too. Invariants: no panic, bounded pending bytes, every
//! byte accounted for, every decoded packet really present in the input, and
//! every decoded packet re-encodes and re-decodes to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use scout::codec::packet::{MAX_PAYLOAD, OVERHEAD};
use scout::codec::{Command, Decoder, Reply};

fuzz_target!(|data: &[u8]| {
    let Some((&chunk, stream)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(chunk).max(1);
    let mut d = Decoder::new();
    let mut consumed = 0;
    for part in stream.chunks(chunk) {
        d.push(part);
        while let Some(p) = d.next_packet() {
            let _ = Reply::from_packet(&p);
            let _ = Command::from_packet(&p);
            let wire = p.encode().expect("a decoded packet fits");
            assert!(stream.windows(wire.len()).any(|w| w == wire.as_slice()));
            let mut again = Decoder::new();
            again.push(&wire);
            assert_eq!(again.next_packet().as_ref(), Some(&p));
            consumed += wire.len();
        }
        assert!(d.pending_bytes() < MAX_PAYLOAD + OVERHEAD);
    }
    assert_eq!(
        d.skipped_bytes() as usize + consumed + d.pending_bytes(),
        stream.len()
    );
});
