//! Robots and attackers as separate processes on 127.0.0.1 (the `teampeer`
//! binary). No timing is asserted except what the staleness rule itself
//! guarantees; latency and loss are printed by `teampeer bench`.
#![cfg(feature = "zenoh")]

use std::collections::BTreeMap;
use std::process::{Child, Command};

use testsupport::{free_port, spawn_captured, wait_success};

const KEY: &str = "a test key for the process tests only";
const STALE_MS: f64 = 500.0;

fn ep(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// `teampeer CMD --listen own --connect others… extra…` with the key in `key`.
fn peer(cmd: &str, own: u16, others: &[u16], key: &str, extra: &[&str]) -> Child {
    let mut c = Command::new(env!("CARGO_BIN_EXE_teampeer"));
    c.arg(cmd).args(["--listen", &ep(own)]);
    for o in others {
        c.args(["--connect", &ep(*o)]);
    }
    c.args(extra).env("SOCROB_TEAM_KEY", key);
    spawn_captured(&mut c)
}

/// The output lines as `kind → [fields]`, e.g. `heard` → `[{robot: 2, …}]`.
fn finish(c: Child) -> BTreeMap<String, Vec<BTreeMap<String, String>>> {
    let out = wait_success(c);
    let mut m: BTreeMap<String, Vec<BTreeMap<String, String>>> = BTreeMap::new();
    for line in out.lines() {
        let mut words = line.split_whitespace();
        let Some(kind) = words.next() else { continue };
        let fields = words
            .filter_map(|w| w.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        m.entry(kind.into()).or_default().push(fields);
    }
    m
}

fn num(fields: &BTreeMap<String, String>, k: &str) -> f64 {
    fields[k].parse().unwrap()
}

fn heard(
    out: &BTreeMap<String, Vec<BTreeMap<String, String>>>,
    robot: u8,
) -> Option<&BTreeMap<String, String>> {
    out.get("heard")?
        .iter()
        .find(|f| f["robot"] == robot.to_string())
}

#[test]
fn two_robots_exchange_entries_and_a_vanished_one_goes_stale() {
    let (p1, p2) = (free_port(), free_port());
    let a = peer("run", p1, &[p2], KEY, &["--id", "1", "--seconds", "4"]);
    let b = peer("run", p2, &[p1], KEY, &["--id", "2", "--seconds", "2"]);
    let (a, b) = (finish(a), finish(b));
    let sent_by_b = num(&b["sent"][0], "count");
    let from_b = heard(&a, 2).expect("robot 1 heard robot 2");
    // Delivered: most of what robot 2 sent after the link came up (how many
    // exactly is a measurement, not a test: `teampeer bench`).
    assert!(num(from_b, "accepted") >= 15.0, "{from_b:?}");
    assert!(num(from_b, "accepted") <= sent_by_b);
    assert!(heard(&b, 1).is_some_and(|f| num(f, "accepted") >= 15.0));
    // Robot 2 stopped at 2 s; robot 1 ran on to 4 s: it dropped robot 2 once
    // its last entry was stale_ms old, and not before half of that.
    assert_eq!(from_b["fresh_at_end"], "0");
    let after = num(from_b, "fresh_after_last_receipt_ms");
    assert!((STALE_MS / 2.0..=STALE_MS).contains(&after), "{after} ms");
    // Nothing else was on the network: nothing rejected.
    let c = &a["counters"][0];
    assert_eq!(num(c, "accepted"), num(from_b, "accepted"));
    for k in [
        "forged",
        "replayed",
        "out_of_order",
        "stale",
        "future",
        "oversized",
        "undecodable",
    ] {
        assert_eq!(c[k], "0", "{k}: {c:?}");
    }
}

#[test]
fn a_wrong_key_a_replayer_and_garbage_are_counted_and_ignored() {
    let [p1, p2, p3, p4, p5] = [(); 5].map(|()| free_port());
    let a = peer(
        "run",
        p1,
        &[p2, p3, p4, p5],
        KEY,
        &["--id", "1", "--seconds", "4"],
    );
    let b = peer(
        "run",
        p2,
        &[p1, p3, p4, p5],
        KEY,
        &["--id", "2", "--seconds", "4"],
    );
    // Robot 3 with another team's key, and one posing as robot 2.
    let wrong = "the key of a team that is not ours";
    let c = peer(
        "run",
        p3,
        &[p1, p2],
        wrong,
        &["--id", "3", "--seconds", "3.5"],
    );
    let c2 = peer(
        "run",
        p5,
        &[p1, p2],
        wrong,
        &["--id", "2", "--seconds", "3.5"],
    );
    let r = peer(
        "replay",
        p4,
        &[p1, p2],
        "",
        &["--seconds", "3.5", "--delay-ms", "150"],
    );
    let (a, b, c, c2, r) = (finish(a), finish(b), finish(c), finish(c2), finish(r));
    let sent_by_b = num(&b["sent"][0], "count");
    assert!(
        num(&r["replayed"][0], "count") > 0.0,
        "the replayer heard nothing"
    );
    let counters = &a["counters"][0];
    // Only robot 2 was heard, at most once per message it sent.
    let from_b = heard(&a, 2).expect("robot 1 heard robot 2");
    assert!(heard(&a, 3).is_none());
    assert!(num(from_b, "accepted") >= 15.0 && num(from_b, "accepted") <= sent_by_b);
    assert_eq!(num(counters, "accepted"), num(from_b, "accepted"));
    // The outsiders' messages arrived and were refused as forged.
    assert!(num(counters, "forged") >= 15.0, "{counters:?}");
    // Every replayed copy arrived later than the original: a replay, never accepted.
    assert!(num(counters, "replayed") >= 15.0, "{counters:?}");
    // The outsiders share a key, so they hear each other; robot 1 they refuse.
    for o in [&c, &c2] {
        assert!(heard(o, 1).is_none());
        assert!(num(&o["counters"][0], "forged") >= 15.0);
    }
}

#[test]
fn garbage_and_oversized_messages_are_counted() {
    let (p1, p2) = (free_port(), free_port());
    let a = peer("run", p1, &[p2], KEY, &["--id", "1", "--seconds", "3"]);
    let i = peer("inject", p2, &[p1], "", &["--seconds", "2.5"]);
    let (a, i) = (finish(a), finish(i));
    assert!(num(&i["injected"][0], "count") > 0.0);
    let c = &a["counters"][0];
    assert!(num(c, "undecodable") >= 3.0, "{c:?}");
    assert!(num(c, "oversized") >= 1.0, "{c:?}");
    assert_eq!(c["accepted"], "0");
    assert!(!a.contains_key("heard"));
}
