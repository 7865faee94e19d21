//! Sources of frames: a recording (all frames known up front) or live
//! telemetry (the newest frame of each robot, as datagrams arrive).

use std::collections::BTreeMap;
use std::net::UdpSocket;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use recording::Recording;
use recording::recording_views;
use telemetry::{CycleView, MAX_VIEW_BYTES};

/// A recording, or why it cannot be shown (the page shows the message).
#[derive(Debug)]
pub struct RecordedGame {
    /// File name, for the page's title.
    pub name: String,
    /// The frames, or a readable error.
    pub frames: Result<Vec<CycleView>, String>,
    /// Bytes after the last complete cycle (a run cut short).
    pub trailing_bytes: usize,
}

impl RecordedGame {
    /// Reads `path`; a bad file is not an error here but a game with a message.
    #[must_use]
    pub fn load(path: &Path) -> Self {
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        let (frames, trailing_bytes) = match Recording::read(path) {
            Err(e) => (Err(format!("{}: {e}", path.display())), 0),
            Ok(rec) => match recording_views(&rec) {
                Err(e) => (Err(format!("{}: {e}", path.display())), rec.trailing_bytes),
                Ok(f) if f.is_empty() => (
                    Err(format!(
                        "{}: the recording holds no complete cycle",
                        path.display()
                    )),
                    rec.trailing_bytes,
                ),
                Ok(f) => (Ok(f), rec.trailing_bytes),
            },
        };
        Self {
            name,
            frames,
            trailing_bytes,
        }
    }
}

/// The newest frame of each robot heard from, with a counter that moves on
/// every accepted datagram (so a client sends only what is new to it).
#[derive(Debug, Default)]
pub struct LiveFrames {
    latest: Mutex<BTreeMap<u8, (u64, CycleView)>>,
    generation: AtomicU64,
    bad_datagrams: AtomicU64,
}

impl LiveFrames {
    /// Stores `f` as its robot's newest frame.
    pub fn put(&self, f: CycleView) {
        let g = self.generation.fetch_add(1, Ordering::Relaxed) + 1;
        let mut m = self.latest.lock().unwrap_or_else(PoisonError::into_inner);
        m.insert(f.robot, (g, f));
    }

    /// The current generation (0: nothing received yet).
    pub fn generation(&self) -> u64 {
        self.generation.load(Ordering::Relaxed)
    }

    /// Frames newer than generation `since`, with the generation they bring the caller to.
    pub fn newer_than(&self, since: u64) -> (u64, Vec<CycleView>) {
        let m = self.latest.lock().unwrap_or_else(PoisonError::into_inner);
        let frames = m
            .values()
            .filter(|(g, _)| *g > since)
            .map(|(_, f)| f.clone())
            .collect();
        (self.generation(), frames)
    }

    /// Datagrams that were not frames.
    pub fn bad_datagrams(&self) -> u64 {
        self.bad_datagrams.load(Ordering::Relaxed)
    }

    /// Receives datagrams on `socket` until it fails; one bad datagram is
    /// counted and logged (the first of a run of them), never fatal.
    pub fn receive(&self, socket: &UdpSocket) -> std::io::Error {
        let mut buf = vec![0u8; MAX_VIEW_BYTES + 1];
        let mut bad_run = false;
        loop {
            match socket.recv_from(&mut buf) {
                Ok((n, from)) => match CycleView::from_bytes(&buf[..n]) {
                    Ok(f) => {
                        bad_run = false;
                        self.put(f);
                    }
                    Err(e) => {
                        let count = self.bad_datagrams.fetch_add(1, Ordering::Relaxed) + 1;
                        if !bad_run {
                            eprintln!(
                                "viewer: datagram from {from} is not a telemetry view ({e}); {count} so far"
                            );
                        }
                        bad_run = true;
                    }
                },
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::Interrupted
                            | std::io::ErrorKind::WouldBlock
                            | std::io::ErrorKind::TimedOut
                    ) => {}
                // A datagram to an unreachable peer can surface here on some systems.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {
                    std::thread::sleep(Duration::from_millis(10));
                }
                Err(e) => return e,
            }
        }
    }
}

/// What the server shows.
#[derive(Debug, Clone)]
pub enum Source {
    /// A recorded game.
    Recorded(Arc<RecordedGame>),
    /// Live telemetry.
    Live(Arc<LiveFrames>),
    /// Omni frames through calibrations (the camera page).
    Camera(Arc<crate::camera::CameraPage>),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn live_frames_hand_each_robot_newest_only_once() {
        let l = LiveFrames::default();
        assert_eq!(l.newer_than(0).1.len(), 0);
        for (robot, cycle) in [(1, 1), (2, 1), (1, 2)] {
            l.put(CycleView {
                robot,
                cycle,
                ..CycleView::default()
            });
        }
        let (g, f) = l.newer_than(0);
        assert_eq!(g, 3);
        let cycles: Vec<_> = f.iter().map(|f| (f.robot, f.cycle)).collect();
        assert_eq!(cycles, [(1, 2), (2, 1)]);
        assert!(l.newer_than(g).1.is_empty());
    }

    #[test]
    fn garbage_datagrams_are_counted_and_good_ones_still_arrive() {
        let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let addr = rx.local_addr().unwrap();
        let live = Arc::new(LiveFrames::default());
        {
            let live = Arc::clone(&live);
            std::thread::spawn(move || live.receive(&rx));
        }
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        tx.send_to(&[0xff, 0xff, 0xff], addr).unwrap();
        let mut buf = Vec::new();
        CycleView {
            robot: 4,
            cycle: 9,
            ..CycleView::default()
        }
        .to_bytes(&mut buf)
        .unwrap();
        tx.send_to(&buf, addr).unwrap();
        for _ in 0..200 {
            if live.generation() > 0 {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(live.newer_than(0).1[0].cycle, 9);
        assert_eq!(live.bad_datagrams(), 1);
    }

    #[test]
    fn a_bad_file_gives_a_readable_message() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.gkrec");
        std::fs::write(&p, b"this is not a recording").unwrap();
        let g = RecordedGame::load(&p);
        let msg = g.frames.unwrap_err();
        assert!(msg.contains("not a goalkeeper recording"), "{msg}");
        let missing = RecordedGame::load(&dir.path().join("none.gkrec"));
        assert!(missing.frames.unwrap_err().contains("none.gkrec"));
    }
}
