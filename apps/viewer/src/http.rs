//! The little HTTP the viewer speaks: one request per connection, its head
//! read within a deadline and a size bound, and the Host and Origin headers
//! checked against the address the viewer serves.
//!
//! Why the Host check: a web page the operator has open elsewhere may point a
//! name of its own at 127.0.0.1 (DNS rebinding) and then read this page and
//! its websocket as same-origin; its requests carry that name as `Host`, so
//! only the address served is accepted: the bound IP and port (any IP literal
//! with our port when bound to an unspecified address: a literal cannot be
//! rebound), and `localhost` with our port on loopback. Why the Origin check:
//! a browser lets any page open a websocket anywhere, and tells the server the
//! page's origin; a request that names an origin must name one of those
//! addresses (tools that name none, as `tungstenite::connect`, are let in).

use std::io::{ErrorKind, Read, Write};
use std::net::{IpAddr, SocketAddr, TcpStream};
use std::time::{Duration, Instant};

/// Longest request head read, bytes.
pub const MAX_HEAD_BYTES: usize = 8192;
/// Most headers parsed.
const MAX_HEADERS: usize = 32;

/// A request that cannot be served, with the status to answer.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// The head did not parse, or misses what is needed.
    #[error("400 Bad Request: {0}")]
    Bad(&'static str),
    /// Host or Origin names another address than the one served.
    #[error("403 Forbidden: {0}")]
    Forbidden(String),
    /// Not a GET.
    #[error("405 Method Not Allowed")]
    Method,
    /// The head did not arrive within the deadline.
    #[error("408 Request Timeout")]
    Timeout,
    /// The head is longer than [`MAX_HEAD_BYTES`].
    #[error("431 Request Header Fields Too Large")]
    TooLarge,
}

impl Refusal {
    /// Status line code and reason.
    #[must_use]
    pub const fn status(&self) -> (u16, &'static str) {
        match self {
            Self::Bad(_) => (400, "Bad Request"),
            Self::Forbidden(_) => (403, "Forbidden"),
            Self::Method => (405, "Method Not Allowed"),
            Self::Timeout => (408, "Request Timeout"),
            Self::TooLarge => (431, "Request Header Fields Too Large"),
        }
    }
}

/// A parsed request head (GET only) and the bytes read after it.
#[derive(Debug)]
pub struct Head {
    /// Path, without the query.
    pub path: String,
    /// The query (after `?`), empty when none.
    pub query: String,
    /// Headers, names lower-cased.
    pub headers: Vec<(String, String)>,
    /// Bytes that arrived after the head.
    pub rest: Vec<u8>,
}

impl Head {
    /// The first header named `name` (lower case).
    #[must_use]
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Reads and parses one request head from `stream` within `timeout`.
///
/// # Errors
/// A [`Refusal`]; an I/O error other than the timeout is a
/// [`Refusal::Bad`] too (the connection is closed anyway).
pub fn read_head(stream: &mut TcpStream, timeout: Duration) -> Result<Head, Refusal> {
    let deadline = Instant::now() + timeout;
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0_u8; 1024];
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(Refusal::Timeout);
        }
        stream
            .set_read_timeout(Some(left))
            .map_err(|_| Refusal::Bad("socket"))?;
        let n = match stream.read(&mut chunk) {
            Ok(0) => return Err(Refusal::Bad("connection closed mid-request")),
            Ok(n) => n,
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return Err(Refusal::Timeout);
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(_) => return Err(Refusal::Bad("read failed")),
        };
        buf.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(&buf) {
            Ok(httparse::Status::Complete(len)) => {
                if req.method != Some("GET") {
                    return Err(Refusal::Method);
                }
                let (path, query) = req
                    .path
                    .unwrap_or("/")
                    .split_once('?')
                    .map_or_else(|| (req.path.unwrap_or("/"), ""), |(p, q)| (p, q));
                return Ok(Head {
                    path: path.to_owned(),
                    query: query.to_owned(),
                    headers: req
                        .headers
                        .iter()
                        .map(|h| {
                            (
                                h.name.to_ascii_lowercase(),
                                String::from_utf8_lossy(h.value).trim().to_owned(),
                            )
                        })
                        .collect(),
                    rest: buf[len..].to_vec(),
                });
            }
            Ok(httparse::Status::Partial) if buf.len() >= MAX_HEAD_BYTES => {
                return Err(Refusal::TooLarge);
            }
            Ok(httparse::Status::Partial) => {}
            Err(httparse::Error::TooManyHeaders) => return Err(Refusal::TooLarge),
            Err(_) => return Err(Refusal::Bad("not an HTTP request")),
        }
    }
}

