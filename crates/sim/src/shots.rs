//! Shot sets: the report's 625-shot grid (reconstructed), seeded Monte Carlo,
//! and slow balls close in front of the keeper's kicker (issue 22).

use bounds::{Interval, ceiling};
use field::{Goal, Point2, Vector2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{ArcStart, SimError};

/// One shot: the ball leaves `start` at `speed_mps` towards (`aim_x_m`, 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shot {
    /// Kick-off point, goal frame.
    pub start: Point2<Goal>,
    /// Aim point on the goal line, goal-frame x, m.
    pub aim_x_m: f64,
    /// Initial ball speed, m/s.
    pub speed_mps: f64,
}

impl Shot {
    /// The ball's initial velocity.
    #[must_use]
    pub fn velocity(&self) -> Vector2<Goal> {
        let d = Point2::new(self.aim_x_m, 0.0) - self.start;
        d * (self.speed_mps / d.norm())
    }
}

/// The report's grid: every speed × start point × aim point. The report's figure
/// of the grid is lost; these defaults are a reconstruction (see docs/simulation.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridConfig {
    /// Ball speeds, m/s. Default: `[2.0,2.5,3.0,3.5,4.0]`.
    pub speeds_mps: Vec<f64>,
    /// Start x values, m. Default: `[-2.5,-1.25,0.0,1.25,2.5]`.
    pub start_x_m: Vec<f64>,
    /// Start y values (the five horizontal lines), m. Default: `[2.0,3.5,5.0,6.5,8.0]`.
    pub start_y_m: Vec<f64>,
    /// Aim points inside the mouth, m. Default: `[-0.8,-0.4,0.0,0.4,0.8]`.
    pub aim_x_m: Vec<f64>,
}

impl Default for GridConfig {
    fn default() -> Self {
        Self {
            speeds_mps: vec![2.0, 2.5, 3.0, 3.5, 4.0],
            start_x_m: vec![-2.5, -1.25, 0.0, 1.25, 2.5],
            start_y_m: vec![2.0, 3.5, 5.0, 6.5, 8.0],
            aim_x_m: vec![-0.8, -0.4, 0.0, 0.4, 0.8],
        }
    }
}

fn check_values(name: &'static str, values: &[f64], positive: bool) -> Result<(), SimError> {
    if values.is_empty() {
        return Err(SimError::Config {
            name,
            reason: "must not be empty",
        });
    }
    for &v in values {
        if positive {
            bounds::positive(name, v)?;
        } else {
            bounds::finite(name, v)?;
        }
    }
    Ok(())
}

impl GridConfig {
    /// All shots, speed-major then start y, start x, aim.
    pub fn shots(&self) -> Result<Vec<Shot>, SimError> {
        check_values("grid.speeds_mps", &self.speeds_mps, true)?;
        check_values("grid.start_x_m", &self.start_x_m, false)?;
        check_values("grid.start_y_m", &self.start_y_m, true)?;
        check_values("grid.aim_x_m", &self.aim_x_m, false)?;
        let mut out = Vec::with_capacity(
            self.speeds_mps.len()
                * self.start_x_m.len()
                * self.start_y_m.len()
                * self.aim_x_m.len(),
        );
        for &speed_mps in &self.speeds_mps {
            for &y in &self.start_y_m {
                for &x in &self.start_x_m {
                    for &aim_x_m in &self.aim_x_m {
                        out.push(Shot {
                            start: Point2::new(x, y),
                            aim_x_m,
                            speed_mps,
                        });
                    }
                }
            }
        }
        Ok(out)
    }
}

/// Random shots over the attacking area, aims uniform over the mouth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MonteCarloConfig {
    /// Start x range, m. Default: `[-2.5,2.5]`.
    pub start_x_m: [f64; 2],
    /// Start y range, m. Default: `[1.5,8.0]`.
    pub start_y_m: [f64; 2],
    /// Aim x range, m (inside the mouth). Default: `[-0.89,0.89]`.
    pub aim_x_m: [f64; 2],
    /// Speed range, m/s (2–4 like the report; 2–10 for today's kicks). Default: `[2.0,4.0]`.
    pub speed_mps: [f64; 2],
}

