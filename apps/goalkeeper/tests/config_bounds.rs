//! Every numeric setting is bounded at load (issue 21 item 3). Each number of
//! the program's default configuration — and of its optional tables
//! `start_pose`, `defender`, `sim.camera.blind_sector` and `sim.camera.front` — is set alone to NaN, ±inf, ±1e300, 0, −1 and
//! u32::MAX. Each must give an error naming it at load, or the binary plays
//! one shot and ends: never a panic, an abort, a hang (30 s) or an
//! out-of-memory (the run is limited to 4 GiB of address space). A refusal
//! names the full dotted key (`keeper.arc.h`, not `h`). And every number has
//! a ceiling a robot could use: NaN, ±inf, ±1e300 and u32::MAX are refused
//! (seeds excepted), each by a message stating the range allowed.

use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use runtime::config::Config;

/// The values tried on every number.
const BAD: [&str; 8] = [
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "0",
    "-1",
    "4294967295",
];
/// The optional tables, present (their other keys at their defaults).
const OPTIONAL: [&str; 6] = [
    "start_pose.x_m=-4.0",
    "start_pose.y_m=0.0",
    "start_pose.heading_rad=0.0",
    "defender.robot_id=2",
    "sim.camera.blind_sector.range_m=0.7",
    "sim.camera.front.centroid_sd_px=1.0",
];
/// The keys of the optional tables.
const OPTIONAL_TABLES: [&str; 4] = [
    "start_pose.",
    "defender.",
    "sim.camera.blind_sector.",
    "sim.camera.front.",
];
/// A run that has not ended by then hangs.
const HANG: Duration = Duration::from_secs(30);

/// The settings to try: (base overrides, key).
fn numbers() -> Vec<(Vec<String>, String)> {
    let optional: Vec<String> = OPTIONAL.iter().map(|s| (*s).to_string()).collect();
    let with_optional = Config::load(None, &optional).unwrap();
    with_optional
        .settings()
        .unwrap()
        .into_iter()
        .filter(|(_, v)| matches!(v, toml::Value::Integer(_) | toml::Value::Float(_)))
        .map(|(key, _)| {
            let base = if OPTIONAL_TABLES.iter().any(|t| key.starts_with(t)) {
                optional.clone()
            } else {
                Vec::new()
            };
            (base, key)
        })
        .collect()
}

/// Plays one shot with `sets`; Err says what went wrong.
fn one_shot(sets: &[String]) -> Result<(), String> {
    let mut cmd = Command::new("sh");
    // 4 GiB of address space: an allocation the size of a bad count fails
    // (an abort, caught below) instead of taking the machine's memory.
    cmd.args(["-c", "ulimit -v 4194304; exec \"$0\" \"$@\""])
        .arg(env!("CARGO_BIN_EXE_goalkeeper"))
        .args(["--shots", "1"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        if started.elapsed() > HANG {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("still running after {HANG:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut err);
    }
    match status.code() {
        Some(0) => Ok(()),
        // The run refused something by name (a device, a shot set).
        Some(1) if err.contains("goalkeeper: ") && !err.contains("panicked") => Ok(()),
        _ => Err(format!("{status}: {}", err.lines().last().unwrap_or(""))),
    }
}

#[test]
fn every_number_bad_alone_is_a_named_error_or_a_shot_that_ends() {
    let cases: Vec<(Vec<String>, String, &str)> = numbers()
        .into_iter()
        .flat_map(|(base, key)| BAD.map(|v| (base.clone(), key.clone(), v)))
        .collect();
    assert!(cases.len() > 8 * 150, "only {} cases", cases.len());
    // Refused at load, in this process: the message must name the key.
    let mut runs = Vec::new();
    let mut failures = Vec::new();
    for (base, key, value) in &cases {
        let mut sets = base.clone();
        sets.push(format!("{key}={value}"));
        match Config::load(None, &sets) {
            Ok(_) => runs.push(sets),
            Err(e) => {
                let named = e.to_string().contains(key.as_str());
                if !named {
                    failures.push(format!("{key}={value}: the error does not name it: {e}"));
                }
            }
        }
    }
    // Accepted: the binary plays one shot, two at a time.
    let queue = Mutex::new(runs.iter());
    let run_failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                while let Some(sets) = queue.lock().unwrap().next() {
                    if let Err(e) = one_shot(sets) {
                        run_failures
                            .lock()
                            .unwrap()
                            .push(format!("{}: {e}", sets.join(" ")));
                    }
                }
            });
        }
    });
    failures.extend(run_failures.into_inner().unwrap());
    eprintln!(
        "{} cases: {} refused at load, {} run",
        cases.len(),
        cases.len() - runs.len(),
        runs.len()
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Keys whose whole range is meaningful.
fn any_value_is_meaningful(key: &str) -> bool {
    key.ends_with("seed")
}

#[test]
fn every_number_has_a_ceiling_and_its_refusal_states_the_range() {
    let mut unbounded = std::collections::BTreeSet::new();
    let mut rangeless = Vec::new();
    for (base, key) in numbers() {
        if any_value_is_meaningful(&key) {
            continue;
        }
        for value in ["nan", "inf", "-inf", "1e300", "-1e300", "4294967295"] {
            let mut sets = base.clone();
            sets.push(format!("{key}={value}"));
            match Config::load(None, &sets) {
                Ok(_) => {
                    unbounded.insert(key.clone());
                }
                Err(e) if !states_a_range(&e.to_string()) => {
                    rangeless.push(format!("{key}={value}: {e}"));
                }
                Err(_) => {}
            }
        }
    }
    assert!(
        unbounded.is_empty() && rangeless.is_empty(),
        "{} keys without a ceiling: {unbounded:#?}\n{} refusals without a range: {rangeless:#?}",
        unbounded.len(),
        rangeless.len()
    );
}

/// True when `message` states an interval (`[0, 10]`, `(0, 100]`,
/// `1..=10000`): a value out of every meaningful range must be told the
/// range. A number of the wrong type for an integer setting (NaN for a count)
/// is told the type instead (`expected u64`).
fn states_a_range(message: &str) -> bool {
    if ["u8", "u16", "u32", "u64", "usize"]
        .iter()
        .any(|t| message.contains(&format!("expected {t}\n")))
    {
        return true;
    }
    let interval = |open: char, close: char| {
        message.split(open).skip(1).any(|rest| {
            rest.split_once(close).is_some_and(|(inside, _)| {
                inside.split(',').count() == 2 && inside.split(',').all(|n| !n.trim().is_empty())
            })
        })
    };
    interval('[', ']')
        || interval('(', ']')
        || interval('[', ')')
        || interval('(', ')')
        || message.contains("..=")
}
