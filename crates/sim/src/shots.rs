//! Shot sets: the report's 625-shot grid (reconstructed) and seeded Monte Carlo.

use field::{Goal, Point2, Vector2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::SimError;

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
    if values
        .iter()
        .any(|v| !v.is_finite() || (positive && *v <= 0.0))
    {
        return Err(SimError::Config {
            name,
            reason: if positive {
                "values must be positive and finite"
            } else {
                "values must be finite"
            },
        });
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
    pub fn shots(&self, count: usize, seed: u64) -> Result<Vec<Shot>, SimError> {
        for (name, [lo, hi]) in [
            ("monte_carlo.start_x_m", self.start_x_m),
            ("monte_carlo.start_y_m", self.start_y_m),
            ("monte_carlo.aim_x_m", self.aim_x_m),
            ("monte_carlo.speed_mps", self.speed_mps),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(SimError::Config {
                    name,
                    reason: "must be a finite range [low, high]",
                });
            }
        }
        if self.start_y_m[0] <= 0.0 || self.speed_mps[0] <= 0.0 {
            return Err(SimError::Config {
                name: "monte_carlo",
                reason: "starts must be in front of the goal, speeds positive",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |[lo, hi]: [f64; 2]| {
            if hi > lo {
                rng.random_range(lo..hi)
            } else {
                lo
            }
        };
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
    }
}