impl Default for MonteCarloConfig {
    fn default() -> Self {
        Self {
            start_x_m: [-2.5, 2.5],
            start_y_m: [1.5, 8.0],
            aim_x_m: [-0.89, 0.89],
            speed_mps: [2.0, 4.0],
        }
    }
}

impl MonteCarloConfig {
    /// `count` shots drawn from `seed` (ChaCha8): the same seed gives the same shots.
    ///
    /// # Errors
    /// A range that is not ordered or has an end outside its bound: the
    /// positions within `ceiling::FIELD_M` of the goal (a start ahead of the
    /// goal line), the speed positive and at most `ceiling::BALL_SPEED_MPS`.
    pub fn shots(&self, count: usize, seed: u64) -> Result<Vec<Shot>, SimError> {
        let field = -ceiling::FIELD_M..=ceiling::FIELD_M;
        bounds::range_in("monte_carlo.start_x_m", self.start_x_m, field.clone())?;
        bounds::range_in(
            "monte_carlo.start_y_m",
            self.start_y_m,
            Interval::above(0.0, ceiling::FIELD_M),
        )?;
        bounds::range_in("monte_carlo.aim_x_m", self.aim_x_m, field)?;
        bounds::range_in(
            "monte_carlo.speed_mps",
            self.speed_mps,
            Interval::above(0.0, ceiling::BALL_SPEED_MPS),
        )?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |range| uniform(&mut rng, range);
        Ok((0..count)
            .map(|_| {
                let start = Point2::new(draw(self.start_x_m), draw(self.start_y_m));
                Shot {
                    start,
                    aim_x_m: draw(self.aim_x_m),
                    speed_mps: draw(self.speed_mps),
                }
            })
            .collect())
    }
}

/// Slow balls starting close in front of the keeper's kicker, where the
/// kicker hides them from the omni camera (issue 22; the report: "closer than
/// 0.7 m and right in front of the goalkeeper"), rolling towards the goal.
/// The shot sets above never start there: every shot a keeper meets crosses
/// that region only in its last few tenths of a second.
///
/// Each ball lies on a bearing from the goal centre, `distance_m` beyond the
/// keeper's start on that bearing (the experiments' [`ArcStart`], kicker
/// outward: so right in front of the kicker), and rolls at `speed_mps`
/// towards a point of the goal line. The slowest stop within centimetres:
/// a ball lying in front of the kicker, for the keeper to reach or leave.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KickerBallConfig {
    /// Ball centre ahead of the keeper's centre, m: from the start's
    /// `ball_gap_m` (closer, the keeper would be placed further back) up.
    /// Default: `[0.5,0.7]`.
    pub distance_m: [f64; 2],
    /// Bearing from the goal centre, rad (π/2: straight out). Default: `[0.35,2.79]`.
    pub bearing_rad: [f64; 2],
    /// Aim x range, m (inside the mouth). Default: `[-0.89,0.89]`.
    pub aim_x_m: [f64; 2],
    /// Speed range, m/s. Default: `[0.2,1.5]`.
    pub speed_mps: [f64; 2],
}

impl Default for KickerBallConfig {
    fn default() -> Self {
        Self {
            distance_m: [0.5, 0.7],
            bearing_rad: [0.35, 2.79],
            aim_x_m: [-0.89, 0.89],
            speed_mps: [0.2, 1.5],
        }
    }
}

