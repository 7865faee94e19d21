//! Shared helpers of the goalkeeper's end-to-end tests.
#![allow(dead_code)]

use runtime::backend;
use runtime::config::Config;
use runtime::cycle::CycleCore;
use runtime::recording::Recorder;
use runtime::run::{self, Devices, RunStats};
use simrobot::{Script, SimRobot};

/// Configuration from `key=value` overrides of the defaults.
pub fn config(sets: &[&str]) -> Config {
    let sets: Vec<String> = sets.iter().map(|s| (*s).to_string()).collect();
    Config::load(None, &sets).unwrap()
}

/// The simulated robot, its devices and a core for `c`.
pub fn sim(c: &Config, script: Script) -> (SimRobot, Devices, CycleCore) {
    backend::simulated_game(c, script).unwrap()
}

/// Runs the loop to its end.
pub fn run(
    c: &Config,
    dev: &mut Devices,
    core: &mut CycleCore,
    rec: Option<&mut Recorder>,
) -> RunStats {
    run::run_alone(dev, core, &backend::loop_config(c), rec).unwrap()
}
