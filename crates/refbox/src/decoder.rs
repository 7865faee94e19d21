//! The RefBox's byte stream, decoded so that no byte can hide a command.
//!
//! Any byte is one single-character command, except a `{`, which opens a JSON
//! frame (the newer RefBox's `{"command": …}`, ended by a NUL). A frame is
//! **accepted only if it parses**: it closes at its matching `}` (strings and
//! escapes are followed, so a `}` inside a string does not close it) and is
//! then handed to `serde_json`. A frame **breaks** when
//!
//! - what arrived so far can no longer be the start of a JSON value (checked
//!   after every piece fed, so a stray `{` followed by `S` breaks at once),
//! - it closes but does not parse, or a NUL comes before it closes,
//! - it grows past [`MAX_FRAME_BYTES`], or
//! - it stays open longer than [`FRAME_TIMEOUT`] (half a message, then silence).
//!
//! A broken frame's bytes are read again, from the byte after its `{`, as
//! single-character commands, so a STOP behind a stray `{` or inside half a
//! message is never lost. (A `{` among them is then an unknown byte, so every
//! byte is read at most twice: the work is linear in the input whatever it
//! holds.) The cost of that choice: a well-formed command right behind a
//! broken frame is read as letters — a START is lost and its letters (`S`,
//! `T`, …) stop play, which is the safe side.
//!
//! A frame that parses but is no command we know (`{"command":"DANCE"}`, or
//! another object) is counted and dropped whole: it was a message, not noise.

use std::time::{Duration, Instant};

use serde::Deserialize;

use crate::protocol::{Command, TeamColour};

/// The longest JSON frame kept: the RefBox's longest command message
/// (`{"command": "SECOND_HALF_OVERTIME", "targetTeam": "224.16.32.201"}`) is
/// under 80 bytes; past this a frame breaks.
pub const MAX_FRAME_BYTES: usize = 1024;

/// The longest a frame may stay open: the RefBox writes each message at once
/// (under 80 bytes: one TCP segment), so a frame still open after this is
/// half a message followed by silence. It bounds how late a STOP sent right
/// after half a message is read, and so is short: with 40 ms, a STOP behind
/// `{"command": "STA` moved the wheels 108 ms after it in the soak (this, a
/// camera frame, the serial round trip). A real message split this long is
/// read as letters: a START lost, play stopped — the safe side.
pub const FRAME_TIMEOUT: Duration = Duration::from_millis(20);

/// What a [`Decoder`] has seen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DecodeCounts {
    /// Commands decoded.
    pub commands: u64,
    /// Bytes that are no command (NUL, CR, LF and spaces between commands are
    /// not counted).
    pub unknown_bytes: u64,
    /// JSON frames that parse but are not a command we know.
    pub bad_messages: u64,
    /// Frames that broke (never parsed) and were read again as characters.
    pub broken_frames: u64,
}

/// The newer RefBox's command message.
#[derive(Deserialize)]
struct JsonCommand {
    command: String,
    #[serde(default, rename = "targetTeam")]
    target_team: String,
}

/// An open JSON frame and where its structure stands.
#[derive(Clone, Debug)]
struct Frame {
    bytes: Vec<u8>,
    opened: Instant,
    depth: usize,
    in_string: bool,
    escaped: bool,
}

impl Frame {
    fn new(opened: Instant) -> Self {
        Self {
            bytes: vec![b'{'],
            opened,
            depth: 1,
            in_string: false,
            escaped: false,
        }
    }

    /// Appends `b`; true when the outermost `{` has been closed.
    fn push(&mut self, b: u8) -> bool {
        self.bytes.push(b);
        if self.in_string {
            if self.escaped {
                self.escaped = false;
            } else if b == b'\\' {
                self.escaped = true;
            } else if b == b'"' {
                self.in_string = false;
            }
        } else {
            match b {
                b'"' => self.in_string = true,
                b'{' | b'[' => self.depth += 1,
                b'}' | b']' => self.depth -= 1,
                _ => {}
            }
        }
        self.depth == 0
    }

    /// Whether the bytes so far can still begin a JSON value.
    fn may_continue(&self) -> bool {
        serde_json::from_slice::<serde::de::IgnoredAny>(&self.bytes).is_err_and(|e| e.is_eof())
    }
}

/// Decodes the RefBox's byte stream, in pieces as they arrive.
#[derive(Clone, Debug)]
pub struct Decoder {
    our: TeamColour,
    our_address: Option<String>,
    frame: Option<Frame>,
    counts: DecodeCounts,
}

