//! The server's defences, tried with plain HTTP and websocket clients on
//! 127.0.0.1: Host and Origin (DNS rebinding, other pages), the websocket
//! message size limit, the bound on connections, idle timeouts, and a live
//! client's close frame.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};
use viewer::server::{Limits, Server};
use viewer::source::{LiveFrames, Source};

/// A live viewer on a free loopback port, serving from a thread of this test.
fn start(limits: Limits) -> (SocketAddr, impl Fn() -> usize) {
    let server = Server::bind("127.0.0.1:0", Source::Live(Arc::new(LiveFrames::default())))
        .unwrap()
        .with_limits(limits);
    let addr = server.addr().unwrap();
    let open = server.open_connections();
    std::thread::spawn(move || server.run());
    (addr, open)
}

fn limits() -> Limits {
    Limits {
        max_connections: 4,
        request_timeout: Duration::from_millis(500),
        ping_interval: Duration::from_millis(100),
        idle_timeout: Duration::from_millis(400),
        max_message_bytes: 1024,
    }
}

/// Sends `request` and returns the status code and the whole response.
fn get(addr: SocketAddr, request: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    s.write_all(request.as_bytes()).unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let text = String::from_utf8_lossy(&out).into_owned();
    let code = text
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (code, text)
}

fn page(addr: SocketAddr, host: &str, extra: &str) -> u16 {
    get(
        addr,
        &format!("GET / HTTP/1.1\r\nHost: {host}\r\n{extra}\r\n"),
    )
    .0
}

fn upgrade(addr: SocketAddr, host: &str, origin: Option<&str>) -> u16 {
    let origin = origin.map_or(String::new(), |o| format!("Origin: {o}\r\n"));
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    s.write_all(
        format!(
            "GET /ws HTTP/1.1\r\nHost: {host}\r\n{origin}Upgrade: websocket\r\nConnection: Upgrade\r\n\
             Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        .as_bytes(),
    )
    .unwrap();
    let mut buf = [0_u8; 256];
    let n = s.read(&mut buf).unwrap_or(0);
    let text = String::from_utf8_lossy(&buf[..n]).into_owned();
    text.split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0)
}

fn websocket(addr: SocketAddr) -> WebSocket<tungstenite::stream::MaybeTlsStream<TcpStream>> {
    let req = format!("ws://{addr}/ws").into_client_request().unwrap();
    let (mut ws, _) = tungstenite::connect(req).unwrap();
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    }
    let hello = ws.read().unwrap();
    assert!(hello.to_text().unwrap().contains("\"live\""), "{hello:?}");
    ws
}

