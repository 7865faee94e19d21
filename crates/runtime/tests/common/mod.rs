//! Shared helpers of the goalkeeper's end-to-end tests.
#![allow(dead_code)]

use std::time::Duration;

use field::{Point2, Pose2, Robot, World};
use messages::VisionMode;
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

/// The ball in the first frame `c`'s simulated robot delivers in `mode`, its
/// keeper standing at `keeper` with the ball lying still at `ball` (robot frame).
pub fn first_ball_seen(
    c: &Config,
    keeper: Pose2<World>,
    ball: Point2<Robot>,
    mode: VisionMode,
) -> Option<Point2<Robot>> {
    let script = Script::PlacedBall {
        ball: keeper.robot_to_frame().point(ball),
        keeper,
    };
    let (sim, mut dev, _) = sim(c, script);
    let mut referee = sim.referee();
    while perception::Referee::poll(&mut referee).is_some() {}
    dev.vision
        .next_frame(mode, Duration::from_millis(500))
        .ok()
        .and_then(|f| f.ball)
        .map(|b| b.position)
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
