//! Points, vectors, poses and rigid transforms tagged with the frame they live in.
//!
//! The tag is a zero-sized marker type, so a frame mix-up is a compile error and
//! costs nothing at run time.

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Add, Mul, Neg, Sub};

use serde::{Deserialize, Serialize};

use crate::angle::normalize_angle;

/// A coordinate frame marker.
pub trait Frame: Copy + Default + fmt::Debug + PartialEq + Send + Sync + 'static {
    /// Short name for logs and error messages.
    const NAME: &'static str;
}

/// Field frame: origin at the field centre, +x towards the opponent goal, +y left.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct World;
/// Own-goal frame: origin at the centre of the own goal mouth on the goal line,
/// +y into the field (world +x), +x = world −y. The control laws live here.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Goal;
/// Robot frame: +x is the driving direction, +y to the left.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Robot;
/// Odometry frame: where the base's dead reckoning integrates its poses. Our
/// code defines it on the world frame (the odometry set to the robot's world
/// pose: a placement, the start pose, a self-localization fix); from then on
/// the two drift apart by the odometry's error (wheel slip, bumps), which the
/// correction `Transform<Odometry, World>` takes back out.
///
/// An odometry pose is not a world pose:
///
/// ```compile_fail
/// use field::{Odometry, Pose2, World};
/// let read: Pose2<Odometry> = Pose2::default();
/// let pose: Pose2<World> = read; // the correction is missing
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Odometry;

impl Frame for World {
    const NAME: &'static str = "world";
}
impl Frame for Goal {
    const NAME: &'static str = "goal";
}
impl Frame for Robot {
    const NAME: &'static str = "robot";
}
impl Frame for Odometry {
    const NAME: &'static str = "odometry";
}

impl Odometry {
    /// What an odometry defined on the world frame reads with the robot at
    /// `pose` (world frame), before any drift: the same numbers, no arithmetic.
    #[must_use]
    pub const fn aligned(pose: Pose2<World>) -> Pose2<Self> {
        Pose2 {
            position: Point2::new(pose.position.x, pose.position.y),
            heading_rad: pose.heading_rad,
        }
    }
}

impl Transform<Odometry, World> {
    /// The correction of an odometry defined on the world frame, before any
    /// drift: none (the identity).
    #[must_use]
    pub fn aligned() -> Self {
        Self::new(Vector2::zeros(), 0.0)
    }
}

/// A position in frame `F`, metres.
#[derive(Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Point2<F: Frame> {
    /// x coordinate, metres.
    pub x: f64,
    /// y coordinate, metres.
    pub y: f64,
    #[serde(skip)]
    frame: PhantomData<F>,
}

/// A displacement (or velocity, when divided by seconds) in frame `F`.
#[derive(Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Vector2<F: Frame> {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    #[serde(skip)]
    frame: PhantomData<F>,
}

impl<F: Frame> fmt::Debug for Point2<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Point2<{}>({:.4}, {:.4})", F::NAME, self.x, self.y)
    }
}
impl<F: Frame> fmt::Debug for Vector2<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Vector2<{}>({:.4}, {:.4})", F::NAME, self.x, self.y)
    }
}

impl<F: Frame> Point2<F> {
    /// A point at (x, y) metres.
    #[must_use]
    pub const fn new(x: f64, y: f64) -> Self {
        Self {
            x,
            y,
            frame: PhantomData,
        }
    }
    /// The frame origin.
    #[must_use]
    pub const fn origin() -> Self {
        Self::new(0.0, 0.0)
    }
    /// The vector from the origin to this point.
    #[must_use]
    pub const fn coords(self) -> Vector2<F> {
        Vector2::new(self.x, self.y)
    }
    /// Euclidean distance to `other`, metres.
    #[must_use]
    pub fn distance(self, other: Self) -> f64 {
        (self - other).norm()
    }
    /// Both coordinates finite (no NaN, no infinity).
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
    /// The untyped nalgebra point, for numerics that do not care about frames.
    #[must_use]
    pub fn to_na(self) -> nalgebra::Point2<f64> {
        nalgebra::Point2::new(self.x, self.y)
    }
    /// Tags an untyped nalgebra point with frame `F`.
    #[must_use]
    pub fn from_na(p: nalgebra::Point2<f64>) -> Self {
        Self::new(p.x, p.y)
    }
}