impl Decoder {
    /// A decoder for the team of colour `our` whose multicast address (how the
    /// newer RefBox names a team) is `our_address`, when known. Without it, a
    /// JSON team command is taken as not ours.
    #[must_use]
    pub const fn new(our: TeamColour, our_address: Option<String>) -> Self {
        Self {
            our,
            our_address,
            frame: None,
            counts: DecodeCounts {
                commands: 0,
                unknown_bytes: 0,
                bad_messages: 0,
                broken_frames: 0,
            },
        }
    }

    /// What was decoded so far.
    #[must_use]
    pub const fn counts(&self) -> DecodeCounts {
        self.counts
    }

    /// When the open frame, if any, breaks for want of its end: call
    /// [`Self::expire`] then.
    #[must_use]
    pub fn deadline(&self) -> Option<Instant> {
        self.frame.as_ref().map(|f| f.opened + FRAME_TIMEOUT)
    }

    /// Decodes `bytes`, which arrived at `now`, appending the commands to `out`.
    pub fn feed(&mut self, bytes: &[u8], now: Instant, out: &mut Vec<Command>) {
        self.expire(now, out);
        for &b in bytes {
            self.byte(b, now, out);
        }
        if self.frame.as_ref().is_some_and(|f| !f.may_continue()) {
            self.break_frame(out);
        }
    }

    /// Breaks a frame that has been open for [`FRAME_TIMEOUT`] at `now`.
    pub fn expire(&mut self, now: Instant, out: &mut Vec<Command>) {
        if self.deadline().is_some_and(|d| now >= d) {
            self.break_frame(out);
        }
    }

    /// Ends the stream (the connection was lost): an open frame breaks, so
    /// the commands in it are read.
    pub fn flush(&mut self, out: &mut Vec<Command>) {
        if self.frame.is_some() {
            self.break_frame(out);
        }
    }

    fn byte(&mut self, b: u8, now: Instant, out: &mut Vec<Command>) {
        let Some(frame) = self.frame.as_mut() else {
            if b == b'{' {
                self.frame = Some(Frame::new(now));
            } else {
                self.single(b, out);
            }
            return;
        };
        if b == 0 {
            // A NUL ends a message, and this one has not closed.
            self.break_frame(out);
        } else if frame.push(b) {
            self.close_frame(out);
        } else if frame.bytes.len() >= MAX_FRAME_BYTES {
            self.break_frame(out);
        }
    }

    /// One byte read as a single-character command.
    fn single(&mut self, b: u8, out: &mut Vec<Command>) {
        match b {
            0 | b'\r' | b'\n' | b' ' => {}
            _ => match Command::from_byte(b, self.our) {
                Some(c) => {
                    self.counts.commands += 1;
                    out.push(c);
                }
                None => self.counts.unknown_bytes += 1,
            },
        }
    }

    fn break_frame(&mut self, out: &mut Vec<Command>) {
        if let Some(f) = self.frame.take() {
            self.counts.broken_frames += 1;
            for &b in &f.bytes[1..] {
                self.single(b, out);
            }
        }
    }

