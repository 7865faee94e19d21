//! The client against a scripted RefBox on 127.0.0.1: commands in, worldstates
//! out, garbage, reconnection.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

use messages::{GameEvent, SetPiece, StopCause};
use perception::Referee;
use refbox::{RefboxConfig, RefboxReferee, TeamColour, connect};

fn listener() -> (TcpListener, String) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let a = l.local_addr().unwrap().to_string();
    (l, a)
}

fn config(address: &str, team: TeamColour) -> RefboxConfig {
    RefboxConfig {
        team,
        reconnect_period_ms: 50,
        ..RefboxConfig::new(address)
    }
}

/// Polls until `n` events arrived or 3 s passed.
fn events(r: &mut RefboxReferee, n: usize) -> Vec<GameEvent> {
    let mut out = Vec::new();
    let until = Instant::now() + Duration::from_secs(3);
    while out.len() < n && Instant::now() < until {
        match r.poll() {
            Some(e) => out.push(e),
            None => std::thread::sleep(Duration::from_millis(5)),
        }
    }
    out
}

/// Reads NUL-terminated messages for `d`.
fn messages(s: &mut TcpStream, d: Duration) -> Vec<(Instant, serde_json::Value)> {
    s.set_read_timeout(Some(Duration::from_millis(20))).unwrap();
    let until = Instant::now() + d;
    let mut buf = Vec::new();
    let mut out = Vec::new();
    let mut chunk = [0_u8; 4096];
    while Instant::now() < until {
        if let Ok(n) = s.read(&mut chunk) {
            buf.extend_from_slice(&chunk[..n]);
        }
        while let Some(i) = buf.iter().position(|&b| b == 0) {
            let msg: Vec<u8> = buf.drain(..=i).collect();
            out.push((
                Instant::now(),
                serde_json::from_slice(&msg[..msg.len() - 1]).unwrap(),
            ));
        }
    }
    out
}

#[test]
fn commands_for_our_colour_garbage_ignored_and_worldstates_at_ten_hertz() {
    let (l, a) = listener();
    let (mut referee, sink) = connect(config(&a, TeamColour::Magenta)).unwrap();
    let (mut s, _) = l.accept().unwrap();
    // Welcome and first half change nothing; a cyan free kick is against us
    // (we are magenta), a magenta corner is ours; garbage between.
    s.write_all(b"W1F?#x\x01c").unwrap();
    assert_eq!(
        events(&mut referee, 2),
        vec![
            GameEvent::Stop(StopCause::SetPiece {
                kind: SetPiece::FreeKick,
                ours: false
            }),
            GameEvent::Stop(StopCause::SetPiece {
                kind: SetPiece::Corner,
                ours: true
            }),
        ]
    );
    s.write_all(b"s").unwrap();
    assert_eq!(events(&mut referee, 1), vec![GameEvent::Start]);
    s.write_all(b"S").unwrap();
    assert_eq!(
        events(&mut referee, 1),
        vec![GameEvent::Stop(StopCause::Stop)]
    );
    assert_eq!(referee.poll(), None);
    let stats = referee.stats();
    assert_eq!(stats.unknown_bytes, 4, "{stats:?}");
    assert_eq!(stats.commands, 6, "{stats:?}");

    sink.publish(
        refbox::Worldstate {
            team_name: "SocRob".into(),
            intention: "keep goal".into(),
            robots: vec![refbox::RobotState {
                id: 1,
                pose: [-5.6, 0.1, 1.57],
                velocity: None,
                intention: "FollowBall".into(),
            }],
            ..Default::default()
        },
        Instant::now(),
    );
    let got = messages(&mut s, Duration::from_millis(1100));
    // 10 Hz for 1.1 s: about 11 messages (loose bounds: a loaded machine).
    assert!((6..=14).contains(&got.len()), "{} messages", got.len());
    for (_, m) in &got {
        assert_eq!(m["type"], "worldstate");
        for key in ["ageMs", "teamName", "intention"] {
            assert!(m.get(key).is_some(), "{key} missing in {m}");
        }
        for key in ["robots", "balls", "obstacles"] {
            assert!(m[key].is_array(), "{key} not an array in {m}");
        }
    }
    let last = &got.last().unwrap().1;
    assert_eq!(last["robots"][0]["id"], 1);
    assert_eq!(last["teamName"], "SocRob");
    // The data was published once, so its age grows from message to message.
    assert!(last["ageMs"].as_u64().unwrap() >= 500, "{last}");
}

