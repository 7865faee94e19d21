//! The page and its websocket, on plain threads: one accepts connections,
//! each connection gets its own thread, so a slow browser holds up only
//! itself — and no more than [`Limits::max_connections`] are open at once
//! (one more is answered 503 and closed). Every request's Host and Origin are
//! checked ([`crate::http`]); a request head must arrive within
//! [`Limits::request_timeout`]; a websocket that answers no ping for
//! [`Limits::idle_timeout`] is closed, and takes messages of at most
//! [`Limits::max_message_bytes`].
//!
//! Messages (JSON text, server to page): `{"kind":"recording", name, total,
//! trailing_bytes}` then `{"kind":"frames", start, frames}` in chunks and
//! `{"kind":"done"}`; or `{"kind":"live"}` then `{"kind":"frames", frames}`
//! with the newest frame of each robot that changed; or `{"kind":"error", message}`.
//!
//! Why not `tiny_http` (which served here before): it hands each connection
//! to a thread pool that grows without bound and reads requests without a
//! timeout, so a client that opens connections and sends nothing holds a
//! thread each, for ever; its two jobs here (read one request head, write
//! one response) are a few lines over `httparse`, which tungstenite links
//! anyway.

use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Duration;

use crate::http::{self, Refusal, Served};
use crate::source::Source;
use crate::websocket;

const INDEX_HTML: &str = include_str!("page/index.html");
const VIEWER_JS: &str = include_str!("page/viewer.js");
const VIEWER_CSS: &str = include_str!("page/viewer.css");
const CAMERA_HTML: &str = include_str!("page/camera.html");
const CAMERA_JS: &str = include_str!("page/camera.js");

/// How much the server takes from its clients.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Connections open at once, page requests and websockets together
    /// (default 32: a browser opens up to 6 to one host).
    pub max_connections: usize,
    /// A request head must arrive within this (default 10 s).
    pub request_timeout: Duration,
    /// A websocket is pinged this often (default 10 s).
    pub ping_interval: Duration,
    /// A websocket from which nothing (no pong) arrived for this long is
    /// closed (default 30 s).
    pub idle_timeout: Duration,
    /// Largest websocket message or frame taken from a client, bytes
    /// (default 64 KiB; the page sends none, browsers answer pings).
    pub max_message_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_connections: 32,
            request_timeout: Duration::from_secs(10),
            ping_interval: Duration::from_secs(10),
            idle_timeout: Duration::from_secs(30),
            max_message_bytes: 64 * 1024,
        }
    }
}

/// The server could not start.
#[derive(Debug, thiserror::Error)]
#[error("cannot serve on {addr}: {source}")]
pub struct ServeError {
    addr: String,
    source: std::io::Error,
}

/// A bound server.
pub struct Server {
    listener: TcpListener,
    served: Served,
    source: Source,
    limits: Limits,
    open: Arc<AtomicUsize>,
    busy: AtomicU64,
}

/// One of the [`Limits::max_connections`] places; given back when dropped.
struct Slot(Arc<AtomicUsize>);

impl Slot {
    fn take(open: &Arc<AtomicUsize>, max: usize) -> Option<Self> {
        open.fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| {
            (n < max).then_some(n + 1)
        })
        .ok()
        .map(|_| Self(Arc::clone(open)))
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Server {
    /// Binds `addr` (port 0: any free port; see [`Self::addr`]) with the
    /// default [`Limits`].
    ///
    /// # Errors
    /// The address cannot be bound.
    pub fn bind(addr: &str, source: Source) -> Result<Self, ServeError> {
        let err = |source| ServeError {
            addr: addr.into(),
            source,
        };
        let listener = TcpListener::bind(addr).map_err(err)?;
        let local = listener.local_addr().map_err(err)?;
        Ok(Self {
            listener,
            served: Served::new(local),
            source,
            limits: Limits::default(),
            open: Arc::default(),
            busy: AtomicU64::new(0),
        })
    }

    /// The same server with other limits.
    #[must_use]
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }

    /// The bound address.
    #[must_use]
    pub fn addr(&self) -> Option<SocketAddr> {
        self.listener.local_addr().ok()
    }

    /// Reads the number of open connections from elsewhere.
    pub fn open_connections(&self) -> impl Fn() -> usize + Send + Sync + use<> {
        let open = Arc::clone(&self.open);
        move || open.load(Ordering::Acquire)
    }

    /// Serves until the process ends.
    pub fn run(self) {
        for conn in self.listener.incoming() {
            let stream = match conn {
                Ok(s) => s,
                Err(e) => {
                    // Out of descriptors, say: wait rather than spin.
                    eprintln!("viewer: accept failed: {e}");
                    std::thread::sleep(Duration::from_millis(100));
                    continue;
                }
            };
            let Some(slot) = Slot::take(&self.open, self.limits.max_connections) else {
                self.turn_away(stream);
                continue;
            };
            let source = self.source.clone();
            let served = self.served.clone();
            let limits = self.limits;
            // Without a thread the closure is dropped: the connection closes
            // and its slot comes back.
            let spawned = std::thread::Builder::new()
                .name("viewer-conn".into())
                .spawn(move || {
                    let _slot = slot;
                    serve(stream, &served, &source, &limits);
                });
            if let Err(e) = spawned {
                eprintln!("viewer: no thread for a connection: {e}");
            }
        }
    }

