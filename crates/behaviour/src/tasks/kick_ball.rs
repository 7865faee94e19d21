//! KICK_BALL: face the ball with the kicker, orbit it until the kick direction is
//! the most open one away from the own goal (into the free sector, `emptyspot`, when
//! vision reports one), and kick.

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
/// is open; among the open ones (or the most open, if none is) the one nearest
/// the free sector (`emptyspot`: inside it, or as close to it as the fan allows),
/// then the one needing the least orbiting from `current` (the ball's bearing
/// from the keeper). Without a free sector, the least orbiting decides.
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
    // How far a direction is outside the free sector (0 inside it, or with none).
    let sector = c
        .world
        .free_sector
        .map(|f| (c.to_goal.vector(f.direction).angle(), 0.5 * f.width_rad));
    let outside = |a: f64| {
        sector.map_or(0.0, |(middle, half)| {
            (angle_difference(a, middle).abs() - half).max(0.0)
        })
    };
    let mut best = (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY, FIELD_DIR);
    for k in 0..CANDIDATES {
        let a = FIELD_DIR + span * (2.0 * k as f64 / (CANDIDATES - 1) as f64 - 1.0);
        let score = clearance(a).min(t.kick_clearance_rad);
        let (miss, turn) = (outside(a), angle_difference(a, current).abs());
        let better = score > best.0 + 1e-9
            || ((score - best.0).abs() <= 1e-9
                && (miss < best.1 - 1e-9 || ((miss - best.1).abs() <= 1e-9 && turn < best.2)));
        if better {
            best = (score, miss, turn, a);
        }
    }
    best.3
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WorldSnapshot;
    use crate::config::GoalkeeperConfig;
    use crate::laws::Laws;
    use kinematics::Twist;
    use messages::{FreeSector, PredicateSet};

    /// The kick direction for a ball straight up-field of the keeper, with no
    /// opponents and the free sector (if any) at `sector` from the field direction.
    fn direction(sector: Option<f64>) -> f64 {
        let config = GoalkeeperConfig::default();
        let laws = Laws::new(&config).expect("default laws");
        let to_goal = config.field.world_to_goal();
        let free_sector = sector.map(|offset| FreeSector {
            direction: to_goal
                .inverse()
                .vector(Vector2::from_angle(FIELD_DIR + offset)),
            width_rad: 0.3,
            nearest_obstacle_m: Some(2.0),
        });
        let world = WorldSnapshot {
            free_sector,
            ..WorldSnapshot::default()
        };
        let keeper = field::Pose2::from_xy_heading(0.0, 0.5, FIELD_DIR);
        let c = TaskContext {
            config: &config,
            laws: &laws,
            to_goal: &to_goal,
            world: &world,
            keeper,
            keeper_twist: Twist::new(0.0, 0.0),
            ball: None,
            predicates: PredicateSet::default(),
            friction_mps2: 0.0,
            entry_line_y_m: 0.0,
            localize_since_s: 0.0,
            cycle_s: 0.1,
        };
        let ball = Point2::new(0.0, 0.8);
        open_direction(&c, &config.tasks, ball, FIELD_DIR)
    }

    #[test]
    fn the_free_sector_picks_the_kick_direction_inside_the_fan() {
        // Without a sector: straight on, no orbiting.
        assert!(angle_difference(direction(None), FIELD_DIR).abs() < 1e-9);
        // A free sector to either side pulls the kick into it.
        for offset in [0.8, -0.8] {
            let a = direction(Some(offset));
            assert!(
                angle_difference(a, FIELD_DIR + offset).abs() <= 0.15,
                "sector at {offset}: kicked at {a}"
            );
        }
        // A free sector towards the own goal: the fan's edge nearest it, never the sector.
        let a = direction(Some(2.5));
        let t = GoalkeeperConfig::default().tasks;
        assert!(angle_difference(a, FIELD_DIR).abs() <= t.kick_max_angle_rad);
        assert!(angle_difference(a, FIELD_DIR) > 1.0, "kicked at {a}");
    }
}
