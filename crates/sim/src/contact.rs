//! Continuous contact between the ball and the keeper's body (parry2d, f64 build).
//!
//! Over each step both bodies move rigidly (the ball in a straight line, the keeper
//! translating and turning), and parry's nonlinear shape cast finds the first time
//! of impact, so a fast ball cannot tunnel through the keeper at a coarse step.

use field::{Goal, Point2, Pose2, Vector2};
use parry2d_f64::math::{Isometry, Point, Vector};
use parry2d_f64::query::{self, NonlinearRigidMotion, ShapeCastStatus};
use parry2d_f64::shape::{Ball, ConvexPolygon};

use crate::{BodyShape, SimError};

/// How far apart a ball and the body still count as touching when a cast
/// starts at contact, m (a bounced ball is set 1 µm off the surface).
const TOUCH_TOLERANCE_M: f64 = 1e-4;

/// The body's placement for parry at `keeper`.
fn body_placement(keeper: Pose2<Goal>) -> Isometry<f64> {
    Isometry::new(
        Vector::new(keeper.position.x, keeper.position.y),
        keeper.heading(),
    )
}

/// A ball–keeper contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Time into the step, s.
    pub after_s: f64,
    /// Ball centre at the contact, goal frame.
    pub ball_centre: Point2<Goal>,
    /// The touching point on the ball's surface, goal frame.
    pub point: Point2<Goal>,
    /// Unit contact normal from the body into the ball, goal frame (parry's).
    pub normal: Vector2<Goal>,
}

/// The keeper's body and the ball, ready for shape casts.
pub struct ContactModel {
    ball: Ball,
    body: ConvexPolygon,
    reach_m: f64,
}

impl std::fmt::Debug for ContactModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ContactModel")
            .field("reach_m", &self.reach_m)
            .finish_non_exhaustive()
    }
}

impl ContactModel {
    /// Builds the shapes; the body must be convex.
    pub fn new(body: &BodyShape, ball_radius_m: f64) -> Result<Self, SimError> {
        body.validate()?;
        let points: Vec<Point<f64>> = body
            .vertices_m
            .iter()
            .map(|&[x, y]| Point::new(x, y))
            .collect();
        let polygon = ConvexPolygon::from_convex_hull(&points).ok_or(SimError::Config {
            name: "body.vertices_m",
            reason: "degenerate polygon",
        })?;
        Ok(Self {
            ball: Ball::new(ball_radius_m),
            body: polygon,
            reach_m: body.circumscribed_radius_m() + ball_radius_m,
        })
    }

    /// First contact within `dt_s`, if any. The ball starts at `ball` moving at
    /// `ball_velocity`; the keeper starts at `keeper` with world-frame velocity
    /// `keeper_velocity` and turn rate `keeper_omega_radps`.
    pub fn first_contact(
        &self,
        ball: Point2<Goal>,
        ball_velocity: Vector2<Goal>,
        keeper: Pose2<Goal>,
        keeper_velocity: Vector2<Goal>,
        keeper_omega_radps: f64,
        dt_s: f64,
    ) -> Option<Contact> {
        // Broad phase: skip when the circumscribed circles cannot meet in this step.
        let gap = ball.distance(keeper.position) - self.reach_m;
        if gap > (ball_velocity - keeper_velocity).norm() * dt_s + 1e-6 {
            return None;
        }
        let ball_motion = NonlinearRigidMotion::new(
            Isometry::translation(ball.x, ball.y),
            Point::origin(),
            Vector::new(ball_velocity.x, ball_velocity.y),
            0.0,
        );
        let keeper_motion = NonlinearRigidMotion::new(
            body_placement(keeper),
            Point::origin(),
            Vector::new(keeper_velocity.x, keeper_velocity.y),
            keeper_omega_radps,
        );
        let hit = query::cast_shapes_nonlinear(
            &ball_motion,
            &self.ball,
            &keeper_motion,
            &self.body,
            0.0,
            dt_s,
            true,
        )
        .ok()??;
        if hit.status == ShapeCastStatus::PenetratingOrWithinTargetDist {
            // Already touching: a contact only if the ball moves into the
            // body's surface where it touches (ω × r for a turning body).
            let (point, normal) = self.touching(ball, keeper)?;
            let r = point - keeper.position;
            let surface =
                keeper_velocity + Vector2::new(-keeper_omega_radps * r.y, keeper_omega_radps * r.x);
            return ((ball_velocity - surface).dot(normal) < 0.0).then_some(Contact {
                after_s: 0.0,
                ball_centre: ball,
                point,
                normal,
            });
        }
        let t = hit.time_of_impact;
        let centre = ball + ball_velocity * t;
        // The ball does not turn, so its local normal is the goal-frame one; it
        // points out of the ball towards the body.
        Some(Contact {
            after_s: t,
            ball_centre: centre,
            point: Point2::new(centre.x + hit.witness1.x, centre.y + hit.witness1.y),
            normal: Vector2::new(-hit.normal1.x, -hit.normal1.y),
        })
    }
}

