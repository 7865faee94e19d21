//! Live telemetry end to end without a browser: a simulated game publishes
//! with `runtime::view::Publisher` (what `goalkeeper --view` runs), the
//! `viewer --live` binary receives the datagrams and pushes them over its
//! websocket, read here by a websocket client. Only 127.0.0.1 is used.

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use blackboard::InProcess;
use runtime::backend;
use runtime::config::Config;
use runtime::recording::Scene;
use runtime::run::{self, LoopEvent};
use runtime::view::Publisher;
use simrobot::Script;

struct Viewer(Child);
impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn a_running_keepers_newest_cycle_reaches_the_page_socket() {
    let udp = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_viewer"))
        .args(["--live", &udp.to_string(), "--addr", "127.0.0.1:0"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let _viewer = Viewer(child);
    let http = line
        .split_whitespace()
        .find(|w| w.starts_with("http://127.0.0.1:"))
        .unwrap_or_else(|| panic!("no local URL in {line:?}"));
    let ws_url = format!("{}ws", http.replacen("http", "ws", 1));
    let (mut ws, _) = tungstenite::connect(ws_url.as_str()).unwrap();
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    }
    let hello: serde_json::Value =
        serde_json::from_str(ws.read().unwrap().to_text().unwrap()).unwrap();
    assert_eq!(hello["kind"], "live");

    // A short game, its telemetry published as `goalkeeper --view` does.
    let c = Config::load(None, &["shots.limit=3".to_owned(), "robot_id=7".to_owned()]).unwrap();
    let (_robot, mut dev, mut core) =
        backend::simulated_game(&c, Script::Shots(c.robot.shots.shots().unwrap())).unwrap();
    let mut view = Publisher::start(udp, Scene::new(core.keeper_config()).unwrap()).unwrap();
    let mut last_behaviour = String::new();
    let stats = run::run(
        &mut dev,
        &mut core,
        &backend::loop_config(&c),
        None,
        &mut InProcess::alone(c.robot.robot_id),
        &AtomicBool::new(false),
        &mut |e| {
            if let LoopEvent::Cycle(c) = e {
                view.offer(&c, None);
                last_behaviour = c.output.trace.behaviour.name().to_owned();
            }
        },
    )
    .unwrap();
    let sent = view.finish();
    assert!(sent.sent >= 1, "{sent:?}");

    // Keep-latest: whatever was dropped on the way, the last cycle arrives.
    let last = stats.cycles - 1;
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut newest = None;
    while Instant::now() < deadline {
        let m: serde_json::Value =
            serde_json::from_str(ws.read().unwrap().to_text().unwrap()).unwrap();
        assert_eq!(m["kind"], "frames");
        for f in m["frames"].as_array().unwrap() {
            assert_eq!(f["robot"], 7);
            newest = Some(f.clone());
        }
        if newest.as_ref().is_some_and(|f| f["cycle"] == last) {
            break;
        }
    }
    let f = newest.expect("a frame reached the websocket");
    assert_eq!(f["cycle"], last, "the newest cycle arrives last");
    assert_eq!(f["behaviour"], last_behaviour.as_str());
    assert!(
        f["keeper"]["position"][0].as_f64().unwrap() < 0.0,
        "keeper in its own half: {f}"
    );
    assert!(
        f["health"]["watchdog_stops"].is_u64(),
        "the loop's counters are sent live"
    );
    assert!(f["referee"]["restarts"].as_u64().unwrap() >= 1);
}