impl<F: Frame> Vector2<F> {
    /// A vector (x, y).
    #[must_use]
    pub const fn new(x: f64, y: f64) -> Self {
        Self {
            x,
            y,
            frame: PhantomData,
        }
    }
    /// The zero vector.
    #[must_use]
    pub const fn zeros() -> Self {
        Self::new(0.0, 0.0)
    }
    /// A unit vector at `angle_rad` from the frame's +x axis.
    #[must_use]
    pub fn from_angle(angle_rad: f64) -> Self {
        Self::new(angle_rad.cos(), angle_rad.sin())
    }
    /// Euclidean length.
    #[must_use]
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }
    /// Direction as an angle from +x, in (−π, π].
    #[must_use]
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }
    /// Dot product.
    #[must_use]
    pub fn dot(self, other: Self) -> f64 {
        self.x * other.x + self.y * other.y
    }
    /// z component of the cross product (positive when `other` is counter-clockwise of `self`).
    #[must_use]
    pub fn perp_dot(self, other: Self) -> f64 {
        self.x * other.y - self.y * other.x
    }
    /// Both components finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
    /// The untyped nalgebra vector.
    #[must_use]
    pub fn to_na(self) -> nalgebra::Vector2<f64> {
        nalgebra::Vector2::new(self.x, self.y)
    }
    /// Tags an untyped nalgebra vector with frame `F`.
    #[must_use]
    pub fn from_na(v: nalgebra::Vector2<f64>) -> Self {
        Self::new(v.x, v.y)
    }
}

impl<F: Frame> Sub for Point2<F> {
    type Output = Vector2<F>;
    fn sub(self, rhs: Self) -> Vector2<F> {
        Vector2::new(self.x - rhs.x, self.y - rhs.y)
    }
}
impl<F: Frame> Add<Vector2<F>> for Point2<F> {
    type Output = Self;
    fn add(self, rhs: Vector2<F>) -> Self {
        Self::new(self.x + rhs.x, self.y + rhs.y)
    }
}
impl<F: Frame> Sub<Vector2<F>> for Point2<F> {
    type Output = Self;
    fn sub(self, rhs: Vector2<F>) -> Self {
        Self::new(self.x - rhs.x, self.y - rhs.y)
    }
}
impl<F: Frame> Add for Vector2<F> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self::new(self.x + rhs.x, self.y + rhs.y)
    }
}
impl<F: Frame> Sub for Vector2<F> {
    type Output = Self;
    fn sub(self, rhs: Self) -> Self {
        Self::new(self.x - rhs.x, self.y - rhs.y)
    }
}
impl<F: Frame> Mul<f64> for Vector2<F> {
    type Output = Self;
    fn mul(self, rhs: f64) -> Self {
        Self::new(self.x * rhs, self.y * rhs)
    }
}
impl<F: Frame> Neg for Vector2<F> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y)
    }
}

/// A position and heading in frame `F`. The heading (radians, in (−π, π]) is the
/// direction of the robot frame's +x axis (its driving direction).
#[derive(Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Pose2<F: Frame> {
    /// Position, metres.
    pub position: Point2<F>,
    heading_rad: f64,
}

impl<F: Frame> fmt::Debug for Pose2<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Pose2<{}>({:.4}, {:.4}, {:.4} rad)",
            F::NAME,
            self.position.x,
            self.position.y,
            self.heading_rad
        )
    }
}