/// The addresses a request may name (Host, Origin): those the viewer serves.
#[derive(Clone, Debug)]
pub struct Served {
    addr: SocketAddr,
}

impl Served {
    /// The viewer bound to `addr`.
    #[must_use]
    pub const fn new(addr: SocketAddr) -> Self {
        Self { addr }
    }

    /// Whether `host` (a Host header: `name[:port]`) is an address served.
    #[must_use]
    pub fn host_ok(&self, host: &str) -> bool {
        let port = self.addr.port();
        let (name, p) = split_host(host);
        let port_ok = match p {
            Some(p) => p == Some(port),
            None => port == 80,
        };
        if !port_ok {
            return false;
        }
        let bound = self.addr.ip();
        if name.eq_ignore_ascii_case("localhost") {
            return bound.is_loopback() || bound.is_unspecified();
        }
        match name.parse::<IpAddr>() {
            Ok(ip) if bound.is_unspecified() => !ip.is_unspecified(),
            Ok(ip) => ip == bound,
            Err(_) => false,
        }
    }

    /// Checks a request's Host and, when it has one, its Origin.
    ///
    /// # Errors
    /// [`Refusal::Bad`] without a Host, [`Refusal::Forbidden`] naming the
    /// header that names another address.
    pub fn check(&self, head: &Head) -> Result<(), Refusal> {
        let host = head.header("host").ok_or(Refusal::Bad("no Host header"))?;
        if !self.host_ok(host) {
            return Err(Refusal::Forbidden(format!(
                "Host {host:?} is not the address served ({})",
                self.addr
            )));
        }
        if let Some(origin) = head.header("origin") {
            let ok = origin
                .strip_prefix("http://")
                .is_some_and(|h| !h.contains('/') && self.host_ok(h));
            if !ok {
                return Err(Refusal::Forbidden(format!(
                    "Origin {origin:?} is not the page served here"
                )));
            }
        }
        Ok(())
    }
}

/// `name` and its port (`Some(None)`: a port that does not parse) of `host`.
fn split_host(host: &str) -> (&str, Option<Option<u16>>) {
    let (name, port) = if let Some(v6) = host.strip_prefix('[') {
        match v6.split_once(']') {
            Some((ip, rest)) => (ip, rest.strip_prefix(':')),
            None => return (host, Some(None)),
        }
    } else {
        match host.rsplit_once(':') {
            Some((n, p)) => (n, Some(p)),
            None => (host, None),
        }
    };
    (name, port.map(|p| p.parse().ok()))
}

/// Writes a whole response and closes the exchange (`Connection: close`).
///
/// # Errors
/// The write failed.
pub fn respond(
    stream: &mut TcpStream,
    (code, reason): (u16, &str),
    content_type: &str,
    body: &[u8],
) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {code} {reason}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         X-Content-Type-Options: nosniff\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()
}

/// Answers a refusal with its status and reason.
///
/// # Errors
/// The write failed.
pub fn refuse(stream: &mut TcpStream, r: &Refusal) -> std::io::Result<()> {
    respond(
        stream,
        r.status(),
        "text/plain; charset=utf-8",
        r.to_string().as_bytes(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn served(a: &str) -> Served {
        Served::new(a.parse().unwrap())
    }

    #[test]
    fn only_the_address_served_is_a_host() {
        let s = served("127.0.0.1:8080");
        for ok in ["127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080"] {
            assert!(s.host_ok(ok), "{ok}");
        }
        for bad in [
            "evil.example:8080",
            "127.0.0.1.evil.example:8080",
            "127.0.0.1:8081",
            "127.0.0.1",
            "127.0.0.2:8080",
            "[::1]:8080",
            "localhost:",
            "localhost:99999",
            "",
        ] {
            assert!(!s.host_ok(bad), "{bad}");
        }
        // Bound to every address: any literal with the port, never a name.
        let any = served("0.0.0.0:8080");
        assert!(any.host_ok("192.168.1.20:8080"));
        assert!(any.host_ok("[fe80::1]:8080"));
        assert!(any.host_ok("localhost:8080"));
        assert!(!any.host_ok("laptop.lan:8080"));
        assert!(!any.host_ok("0.0.0.0:8080"));
        // Port 80 may be left out.
        assert!(served("[::1]:80").host_ok("[::1]"));
        assert!(served("10.0.0.5:80").host_ok("10.0.0.5"));
        assert!(!served("10.0.0.5:80").host_ok("localhost"));
    }
}