    /// Answers 503 at once, without a thread, and closes.
    fn turn_away(&self, mut stream: TcpStream) {
        let n = self.busy.fetch_add(1, Ordering::Relaxed) + 1;
        if n.is_power_of_two() {
            eprintln!(
                "viewer: {} connections open, turning more away ({n} so far)",
                self.limits.max_connections
            );
        }
        let _ = stream.set_write_timeout(Some(Duration::from_millis(100)));
        let _ = http::respond(
            &mut stream,
            (503, "Service Unavailable"),
            "text/plain; charset=utf-8",
            b"too many connections to the viewer",
        );
    }
}

/// One connection: one request, answered; a websocket lives on.
fn serve(mut stream: TcpStream, served: &Served, source: &Source, limits: &Limits) {
    let _ = stream.set_nodelay(true);
    let _ = stream.set_write_timeout(Some(limits.request_timeout));
    let head = match http::read_head(&mut stream, limits.request_timeout)
        .and_then(|h| served.check(&h).map(|()| h))
    {
        Ok(h) => h,
        Err(r) => {
            if matches!(r, Refusal::Forbidden(_)) {
                eprintln!("viewer: refused: {r}");
            }
            let _ = http::refuse(&mut stream, &r);
            return;
        }
    };
    if let Source::Camera(camera) = source {
        let _ = serve_camera(&mut stream, &head, camera);
        return;
    }
    let (body, mime) = match head.path.as_str() {
        "/" | "/index.html" => (INDEX_HTML, "text/html; charset=utf-8"),
        "/viewer.js" => (VIEWER_JS, "text/javascript; charset=utf-8"),
        "/viewer.css" => (VIEWER_CSS, "text/css; charset=utf-8"),
        "/ws" => {
            if let Err(e) = websocket::serve(stream, head, source, limits) {
                eprintln!("viewer: websocket: {e}");
            }
            return;
        }
        _ => {
            let _ = http::respond(
                &mut stream,
                (404, "Not Found"),
                "text/plain; charset=utf-8",
                b"not found",
            );
            return;
        }
    };
    let _ = http::respond(&mut stream, (200, "OK"), mime, body.as_bytes());
}

/// A camera answer as JSON text.
fn to_json<T: serde::Serialize>(v: &T) -> Result<String, String> {
    serde_json::to_string(v).map_err(|e| e.to_string())
}

/// The value of `key` in `query`, parsed; `default` when absent.
fn query<T: std::str::FromStr>(query: &str, key: &str, default: T) -> Result<T, String> {
    for pair in query.split('&') {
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

/// The camera page: its page and script, and `/camera/info`,
/// `/camera/analysis?frame=N&cal=K` (JSON), `/camera/frame.png?frame=N`,
/// `/camera/classes.png?frame=N&cal=K`.
fn serve_camera(
    stream: &mut TcpStream,
    head: &http::Head,
    camera: &crate::camera::CameraPage,
) -> std::io::Result<()> {
    let args = || -> Result<(u64, usize), String> {
        Ok((
            query(&head.query, "frame", 0u64)?,
            query(&head.query, "cal", 0usize)?,
        ))
    };
    let json = |v: Result<String, String>| match v {
        Ok(body) => (200, "OK", "application/json", body.into_bytes()),
        Err(e) => (
            404,
            "Not Found",
            "text/plain; charset=utf-8",
            e.into_bytes(),
        ),
    };
    let png = |v: Result<Vec<u8>, String>| match v {
        Ok(bytes) => (200, "OK", "image/png", bytes),
        Err(e) => (
            404,
            "Not Found",
            "text/plain; charset=utf-8",
            e.into_bytes(),
        ),
    };
    let (code, reason, mime, body) = match head.path.as_str() {
        "/" | "/camera" | "/camera.html" => (
            200,
            "OK",
            "text/html; charset=utf-8",
            CAMERA_HTML.as_bytes().to_vec(),
        ),
        "/camera.js" => (
            200,
            "OK",
            "text/javascript; charset=utf-8",
            CAMERA_JS.as_bytes().to_vec(),
        ),
        "/viewer.css" => (
            200,
            "OK",
            "text/css; charset=utf-8",
            VIEWER_CSS.as_bytes().to_vec(),
        ),
        "/camera/info" => json(to_json(&camera.info())),
        "/camera/analysis" => json(
            args()
                .and_then(|(f, c)| camera.analysis(f, c))
                .and_then(|a| to_json(&a)),
        ),
        "/camera/frame.png" => png(args().and_then(|(f, _)| camera.frame_png(f))),
        "/camera/classes.png" => png(args().and_then(|(f, c)| camera.classes_png(f, c))),
        _ => (
            404,
            "Not Found",
            "text/plain; charset=utf-8",
            b"not found".to_vec(),
        ),
    };
    http::respond(stream, (code, reason), mime, &body)
}
