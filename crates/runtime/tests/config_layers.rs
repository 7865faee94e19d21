//! `--set` of one key changes that key only: every leaf of the program's
//! default configuration, set alone (to its own value, then to a nearby one),
//! leaves every other leaf at the program's default (issue 21 item 3: a key
//! used to reset the rest of its table to the struct's own defaults).

use runtime::config::Config;

/// Every leaf of the configuration.
fn leaves(config: &Config) -> Vec<(String, toml::Value)> {
    config.settings().unwrap()
}

fn load(assignment: &str) -> Result<Config, runtime::config::ConfigError> {
    Config::load(None, &[assignment.to_string()])
}

/// The value next to `v` (same type), if it has one.
fn nearby(v: &toml::Value) -> Option<toml::Value> {
    match v {
        toml::Value::Integer(i) => Some(toml::Value::Integer(i + 1)),
        toml::Value::Float(f) if *f == 0.0 => Some(toml::Value::Float(0.01)),
        toml::Value::Float(f) => Some(toml::Value::Float(f * 1.01)),
        toml::Value::Boolean(b) => Some(toml::Value::Boolean(!b)),
        _ => None,
    }
}

#[test]
fn a_key_set_to_its_default_changes_nothing() {
    let defaults = Config::load(None, &[]).unwrap();
    let all = leaves(&defaults);
    assert!(all.len() > 150, "only {} leaves", all.len());
    for (key, value) in &all {
        let c = load(&format!("{key}={value}"))
            .unwrap_or_else(|e| panic!("--set {key}={value} (its default) refused: {e}"));
        assert_eq!(
            c, defaults,
            "--set {key}={value} (its default) moved another key"
        );
    }
}

#[test]
fn a_key_set_alone_changes_that_key_only() {
    let defaults = Config::load(None, &[]).unwrap();
    let base = leaves(&defaults);
    let mut changed = 0;
    let mut tried = 0;
    for (key, value) in &base {
        let Some(new) = nearby(value) else { continue };
        tried += 1;
        // Refusals (a bound, an ordered pair) are fine here; the bounds test
        // checks them. An accepted value must move its key and no other.
        let Ok(c) = load(&format!("{key}={new}")) else {
            continue;
        };
        changed += 1;
        let after = leaves(&c);
        let moved: Vec<&str> = base
            .iter()
            .zip(&after)
            .filter(|(a, b)| a != b)
            .map(|(a, _)| a.0.as_str())
            .collect();
        assert_eq!(
            after.len(),
            base.len(),
            "--set {key}={new} added or removed keys"
        );
        assert_eq!(moved, [key.as_str()], "--set {key}={new}");
    }
    // Nearly every number and flag has a valid neighbour.
    assert!(
        changed * 10 >= tried * 8,
        "{changed} of {tried} keys changed"
    );
}

/// The two cases of the issue, spelled out.
#[test]
fn camera_jitter_and_random_shots_keep_their_table() {
    let defaults = Config::load(None, &[]).unwrap();
    let c = load("sim.camera.latency_jitter_s=0.1").unwrap();
    assert_eq!(
        c.robot.sim.camera.rate_hz,
        defaults.robot.sim.camera.rate_hz
    );
    assert_eq!(c.robot.sim.camera.latency_jitter_s, 0.1);
    let c = load("shots.set=\"random\"").unwrap();
    assert_eq!(c.robot.shots.count, defaults.robot.shots.count);
    assert_eq!(c.robot.shots.seed, defaults.robot.shots.seed);
    assert!(c.robot.shots.count > 0);
    assert!(!c.robot.shots.shots().unwrap().is_empty());
}
