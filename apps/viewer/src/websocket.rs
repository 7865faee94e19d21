//! The page's websocket: the handshake on a request already read and
//! checked, then a recording sent whole or live frames as they come, with
//! pings so a client that went away without a word is noticed, and the
//! client's own messages read (a close is answered, a message over the size
//! limit ends the connection).

use std::net::TcpStream;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Serialize;
use telemetry::CycleView;
use tungstenite::protocol::frame::CloseFrame;
use tungstenite::protocol::frame::coding::CloseCode;
use tungstenite::protocol::{Role, WebSocketConfig};
use tungstenite::{Message, WebSocket};

use crate::http::{self, Head, Refusal};
use crate::server::Limits;
use crate::source::{LiveFrames, RecordedGame, Source};

/// Frames per websocket message when sending a recording.
const CHUNK_FRAMES: usize = 1000;
/// How often a live client looks for new frames (≈ 50 Hz: faster than any
/// camera); also how long a read waits for the client's messages.
const LIVE_POLL: Duration = Duration::from_millis(20);

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum Msg<'a> {
    Recording {
        name: &'a str,
        total: usize,
        trailing_bytes: usize,
    },
    Frames {
        #[serde(skip_serializing_if = "Option::is_none")]
        start: Option<usize>,
        frames: &'a [CycleView],
    },
    Done,
    Live,
    Error {
        message: &'a str,
    },
}

type Ws = WebSocket<TcpStream>;

/// Completes the handshake of `head` on `stream` and serves `source`.
///
/// # Errors
/// A websocket failure other than the client going away.
pub fn serve(
    mut stream: TcpStream,
    head: Head,
    source: &Source,
    limits: &Limits,
) -> Result<(), tungstenite::Error> {
    let upgrade = head
        .header("upgrade")
        .is_some_and(|u| u.eq_ignore_ascii_case("websocket"));
    let key = head.header("sec-websocket-key").filter(|_| upgrade);
    let Some(key) = key else {
        let _ = http::refuse(&mut stream, &Refusal::Bad("websocket upgrade expected"));
        return Ok(());
    };
    if head.header("sec-websocket-version") != Some("13") {
        let _ = http::refuse(&mut stream, &Refusal::Bad("websocket version 13 expected"));
        return Ok(());
    }
    let accept = tungstenite::handshake::derive_accept_key(key.as_bytes());
    let response = format!(
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Accept: {accept}\r\n\r\n"
    );
    std::io::Write::write_all(&mut stream, response.as_bytes())?;
    let config = WebSocketConfig::default()
        .max_message_size(Some(limits.max_message_bytes))
        .max_frame_size(Some(limits.max_message_bytes));
    let ws = WebSocket::from_partially_read(stream, head.rest, Role::Server, Some(config));
    let result = match source {
        Source::Recorded(game) => send_recording(ws, game, limits),
        Source::Live(live) => send_live(ws, live, limits),
        // The camera page has no websocket (the server answers its plain
        // requests); a game page opened on it is told so and closed.
        Source::Camera(_) => send_error(ws, "this viewer shows a camera: open /camera"),
    };
    match result {
        // A browser that went away is the normal end of a connection.
        Err(
            tungstenite::Error::ConnectionClosed
            | tungstenite::Error::AlreadyClosed
            | tungstenite::Error::Io(_)
            | tungstenite::Error::Protocol(
                tungstenite::error::ProtocolError::ResetWithoutClosingHandshake,
            ),
        ) => Ok(()),
        r => r,
    }
}

fn send(ws: &mut Ws, msg: &Msg<'_>) -> Result<(), tungstenite::Error> {
    let text = serde_json::to_string(msg).map_err(|e| {
        tungstenite::Error::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, e))
    })?;
    ws.send(Message::text(text))
}

/// Reads what the client sent within `wait`, pings it when due, and closes a
/// client that has been silent for the idle timeout. `Ok(false)`: closed.
struct Keepalive {
    heard: Instant,
    pinged: Instant,
}

impl Keepalive {
    fn new() -> Self {
        let now = Instant::now();
        Self {
            heard: now,
            pinged: now,
        }
    }

    fn tick(
        &mut self,
        ws: &mut Ws,
        wait: Duration,
        limits: &Limits,
    ) -> Result<bool, tungstenite::Error> {
        ws.get_ref()
            .set_read_timeout(Some(wait.max(Duration::from_millis(1))))?;
        match ws.read() {
            // Pongs, and anything else the client sends, show it is there; a
            // close is answered by tungstenite on the next read or write.
            Ok(_) => self.heard = Instant::now(),
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(e) => return Err(e),
        }
        if self.heard.elapsed() >= limits.idle_timeout {
            ws.close(Some(CloseFrame {
                code: CloseCode::Away,
                reason: "no answer to pings".into(),
            }))?;
            let _ = ws.flush();
            return Ok(false);
        }
        if self.pinged.elapsed() >= limits.ping_interval {
            self.pinged = Instant::now();
            ws.send(Message::Ping(Vec::new().into()))?;
        }
        Ok(true)
    }
}

fn send_recording(
    mut ws: Ws,
    game: &RecordedGame,
    limits: &Limits,
) -> Result<(), tungstenite::Error> {
    match &game.frames {
        Err(message) => send(&mut ws, &Msg::Error { message })?,
        Ok(frames) => {
            send(
                &mut ws,
                &Msg::Recording {
                    name: &game.name,
                    total: frames.len(),
                    trailing_bytes: game.trailing_bytes,
                },
            )?;
            for (i, chunk) in frames.chunks(CHUNK_FRAMES).enumerate() {
                send(
                    &mut ws,
                    &Msg::Frames {
                        start: Some(i * CHUNK_FRAMES),
                        frames: chunk,
                    },
                )?;
            }
            send(&mut ws, &Msg::Done)?;
        }
    }
    // Answer pings and the close handshake until the page goes.
    let mut alive = Keepalive::new();
    while alive.tick(&mut ws, limits.ping_interval, limits)? {}
    Ok(())
}

/// Tells the page why there is nothing to play, and closes.
fn send_error(mut ws: Ws, message: &str) -> Result<(), tungstenite::Error> {
    send(&mut ws, &Msg::Error { message })?;
    ws.close(None)
}

fn send_live(
    mut ws: Ws,
    live: &Arc<LiveFrames>,
    limits: &Limits,
) -> Result<(), tungstenite::Error> {
    send(&mut ws, &Msg::Live)?;
    let mut seen = 0;
    let mut alive = Keepalive::new();
    loop {
        if live.generation() != seen {
            let (g, frames) = live.newer_than(seen);
            seen = g;
            if !frames.is_empty() {
                send(
                    &mut ws,
                    &Msg::Frames {
                        start: None,
                        frames: &frames,
                    },
                )?;
            }
        }
        if !alive.tick(&mut ws, LIVE_POLL, limits)? {
            return Ok(());
        }
    }
}
