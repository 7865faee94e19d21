//! KICK_BALL: face the ball with the kicker, orbit it until the kick direction is
//! the most open one away from the own goal, and kick.

use std::f64::consts::{FRAC_PI_2, PI};

use field::{Goal, Point2, Vector2, angle_difference};
use kinematics::Twist;
use messages::KickCommand;

use super::{TaskContext, TaskOutput};
use crate::config::tasks::TaskConfig;

/// Kick directions tried across the allowed fan.
const CANDIDATES: usize = 13;

/// The field direction (world +x) in the goal frame.
const FIELD_DIR: f64 = FRAC_PI_2;

/// Turns onto the ball, orbits to the chosen direction, fires when aimed.
pub fn kick_ball(c: &TaskContext<'_>, ball: Point2<Goal>) -> TaskOutput {
    let t = &c.config.tasks;
    let keeper = c.keeper;
    let mount = c.config.kicker.mount_rad();
    let rel = ball - keeper.position;
    let rho = rel.norm().max(0.05);
    let current = rel.angle();
    let facing_error = angle_difference(current, keeper.heading() + mount);
    let direction_error = angle_difference(open_direction(c, t, ball, current), current);
    let side = mount.signum();
    // Turn the kicker onto the ball first; orbit only while facing it.
    let facing = facing_error.abs() <= t.kick_facing_tolerance_rad;
    let u = if facing {
        (t.kick_turn_gain_per_s * direction_error * rho * side)
            .clamp(-t.kick_orbit_speed_mps, t.kick_orbit_speed_mps)
    } else {
        0.0
    };
    let omega = side * u / rho + t.kick_turn_gain_per_s * facing_error;
    let allowed = angle_difference(current, FIELD_DIR).abs() <= t.kick_max_angle_rad;
    let fire = allowed
        && facing
        && rho <= c.config.predicates.front_distance_m
        && direction_error.abs() <= t.kick_direction_tolerance_rad;
    TaskOutput {
        twist: Twist::new(u, omega),
        kick: if fire {
            KickCommand::Kick
        } else {
            KickCommand::Hold
        },
        target: Some(ball),
        correction: None,
        success: fire,
    }
}

/// The kick direction: every direction with enough clearance from the opponents
/// is open; among the open ones (or the most open, if none is) the one needing
/// the least orbiting from `current` (the ball's bearing from the keeper).
fn open_direction(c: &TaskContext<'_>, t: &TaskConfig, ball: Point2<Goal>, current: f64) -> f64 {
    let clearance = |a: f64| {
        c.world
            .opponents
            .iter()
            .map(|o| c.to_goal.point(*o) - ball)
            .filter(|d: &Vector2<Goal>| d.norm() <= t.kick_opponent_range_m)
            .map(|d| angle_difference(d.angle(), a).abs())
            .fold(PI, f64::min)
    };
    // Candidates stay a tolerance inside the allowed fan, so aiming at the
    // outermost one ends inside it.
    let span = (t.kick_max_angle_rad - t.kick_direction_tolerance_rad).max(0.0);
    let mut best = (f64::NEG_INFINITY, f64::INFINITY, FIELD_DIR);
    for k in 0..CANDIDATES {
        let a = FIELD_DIR + span * (2.0 * k as f64 / (CANDIDATES - 1) as f64 - 1.0);
        let score = clearance(a).min(t.kick_clearance_rad);
        let turn = angle_difference(a, current).abs();
        if score > best.0 + 1e-9 || ((score - best.0).abs() <= 1e-9 && turn < best.1) {
            best = (score, turn, a);
        }
    }
    best.2
}
