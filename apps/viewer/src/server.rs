//! The page and its websocket. One thread accepts HTTP requests; each
//! websocket gets its own thread, so a slow browser holds up only itself.
//!
//! Messages (JSON text, server to page): `{"kind":"recording", name, total,
//! trailing_bytes}` then `{"kind":"frames", start, frames}` in chunks and
//! `{"kind":"done"}`; or `{"kind":"live"}` then `{"kind":"frames", frames}`
//! with the newest frame of each robot that changed; or `{"kind":"error", message}`.

use std::io::{Read, Write};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use serde::Serialize;
use telemetry::Frame;
use tiny_http::{Header, Request, Response, StatusCode};
use tungstenite::protocol::Role;
use tungstenite::{Message, WebSocket};

use crate::source::{LiveFrames, RecordedGame, Source};

const INDEX_HTML: &str = include_str!("page/index.html");
const VIEWER_JS: &str = include_str!("page/viewer.js");
const VIEWER_CSS: &str = include_str!("page/viewer.css");
const CAMERA_HTML: &str = include_str!("page/camera.html");
const CAMERA_JS: &str = include_str!("page/camera.js");

/// Frames per websocket message when sending a recording.
const CHUNK_FRAMES: usize = 1000;
/// How often a live client looks for new frames (≈ 50 Hz: faster than any camera).
const LIVE_POLL: Duration = Duration::from_millis(20);

/// The server could not start.
#[derive(Debug, thiserror::Error)]
#[error("cannot serve on {addr}: {message}")]
pub struct ServeError {
    addr: String,
    message: String,
}

/// A bound server.
pub struct Server {
    http: tiny_http::Server,
    source: Source,
}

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
        frames: &'a [Frame],
    },
    Done,
    Live,
    Error {
        message: &'a str,
    },
}

impl Server {
    /// Binds `addr` (port 0: any free port; see [`Self::addr`]).
    ///
    /// # Errors
    /// The address cannot be bound.
    pub fn bind(addr: &str, source: Source) -> Result<Self, ServeError> {
        let http = tiny_http::Server::http(addr).map_err(|e| ServeError {
            addr: addr.into(),
            message: e.to_string(),
        })?;
        Ok(Self { http, source })
    }

    /// The bound address.
    #[must_use]
    pub fn addr(&self) -> Option<SocketAddr> {
        self.http.server_addr().to_ip()
    }

    /// Serves until the process ends. Each request is answered on its own
    /// thread, so a slow browser holds up only itself.
    pub fn run(self) {
        for req in self.http.incoming_requests() {
            let source = self.source.clone();
            // When no thread can be made (the system's limit) the request is
            // dropped, and tiny_http answers a dropped request with a 500.
            let spawned = std::thread::Builder::new()
                .name("http".into())
                .spawn(move || {
                    if let Err(e) = handle(req, source) {
                        eprintln!("viewer: request failed: {e}");
                    }
                });
            if let Err(e) = spawned {
                eprintln!("viewer: no thread for a request: {e}");
            }
        }
    }
}

/// `resp` with a header added (names and values are built here, ASCII; one
/// that would not parse is left out rather than failing the request).
fn with_header<R: Read>(resp: Response<R>, name: &str, value: &str) -> Response<R> {
    match Header::from_bytes(name.as_bytes(), value.as_bytes()) {
        Ok(h) => resp.with_header(h),
        Err(()) => resp,
    }
}

fn handle(req: Request, source: Source) -> std::io::Result<()> {
    let path = req.url().split('?').next().unwrap_or("/").to_owned();
    let page = |body: &'static str, mime: &str| {
        with_header(Response::from_string(body), "Content-Type", mime)
    };
    if let Source::Camera(camera) = &source {
        return match path.as_str() {
            "/" | "/camera" | "/camera.html" => {
                req.respond(page(CAMERA_HTML, "text/html; charset=utf-8"))
            }
            "/camera.js" => req.respond(page(CAMERA_JS, "text/javascript; charset=utf-8")),
            "/viewer.css" => req.respond(page(VIEWER_CSS, "text/css; charset=utf-8")),
            p if p.starts_with("/camera/") => camera_request(req, camera),
            _ => req.respond(Response::from_string("not found").with_status_code(StatusCode(404))),
        };
    }
    match path.as_str() {
        "/" | "/index.html" => req.respond(page(INDEX_HTML, "text/html; charset=utf-8")),
        "/viewer.js" => req.respond(page(VIEWER_JS, "text/javascript; charset=utf-8")),
        "/viewer.css" => req.respond(page(VIEWER_CSS, "text/css; charset=utf-8")),
        "/ws" => upgrade(req, source),
        _ => req.respond(Response::from_string("not found").with_status_code(StatusCode(404))),
    }
}

