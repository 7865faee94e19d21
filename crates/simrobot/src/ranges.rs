//! Sonars and bumpers of the simulated Scout.

use field::{Field, Goal, Point2, Pose2, World};
use hardware::{Bumpers, SONAR_COUNT, SonarRange, sonar_bearing_rad};

/// Each sonar's range along its axis to the field boundary, from a ring of
/// `ring_radius_m`; no echo beyond `max_range_m`.
pub(crate) fn sonar_ranges(
    pose: Pose2<World>,
    field: &Field,
    ring_radius_m: f64,
    max_range_m: f64,
) -> [SonarRange; SONAR_COUNT] {
    let mut sonars = [SonarRange::NoEcho; SONAR_COUNT];
    let (hx, hy) = (field.half_length_m(), field.half_width_m());
    for (i, s) in sonars.iter_mut().enumerate() {
        let a = pose.heading() + sonar_bearing_rad(i);
        let (c, d) = (a.cos(), a.sin());
        let (x, y) = (pose.position.x, pose.position.y);
        let tx = if c > 1e-12 {
            (hx - x) / c
        } else if c < -1e-12 {
            (-hx - x) / c
        } else {
            f64::INFINITY
        };
        let ty = if d > 1e-12 {
            (hy - y) / d
        } else if d < -1e-12 {
            (-hy - y) / d
        } else {
            f64::INFINITY
        };
        let range = tx.min(ty) - ring_radius_m;
        if range.is_finite() && range <= max_range_m {
            *s = SonarRange::Echo(range.max(0.0));
        }
    }
    sonars
}

/// Eight bumper switches around the body, switch 0 at the front, counter-clockwise.
pub(crate) fn bumper_for(keeper: Pose2<Goal>, contact: Point2<Goal>) -> Bumpers {
    let rel = contact - keeper.position;
    let bearing = field::normalize_angle(rel.angle() - keeper.heading());
    let sector = (bearing.rem_euclid(std::f64::consts::TAU) / (std::f64::consts::TAU / 8.0)).round()
        as u32
        % 8;
    Bumpers {
        pressed: 1 << sector,
    }
}