impl KickerBallConfig {
    /// `count` balls drawn from `seed` (ChaCha8) in front of the kicker of a
    /// keeper started by `start`.
    ///
    /// # Errors
    /// A range that is not finite and ordered, a distance closer than
    /// `start.ball_gap_m` or past 2 m, a bearing outside (0, π), an aim
    /// past `ceiling::FIELD_M`, a speed not positive or past
    /// `ceiling::BALL_SPEED_MPS`.
    pub fn shots(&self, start: &ArcStart, count: usize, seed: u64) -> Result<Vec<Shot>, SimError> {
        let [near, _] = bounds::range_in("kicker_balls.distance_m", self.distance_m, 0.0..=2.0)?;
        bounds::require(
            "kicker_balls.distance_m",
            near,
            near >= start.ball_gap_m,
            "must start at the keeper's start gap (the ball would push the keeper back)",
        )?;
        // (0, π): on the field side of the goal line.
        bounds::range_in(
            "kicker_balls.bearing_rad",
            self.bearing_rad,
            Interval::open(0.0, std::f64::consts::PI),
        )?;
        bounds::range_in(
            "kicker_balls.aim_x_m",
            self.aim_x_m,
            -ceiling::FIELD_M..=ceiling::FIELD_M,
        )?;
        bounds::range_in(
            "kicker_balls.speed_mps",
            self.speed_mps,
            Interval::above(0.0, ceiling::BALL_SPEED_MPS),
        )?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |range| uniform(&mut rng, range);
        Ok((0..count)
            .map(|_| {
                let (b, d) = (draw(self.bearing_rad), draw(self.distance_m));
                let r = start.radius_m + d;
                Shot {
                    start: Point2::new(r * b.cos(), r * b.sin()),
                    aim_x_m: draw(self.aim_x_m),
                    speed_mps: draw(self.speed_mps),
                }
            })
            .collect())
    }
}

/// A uniform draw from `[low, high)` (`low` itself for an empty range): the
/// one draw of every seeded set of balls.
pub fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_grid_has_625_shots_aimed_inside_the_mouth() {
        let shots = GridConfig::default().shots().unwrap();
        assert_eq!(shots.len(), 625);
        assert!(shots.iter().all(|s| s.aim_x_m.abs() < 1.0 && (s.velocity().norm() - s.speed_mps).abs() < 1e-12));
    }

    #[test]
    fn kicker_balls_lie_in_front_of_the_kicker_of_the_keeper_the_start_places() {
        let start = ArcStart {
            radius_m: 0.8,
            alpha_star_rad: -std::f64::consts::FRAC_PI_2,
            ball_gap_m: 0.46,
        };
        let c = KickerBallConfig::default();
        let shots = c.shots(&start, 200, 7).unwrap();
        assert_eq!(shots, c.shots(&start, 200, 7).unwrap());
        let sector = field::BlindSector::default();
        for s in &shots {
            let keeper = start.for_shot(s);
            let to_robot: field::Transform<Goal, field::Robot> = keeper.robot_to_frame().inverse();
            let p = to_robot.point(s.start);
            // On the kicker's axis, 0.5-0.7 m out: inside the default sector.
            assert!(
                sector.hides(p) && p.x.abs() < 1e-9 && (0.5..0.7).contains(&p.y),
                "{p:?}"
            );
            assert!((0.2..1.5).contains(&s.speed_mps) && s.aim_x_m.abs() < 0.89);
        }
        // A ball closer than the start's gap would move the keeper back.
        let near = KickerBallConfig {
            distance_m: [0.3, 0.7],
            ..c
        };
        let e = near.shots(&start, 1, 0).unwrap_err().to_string();
        assert!(e.contains("kicker_balls.distance_m"), "{e}");
        let fast = KickerBallConfig {
            speed_mps: [0.2, 1e300],
            ..c
        };
        assert!(fast.shots(&start, 1, 0).is_err());
    }

    #[test]
    fn monte_carlo_is_reproducible_and_in_range() {
        let c = MonteCarloConfig::default();
        let a = c.shots(100, 7).unwrap();
        assert_eq!(a, c.shots(100, 7).unwrap());
        assert_ne!(a, c.shots(100, 8).unwrap());
        assert!(
            a.iter()
                .all(|s| (2.0..4.0).contains(&s.speed_mps) && s.start.y >= 1.5)
        );
        let bad = MonteCarloConfig {
            speed_mps: [4.0, 2.0],
            ..c
        };
        assert!(bad.shots(1, 0).is_err());
        // Finite but off any field: refused with the setting's name.
        for bad in [
            MonteCarloConfig {
                start_x_m: [-1e300, 2.5],
                ..c
            },
            MonteCarloConfig {
                aim_x_m: [-0.89, 1e6],
                ..c
            },
            MonteCarloConfig {
                start_y_m: [1.5, 1e300],
                ..c
            },
            MonteCarloConfig {
                speed_mps: [2.0, 1e300],
                ..c
            },
        ] {
            let e = bad.shots(1, 0).unwrap_err().to_string();
            assert!(e.contains("monte_carlo."), "{e}");
        }
    }
}
