//! Building a backend's devices and the matching cycle core.

use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use experiment::ExperimentConfig;
use hardware::{Clock, Kicker, MonotonicClock};
use scout::ScoutLink;
use simrobot::{Arena, Script, SimRobot};

use crate::blind::Blind;
use crate::camera;
use crate::config::{CameraSpec, Config, SimVisionKind};
use crate::kicker::KickerBackend;
use crate::refbox_board::RefboxBoard;
use crate::run::{Devices, LoopConfig};
use crate::threaded_base::ThreadedBase;
use blackboard::Blackboard;
use cycle::{CoreConfig, CycleCore};
use omnirender::CameraModel;
use omnivision::ColourThresholds;
use perception::{Referee, Vision};
use pinhole::Pinhole;
use refbox::WorldstateSink;

/// The loop settings of a configuration.
#[must_use]
pub fn loop_config(c: &Config) -> LoopConfig {
    LoopConfig {
        watchdog: Duration::from_millis(c.robot.watchdog_ms),
        frame_timeout: Duration::from_millis(c.robot.frame_timeout_ms),
        kick: c.robot.kicker.pulse(),
        max_cycles: c.robot.max_cycles,
        max_time: c.robot.max_time_s.map(Duration::from_secs_f64),
        start_pose: c.robot.start_pose.map(|p| p.pose()),
        referee_loss: c.robot.referee.policy(),
    }
}

/// A core for `c` on a base with `track_width_m`.
///
/// # Errors
/// A bad keeper configuration.
pub fn core(c: &Config, track_width_m: f64) -> Result<CycleCore> {
    CycleCore::new(
        c.keeper,
        CoreConfig {
            pose_source: c.robot.pose_source,
            pose_history: c.robot.pose_history,
            pose_rates: c.robot.pose_rates,
            track_width_m,
        },
    )
    .context("keeper configuration")
}

/// The simulated world for `c`'s keeper: its field, its footprint and its start
/// on the arc, derived as an experiment derives them.
#[must_use]
pub fn arena(c: &Config) -> Arena {
    Arena {
        field: c.keeper.field,
        footprint: experiment::scout_footprint(&c.keeper),
        start: experiment::arc_start(&c.keeper),
    }
}

/// The experiment that plays the simulated game of `c` shot by shot: the same
/// physics, camera, seeds, odometry slip, stand-in localization and pose
/// source (the occluder and a defender it does not model). Over the same shots
/// it gives the game's bits (`tests/game_vs_experiment.rs`).
#[must_use]
pub fn experiment_config(c: &Config) -> ExperimentConfig {
    let s = &c.robot.sim;
    ExperimentConfig {
        dynamics: s.dynamics,
        camera: s.camera,
        friction_mps2: s.friction_mps2,
        dt_s: s.dt_s,
        seed: s.seed,
        pose_source: c.robot.pose_source,
        odometry_slip_sd: s.odometry_slip_sd,
        localization: s.localization,
        noise_seed: s.noise_seed,
        // The game restarts the keeper at each kick: it starts blind.
        pre_kick_s: 0.0,
        ..ExperimentConfig::scout_model(c.keeper)
    }
}

/// The simulated robot playing `script`, and its devices.
///
/// # Errors
/// A bad simulation setting.
pub fn simulated(c: &Config, script: Script) -> Result<(SimRobot, Devices)> {
    simulated_in(c, arena(c), script)
}

/// The simulated robot of `c` in `arena` (any role's: its field, footprint and
/// where each shot places it) playing `script`, and its devices.
///
/// # Errors
/// A bad simulation setting.
pub fn simulated_in(c: &Config, arena: Arena, script: Script) -> Result<(SimRobot, Devices)> {
    let robot = SimRobot::new(c.robot.sim, arena, script).context("simulated robot")?;
    let clock: Arc<dyn Clock> = robot.clock();
    let vision: Box<dyn Vision> = match c.robot.sim_vision {
        SimVisionKind::Measured => Box::new(robot.vision()),
        SimVisionKind::Rendered => {
            let calibration = CameraModel::default_2002()
                .calibration()
                .context("the simulated omni camera's calibration")?;
            let omni =
                camera::vision_over(c, robot.camera(), calibration, ColourThresholds::default())?;
            match (robot.front_camera(), c.robot.sim.camera.front) {
                (Some(front), Some(f)) => {
                    let pinhole = Pinhole::new(f.calibration).context("sim.camera.front")?;
                    crate::front::with_front(c, omni, front, pinhole)?
                }
                _ => omni,
            }
        }
    };
    let devices = Devices {
        base: Box::new(robot.base()),
        vision,
        kicker: kicker(c, Some(&robot))?,
        mouse: crate::mouse::floor_mouse(&c.robot.mouse, Some(&robot), Arc::clone(&clock))?,
        referee: Some(Box::new(robot.referee())),
        clock,
        start_gate: None,
    };
    Ok((robot, devices))
}