fn wait_until(mut f: impl FnMut() -> bool, within: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < within {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    f()
}

#[test]
fn only_requests_naming_the_address_served_are_answered() {
    let (addr, _) = start(limits());
    let port = addr.port();
    assert_eq!(page(addr, &format!("127.0.0.1:{port}"), ""), 200);
    assert_eq!(page(addr, &format!("localhost:{port}"), ""), 200);
    // A rebound name, another port, no Host at all.
    assert_eq!(page(addr, &format!("evil.example:{port}"), ""), 403);
    assert_eq!(page(addr, &format!("127.0.0.1:{}", port + 1), ""), 403);
    assert_eq!(get(addr, "GET / HTTP/1.1\r\n\r\n").0, 400);
    // Another page's script fetching ours.
    let own = format!("127.0.0.1:{port}");
    assert_eq!(page(addr, &own, "Origin: http://evil.example\r\n"), 403);
    assert_eq!(page(addr, &own, &format!("Origin: http://{own}\r\n")), 200);
    // The websocket: a browser always names the page's origin.
    assert_eq!(upgrade(addr, &own, Some("http://evil.example")), 403);
    assert_eq!(upgrade(addr, &own, Some("null")), 403);
    assert_eq!(upgrade(addr, &format!("evil.example:{port}"), None), 403);
    assert_eq!(upgrade(addr, &own, Some(&format!("http://{own}"))), 101);
    assert_eq!(upgrade(addr, &own, None), 101, "a tool naming no origin");
    // Not a GET, and a head that never ends.
    assert_eq!(
        get(addr, &format!("POST / HTTP/1.1\r\nHost: {own}\r\n\r\n")).0,
        405
    );
    let long = format!(
        "GET / HTTP/1.1\r\nHost: {own}\r\nX: {}\r\n",
        "a".repeat(9000)
    );
    assert_eq!(get(addr, &long).0, 431);
}

#[test]
fn connections_are_bounded_and_a_silent_one_times_out() {
    let (addr, open) = start(limits());
    // Four clients that send nothing hold every place.
    let silent: Vec<TcpStream> = (0..4).map(|_| TcpStream::connect(addr).unwrap()).collect();
    assert!(wait_until(|| open() == 4, Duration::from_secs(2)));
    let (code, text) = get(addr, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
    assert_eq!(code, 503, "{text}");
    // Each is answered 408 and closed after the request timeout (500 ms).
    for mut s in silent {
        s.set_read_timeout(Some(Duration::from_secs(3))).unwrap();
        let mut out = String::new();
        let _ = s.read_to_string(&mut out);
        assert!(out.starts_with("HTTP/1.1 408"), "{out}");
    }
    assert!(wait_until(|| open() == 0, Duration::from_secs(2)));
    assert_eq!(page(addr, &format!("127.0.0.1:{}", addr.port()), ""), 200);
}

#[test]
fn a_message_over_the_limit_ends_the_websocket() {
    let (addr, open) = start(limits());
    let mut ws = websocket(addr);
    assert_eq!(open(), 1);
    // Small messages are read (and ignored).
    ws.send(Message::text("hello")).unwrap();
    ws.send(Message::text("x".repeat(4096))).unwrap();
    // The server drops the connection: the client reads a reset or a close
    // (until then, pings every 100 ms).
    let ended = wait_until(
        || match ws.read() {
            Ok(Message::Close(_)) => true,
            Ok(_) => false,
            Err(tungstenite::Error::Io(e)) => !matches!(
                e.kind(),
                std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
            ),
            Err(_) => true,
        },
        Duration::from_secs(3),
    );
    assert!(ended, "the connection ended");
    assert!(wait_until(|| open() == 0, Duration::from_secs(2)));
}

#[test]
fn a_live_client_that_closes_is_let_go_and_a_silent_one_is_closed() {
    let (addr, open) = start(limits());
    // A close frame is answered and the connection ends (it used to be
    // never read in live mode: the thread lived on).
    let mut ws = websocket(addr);
    ws.close(None).unwrap();
    let mut answered = false;
    for _ in 0..100 {
        match ws.read() {
            Ok(Message::Close(_)) => answered = true,
            Ok(_) => {}
            Err(tungstenite::Error::ConnectionClosed) => break,
            Err(e) => panic!("{e}"),
        }
    }
    assert!(answered, "the server answered the close");
    assert!(wait_until(|| open() == 0, Duration::from_secs(2)));

    // A client that reads nothing never answers the pings: closed after
    // the idle timeout (400 ms) with a close frame.
    let mut raw = TcpStream::connect(addr).unwrap();
    raw.write_all(
        format!(
            "GET /ws HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
             Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        .as_bytes(),
    )
    .unwrap();
    let t0 = Instant::now();
    assert!(wait_until(|| open() == 1, Duration::from_secs(1)));
    assert!(wait_until(|| open() == 0, Duration::from_secs(3)));
    let closed_after = t0.elapsed();
    assert!(
        closed_after >= Duration::from_millis(400),
        "{closed_after:?}"
    );
    raw.set_read_timeout(Some(Duration::from_secs(1))).unwrap();
    let mut got = Vec::new();
    let _ = raw.read_to_end(&mut got);
    // 101, the hello, pings, and a close frame (opcode 0x8) with code 1001.
    assert!(
        got.windows(4)
            .any(|w| w[0] == 0x88 && w[2..4] == [0x03, 0xE9]),
        "no close frame in {got:?}"
    );
}
