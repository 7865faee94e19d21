//! A simulated Scout answering the direct protocol on a pseudo-terminal, so the
//! real [`ScoutLink`](crate::ScoutLink) can be tested end to end.
//!
//! The emulator owns the pty master and publishes the slave's path through a
//! symlink (`link_path`), which a [`SerialConnector`](crate::SerialConnector)
//! opens like a real device. "Pulling the cable" closes the pty and removes the
//! symlink; "plugging it in" opens a new pty and points the symlink at it. The
//! simulated robot keeps running meanwhile, so its CONF_TM watchdog is observable.

mod robot;

pub use robot::{EmulatorConfig, MOTORS_ON, MOVING, SimScout};

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serialport::{SerialPort, TTYPort};

use crate::codec::{Decoder, Packet};

/// How long the emulator blocks in one read; also its physics step when idle.
const POLL: Duration = Duration::from_millis(2);
/// Bound on waiting for the emulator thread to plug or unplug.
const CONTROL_TIMEOUT: Duration = Duration::from_secs(5);

/// A fault to inject into the next replies.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Fault {
    /// Answer the next `n` commands with NAK (as if they arrived corrupted).
    Nak(u32),
    /// Execute the next `n` commands but send no reply (a lost reply).
    DropReply(u32),
    /// Send these bytes on the line before the next reply.
    Garbage(Vec<u8>),
    /// Send the first half of the next reply, then pull the cable.
    PullCableMidReply,
}

struct Shared {
    robot: SimScout,
    faults: VecDeque<Fault>,
    reply_delay: Duration,
    answering: bool,
    want_plugged: Option<bool>,
    plugged: bool,
    /// Wedges asked for by [`Emulator::wedge_line`], and done.
    wedges_wanted: u64,
    wedges_done: u64,
    stop: bool,
    error: Option<String>,
}

type Sync = (Mutex<Shared>, Condvar);

fn lock(sync: &Sync) -> MutexGuard<'_, Shared> {
    sync.0.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A running emulator. Dropping it stops its thread and removes the symlink.
pub struct Emulator {
    sync: Arc<Sync>,
    link_path: PathBuf,
    thread: Option<JoinHandle<()>>,
}

impl Emulator {
    /// Starts the robot and plugs the cable in at `link_path`.
    ///
    /// # Errors
    /// A bad config, or when no pty could be opened.
    pub fn start(config: EmulatorConfig, link_path: impl Into<PathBuf>) -> io::Result<Self> {
        let robot = SimScout::new(config).map_err(io::Error::other)?;
        let sync = Arc::new((
            Mutex::new(Shared {
                robot,
                faults: VecDeque::new(),
                reply_delay: Duration::ZERO,
                answering: true,
                want_plugged: None,
                plugged: false,
                wedges_wanted: 0,
                wedges_done: 0,
                stop: false,
                error: None,
            }),
            Condvar::new(),
        ));
        let link_path = link_path.into();
        let thread = {
            let sync = Arc::clone(&sync);
            let path = link_path.clone();
            std::thread::Builder::new()
                .name("scout-emulator".into())
                .spawn(move || serve(&sync, &path))?
        };
        let emulator = Self {
            sync,
            link_path,
            thread: Some(thread),
        };
        emulator.plug_cable()?;
        Ok(emulator)
    }

    /// The path a link should open.
    #[must_use]
    pub fn link_path(&self) -> &Path {
        &self.link_path
    }

    /// Queues a fault for the next replies.
    pub fn inject(&self, fault: Fault) {
        lock(&self.sync).faults.push_back(fault);
    }

    /// Delays every reply by `delay` (a slow robot or a slow line); the robot
    /// executes each command when it arrives.
    pub fn set_reply_delay(&self, delay: Duration) {
        lock(&self.sync).reply_delay = delay;
    }

    /// With `false` the robot stops answering: bytes on the line are read and
    /// ignored, no command is executed, nothing is sent (a hung controller with
    /// the cable still in).
    pub fn set_answering(&self, answering: bool) {
        lock(&self.sync).answering = answering;
    }

