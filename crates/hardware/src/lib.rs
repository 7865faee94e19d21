//! Capability traits for the goalkeeper's hardware, one small trait per capability
//! (drive base, range sensors, kicker, cameras, the floor-motion mouse, clock).
//!
//! Pure crates (behaviour, tracking, vision) never see a backend; the apps choose
//! one (the Nomadic Scout over a serial link, the simulator, ...) and hand each
//! consumer only the capability it needs.
//!
//! Why the traits are separate rather than one `Robot` trait:
//! - [`DriveBase`] and [`RangeSensors`] share a serial link on the Scout, but the
//!   [`Kicker`] valve is driven through another output (the Nomadic protocol has
//!   no kicker command) and the [`Camera`]s are separate USB/frame-grabber devices.
//!   Separate traits let each device be opened, fail and be replaced alone.
//! - A consumer that only reads sonars cannot command the motors by accident.
//! - Blocking devices (camera capture, serial link) can each live in their own
//!   thread; every trait object is `Send`.
//! - A backend that lacks a capability simply does not implement that trait.
//!
//! Motion values (`kinematics::Twist`, `WheelSpeeds`, `DiffDrive`,
//! `AccelerationLimits`) are the kinematics crate's, the same types the brain
//! and the simulator use; time stamps are `messages::Timestamp`.
//!
//! Besides the traits and their value types, the crate holds only
//! [`MonotonicClock`], the std clock every real backend shares.
//!
//! Units are SI at this interface (metres, radians, seconds); conversion from a
//! device's native units happens inside its backend and nowhere else. Backends
//! refuse NaN and infinities before sending anything ([`HardwareError::NonFinite`];
//! the value types offer `checked()` for that).

mod camera;
mod clock;
mod drive;
mod error;
mod kicker;
mod motion;
mod range;

pub use camera::{Camera, CameraFrame, CameraId};
pub use clock::{Clock, MonotonicClock};
pub use drive::{DriveBase, OdometrySample};
pub use error::HardwareError;
pub use kicker::Kicker;
/// Re-exported: every reading a device hands out carries one.
pub use messages::Timestamp;
pub use motion::{FloorMotion, MotionSensor};
pub use range::{Bumpers, RangeSample, RangeSensors, SONAR_COUNT, SonarRange, sonar_bearing_rad};