impl ContactModel {
    /// Where a ball centred at `ball` touches or overlaps the body at
    /// `keeper`: the point on the ball and the unit normal from the body into
    /// it. For a cast that starts at contact (as after a bounce, the ball set
    /// a micrometre off the body): parry's cast then stops at once without
    /// contact geometry (its normal a fixed axis, whose "bounce" can turn the
    /// ball back into the body and through it), so it is taken from the
    /// shapes' overlap instead (a touch later in the step is found at the next).
    fn touching(
        &self,
        ball: Point2<Goal>,
        keeper: Pose2<Goal>,
    ) -> Option<(Point2<Goal>, Vector2<Goal>)> {
        let c = query::contact(
            &Isometry::translation(ball.x, ball.y),
            &self.ball,
            &body_placement(keeper),
            &self.body,
            TOUCH_TOLERANCE_M,
        )
        .ok()??;
        Some((
            Point2::new(c.point1.x, c.point1.y),
            Vector2::new(-c.normal1.x, -c.normal1.y),
        ))
    }

    /// The body's deepest overlap with a disc of `radius_m` at `centre` (a goal
    /// post): the contact point and the unit normal from the disc into the body.
    #[must_use]
    pub fn overlap_disc(
        &self,
        keeper: Pose2<Goal>,
        centre: Point2<Goal>,
        radius_m: f64,
    ) -> Option<(Point2<Goal>, Vector2<Goal>, f64)> {
        if keeper.position.distance(centre) > self.reach_m - self.ball.radius + radius_m {
            return None;
        }
        let body = body_placement(keeper);
        let post = Isometry::translation(centre.x, centre.y);
        let c = query::contact(&post, &Ball::new(radius_m), &body, &self.body, 0.0).ok()??;
        (c.dist < 0.0).then(|| {
            (
                Point2::new(c.point1.x, c.point1.y),
                Vector2::new(c.normal1.x, c.normal1.y),
                -c.dist,
            )
        })
    }

    /// The body's vertices at `keeper`, goal frame, visited without allocating.
    pub fn for_each_vertex(&self, keeper: Pose2<Goal>, mut visit: impl FnMut(Point2<Goal>)) {
        let (s, c) = keeper.heading().sin_cos();
        for p in self.body.points() {
            visit(Point2::new(
                keeper.position.x + c * p.x - s * p.y,
                keeper.position.y + s * p.x + c * p.y,
            ));
        }
    }