/// The kicker of `[kicker]` on the simulated robot `sim` (a Scout without one).
///
/// # Errors
/// A GPIO line that cannot be opened (named), or a build without `gpio`.
pub fn kicker(c: &Config, sim: Option<&SimRobot>) -> Result<Option<Box<dyn Kicker>>> {
    Ok(match (c.robot.kicker.resolved(sim.is_some()), sim) {
        (KickerBackend::Sim, Some(robot)) => Some(Box::new(robot.kicker())),
        (KickerBackend::Sim, None) => bail!("kicker.backend = \"sim\" needs the simulated robot"),
        (KickerBackend::Gpio, _) => Some(crate::kicker::gpio_kicker(&c.robot.kicker)?),
        (KickerBackend::None, _) => None,
    })
}

/// The simulated robot playing `script`, its devices and a core on its base:
/// what the program, its tests and its benches all start a simulated game from.
///
/// # Errors
/// A bad simulation or keeper setting.
pub fn simulated_game(c: &Config, script: Script) -> Result<(SimRobot, Devices, CycleCore)> {
    let (robot, devices) = simulated(c, script)?;
    let core = core(c, c.robot.sim.dynamics.drive.track_width_m)?;
    Ok((robot, devices, core))
}

/// A Scout on `c.robot.port` (its link in its own thread), with vision over
/// `c.robot.camera` (blind without one) and the referee box of `c.robot.refbox`
/// (its worldstate sink returned alongside).
///
/// # Errors
/// A bad Scout setting, or the thread cannot start. The port itself is opened
/// on first use, so a robot that is switched on later is picked up.
pub fn scout(c: &Config) -> Result<(Devices, Arc<dyn Clock>, Option<WorldstateSink>)> {
    let clock: Arc<dyn Clock> = Arc::new(MonotonicClock::new());
    let link = ScoutLink::serial(
        c.robot.port.clone(),
        c.robot.scout.clone(),
        Arc::clone(&clock),
    )
    .map_err(|e| anyhow::anyhow!("scout.{} = {}: {}", e.field, e.value, e.why))?;
    let base = ThreadedBase::spawn(
        link,
        Arc::clone(&clock),
        Duration::from_millis(c.robot.watchdog_ms),
        Duration::from_millis(c.robot.watchdog_ms),
    )
    .context("starting the base thread")?;
    let mut vision: Box<dyn Vision> = match &c.robot.camera {
        Some(spec) => camera::omni_vision(c, &CameraSpec::parse(spec)?, Arc::clone(&clock))?,
        None => Box::new(Blind::new(Arc::clone(&clock), c.robot.scout_frame_rate_hz)),
    };
    if let Some(spec) = &c.robot.front_camera {
        let spec = CameraSpec::parse_setting("front_camera", spec)?;
        vision = crate::front::front_vision(c, &spec, vision, Arc::clone(&clock))?;
    }
    let (referee, sink) = match &c.robot.refbox {
        Some(rb) => {
            let (referee, sink) = refbox::connect(rb.clone()).context("referee box")?;
            (Some(Box::new(referee) as Box<dyn Referee>), Some(sink))
        }
        None => (None, None),
    };
    let devices = Devices {
        base: Box::new(base),
        vision,
        kicker: kicker(c, None)?,
        mouse: crate::mouse::floor_mouse(&c.robot.mouse, None, Arc::clone(&clock))?,
        referee,
        clock: Arc::clone(&clock),
        start_gate: None,
    };
    Ok((devices, clock, sink))
}

/// The team blackboard of a run: `board` itself, or — with a referee box —
/// `board` also feeding the RefBox's worldstate (entries stamped on `clock`).
#[must_use]
pub fn team_board<B: Blackboard + 'static>(
    c: &Config,
    board: B,
    clock: Arc<dyn Clock>,
    sink: Option<WorldstateSink>,
) -> Box<dyn Blackboard> {
    match (sink, &c.robot.refbox) {
        (Some(sink), Some(rb)) => {
            Box::new(RefboxBoard::new(board, sink, rb.team_name.clone(), clock))
        }
        _ => Box::new(board),
    }
}
