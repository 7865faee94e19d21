//! The simulated robot as its users see it: what it plays, and the devices it hands out.

use std::sync::{Arc, Mutex};

use field::{Pose2, World};
use hardware::Timestamp;
use kinematics::Twist;

use crate::clock::SimClock;
use crate::devices::{SimBase, SimCamera, SimFrontCamera, SimKicker, SimReferee, SimVision};
use crate::mouse::{Disturbance, MouseState, Scheduled, SimMouse};
use crate::script::{Arena, Script, ShotOutcome};
use crate::world::{Shared, SimWorld, Spectator, lock};
use crate::{SimRobotConfig, SimRobotError};

/// The simulated robot and its game; hands out the devices.
#[derive(Clone)]
pub struct SimRobot {
    world: Shared,
}

impl std::fmt::Debug for SimRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimRobot").finish_non_exhaustive()
    }
}

impl SimRobot {
    /// A world playing `script` in `arena`.
    ///
    /// The physics is `sim::SimSetup::new`'s for the Scout plant with the
    /// configured dynamics, camera, friction and step, and the per-shot seeds
    /// are `sim::shot_seed`'s: an experiment over the same shots with the same
    /// settings sees the same physics.
    ///
    /// # Errors
    /// A bad setting, named.
    pub fn new(
        config: SimRobotConfig,
        arena: Arena,
        script: Script,
    ) -> Result<Self, SimRobotError> {
        let game = SimWorld::new(config, arena, script)?;
        Ok(Self {
            world: Arc::new(Mutex::new(game)),
        })
    }

    /// The drive base and range sensors.
    #[must_use]
    pub fn base(&self) -> SimBase {
        SimBase::new(Arc::clone(&self.world))
    }

    /// The ball camera with the stand-in localization.
    #[must_use]
    pub fn vision(&self) -> SimVision {
        SimVision::new(Arc::clone(&self.world))
    }

    /// The omni camera: rendered frames of the true scene, for real vision
    /// (`omnipercept::OmniVision`) instead of [`Self::vision`]'s direct measurements.
    #[must_use]
    pub fn camera(&self) -> SimCamera {
        SimCamera::new(Arc::clone(&self.world))
    }

    /// The front camera of `sim.camera.front` (none without it): a frame
    /// through its pinhole with each frame of [`Self::camera`].
    #[must_use]
    pub fn front_camera(&self) -> Option<SimFrontCamera> {
        lock(&self.world)
            .renderer
            .has_front()
            .then(|| SimFrontCamera::new(Arc::clone(&self.world)))
    }

    /// The floor mouse, read as `config` says (its CPI, mounting); the sensor
    /// itself has `sim.mouse`'s errors. Asking again starts a fresh mouse.
    ///
    /// # Errors
    /// A bad mouse setting, named.
    pub fn mouse(&self, config: evdevmouse::MouseConfig) -> Result<SimMouse, SimRobotError> {
        let config = config
            .validate()
            .map_err(|e| SimRobotError::config(e.name, e.reason))?;
        let mut w = lock(&self.world);
        w.mouse = Some(MouseState::new(config, w.config.mouse));
        Ok(SimMouse::new(Arc::clone(&self.world)))
    }

    /// Over `[from, until)` of simulated time, `what` moves the body without
    /// its wheels (or the wheels without the body). Overlapping ones: the
    /// first scheduled acts.
    ///
    /// # Errors
    /// An empty stretch of time, or a disturbance out of range.
    pub fn disturb(
        &self,
        from: Timestamp,
        until: Timestamp,
        what: Disturbance,
    ) -> Result<(), SimRobotError> {
        let s = Scheduled::new(from, until, what)?;
        lock(&self.world).disturbances.scheduled.push(s);
        Ok(())
    }

    /// The disturbance acting at `t` (the truth a test scores Halt against).
    #[must_use]
    pub fn disturbance_at(&self, t: Timestamp) -> Option<Disturbance> {
        lock(&self.world).disturbances.at(t)
    }

    /// The kicker.
    #[must_use]
    pub fn kicker(&self) -> SimKicker {
        SimKicker::new(Arc::clone(&self.world))
    }

    /// The game's events.
    #[must_use]
    pub fn referee(&self) -> SimReferee {
        SimReferee::new(Arc::clone(&self.world))
    }

    /// Simulated time.
    #[must_use]
    pub fn clock(&self) -> Arc<SimClock> {
        Arc::clone(&lock(&self.world).clock)
    }

    /// Finished shots so far, in order.
    #[must_use]
    pub fn results(&self) -> Vec<ShotOutcome> {
        lock(&self.world).results.clone()
    }

    /// Number of shots in the script.
    #[must_use]
    pub fn shot_count(&self) -> usize {
        lock(&self.world).shots.len()
    }

    /// The keeper's true pose, world frame (`None` between shots).
    #[must_use]
    pub fn true_pose(&self) -> Option<Pose2<World>> {
        let w = lock(&self.world);
        w.run.as_ref().map(|(_, r)| w.to_world.pose(r.plant().pose))
    }

    /// The motion command the base holds now.
    #[must_use]
    pub fn command(&self) -> Twist {
        lock(&self.world).command
    }

    /// Motion commands received so far.
    #[must_use]
    pub fn commands_received(&self) -> u64 {
        lock(&self.world).commands
    }

    /// Kicks fired so far.
    #[must_use]
    pub fn kicks(&self) -> u32 {
        lock(&self.world).kicks
    }

    /// Lifts the keeper and puts it down at `pose` (world frame) without telling
    /// its odometry: the report's kidnapping.
    pub fn kidnap(&self, pose: Pose2<World>) {
        let mut w = lock(&self.world);
        let goal_pose = w.to_goal.pose(pose);
        let SimWorld { run, setup, .. } = &mut *w;
        if let Some((_, r)) = run {
            r.teleport_keeper(goal_pose, setup);
        }
    }

    /// The first `n` frames from simulated time `from` on are lost (never delivered).
    pub fn drop_frames(&self, from: Timestamp, n: u32) {
        let mut w = lock(&self.world);
        w.drop_from = from;
        w.drop_frames = n;
    }

    /// Schedules a camera outage over `[from, to)` of simulated time.
    pub fn vision_outage(&self, from: Timestamp, to: Timestamp) {
        lock(&self.world).outage = Some((from, to));
    }

    /// Adds a spectator, called every physics step from now on.
    pub fn add_spectator(&self, s: Box<dyn Spectator>) {
        lock(&self.world).spectators.push(s);
    }

    /// Breaks (or repairs) the camera: while broken, no frame is delivered and
    /// `next_frame` fails after its timeout.
    pub fn set_vision_failed(&self, failed: bool) {
        lock(&self.world).vision_failed = failed;
    }
}