#[test]
fn reconnects_after_the_refbox_drops_the_connection() {
    let (l, a) = listener();
    let (mut referee, _sink) = connect(config(&a, TeamColour::Cyan)).unwrap();
    let (mut s, _) = l.accept().unwrap();
    s.write_all(b"s").unwrap();
    assert_eq!(events(&mut referee, 1), vec![GameEvent::Start]);
    drop(s);
    let (mut s, _) = l.accept().unwrap();
    s.write_all(b"S").unwrap();
    assert_eq!(
        events(&mut referee, 1),
        vec![GameEvent::Stop(StopCause::Stop)]
    );
    let stats = referee.stats();
    assert_eq!(stats.connects, 2, "{stats:?}");
    assert_eq!(stats.disconnects, 1, "{stats:?}");
}

#[test]
fn a_refbox_that_is_not_up_yet_is_retried_at_a_bounded_rate() {
    // A port nothing listens on (bound, then released).
    let a = {
        let (l, a) = listener();
        drop(l);
        a
    };
    let (referee, _sink) = connect(config(&a, TeamColour::Cyan)).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let failed = referee.stats().failed_connects;
    // Every 50 ms: about 10 attempts in 0.5 s, never a spin.
    assert!((3..=12).contains(&failed), "{failed} attempts");
    // Now the RefBox comes up on that port and is picked up.
    let l = TcpListener::bind(&a).unwrap();
    let (mut s, _) = l.accept().unwrap();
    s.write_all(b"N").unwrap();
    let mut referee = referee;
    assert_eq!(
        events(&mut referee, 1),
        vec![GameEvent::Stop(StopCause::DroppedBall)]
    );
}

#[test]
fn newer_json_commands_are_understood() {
    let (l, a) = listener();
    let cfg = RefboxConfig {
        team_address: Some("224.16.32.44".into()),
        ..config(&a, TeamColour::Cyan)
    };
    let (mut referee, _sink) = connect(cfg).unwrap();
    let (mut s, _) = l.accept().unwrap();
    s.write_all(b"{\"command\":\"WELCOME\",\"targetTeam\":\"\"}\0")
        .unwrap();
    s.write_all(b"{\"command\":\"PENALTY\",\"targetTeam\":\"224.16.32.44\"}\0")
        .unwrap();
    s.write_all(b"{\"command\":\"START\",\"targetTeam\":\"\"}\0")
        .unwrap();
    assert_eq!(
        events(&mut referee, 2),
        vec![
            GameEvent::Stop(StopCause::SetPiece {
                kind: SetPiece::Penalty,
                ours: true
            }),
            GameEvent::Start
        ]
    );
    assert_eq!(referee.stats().unknown_bytes, 0);
}

#[test]
fn bad_settings_are_refused() {
    for (cfg, field) in [
        (RefboxConfig::new("no-port"), "address"),
        (RefboxConfig::new("host:99999"), "address"),
        (
            RefboxConfig {
                worldstate_period_ms: 0,
                ..RefboxConfig::new("127.0.0.1:28097")
            },
            "worldstate_period_ms",
        ),
        (
            RefboxConfig {
                reconnect_period_ms: 1,
                ..RefboxConfig::new("127.0.0.1:28097")
            },
            "reconnect_period_ms",
        ),
    ] {
        let e = connect(cfg).err().unwrap().to_string();
        assert!(e.contains(field), "{e}");
    }
}

/// Polls until a STOP arrives or `within` passed; the time it took.
fn stop_within(r: &mut RefboxReferee, within: Duration) -> Option<Duration> {
    let t0 = Instant::now();
    while t0.elapsed() < within {
        match r.poll() {
            Some(GameEvent::Stop(StopCause::Stop)) => return Some(t0.elapsed()),
            Some(_) => {}
            None => std::thread::sleep(Duration::from_millis(1)),
        }
    }
    None
}

