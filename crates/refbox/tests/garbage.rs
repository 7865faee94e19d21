//! No byte hides a command: whatever garbage comes before it (random bytes,
//! half a JSON message, NULs, a megabyte without a NUL, in any pieces), an `S`
//! is read as STOP — at once, or when the frame it fell into breaks, at most
//! `FRAME_TIMEOUT` later.

use std::time::Instant;

use proptest::prelude::*;
use refbox::decoder::{FRAME_TIMEOUT, MAX_FRAME_BYTES};
use refbox::{Command, Decoder, TeamColour};

/// Prefixes of real command messages and of JSON of other shapes.
fn half_json() -> impl Strategy<Value = Vec<u8>> {
    let messages = [
        &br#"{"command": "START", "targetTeam": "224.16.32.201"}"#[..],
        br#"{"command":"STOP","targetTeam":""}"#,
        br#"{"a":{"b":[1,2,{"c":"}\"{"}]},"d":tru"#,
        br#"{"x":"\\\"}}}}"#,
    ];
    (0..messages.len(), any::<prop::sample::Index>()).prop_map(move |(m, cut)| {
        let msg = messages[m];
        msg[..cut.index(msg.len() + 1)].to_vec()
    })
}

/// A megabyte without a NUL, in three shapes.
fn megabyte() -> impl Strategy<Value = Vec<u8>> {
    (0..3_u8, any::<u8>()).prop_map(|(shape, fill)| {
        let fill = fill.max(1);
        let mut v = match shape {
            0 => b"{".to_vec(),
            1 => br#"{"x":""#.to_vec(),
            _ => Vec::new(),
        };
        v.resize(1 << 20, fill);
        v
    })
}

fn piece() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        8 => prop::collection::vec(any::<u8>(), 0..300),
        8 => half_json(),
        4 => prop::collection::vec(Just(0_u8), 1..5),
        4 => prop::collection::vec(prop::sample::select(&b"{}[]\":,\\ sS"[..]), 0..200),
        1 => megabyte(),
    ]
}

fn garbage() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(piece(), 0..4).prop_map(|p| p.concat())
}

proptest! {
    #[test]
    fn a_stop_after_any_garbage_is_read(
        garbage in garbage(),
        cuts in prop::collection::vec(any::<prop::sample::Index>(), 0..6),
        magenta in any::<bool>(),
    ) {
        let colour = if magenta { TeamColour::Magenta } else { TeamColour::Cyan };
        let mut d = Decoder::new(colour, Some("224.16.32.201".into()));
        let mut stream = garbage;
        stream.push(b'S');
        // Fed in pieces, as reads deliver them.
        let mut at: Vec<usize> = cuts.iter().map(|c| c.index(stream.len() + 1)).collect();
        at.push(0);
        at.push(stream.len());
        at.sort_unstable();
        let t0 = Instant::now();
        let mut out = Vec::new();
        for w in at.windows(2) {
            d.feed(&stream[w[0]..w[1]], t0, &mut out);
        }
        d.expire(t0 + FRAME_TIMEOUT, &mut out);
        prop_assert_eq!(out.last(), Some(&Command::Stop));
        prop_assert!(d.deadline().is_none(), "no frame left open");
    }
}

#[test]
fn worst_cases_for_re_reading_still_give_the_stop_and_re_read_each_byte_once() {
    // Nested valid prefixes, braces without end, empty objects: a decoder that
    // re-read a broken frame's bytes as frames again would re-read each byte
    // up to MAX_FRAME_BYTES times.
    let nested = br#"{"a":"#.repeat(200_000);
    let braces = vec![b'{'; 1 << 20];
    let pairs = b"{}".repeat(1 << 19);
    for input in [nested, braces, pairs] {
        let mut d = Decoder::new(TeamColour::Cyan, None);
        let mut out = Vec::new();
        let t = Instant::now();
        d.feed(&input, t, &mut out);
        d.feed(b"S", t, &mut out);
        d.expire(t + FRAME_TIMEOUT, &mut out);
        assert_eq!(out.last(), Some(&Command::Stop));
        let c = d.counts();
        // Broken frames re-read at most MAX_FRAME_BYTES each: in all, at
        // most the input once more.
        assert!(
            c.broken_frames * MAX_FRAME_BYTES as u64 <= input.len() as u64 + MAX_FRAME_BYTES as u64,
            "{c:?}"
        );
    }
}