fn upgrade(req: Request, source: Source) -> std::io::Result<()> {
    let key = req
        .headers()
        .iter()
        .find(|h| h.field.equiv("Sec-WebSocket-Key"))
        .map(|h| h.value.as_str().to_owned());
    let Some(key) = key else {
        return req.respond(
            Response::from_string("websocket upgrade expected").with_status_code(StatusCode(400)),
        );
    };
    let accept = tungstenite::handshake::derive_accept_key(key.as_bytes());
    let resp = with_header(
        Response::empty(StatusCode(101)),
        "Sec-WebSocket-Accept",
        &accept,
    );
    let stream = req.upgrade("websocket", resp);
    let spawned = std::thread::Builder::new()
        .name("websocket".into())
        .spawn(move || {
            let ws = WebSocket::from_raw_socket(stream, Role::Server, None);
            let result = match source {
                Source::Recorded(game) => send_recording(ws, &game),
                Source::Live(live) => send_live(ws, &live),
                Source::Camera(_) => send_camera_only(ws),
            };
            // A browser that went away is the normal end of a connection.
            if let Err(e) = result
                && !matches!(
                    e,
                    tungstenite::Error::ConnectionClosed
                        | tungstenite::Error::AlreadyClosed
                        | tungstenite::Error::Io(_)
                )
            {
                eprintln!("viewer: websocket: {e}");
            }
        });
    // No thread: the connection is dropped, the page says it closed.
    spawned.map(drop)
}

/// The camera page serves no game: a game page gets told so.
fn send_camera_only<S: Read + Write>(mut ws: WebSocket<S>) -> Result<(), tungstenite::Error> {
    send(
        &mut ws,
        &Msg::Error {
            message: "this viewer shows a camera: open /camera",
        },
    )?;
    loop {
        ws.read()?;
    }
}

/// The value of `key` in the request's query, parsed; `default` when absent.
fn query<T: std::str::FromStr>(url: &str, key: &str, default: T) -> Result<T, String> {
    let Some(q) = url.split_once('?').map(|(_, q)| q) else {
        return Ok(default);
    };
    for pair in q.split('&') {
        if let Some((k, v)) = pair.split_once('=')
            && k == key
        {
            return v
                .parse()
                .map_err(|_| format!("{key}={v} is not a valid value"));
        }
    }
    Ok(default)
}

/// `/camera/info`, `/camera/analysis?frame=N&cal=K`, `/camera/frame.png?frame=N`,
/// `/camera/classes.png?frame=N&cal=K`.
fn camera_request(req: Request, camera: &crate::camera::CameraPage) -> std::io::Result<()> {
    let url = req.url().to_owned();
    let path = url.split('?').next().unwrap_or_default();
    let args = || -> Result<(u64, usize), String> {
        Ok((query(&url, "frame", 0u64)?, query(&url, "cal", 0usize)?))
    };
    let json = |v: Result<String, String>| match v {
        Ok(body) => with_header(
            Response::from_string(body),
            "Content-Type",
            "application/json",
        ),
        Err(e) => Response::from_string(e).with_status_code(StatusCode(404)),
    };
    let image = |v: Result<Vec<u8>, String>| match v {
        Ok(bytes) => with_header(Response::from_data(bytes), "Content-Type", "image/png"),
        Err(e) => with_header(
            Response::from_data(e.into_bytes()),
            "Content-Type",
            "text/plain",
        )
        .with_status_code(StatusCode(404)),
    };
    match path {
        "/camera/info" => req.respond(json(to_json(&camera.info()))),
        "/camera/analysis" => req.respond(json(
            args()
                .and_then(|(f, c)| camera.analysis(f, c))
                .and_then(|a| to_json(&a)),
        )),
        "/camera/frame.png" => req.respond(image(args().and_then(|(f, _)| camera.frame_png(f)))),
        "/camera/classes.png" => {
            req.respond(image(args().and_then(|(f, c)| camera.classes_png(f, c))))
        }
        _ => req.respond(Response::from_string("not found").with_status_code(StatusCode(404))),
    }
}

/// A camera answer as JSON text.
fn to_json<T: Serialize>(v: &T) -> Result<String, String> {
    serde_json::to_string(v).map_err(|e| e.to_string())
}

fn send<S: Read + Write>(ws: &mut WebSocket<S>, msg: &Msg<'_>) -> Result<(), tungstenite::Error> {
    let text = serde_json::to_string(msg).map_err(|e| {
        tungstenite::Error::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, e))
    })?;
    ws.send(Message::text(text))
}

fn send_recording<S: Read + Write>(
    mut ws: WebSocket<S>,
    game: &RecordedGame,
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
    loop {
        ws.read()?;
    }
}

fn send_live<S: Read + Write>(
    mut ws: WebSocket<S>,
    live: &Arc<LiveFrames>,
) -> Result<(), tungstenite::Error> {
    send(&mut ws, &Msg::Live)?;
    let mut seen = 0;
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
        std::thread::sleep(LIVE_POLL);
    }
}