#[test]
fn a_stop_behind_garbage_reaches_the_loop() {
    let (l, a) = listener();
    let (mut referee, _sink) = connect(config(&a, TeamColour::Cyan)).unwrap();
    let (mut s, _) = l.accept().unwrap();
    // Each write its own segment (no Nagle delay on the `S`).
    s.set_nodelay(true).unwrap();
    // The case first: W, s, a stray `{`, and S 0.3 s later.
    s.write_all(b"Ws{").unwrap();
    assert_eq!(events(&mut referee, 1), vec![GameEvent::Start]);
    std::thread::sleep(Duration::from_millis(300));
    s.write_all(b"S").unwrap();
    let mut late = Vec::new();
    let mut megabyte = b"{\"x\":\"".to_vec();
    megabyte.resize(1 << 20, b'x');
    // No `S` in the garbage: each case gives one STOP.
    let cases: [&[u8]; 5] = [
        b"{",
        b"{\"command\":\"GO",
        b"\0\0{\0\x01\xff{{[",
        &megabyte,
        b"{\"a\":[{\"b\":\"}\\\"",
    ];
    late.push(stop_within(&mut referee, Duration::from_secs(2)).expect("the issue's STOP"));
    for garbage in cases {
        s.write_all(garbage).unwrap();
        s.write_all(b"S").unwrap();
        late.push(stop_within(&mut referee, Duration::from_secs(2)).expect("STOP behind garbage"));
    }
    // Half a message then silence breaks at FRAME_TIMEOUT (20 ms); allow a
    // loaded machine its scheduling.
    assert_eq!(referee.poll(), None, "one STOP each");
    assert!(
        late.iter().all(|d| *d < Duration::from_millis(500)),
        "{late:?}"
    );
    println!("STOP reached the loop after {late:?}");
    assert!(referee.stats().broken_frames >= 5, "{:?}", referee.stats());
}

#[test]
fn a_lost_link_is_known_at_once_and_a_reconnect_clears_it() {
    let (l, a) = listener();
    let (referee, _sink) = connect(config(&a, TeamColour::Cyan)).unwrap();
    assert!(referee.link_lost_for().is_some(), "not connected yet");
    let (s, _) = l.accept().unwrap();
    let until = Instant::now() + Duration::from_secs(2);
    while referee.link_lost_for().is_some() && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(referee.link_lost_for(), None, "connected");
    drop(s);
    let t0 = Instant::now();
    while referee.link_lost_for().is_none() && t0.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(1));
    }
    let noticed = t0.elapsed();
    assert!(referee.link_lost_for().is_some(), "the loss is seen");
    // The client reads every 20 ms and sees the close as an end of stream;
    // the bound leaves a loaded machine's scheduling room but stays under
    // the 1 s `ack_timeout_ms`, the other way a loss is found.
    assert!(noticed < Duration::from_millis(700), "{noticed:?}");
    let (_s, _) = l.accept().unwrap();
    let until = Instant::now() + Duration::from_secs(2);
    while referee.link_lost_for().is_some() && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(referee.link_lost_for(), None, "reconnected");
}

#[test]
fn a_flood_of_commands_keeps_the_newest_and_few_log_lines() {
    let (l, a) = listener();
    let (mut referee, _sink) = connect(config(&a, TeamColour::Cyan)).unwrap();
    let (mut s, _) = l.accept().unwrap();
    let mut flood = b"sS".repeat(5000);
    flood.push(b'S');
    s.write_all(&flood).unwrap();
    // Nobody polls while the flood arrives.
    let until = Instant::now() + Duration::from_secs(3);
    while referee.stats().commands < 10_001 && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(5));
    }
    let stats = referee.stats();
    assert_eq!(stats.commands, 10_001, "{stats:?}");
    let mut got = Vec::new();
    while let Some(e) = referee.poll() {
        got.push(e);
    }
    assert_eq!(got.len(), refbox::client::EVENT_QUEUE, "bounded");
    assert_eq!(
        got.last(),
        Some(&GameEvent::Stop(StopCause::Stop)),
        "newest kept"
    );
    assert_eq!(
        stats.dropped_events,
        10_001 - refbox::client::EVENT_QUEUE as u64
    );
    // At most LOG_LINES_PER_S lines a second were logged.
    assert!(stats.unlogged_lines >= 10_001 - 10 * 4, "{stats:?}");
}