    fn close_frame(&mut self, out: &mut Vec<Command>) {
        let Some(f) = self.frame.take() else {
            return;
        };
        match serde_json::from_slice::<JsonCommand>(&f.bytes) {
            Ok(m) => {
                let ours = self
                    .our_address
                    .as_deref()
                    .is_some_and(|a| a == m.target_team);
                match Command::from_name(&m.command, ours) {
                    Some(c) => {
                        self.counts.commands += 1;
                        out.push(c);
                    }
                    None => self.counts.bad_messages += 1,
                }
            }
            // Well-formed JSON of another shape: a message, not noise.
            Err(e) if e.is_data() => self.counts.bad_messages += 1,
            Err(_) => {
                self.frame = Some(f);
                self.break_frame(out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use messages::SetPiece;

    use crate::protocol::{Half, TeamCommand};

    fn decode(d: &mut Decoder, bytes: &[u8]) -> Vec<Command> {
        let mut out = Vec::new();
        d.feed(bytes, Instant::now(), &mut out);
        out
    }

    #[test]
    fn garbage_is_counted_and_skipped() {
        let mut d = Decoder::new(TeamColour::Cyan, None);
        let out = decode(&mut d, b"W\n1 x?s\0\xffS");
        assert_eq!(
            out,
            vec![
                Command::Welcome,
                Command::Half(Half::First),
                Command::Start,
                Command::Stop
            ]
        );
        assert_eq!(d.counts().unknown_bytes, 3);
        assert_eq!(d.counts().commands, 4);
    }

    #[test]
    fn json_commands_split_across_reads_and_their_letters_are_not_commands() {
        let mut d = Decoder::new(TeamColour::Cyan, Some("224.16.32.201".into()));
        let mut out = Vec::new();
        let now = Instant::now();
        let msg = b"{\"command\": \"FREEKICK\", \"targetTeam\": \"224.16.32.201\"}\0";
        let (a, b) = msg.split_at(17);
        d.feed(a, now, &mut out);
        assert!(out.is_empty());
        d.feed(b, now, &mut out);
        d.feed(
            b"{\"command\":\"START\",\"targetTeam\":\"\"}\0",
            now,
            &mut out,
        );
        // The NUL is optional: a frame ends where its object closes.
        d.feed(
            b"{\"command\":\"CORNER\",\"targetTeam\":\"224.16.32.7\"}",
            now,
            &mut out,
        );
        assert_eq!(
            out,
            vec![
                Command::Team {
                    ours: true,
                    command: TeamCommand::SetPiece(SetPiece::FreeKick)
                },
                Command::Start,
                Command::Team {
                    ours: false,
                    command: TeamCommand::SetPiece(SetPiece::Corner)
                },
            ]
        );
        assert_eq!(d.counts().unknown_bytes, 0);
        // Well-formed JSON that is no command we know is one bad message each,
        // not a burst of single-letter commands; braces inside strings do not
        // close a frame.
        let out = decode(
            &mut d,
            b"{\"command\":\"DANCE\"}\0{\"x\":1}\0{\"a\":\"}S{\",\"b\":[{}]}\0",
        );
        assert!(out.is_empty(), "{out:?}");
        assert_eq!(d.counts().bad_messages, 3);
        assert_eq!(d.counts().broken_frames, 0);
    }

    #[test]
    fn a_stray_brace_breaks_at_once_and_its_bytes_are_commands_again() {
        let mut d = Decoder::new(TeamColour::Cyan, None);
        // The case: `W`, `s`, a stray `{`, then `S` in a later read.
        assert_eq!(
            decode(&mut d, b"Ws{"),
            vec![Command::Welcome, Command::Start]
        );
        assert!(d.deadline().is_some(), "a `{{` opens a frame");
        assert_eq!(decode(&mut d, b"S"), vec![Command::Stop]);
        assert_eq!(d.counts().broken_frames, 1);
        // In one read, and a frame that closes without parsing.
        assert_eq!(decode(&mut d, b"{S"), vec![Command::Stop]);
        assert_eq!(decode(&mut d, b"{S}"), vec![Command::Stop]);
        // A NUL before the frame closes breaks it.
        assert_eq!(decode(&mut d, b"{\"x\":\"S\0"), vec![Command::Stop]);
        assert_eq!(d.counts().broken_frames, 4);
        assert_eq!(d.deadline(), None);
    }

    #[test]
    fn half_a_message_then_silence_breaks_at_the_timeout() {
        let mut d = Decoder::new(TeamColour::Cyan, None);
        let t0 = Instant::now();
        let mut out = Vec::new();
        // `S` inside a string: still a possible JSON value.
        d.feed(b"{\"command\":\"S", t0, &mut out);
        assert!(out.is_empty());
        d.expire(t0 + FRAME_TIMEOUT / 2, &mut out);
        assert!(out.is_empty(), "not yet");
        assert_eq!(d.deadline(), Some(t0 + FRAME_TIMEOUT));
        d.expire(t0 + FRAME_TIMEOUT, &mut out);
        // `c` (a magenta corner), …, `S`: the STOP is read.
        assert_eq!(out.last(), Some(&Command::Stop), "{out:?}");
        assert_eq!(d.counts().broken_frames, 1);
        // A late byte breaks an expired frame before it is read.
        let mut out = Vec::new();
        d.feed(b"{\"x\":", t0, &mut out);
        d.feed(b"\"S\"}", t0 + FRAME_TIMEOUT, &mut out);
        assert_eq!(out, vec![Command::Stop], "the `S` as a command");
        // A lost connection breaks the open frame too.
        let mut out = Vec::new();
        d.feed(b"{\"command\":\"S", t0, &mut out);
        d.flush(&mut out);
        assert_eq!(out.last(), Some(&Command::Stop));
    }

    #[test]
    fn an_endless_frame_breaks_at_its_bound() {
        let mut d = Decoder::new(TeamColour::Cyan, None);
        let mut long = b"{\"x\":\"".to_vec();
        long.extend(std::iter::repeat_n(b'x', MAX_FRAME_BYTES + 10));
        long.push(b'S');
        assert_eq!(decode(&mut d, &long), vec![Command::Stop]);
        assert_eq!(d.counts().broken_frames, 1);
        assert_eq!(d.deadline(), None);
    }
}
