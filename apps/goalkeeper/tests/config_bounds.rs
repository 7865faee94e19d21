//! Every numeric setting is bounded at load (issue 21 item 3). Each number of
//! the program's default configuration — and of its optional tables
//! `start_pose` and `defender` — is set alone to NaN, ±inf, ±1e300, 0, −1 and
//! u32::MAX. Each must give an error naming it at load, or the binary plays
//! one shot and ends: never a panic, an abort, a hang (30 s) or an
//! out-of-memory (the run is limited to 4 GiB of address space). And every
//! number has a ceiling a robot could use: NaN, ±inf, ±1e300 and u32::MAX are
//! refused (seeds excepted), but for the keys [`NO_CEILING_YET`] lists, exactly.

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
const OPTIONAL: [&str; 4] = [
    "start_pose.x_m=-4.0",
    "start_pose.y_m=0.0",
    "start_pose.heading_rad=0.0",
    "defender.robot_id=2",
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
            let base = if key.starts_with("start_pose.") || key.starts_with("defender.") {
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
                let leaf = key.rsplit('.').next().unwrap_or(key);
                let table = key.rsplit_once('.').map_or("", |(t, _)| t);
                let named = e.to_string().contains(leaf)
                    || (NAMED_BY_TABLE_ONLY.contains(&key.as_str())
                        && e.to_string().contains(table));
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

/// Keys that still take NaN, an infinity, ±1e300 or u32::MAX at load: the component crates'
/// own checks (behaviour, control, field, sim, the defender, the kicker)
/// only ask for positive or finite numbers there. The list is exact: a key
/// bounded since fails the test until it is taken off (docs/robot.md).
const NO_CEILING_YET: &[&str] = &[
    "defender.camera.noise_sd_m",
    "defender.camera.noise_sd_per_m",
    "defender.camera.rate_hz",
    "keeper.arc.gamma_per_s",
    "keeper.arc.h",
    "keeper.arc.kp_mps_per_rad",
    "keeper.arc.min_turn_radius_m",
    "keeper.arc.u_max_mps",
    "keeper.body.acceleration.angular_radps2",
    "keeper.body.acceleration.linear_mps2",
    "keeper.body.length_m",
    "keeper.body.max_speed_mps",
    "keeper.body.max_turn_radps",
    "keeper.body.width_m",
    "keeper.field.border_line_width_m",
    "keeper.field.carpet_margin_m",
    "keeper.field.goal.depth_m",
    "keeper.field.goal.height_m",
    "keeper.field.inner_line_width_m",
    "keeper.field.length_m",
    "keeper.field.poles.distance_outside_m",
    "keeper.field.poles.height_m",
    "keeper.field.poles.radius_m",
    "keeper.field.poles.spacing_m",
    "keeper.field.width_m",
    "keeper.final_approach.along_window_m",
    "keeper.final_approach.path_error_m",
    "keeper.final_approach.posture.arrival_m",
    "keeper.final_approach.posture.h",
    "keeper.final_approach.posture.speed_gain_per_s",
    "keeper.final_approach.posture.turn_gain_per_s",
    "keeper.final_approach.posture.u_max_mps",
    "keeper.improvements.entry_line_max_m",
    "keeper.improvements.team_ball_max_spread_m",
    "keeper.interception.min_approach_speed_mps",
    "keeper.line.gamma_per_s",
    "keeper.line.h",
    "keeper.line.kp_per_s",
    "keeper.line.line_y_m",
    "keeper.line.target_x_limit_m",
    "keeper.line.u_max_mps",
    "keeper.posture.arrival_m",
    "keeper.posture.h",
    "keeper.posture.speed_gain_per_s",
    "keeper.posture.turn_gain_per_s",
    "keeper.posture.u_max_mps",
    "keeper.predicates.aim_margin_m",
    "keeper.predicates.away_speed_mps",
    "keeper.predicates.danger_hysteresis_m",
    "keeper.predicates.danger_zone.width_m",
    "keeper.predicates.far_m",
    "keeper.predicates.front_distance_m",
    "keeper.predicates.front_half_angle_rad",
    "keeper.predicates.front_hysteresis_m",
    "keeper.predicates.go_localize",
    "keeper.predicates.still_speed_mps",
    "keeper.predicates.still_turn_radps",
    "keeper.predicates.towards_speed_mps",
    "keeper.predicates.velocity_sigmas",
    "keeper.radius.r_max_m",
    "keeper.radius.rzone_depth_m",
    "keeper.switch_delay_cycles",
    "keeper.tasks.block_distance_m",
    "keeper.tasks.block_reach_m",
    "keeper.tasks.coverage_max_radius_m",
    "keeper.tasks.coverage_min_ball_gap_m",
    "keeper.tasks.coverage_min_depth_m",
    "keeper.tasks.front_view_half_angle_rad",
    "keeper.tasks.front_view_m",
    "keeper.tasks.go2area_y_m",
    "keeper.tasks.intercept_speed_mps",
    "keeper.tasks.kick_clearance_rad",
    "keeper.tasks.kick_direction_tolerance_rad",
    "keeper.tasks.kick_facing_tolerance_rad",
    "keeper.tasks.kick_max_angle_rad",
    "keeper.tasks.kick_opponent_range_m",
    "keeper.tasks.kick_orbit_speed_mps",
    "keeper.tasks.kick_turn_gain_per_s",
    "keeper.tasks.localize_field_margin_m",
    "keeper.tasks.return_speed_mps",
    "keeper.tasks.safe_spot_y_m",
    "keeper.tracker.kalman.confirm_gate_chi2",
    "keeper.tracker.kalman.fast_pair_speed_mps",
    "keeper.tracker.kalman.gate_chi2",
    "keeper.tracker.kalman.kick_gate_chi2",
    "keeper.tracker.kalman.max_ball_speed_mps",
    "keeper.tracker.kalman.max_innovation_m",
    "keeper.tracker.kalman.measurement_std_m",
    "keeper.tracker.kalman.process_noise_m2ps3",
    "keeper.tracker.kalman.rolling_friction_mps2",
    "keeper.tracker.kalman.still_speed_mps",
    "keeper.tracker.report.threshold_m",
    "kicker.blind_sector.bearing_rad",
    "kicker.line",
    "mouse.mount_rad",
    "sim.camera.noise_sd_m",
    "sim.camera.noise_sd_per_m",
    "sim.dynamics.acceleration.angular_radps2",
    "sim.dynamics.acceleration.linear_mps2",
    "sim.dynamics.drive.track_width_m",
    "sim.dynamics.drive.wheel_radius_m",
    "sim.dynamics.max_wheel_mps",
    "sim.dynamics.motor_lag_s",
    "sim.friction_mps2",
    "sim.localization.heading_sd_rad",
    "sim.localization.position_sd_m",
    "sim.sonar_max_range_m",
    "sim.sonar_ring_radius_m",
];

/// Keys whose refusal names their table only (`sim.camera = : camera: noise
/// must be finite and ≥ 0`): the simulator's camera check says "noise" for
/// both noise settings. Exact, as [`NO_CEILING_YET`].
const NAMED_BY_TABLE_ONLY: &[&str] = &[
    "defender.camera.noise_sd_m",
    "defender.camera.noise_sd_per_m",
    "sim.camera.noise_sd_m",
    "sim.camera.noise_sd_per_m",
];

/// Keys whose whole range is meaningful.
fn any_value_is_meaningful(key: &str) -> bool {
    key.ends_with("seed")
}

#[test]
fn every_number_has_a_ceiling() {
    let mut unbounded = std::collections::BTreeSet::new();
    for (base, key) in numbers() {
        if any_value_is_meaningful(&key) {
            continue;
        }
        for value in ["nan", "inf", "-inf", "1e300", "-1e300", "4294967295"] {
            let mut sets = base.clone();
            sets.push(format!("{key}={value}"));
            if Config::load(None, &sets).is_ok() {
                unbounded.insert(key.clone());
            }
        }
    }
    let listed: std::collections::BTreeSet<String> =
        NO_CEILING_YET.iter().map(|s| (*s).to_string()).collect();
    let new: Vec<&String> = unbounded.difference(&listed).collect();
    let fixed: Vec<&String> = listed.difference(&unbounded).collect();
    assert!(
        new.is_empty() && fixed.is_empty(),
        "{} keys without a ceiling not listed: {new:#?}\n{} listed keys bounded now: {fixed:#?}",
        new.len(),
        fixed.len()
    );
}
