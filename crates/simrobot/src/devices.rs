//! One device per trait, each a handle on the shared [`SimWorld`](crate::SimWorld).

use std::time::Duration;

use field::{Pose2, World};
use hardware::{
    Camera, CameraFrame, CameraId, DriveBase, HardwareError, Kicker, OdometrySample, RangeSample,
    RangeSensors,
};
use kinematics::{AccelerationLimits, DiffDrive, Twist, WheelSpeeds};
use messages::{GameEvent, VisionFrame, VisionMode};
use perception::{Referee, Vision};

use crate::world::{Shared, lock};

/// The Scout base in the simulated world: `DriveBase` and `RangeSensors`.
pub struct SimBase {
    world: Shared,
    geometry: DiffDrive,
}

impl SimBase {
    pub(crate) fn new(world: Shared) -> Self {
        let geometry = lock(&world).geometry;
        Self { world, geometry }
    }

    fn command(&mut self, twist: Twist) -> Result<(), HardwareError> {
        lock(&self.world).command(twist)
    }
}

impl DriveBase for SimBase {
    fn geometry(&self) -> DiffDrive {
        self.geometry
    }

    fn set_wheel_speeds(&mut self, wheels: WheelSpeeds) -> Result<(), HardwareError> {
        let twist = self.geometry.twist(wheels)?;
        self.command(twist)
    }

    /// Hands (u, ω) to the plant as is (no round trip through wheel speeds), so
    /// the plant sees exactly the behaviour's command; the plant saturates the
    /// wheels itself, keeping the curvature.
    fn set_velocity(&mut self, velocity: Twist) -> Result<(), HardwareError> {
        self.command(velocity)
    }

    fn stop(&mut self) -> Result<(), HardwareError> {
        self.command(Twist::ZERO)
    }

    fn limp(&mut self) -> Result<(), HardwareError> {
        let mut w = lock(&self.world);
        w.command = Twist::ZERO;
        w.limp = true;
        Ok(())
    }

    /// The plant's acceleration limits come from `sim.dynamics`; this backend
    /// cannot change them at run time.
    fn set_acceleration_limits(&mut self, _: AccelerationLimits) -> Result<(), HardwareError> {
        Err(HardwareError::Unsupported(
            "changing the simulated plant's acceleration limits",
        ))
    }

    fn odometry(&mut self) -> Result<OdometrySample, HardwareError> {
        Ok(lock(&self.world).odometry())
    }

    fn set_odometry(&mut self, pose: Pose2<World>) -> Result<(), HardwareError> {
        lock(&self.world).set_odometry(pose)
    }
}

impl RangeSensors for SimBase {
    fn ranges(&mut self) -> Result<RangeSample, HardwareError> {
        Ok(lock(&self.world).ranges())
    }
}

/// The ball camera and the stand-in self-localization.
pub struct SimVision {
    world: Shared,
}

impl SimVision {
    pub(crate) const fn new(world: Shared) -> Self {
        Self { world }
    }
}

impl Vision for SimVision {
    /// Steps the world's physics until the next frame is delivered (at most
    /// `timeout` of simulated time): the camera paces the loop.
    fn next_frame(
        &mut self,
        mode: VisionMode,
        timeout: Duration,
    ) -> Result<VisionFrame, HardwareError> {
        lock(&self.world).next_frame(mode, timeout)
    }
}

/// The omni camera: frames rendered from the true scene at the camera's rate.
pub struct SimCamera {
    world: Shared,
}

impl SimCamera {
    pub(crate) const fn new(world: Shared) -> Self {
        Self { world }
    }
}

impl Camera for SimCamera {
    fn id(&self) -> CameraId {
        CameraId::Omni
    }

    /// Steps the world until the next frame is captured and delivered, then renders it.
    fn next_frame(&mut self, timeout: Duration) -> Result<CameraFrame, HardwareError> {
        lock(&self.world).next_camera_frame(timeout)
    }
}

/// The front camera (`sim.camera.front`): a frame rendered through its
/// pinhole with each omni frame the [`SimCamera`] delivers, at the same
/// capture; it never steps the world itself.
pub struct SimFrontCamera {
    world: Shared,
}

impl SimFrontCamera {
    pub(crate) const fn new(world: Shared) -> Self {
        Self { world }
    }
}

impl Camera for SimFrontCamera {
    fn id(&self) -> CameraId {
        CameraId::Front
    }

    /// The frame taken with the last omni frame; a timeout when that one was
    /// already returned.
    fn next_frame(&mut self, _timeout: Duration) -> Result<CameraFrame, HardwareError> {
        lock(&self.world).next_front_frame()
    }
}

/// The kicker: fires, then needs `sim.kicker_recharge_s`.
pub struct SimKicker {
    world: Shared,
}

impl SimKicker {
    pub(crate) const fn new(world: Shared) -> Self {
        Self { world }
    }
}

impl Kicker for SimKicker {
    fn fire(&mut self, duration: Duration) -> Result<(), HardwareError> {
        let s = duration.as_secs_f64();
        if !(s > 0.0 && s <= 1.0) {
            return Err(HardwareError::OutOfRange {
                quantity: "kick duration (s)",
                value: s,
                min: 0.0,
                max: 1.0,
            });
        }
        if !self.ready() {
            return Err(HardwareError::Rejected {
                operation: "kick",
                reason: "recharging".into(),
            });
        }
        let mut w = lock(&self.world);
        w.last_kick = Some(w.now());
        w.kicks += 1;
        Ok(())
    }

    fn ready(&self) -> bool {
        let w = lock(&self.world);
        // Validated to [0, 3600] s; saturate rather than panic all the same.
        let recharge =
            Duration::try_from_secs_f64(w.config.kicker_recharge_s).unwrap_or(Duration::MAX);
        w.last_kick
            .is_none_or(|t| w.now().saturating_since(t) >= recharge)
    }

    /// The simulated kick has no valve left open: nothing to close.
    fn close(&mut self) -> Result<(), HardwareError> {
        Ok(())
    }
}

/// The simulated game's referee.
pub struct SimReferee {
    world: Shared,
}

impl SimReferee {
    pub(crate) const fn new(world: Shared) -> Self {
        Self { world }
    }
}

impl Referee for SimReferee {
    fn poll(&mut self) -> Option<GameEvent> {
        lock(&self.world).poll_event()
    }
}
