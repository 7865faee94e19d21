//! The goalkeeper binary on the team network (feature `team-zenoh`): two
//! processes on 127.0.0.1, explicit endpoints, multicast scouting off.
//!
//! Robot 1 plays occluded shots at wall-clock pace with the simulated
//! defender (robot 2) on a zenoh session of its own, connected over TCP to
//! the keeper's listen endpoint; robot 3, a second goalkeeper process with
//! another key, connects to the same endpoint. No timing is asserted.
#![cfg(feature = "team-zenoh")]

use std::collections::BTreeMap;
use std::process::{Child, Command};

use messages::BallSource;
use runtime::recording::{Recording, replay};
use testsupport::{free_port, spawn_captured, wait_success};

/// A goalkeeper on the team network with `key`, at wall-clock pace, stdout
/// and stderr captured.
fn keeper(key: &str, sets: &[String], extra: &[&str]) -> Child {
    let mut c = Command::new(env!("CARGO_BIN_EXE_goalkeeper"));
    c.arg("--real-time")
        .args(["--set", "team.transport=\"zenoh\""])
        .args(["--log", "info"]);
    for s in sets {
        c.args(["--set", s]);
    }
    c.args(extra).env("SOCROB_TEAM_KEY", key);
    spawn_captured(&mut c)
}

/// The `team network: accepted=… forged=…` line as numbers.
fn network(out: &str) -> BTreeMap<String, u64> {
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("team network: "))
        .unwrap_or_else(|| panic!("no team network line in\n{out}"));
    line.split_whitespace()
        .filter_map(|w| w.split_once('='))
        .map(|(k, v)| (k.to_string(), v.parse().unwrap()))
        .collect()
}

/// `N cycles on a teammate's ball` from the report line.
fn team_ball_cycles(out: &str) -> u64 {
    let (before, _) = out
        .split_once(" cycles on a teammate's ball")
        .unwrap_or_else(|| panic!("no team-ball count in\n{out}"));
    before.rsplit(' ').next().unwrap().parse().unwrap()
}

#[test]
fn the_keeper_plays_on_the_defenders_ball_over_zenoh_and_ignores_a_wrong_key() {
    let endpoint = format!("[\"tcp/127.0.0.1:{}\"]", free_port());
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("keeper.gkrec");
    // Five 3 m/s shots from (0, 5) m (about 9 s): in-process, the keeper
    // plays 78 of their 281 cycles on the defender's ball.
    let keeper_sets = [
        format!("team.listen={endpoint}"),
        "defender.robot_id=2".into(),
        "sim.occluder.fraction=0.3".into(),
        "shots.grid.start_y_m=[5.0]".into(),
        "shots.grid.start_x_m=[0.0]".into(),
        "shots.grid.speeds_mps=[3.0]".into(),
    ];
    let outsider_sets = [
        "robot_id=3".into(),
        format!("team.connect={endpoint}"),
        "team.listen=[]".into(),
    ];
    let k = keeper(
        "the team's key for this test only",
        &keeper_sets,
        &["--record", file.to_str().unwrap()],
    );
    let o = keeper(
        "somebody else's key, not the team's",
        &outsider_sets,
        &["--shots", "3"],
    );
    let (k, o) = (wait_success(k), wait_success(o));

    // The keeper heard its defender and refused the outsider.
    let net = network(&k);
    assert!(net["accepted"] > 0, "{k}");
    assert!(net["forged"] > 0, "{k}");
    assert!(team_ball_cycles(&k) > 0, "{k}");
    let rec = Recording::read(&file).unwrap();
    let sources: Vec<BallSource> = rec
        .cycles
        .iter()
        .map(|c| c.output.trace.ball_source)
        .collect();
    assert!(sources.contains(&BallSource::Team { robot: 2 }), "{k}");
    assert!(sources.contains(&BallSource::Own));
    let mates: Vec<u8> = rec
        .cycles
        .iter()
        .flat_map(|c| c.sensed.team_balls.iter().map(|b| b.robot))
        .collect();
    assert!(
        mates.iter().all(|&r| r == 2),
        "only the defender's balls reach the keeper"
    );
    // What came over the network is in the recording: it replays bit for bit.
    assert!(replay(&rec).unwrap().is_none());

    // The outsider heard the keeper and its defender, and took none of it.
    let net = network(&o);
    assert_eq!(net["accepted"], 0, "{o}");
    assert!(net["forged"] > 0, "{o}");
    assert_eq!(team_ball_cycles(&o), 0, "{o}");
}

#[test]
fn a_defender_over_zenoh_needs_real_time_pace_and_a_listen_endpoint() {
    let run = |sets: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_goalkeeper"));
        c.args([
            "--shots",
            "1",
            "--set",
            "team.transport=\"zenoh\"",
            "--set",
            "defender.robot_id=2",
        ]);
        for s in sets {
            c.args(["--set", s]);
        }
        let o = c
            .env("SOCROB_TEAM_KEY", "the team's key for this test only")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{sets:?}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let port = free_port();
    let listen = format!("team.listen=[\"tcp/127.0.0.1:{port}\"]");
    assert!(run(&[&listen]).contains("real_time"));
    let err = run(&[
        "sim.pace=\"real_time\"",
        "team.listen=[\"tcp/127.0.0.1:0\"]",
    ]);
    assert!(err.contains("listen"), "{err}");
}
