//! The scripted referee box: it listens on 127.0.0.1, and once the keeper is
//! connected sends, every 0.5–1.5 s (seeded), a piece of garbage and then
//! START or STOP in turn. The garbage is what a referee box or its network
//! might send — random bytes, half a JSON message, NULs, a long run without a
//! NUL — but never a lower-case `s`: garbage that said START would make "the
//! keeper holds still after STOP" unmeasurable (every other letter it may
//! hold is a command that stops play, or none). Halfway between a STOP and
//! the next START the robot is put back where it started.

use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A command the referee sent, and when.
#[derive(Clone, Debug)]
pub struct Sent {
    /// START (`true`) or STOP.
    pub start: bool,
    /// When its byte was written.
    pub at: Instant,
    /// The garbage right before it.
    pub garbage: Vec<u8>,
}

/// The referee's log, shared with its thread.
pub type Log = Arc<Mutex<Vec<Sent>>>;

const HALF_JSON: [&[u8]; 4] = [
    br#"{"command": "STA"#,
    br#"{"command":"GOALKICK","targetTeam":"224.16"#,
    br#"{"a":{"b":[1,2,{"c":"}\"{"#,
    b"{",
];

fn garbage(rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut g = match rng.random_range(0..5_u8) {
        0 => (0..rng.random_range(1..200))
            .map(|_| rng.random::<u8>())
            .collect(),
        1 => HALF_JSON[rng.random_range(0..HALF_JSON.len())].to_vec(),
        2 => vec![0; rng.random_range(1..8)],
        // A long run without a NUL, behind a brace.
        3 => {
            let mut v = b"{\"x\":\"".to_vec();
            v.resize(rng.random_range(2000..20_000), b'x');
            v
        }
        _ => Vec::new(),
    };
    for b in &mut g {
        if *b == b's' {
            *b = b'x';
        }
    }
    g
}

/// Serves one keeper connection until `stop`, logging what it sent. Before
/// each START, `place` puts the robot back where it started (a referee's
/// placement while play is stopped), so that every START sends the keeper
/// driving to its spot again and the STOP after it finds the wheels turning.
pub fn serve(listener: &TcpListener, seed: u64, log: &Log, stop: &AtomicBool, place: &dyn Fn()) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let Some(mut stream) = accept(listener, stop) else {
        return;
    };
    let _ = stream.write_all(b"W1");
    let mut start = true;
    while !stop.load(Ordering::Relaxed) {
        let wait = Duration::from_millis(rng.random_range(500..1500));
        if start {
            std::thread::sleep(wait / 2);
            place();
            std::thread::sleep(wait / 2);
        } else {
            std::thread::sleep(wait);
        }
        let g = garbage(&mut rng);
        let command: &[u8] = if start { b"s" } else { b"S" };
        if stream
            .write_all(&g)
            .and_then(|()| stream.write_all(command))
            .is_err()
        {
            return;
        }
        if let Ok(mut l) = log.lock() {
            l.push(Sent {
                start,
                at: Instant::now(),
                garbage: g,
            });
        }
        start = !start;
    }
}

fn accept(listener: &TcpListener, stop: &AtomicBool) -> Option<TcpStream> {
    listener.set_nonblocking(true).ok()?;
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((s, _)) => {
                s.set_nonblocking(false).ok()?;
                s.set_nodelay(true).ok()?;
                return Some(s);
            }
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
    None
}
