//! The binary itself: a short game, a bad configuration, record and replay,
//! telemetry to a viewer.

use std::process::Command;

fn goalkeeper() -> Command {
    Command::new(env!("CARGO_BIN_EXE_goalkeeper"))
}

#[test]
fn a_short_game_prints_a_line_per_shot_and_the_save_rate() {
    let out = goalkeeper().args(["--shots", "12"]).output().unwrap();
    testsupport::assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("shot ")).count(),
        12,
        "{text}"
    );
    assert!(
        text.contains("12 shots:") && text.contains("save rate"),
        "{text}"
    );
}

/// The README's first command: the report's 625 grid shots on the simulated
/// robot. docs/robot.md quotes `625 shots: 614 saves, 4 goals, 0 wide, 7
/// stopped: save rate 99.4 %`; the test holds the save rate (saves over saves
/// and goals) at 99 % or more — two more goals than measured.
#[test]
fn the_default_game_saves_at_least_ninety_nine_percent() {
    let out = goalkeeper().output().unwrap();
    testsupport::assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let summary = text
        .lines()
        .find(|l| l.starts_with("625 shots:"))
        .unwrap_or_else(|| panic!("no summary line in {text}"));
    let words: Vec<&str> = summary.split_whitespace().collect();
    let count = |what: &str| -> u32 {
        words
            .windows(2)
            .find(|w| w[1].trim_end_matches(',') == what)
            .and_then(|w| w[0].parse().ok())
            .unwrap_or_else(|| panic!("no {what} in {summary:?}"))
    };
    let (saves, goals) = (count("saves"), count("goals"));
    let rate = f64::from(saves) / f64::from(saves + goals);
    assert!(rate >= 0.99, "{summary}: save rate {rate}");
    assert_eq!(
        text.lines().filter(|l| l.starts_with("shot ")).count(),
        625,
        "a line per shot"
    );
}

#[test]
fn a_bad_value_stops_start_up_naming_it() {
    for (args, name) in [
        (vec!["--set", "watchdog_ms=5"], "watchdog_ms"),
        (vec!["--set", "sim.camera.rate_hz=-3"], "sim.camera.rate_hz"),
        (vec!["--set", "sim.camra.rate_hz=10"], "camra"),
        (vec!["--set", "keeper.arc.radius_m=-1"], "radius_m"),
    ] {
        let out = goalkeeper().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name), "{args:?}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, "watchdog_ms = 200\nbackend = \"warp\"\n").unwrap();
    let out = goalkeeper().arg("--config").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("warp"));
}

#[test]
fn a_recorded_run_replays_bit_for_bit_through_the_binary() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("game.gkrec");
    let out = goalkeeper()
        .args(["--shots", "8", "--record"])
        .arg(&file)
        .output()
        .unwrap();
    testsupport::assert_success(&out);
    let out = goalkeeper().arg("replay").arg(&file).output().unwrap();
    testsupport::assert_success(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("bit-for-bit equal"));
    std::fs::write(&file, b"garbage").unwrap();
    let out = goalkeeper().arg("replay").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn view_sends_the_games_telemetry_as_datagrams_with_the_score() {
    let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    let addr = rx.local_addr().unwrap().to_string();
    let out = goalkeeper()
        .args(["--shots", "5", "--view", &addr])
        .output()
        .unwrap();
    testsupport::assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("telemetry: ") && text.contains(" sent"),
        "{text}"
    );
    // The last datagram is the game's last cycle, with every shot scored.
    let mut buf = vec![0u8; telemetry::MAX_VIEW_BYTES];
    let n = rx.recv(&mut buf).unwrap();
    let mut f = telemetry::CycleView::from_bytes(&buf[..n]).unwrap();
    rx.set_nonblocking(true).unwrap();
    while let Ok(n) = rx.recv(&mut buf) {
        f = telemetry::CycleView::from_bytes(&buf[..n]).unwrap();
    }
    assert_eq!(f.robot, 1);
    let s = f.score.expect("a simulated game is scored");
    assert_eq!(s.saves + s.goals + s.wide + s.stopped, 5, "{s:?}");
    assert!(f.referee.is_some_and(|r| r.restarts == 5));
}

#[test]
fn logs_to_a_pipe_are_plain_text_or_json_lines() {
    let run = |extra: &[&str]| {
        let out = goalkeeper()
            .args(["--shots", "2", "--log", "info"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{extra:?}");
        String::from_utf8(out.stderr).unwrap()
    };
    // stderr is a pipe here, not a terminal: no colour codes.
    let text = run(&[]);
    assert!(text.contains("control loop ended"), "{text}");
    assert!(!text.contains('\u{1b}'), "escape codes in {text:?}");
    let json = run(&["--log-format", "json"]);
    let lines: Vec<&str> = json.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(!lines.is_empty());
    for l in &lines {
        let v: serde_json::Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"));
        assert!(v["level"].is_string() && v["fields"].is_object(), "{l}");
    }
    assert!(
        lines.iter().any(|l| l.contains("control loop ended")),
        "{json}"
    );
    // A filter that does not parse, or an unknown format, is named.
    for (args, name) in [
        (vec!["--log", "info,=x=y"], "--log"),
        (vec!["--log-format", "xml"], "xml"),
    ] {
        let out = goalkeeper().args(&args).output().unwrap();
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name), "{args:?}: {err}");
    }
}
