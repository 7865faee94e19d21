//! Shared helpers of the goalkeeper's end-to-end tests.
#![allow(dead_code)]

use std::sync::atomic::AtomicBool;

use blackboard::InProcess;
use goalkeeper::backend;
use goalkeeper::config::Config;
use goalkeeper::cycle::CycleCore;
use goalkeeper::record::Recorder;
use goalkeeper::run::{self, Devices, RunStats};
use simrobot::{Script, SimRobot};

/// Configuration from `key=value` overrides of the defaults.
pub fn config(sets: &[&str]) -> Config {
    let sets: Vec<String> = sets.iter().map(|s| (*s).to_string()).collect();
    Config::load(None, &sets).unwrap()
}

/// The simulated robot, its devices and a core for `c`.
pub fn sim(c: &Config, script: Script) -> (SimRobot, Devices, CycleCore) {
    let (robot, devices) = backend::simulated(c, script).unwrap();
    let core = backend::core(c, c.robot.sim.dynamics.drive.track_width_m).unwrap();
    (robot, devices, core)
}

/// Runs the loop to its end.
pub fn run(
    c: &Config,
    dev: &mut Devices,
    core: &mut CycleCore,
    rec: Option<&mut Recorder>,
) -> RunStats {
    let mut board = InProcess::alone(1);
    let stop = AtomicBool::new(false);
    run::run(
        dev,
        core,
        &backend::loop_config(c),
        rec,
        &mut board,
        &stop,
        &mut |_| {},
    )
    .unwrap()
}
