//! The simulated robot: the [`hardware`] and [`perception`] traits over the
//! shot simulator's physics, in simulated time.
//!
//! A [`SimWorld`] plays a [`Script`] (shots one after the other, one shot of a
//! set, a [`Series`] of consecutive shots with one keeper, or a ball lying
//! still) in an [`Arena`]: it is the one driver of `sim`'s shot
//! physics. One [`SimRobot`] owns a world and hands out one device per trait,
//! all sharing it; the shot experiments (`experiment::play`) own one world per
//! shot and read it directly, in the order the robot loop reads the devices:
//!
//! | device | trait | model |
//! |---|---|---|
//! | [`SimBase`] | `DriveBase`, `RangeSensors` | `sim`'s Scout plant; odometry with seeded wheel slip; sonars to the field boundary; bumpers from contact with ball, posts and boundary (latched until read) |
//! | [`SimVision`] | `perception::Vision` | `sim::Sensor` (rate, latency, noise, misses) in the robot frame; in `self` mode the **stand-in** localization: true pose + noise |
//! | [`SimMouse`] | `MotionSensor` | the floor's true motion under the mouse in counts at the real CPI (`sim.mouse.cpi_error` off the configured one), with noise; nothing while carried. [`SimRobot::disturb`] slips, pushes or carries the body without its wheels |
//! | [`SimCamera`] | `Camera` (omni) | the true scene rendered by `omnirender` at the camera's frame times (`sim_vision = "rendered"`) |
//! | [`SimFrontCamera`] | `Camera` (front) | with `sim.camera.front`: the same scene through its pinhole (`omnirender::FrontRenderer`), one frame with each omni frame, same capture |
//! | [`SimKicker`] | `Kicker` | fires and recharges; the ball model has no kick, so a kick does not move the ball |
//! | [`SimReferee`] | `perception::Referee` | a restart and a START per shot, the end after the last |
//! | [`SimClock`] | `hardware::Clock` | simulated time: physics steps × step |
//!
//! Time advances only inside the world's `next_frame` (the devices'
//! [`SimVision`] and [`SimCamera`]), which steps the physics until the next
//! frame is delivered: the camera paces the control loop, as on the robot.
//! Every shot has its own seeds (`sim::shot_seed` of its index in the set: the
//! frame phase and camera noise from `sim.seed`, the odometry slip, the stand-in
//! localization and the seen opponents from `sim.noise_seed`), so a shot plays
//! the same alone as in its set, and a game and an experiment over the same
//! shots give the same bits.
//!
//! Modules, imports pointing down: `robot` (the handle) → `devices` → `world`
//! (scheduling, frame delivery, pacing, the physics step, the device
//! readings) → `series` (gaps, carried pose, ghosts), `odometry`, `ranges`,
//! `noise` (the stand-in localization, the opponents seen), `rendered`, `clock`; `script` and `config` are plain values.

mod clock;
mod config;
mod devices;
mod mouse;
mod noise;
mod odometry;
mod ranges;
mod rendered;
mod robot;
mod script;
mod series;
mod world;

pub use clock::SimClock;
pub use config::{LocalizationStandIn, Occluder, Pace, SimRobotConfig};
pub use devices::{SimBase, SimCamera, SimFrontCamera, SimKicker, SimReferee, SimVision};
pub use mouse::{Disturbance, MouseModel, SimMouse};
pub use robot::SimRobot;
pub use script::{Arena, Script, Series, ShotOutcome};
pub use world::{SimWorld, Spectator};

/// A simulated robot that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimRobotError {
    /// A simulation setting that cannot be used, named: refused by the shot
    /// simulator or by the simulated robot's own checks (its devices, its
    /// disturbances), which are of the same two kinds, a number out of its
    /// bound or a rule.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// The odometry's wheel geometry is refused.
    #[error("sim.dynamics.drive: {0}")]
    Drive(#[from] kinematics::KinematicsError),
}

impl From<bounds::BoundError> for SimRobotError {
    fn from(e: bounds::BoundError) -> Self {
        Self::Sim(e.into())
    }
}

impl SimRobotError {
    /// A setting that is not a number out of bounds (a rule, a device's own
    /// check): `name` is its dotted name.
    pub(crate) const fn config(name: &'static str, reason: &'static str) -> Self {
        Self::Sim(sim::SimError::Config { name, reason })
    }
}