    /// Closes the pty and removes the symlink; returns once done.
    ///
    /// # Errors
    /// When the emulator thread did not respond in time.
    pub fn pull_cable(&self) -> io::Result<()> {
        self.set_plugged(false)
    }

    /// Opens a new pty and points the symlink at it; returns once done.
    ///
    /// # Errors
    /// When no pty could be opened or the thread did not respond in time.
    pub fn plug_cable(&self) -> io::Result<()> {
        self.set_plugged(true)
    }

    /// The open line goes dead for good with the cable still in: the emulator
    /// keeps its end open but never reads or answers it again, and points
    /// the symlink at a fresh line to the same robot (a USB-serial adapter
    /// that wedged and came back under its stable name). Only a link that
    /// closes and reopens the port reaches the robot again. Returns once done.
    ///
    /// # Errors
    /// When no pty could be opened or the thread did not respond in time.
    pub fn wedge_line(&self) -> io::Result<()> {
        let mut g = lock(&self.sync);
        g.wedges_wanted += 1;
        let want = g.wedges_wanted;
        self.wait_for(g, |s| s.wedges_done >= want)
    }

    fn set_plugged(&self, plugged: bool) -> io::Result<()> {
        let mut g = lock(&self.sync);
        g.want_plugged = Some(plugged);
        self.wait_for(g, |s| s.plugged == plugged)
    }