    /// Radius of the body's circumscribed circle, m.
    #[must_use]
    pub fn body_radius_m(&self) -> f64 {
        self.reach_m - self.ball.radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// A 10 m/s ball crossing a standing keeper is caught even with a 0.1 s step
        /// (1 m per step, more than the body is wide).
        #[test]
        fn no_tunnelling_at_ten_metres_per_second(offset in -0.25f64..0.25, heading in -3.1f64..3.1) {
            let m = ContactModel::new(&BodyShape::scout(), 0.11).unwrap();
            let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, heading);
            // Starts 0.6 m beside the keeper, ends 0.4 m past it on the other side.
            let ball = Point2::new(-0.6 - 0.3, 1.0 + offset * 0.5);
            let c = m.first_contact(ball, Vector2::new(10.0, 0.0), keeper, Vector2::zeros(), 0.0, 0.1);
            prop_assert!(c.is_some());
            let c = c.unwrap();
            prop_assert!(c.after_s > 0.0 && c.after_s < 0.1);
        }
    }

    /// A ball that starts a step touching or overlapping the body (a bounce
    /// leaves it a micrometre off; a turning body sweeps into it) bounces off
    /// the surface it touches: parry's cast reports such a start without
    /// contact geometry, a fixed axis as its normal, whose "bounce" used to
    /// turn the ball back into the body and let it slide through.
    #[test]
    fn a_ball_starting_at_contact_bounces_off_the_surface_it_touches() {
        let m = ContactModel::new(&BodyShape::scout(), 0.11).unwrap();
        let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0);
        // On the flank (0.205 m from the axis), the ball's centre above it.
        let touch = 1.0 + 0.205 + 0.11;
        for (gap, what) in [(1e-6, "touching"), (-0.005, "5 mm into the body")] {
            let ball = Point2::new(0.02, touch + gap);
            let c = m
                .first_contact(
                    ball,
                    Vector2::new(-0.3, -2.0),
                    keeper,
                    Vector2::zeros(),
                    0.0,
                    0.01,
                )
                .unwrap_or_else(|| panic!("{what}: moving in is a contact"));
            assert!(c.after_s.abs() < 1e-6, "{what}: {c:?}");
            assert!(c.normal.y > 0.99, "{what}: the flank's normal, got {c:?}");
            assert!((c.point.y - (touch - 0.11)).abs() < 0.01, "{what}: {c:?}");
            // Moving apart (or with a body that drives away faster) is free.
            let away = m.first_contact(
                ball,
                Vector2::new(0.0, 1.0),
                keeper,
                Vector2::zeros(),
                0.0,
                0.01,
            );
            assert!(away.is_none(), "{what}: {away:?}");
            let fleeing = m.first_contact(
                ball,
                Vector2::new(0.0, -0.5),
                keeper,
                Vector2::new(0.0, -1.0),
                0.0,
                0.01,
            );
            assert!(fleeing.is_none(), "{what}: {fleeing:?}");
        }
        // A body turning into a ball at rest on its flank near the front end:
        // the surface there moves at ω × r into the ball (2 rad/s × 0.09 m);
        // turning the other way it moves apart.
        let ball = Point2::new(0.09, touch - 0.002);
        let c = m.first_contact(ball, Vector2::zeros(), keeper, Vector2::zeros(), 2.0, 0.01);
        assert!(c.is_some_and(|c| c.normal.y > 0.99), "{c:?}");
        let c = m.first_contact(ball, Vector2::zeros(), keeper, Vector2::zeros(), -2.0, 0.01);
        assert!(c.is_none(), "{c:?}");
    }

    #[test]
    fn misses_are_misses() {
        let m = ContactModel::new(&BodyShape::scout(), 0.11).unwrap();
        let keeper = Pose2::<Goal>::from_xy_heading(0.0, 1.0, 0.0);
        // Passes 0.5 m in front of the keeper's centre: body half-width 0.205 + 0.11 < 0.5.
        let c = m.first_contact(
            Point2::new(-1.0, 1.5),
            Vector2::new(10.0, 0.0),
            keeper,
            Vector2::zeros(),
            0.0,
            0.2,
        );
        assert!(c.is_none());
        // Along the driving axis the body reaches 0.30 m: a ball 0.38 m ahead on that axis is hit.
        let c = m.first_contact(
            Point2::new(0.38, 2.0),
            Vector2::new(0.0, -10.0),
            keeper,
            Vector2::zeros(),
            0.0,
            0.2,
        );
        assert!(c.is_some());
        // The same ball misses once the keeper is turned 90°: its width across is 0.41 m.
        let turned = Pose2::<Goal>::from_xy_heading(0.0, 1.0, std::f64::consts::FRAC_PI_2);
        let c = m.first_contact(
            Point2::new(0.38, 2.0),
            Vector2::new(0.0, -10.0),
            turned,
            Vector2::zeros(),
            0.0,
            0.2,
        );
        assert!(c.is_none());
    }
}