impl<F: Frame> Pose2<F> {
    /// A pose; the heading is normalized to (−π, π].
    #[must_use]
    pub fn new(position: Point2<F>, heading_rad: f64) -> Self {
        Self {
            position,
            heading_rad: normalize_angle(heading_rad),
        }
    }
    /// Shorthand for `new(Point2::new(x, y), heading)`.
    #[must_use]
    pub fn from_xy_heading(x: f64, y: f64, heading_rad: f64) -> Self {
        Self::new(Point2::new(x, y), heading_rad)
    }
    /// Heading in (−π, π].
    #[must_use]
    pub const fn heading(&self) -> f64 {
        self.heading_rad
    }
    /// Position and heading all finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.position.is_finite() && self.heading_rad.is_finite()
    }
    /// The transform that takes robot-frame coordinates into frame `F`.
    #[must_use]
    pub fn robot_to_frame(&self) -> Transform<Robot, F> {
        Transform::new(self.position.coords(), self.heading_rad)
    }
}

/// A rigid transform taking coordinates in frame `From` to frame `To`.
#[derive(Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Transform<From: Frame, To: Frame> {
    iso: nalgebra::Isometry2<f64>,
    #[serde(skip)]
    frames: PhantomData<(From, To)>,
}

impl<From: Frame, To: Frame> fmt::Debug for Transform<From, To> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Transform<{}->{}>(t=({:.4}, {:.4}), rot={:.4} rad)",
            From::NAME,
            To::NAME,
            self.iso.translation.x,
            self.iso.translation.y,
            self.iso.rotation.angle()
        )
    }
}

impl<From: Frame, To: Frame> Transform<From, To> {
    /// Rotate by `rotation_rad`, then translate by `translation` (expressed in `To`).
    #[must_use]
    pub fn new(translation: Vector2<To>, rotation_rad: f64) -> Self {
        Self {
            iso: nalgebra::Isometry2::new(translation.to_na(), rotation_rad),
            frames: PhantomData,
        }
    }
    /// The rotation part, radians in (−π, π].
    #[must_use]
    pub fn rotation(&self) -> f64 {
        self.iso.rotation.angle()
    }
    /// Maps a point.
    #[must_use]
    pub fn point(&self, p: Point2<From>) -> Point2<To> {
        Point2::from_na(self.iso.transform_point(&p.to_na()))
    }
    /// Maps a vector (rotation only).
    #[must_use]
    pub fn vector(&self, v: Vector2<From>) -> Vector2<To> {
        Vector2::from_na(self.iso.transform_vector(&v.to_na()))
    }
    /// Maps a pose: position transformed, heading rotated.
    #[must_use]
    pub fn pose(&self, p: Pose2<From>) -> Pose2<To> {
        Pose2::new(self.point(p.position), p.heading() + self.rotation())
    }
    /// The transform back from `To` to `From`.
    #[must_use]
    pub fn inverse(&self) -> Transform<To, From> {
        Transform {
            iso: self.iso.inverse(),
            frames: PhantomData,
        }
    }
    /// `other ∘ self`: first `self` (From → To), then `other` (To → Next).
    #[must_use]
    pub fn then<Next: Frame>(&self, other: &Transform<To, Next>) -> Transform<From, Next> {
        Transform {
            iso: other.iso * self.iso,
            frames: PhantomData,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn robot_point_ahead_lands_ahead_in_world() {
        let pose = Pose2::<World>::from_xy_heading(1.0, 2.0, FRAC_PI_2);
        let ahead = pose.robot_to_frame().point(Point2::<Robot>::new(1.0, 0.0));
        assert_abs_diff_eq!(ahead.x, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(ahead.y, 3.0, epsilon = 1e-12);
    }

    proptest! {
        #[test]
        fn inverse_round_trips(tx in -10.0f64..10.0, ty in -10.0f64..10.0, rot in -4.0f64..4.0,
                               px in -10.0f64..10.0, py in -10.0f64..10.0, h in -4.0f64..4.0) {
            let t = Transform::<World, Goal>::new(Vector2::new(tx, ty), rot);
            let pose = Pose2::<World>::from_xy_heading(px, py, h);
            let back = t.inverse().pose(t.pose(pose));
            prop_assert!((back.position.x - px).abs() < 1e-9);
            prop_assert!((back.position.y - py).abs() < 1e-9);
            prop_assert!(crate::angle_difference(back.heading(), h).abs() < 1e-9);
            let id = t.then(&t.inverse());
            let q = id.point(pose.position);
            prop_assert!(q.distance(pose.position) < 1e-9);
        }
    }
}