    /// Waits (holding `g` between checks) until the thread has done what
    /// `done` asks, at most [`CONTROL_TIMEOUT`].
    fn wait_for(
        &self,
        mut g: MutexGuard<'_, Shared>,
        done: impl Fn(&Shared) -> bool,
    ) -> io::Result<()> {
        let deadline = Instant::now() + CONTROL_TIMEOUT;
        while !done(&g) {
            if let Some(e) = g.error.take() {
                return Err(io::Error::other(e));
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(io::Error::new(
                    io::ErrorKind::TimedOut,
                    "emulator thread unresponsive",
                ));
            }
            g = self
                .sync
                .1
                .wait_timeout(g, deadline - now)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        Ok(())
    }

    /// True while the cable is plugged in.
    #[must_use]
    pub fn is_plugged(&self) -> bool {
        lock(&self.sync).plugged
    }

    /// Reads (or, through `f`'s `&mut`, changes) the simulated robot.
    pub fn with_robot<R>(&self, f: impl FnOnce(&mut SimScout) -> R) -> R {
        f(&mut lock(&self.sync).robot)
    }

    /// Waits until `pred` holds for the robot, at most `timeout`; true if it did.
    /// The robot is checked after every emulator step, so no fixed sleeps are needed.
    pub fn wait_until(&self, timeout: Duration, mut pred: impl FnMut(&SimScout) -> bool) -> bool {
        let deadline = Instant::now() + timeout;
        let mut g = lock(&self.sync);
        loop {
            if pred(&g.robot) {
                return true;
            }
            let now = Instant::now();
            if now >= deadline {
                return false;
            }
            g = self
                .sync
                .1
                .wait_timeout(g, deadline - now)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        lock(&self.sync).stop = true;
        if let Some(t) = self.thread.take() {
            // A panicked emulator thread has nothing left to clean up.
            let _ = t.join();
        }
        let _ = std::fs::remove_file(&self.link_path);
    }
}

/// The open "cable": pty master (ours) and slave (kept open so the master stays
/// usable until the link opens the slave by path).
struct Cable {
    master: TTYPort,
    _slave: TTYPort,
}

fn plug(link_path: &Path) -> io::Result<Cable> {
    let (mut master, slave) = TTYPort::pair().map_err(io::Error::from)?;
    master.set_timeout(POLL).map_err(io::Error::from)?;
    let name = slave
        .name()
        .ok_or_else(|| io::Error::other("pty slave has no name"))?;
    let tmp = link_path.with_extension("plugging");
    let _ = std::fs::remove_file(&tmp);
    std::os::unix::fs::symlink(name, &tmp)?;
    std::fs::rename(&tmp, link_path)?;
    Ok(Cable {
        master,
        _slave: slave,
    })
}

fn unplug(cable: &mut Option<Cable>, link_path: &Path) {
    let _ = std::fs::remove_file(link_path);
    *cable = None;
}

/// What to put on the line for one received packet.
enum Answer {
    Send(Vec<u8>),
    SendHalfThenPull(Vec<u8>),
    Nothing,
}

fn answer(shared: &mut Shared, packet: &Packet) -> Answer {
    let fault = shared.faults.pop_front();
    let (reply, requeue) = match fault {
        Some(Fault::Nak(n)) => (
            shared.robot.refuse(packet),
            (n > 1).then(|| Fault::Nak(n - 1)),
        ),
        other => (shared.robot.handle(packet), other),
    };
    let bytes = reply.to_packet().encode().unwrap_or_default();
    match requeue {
        None | Some(Fault::Nak(_)) => {
            if let Some(f) = requeue {
                shared.faults.push_front(f);
            }
            Answer::Send(bytes)
        }
        Some(Fault::DropReply(n)) => {
            if n > 1 {
                shared.faults.push_front(Fault::DropReply(n - 1));
            }
            Answer::Nothing
        }
        Some(Fault::Garbage(mut g)) => {
            g.extend_from_slice(&bytes);
            Answer::Send(g)
        }
        Some(Fault::PullCableMidReply) => Answer::SendHalfThenPull(bytes),
    }
}

fn serve(sync: &Sync, link_path: &Path) {
    let mut cable: Option<Cable> = None;
    // A wedged line: open, never read again (only the last one is kept).
    let mut _wedged: Option<Cable> = None;
    let mut decoder = Decoder::new();
    let mut last = Instant::now();
    let mut buf = [0u8; 256];
    loop {
        {
            let mut g = lock(sync);
            let now = Instant::now();
            g.robot.step(now - last);
            last = now;
            if g.stop {
                unplug(&mut cable, link_path);
                return;
            }
            match g.want_plugged.take() {
                Some(true) if cable.is_none() => match plug(link_path) {
                    Ok(c) => {
                        cable = Some(c);
                        decoder = Decoder::new();
                        g.plugged = true;
                    }
                    Err(e) => g.error = Some(e.to_string()),
                },
                Some(false) => {
                    unplug(&mut cable, link_path);
                    g.plugged = false;
                }
                _ => {}
            }
            if g.wedges_done < g.wedges_wanted {
                match plug(link_path) {
                    Ok(c) => {
                        _wedged = cable.replace(c);
                        decoder = Decoder::new();
                        g.plugged = true;
                        g.wedges_done = g.wedges_wanted;
                    }
                    Err(e) => g.error = Some(e.to_string()),
                }
            }
            sync.1.notify_all();
        }
        let Some(c) = cable.as_mut() else {
            std::thread::sleep(POLL);
            continue;
        };
        match c.master.read(&mut buf) {
            Ok(n) => decoder.push(&buf[..n]),
            Err(e) if e.kind() == io::ErrorKind::TimedOut => continue,
            Err(_) => {
                // The slave side went away; wait for the next read.
                std::thread::sleep(POLL);
                continue;
            }
        }
        while let Some(packet) = decoder.next_packet() {
            let (todo, delay) = {
                let mut g = lock(sync);
                if !g.answering {
                    continue;
                }
                (answer(&mut g, &packet), g.reply_delay)
            };
            if !delay.is_zero() {
                std::thread::sleep(delay);
            }
            match todo {
                Answer::Send(bytes) => {
                    let _ = c.master.write_all(&bytes);
                }
                Answer::SendHalfThenPull(bytes) => {
                    let _ = c.master.write_all(&bytes[..bytes.len() / 2]);
                    let _ = c.master.flush();
                    // Under the lock, so nobody sees the hang-up before `plugged` says so.
                    let mut g = lock(sync);
                    unplug(&mut cable, link_path);
                    g.plugged = false;
                    sync.1.notify_all();
                    break;
                }
                Answer::Nothing => {}
            }
        }
    }
}
