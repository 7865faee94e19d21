//! What the gap between two shots lets a keeper know, and what that can save.
//!
//! In the consecutive-shot mode with the teleported ball, the next ball
//! appears at its kick point `gap_s` before the kick, the keeper at rest where
//! the last shot left it. In the gap it can know where the ball lies (the kick
//! point), not where it will be kicked (the aim, the speed). This bounds every
//! keeper that does not know more: standing at rest at a pose p when the ball
//! appears, it can be at rest (the mode stops the body at the kick) anywhere
//! its drive reaches from p in the gap, chosen knowing the kick point, and from
//! there it meets the shot at best as the drive bound does (told the shot by
//! the kick's own frames). So each kick point k of a shot set scores at most
//!
//!   best_k(p) = max over poses s reachable from p in the gap of the number of
//!               k's shots the drive bound saves from s,
//!
//! and a keeper standing at p for every next ball saves at most
//! B(p) = Σ_k best_k(p) of the set. A keeper whose pose when a ball appears
//! does not depend on that ball (shots in an order it does not know) saves, on
//! average, at most max over p of B(p).
//!
//! Poses are taken on a grid of cells. With `covering`, each cell's count is
//! the drive bound for every start in the cell at once
//! ([`crate::DriveOracle::covering`]) and the reach from a cell is widened by
//! the cells' spread on both ends, so the figure bounds every pose in the
//! grid's area, not only its cell centres; without, it is the bound at the
//! centres (a tighter estimate, not a bound between them).

use std::collections::BTreeMap;

use field::{Goal, Point2, Pose2};
use rayon::prelude::*;
use serde::Serialize;
use sim::{Shot, shot_seed};

use crate::oracle::{DriveLimits, ShotQuery, StartSpread};
use crate::{Experiment, ExperimentError, SeriesConfig};

/// The poses the bound is taken over: square cells of side `step_m` tiling a
/// rectangle of the goal frame from its lower corner (the last row and column
/// may reach past its far sides), each cell with `headings` headings over a
/// turn.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseGrid {
    /// The rectangle across the goal, m (goal frame x).
    pub x_m: [f64; 2],
    /// … and out from the goal line, m (goal frame y).
    pub y_m: [f64; 2],
    /// Cell side, m.
    pub step_m: f64,
    /// Headings per turn.
    pub headings: usize,
}

impl Default for PoseGrid {
    /// The area in front of the goal where a keeper stands: 1.5 m either side
    /// of its axis, from 0.2 m (short of the body's half width: the body
    /// cannot cross the goal line) to 2 m out; 5 cm cells, 32 headings.
    fn default() -> Self {
        Self {
            x_m: [-1.5, 1.5],
            y_m: [0.2, 2.0],
            step_m: 0.05,
            headings: 32,
        }
    }
}

impl PoseGrid {
    /// The grids [`Experiment::kick_point_bound_nested`] bounds a field of
    /// half width `half_width_m` and length `length_m` with: the whole field
    /// in 10 cm cells (16 headings), the area in front of the goal
    /// ([`Self::default`]), and where a keeper saves most (0.4 m either side
    /// of the goal's axis, 0.2–0.6 m out) in 2.5 cm cells (64 headings).
    #[must_use]
    pub fn levels(half_width_m: f64, length_m: f64) -> [Self; 3] {
        [
            Self {
                x_m: [-half_width_m, half_width_m],
                y_m: [0.2, length_m],
                step_m: 0.1,
                headings: 16,
            },
            Self::default(),
            Self {
                x_m: [-0.4, 0.4],
                y_m: [0.2, 0.6],
                step_m: 0.025,
                headings: 64,
            },
        ]
    }
}

/// At most this many cells (poses × headings) in a grid, its margin included.
const MAX_CELLS: usize = 2_000_000;

impl PoseGrid {
    fn validate(&self) -> Result<(), ExperimentError> {
        let ordered = |[a, b]: [f64; 2]| a.is_finite() && b.is_finite() && a <= b;
        bounds::require(
            "grid.x_m",
            self.x_m[0],
            ordered(self.x_m) && self.x_m[0].abs() <= 10.0 && self.x_m[1].abs() <= 10.0,
            "must be an ordered pair within 10 m of the goal's axis",
        )?;
        bounds::require(
            "grid.y_m",
            self.y_m[0],
            ordered(self.y_m) && self.y_m[0] >= 0.0 && self.y_m[1] <= 20.0,
            "must be an ordered pair from 0 to 20 m out",
        )?;
        bounds::positive_at_most("grid.step_m", self.step_m, 1.0)?;
        bounds::require(
            "grid.headings",
            self.headings as f64,
            (1..=360).contains(&self.headings),
            "must be from 1 to 360",
        )?;
        Ok(())
    }

    /// Cells along x and y, from the first centre on.
    #[must_use]
    pub fn counts(&self) -> [usize; 2] {
        [self.x_m, self.y_m].map(|[a, b]| (((b - a) / self.step_m - 1e-9).ceil() as usize).max(1))
    }

    /// The rectangle its cells cover: [x0, x1], [y0, y1], m.
    #[must_use]
    pub fn covered_m(&self) -> [[f64; 2]; 2] {
        let [nx, ny] = self.counts();
        [(self.x_m[0], nx), (self.y_m[0], ny)].map(|(a, n)| [a, a + n as f64 * self.step_m])
    }

    /// The centre of cell (i, j), counted from the rectangle's lower corner.
    fn centre(&self, i: isize, j: isize) -> Point2<Goal> {
        Point2::new(
            self.x_m[0] + (i as f64 + 0.5) * self.step_m,
            self.y_m[0] + (j as f64 + 0.5) * self.step_m,
        )
    }

    /// Whether the cell centred at (x, y) lies inside `area`.
    fn cell_inside(&self, x: f64, y: f64, area: [[f64; 2]; 2]) -> bool {
        let h = 0.5 * self.step_m;
        let eps = 1e-9;
        x - h >= area[0][0] - eps
            && x + h <= area[0][1] + eps
            && y - h >= area[1][0] - eps
            && y + h <= area[1][1] + eps
    }

    fn heading_step_rad(&self) -> f64 {
        std::f64::consts::TAU / self.headings as f64
    }
}

/// How far a body at rest can get in `gap_s`, as the drive bound counts it (a
/// speed at most k × rate × step in the k-th plant step): (centre, heading).
#[must_use]
pub fn gap_reach(limits: DriveLimits, gap_s: f64) -> (f64, f64) {
    let steps = plant_steps(limits, gap_s);
    let moved = |max: f64, rate: f64| {
        (1..=steps)
            .map(|k| step_top(max, rate, limits.step_s, k) * limits.step_s)
            .sum::<f64>()
    };
    (
        moved(limits.max_speed_mps, limits.max_accel_mps2),
        moved(limits.max_turn_radps, limits.max_turn_accel_radps2),
    )
}

fn plant_steps(limits: DriveLimits, gap_s: f64) -> usize {
    (gap_s / limits.step_s - 1e-9).ceil().max(0.0) as usize
}

/// The top speed in the k-th plant step from rest.
fn step_top(max: f64, rate: f64, step_s: f64, k: usize) -> f64 {
    max.min(rate * step_s * k as f64)
}

/// Directions the gap's reach is bounded in, relative to the start heading.
const DIRECTIONS: usize = 32;

/// The support of where the centre of a body at rest can get in `gap_s`, in
/// each of [`DIRECTIONS`] directions relative to its heading (direction j at
/// 2πj / [`DIRECTIONS`]), its heading already off by up to `turned_rad`: a
/// centre moves only along its heading (forwards or backwards), so off the
/// axis it gets only as far as the turn allows, as the drive bound counts it
/// (each plant step at its top speed and its turn at the step's end).
#[must_use]
pub fn gap_support(limits: DriveLimits, gap_s: f64, turned_rad: f64) -> [f64; DIRECTIONS] {
    let mut support = [0.0; DIRECTIONS];
    let mut turned = turned_rad;
    for k in 1..=plant_steps(limits, gap_s) {
        let dt = limits.step_s;
        let speed = step_top(limits.max_speed_mps, limits.max_accel_mps2, dt, k);
        turned += step_top(limits.max_turn_radps, limits.max_turn_accel_radps2, dt, k) * dt;
        for (j, d) in support.iter_mut().enumerate() {
            let psi = std::f64::consts::TAU * j as f64 / DIRECTIONS as f64;
            let m = psi.rem_euclid(std::f64::consts::PI);
            let off = m.min(std::f64::consts::PI - m);
            let reach = if turned >= off {
                1.0
            } else {
                (off - turned).cos()
            };
            *d += speed * reach * dt;
        }
    }
    support
}

/// One pose's bound.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseBound {
    /// The pose (a cell's centre) when the next ball appears.
    pub pose: Pose2<Goal>,
    /// Threatening shots of the set it can save at most.
    pub saved: usize,
}

/// The bound over a grid ([`Experiment::kick_point_bound`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KickPointBound {
    /// The grid.
    pub grid: PoseGrid,
    /// Whether it bounds every pose of the grid's area (cells covered), or
    /// only its centres.
    pub covering: bool,
    /// The gap, s.
    pub gap_s: f64,
    /// How far a body at rest gets in it, m ([`gap_reach`]).
    pub gap_reach_m: f64,
    /// How far it turns in it, rad.
    pub gap_turn_rad: f64,
    /// Shots kicked after a gap (all but each series' first).
    pub gap_shots: usize,
    /// Threatening ones among them.
    pub threats: usize,
    /// Kick points of the set.
    pub kick_points: usize,
    /// The drive bound at rest at the best cell, told by the kick's frames
    /// (no gap motion): the series' own bound for a keeper standing there.
    pub standing: PoseBound,
    /// The best poses, best first (ties in grid order).
    pub best: Vec<PoseBound>,
    /// Per position of the grid, the best over its headings: (x, y, saved).
    pub map: Vec<(f64, f64, usize)>,
}

/// How far the gap reaches on a grid: the offsets a cell's bound looks at.
#[derive(Clone, Copy, Debug)]
struct Reach {
    gap_s: f64,
    reach_m: f64,
    turn_rad: f64,
    spread: StartSpread,
    /// From a cell, the cells whose centres lie this near (and within `dh`
    /// heading steps): the gap's reach widened by the spread at both ends.
    near_m: f64,
    /// The margin of cells around the grid, and the heading steps.
    r: isize,
    dh: isize,
    /// [`gap_support`] from a start off by the spread's heading, widened by
    /// the spread at both ends.
    support: [f64; DIRECTIONS],
}

impl Reach {
    fn new(
        exp: &Experiment,
        grid: PoseGrid,
        series: &SeriesConfig,
        covering: bool,
    ) -> Result<Self, ExperimentError> {
        grid.validate()?;
        let series = series.validate()?;
        // The bound is for a ball that appears at its kick point and a body
        // stopped at each gap's start and kick.
        let refuse = |name| sim::SimError::Config {
            name,
            reason: "must be unset for the kick-point bound (a teleported ball, a body stopped at each gap's start and kick)",
        };
        if series.ball_return_mps.is_some() {
            return Err(refuse("series.ball_return_mps").into());
        }
        if series.carry_motion {
            return Err(refuse("series.carry_motion").into());
        }
        let gap_s = series.gap_s;
        let (reach_m, turn_rad) = gap_reach(exp.bounds().drive_limits(), gap_s);
        let h_step = grid.heading_step_rad();
        let spread = if covering {
            StartSpread {
                position_m: grid.step_m * std::f64::consts::FRAC_1_SQRT_2,
                heading_rad: 0.5 * h_step,
            }
        } else {
            StartSpread::default()
        };
        let near_m = reach_m + 2.0 * spread.position_m;
        let support = gap_support(exp.bounds().drive_limits(), gap_s, spread.heading_rad)
            .map(|d| d + 2.0 * spread.position_m);
        let turn = turn_rad + 2.0 * spread.heading_rad;
        let r = (near_m / grid.step_m + 1e-9).floor() as isize;
        let dh = ((turn / h_step + 1e-9).floor() as isize).min(grid.headings as isize / 2);
        let [nx, ny] = grid.counts();
        let states = (nx + 2 * r as usize) * (ny + 2 * r as usize) * grid.headings;
        bounds::require(
            "grid",
            states as f64,
            states <= MAX_CELLS,
            "must have at most two million cells with its margin",
        )?;
        Ok(Self {
            gap_s,
            reach_m,
            turn_rad,
            spread,
            near_m,
            r,
            dh,
            support,
        })
    }

    /// Positions evaluated: the grid's and its margin's.
    fn positions(&self, grid: PoseGrid) -> usize {
        let [nx, ny] = grid.counts();
        let m = 2 * self.r as usize;
        (nx + m) * (ny + m)
    }
}

impl Experiment {
    /// How many times [`Self::kick_point_bound`] calls its `progress` for
    /// these arguments (positions of the grid and its margin).
    ///
    /// # Errors
    /// As [`Self::kick_point_bound`].
    pub fn kick_point_work(
        &self,
        grid: PoseGrid,
        series: &SeriesConfig,
        covering: bool,
    ) -> Result<usize, ExperimentError> {
        Ok(Reach::new(self, grid, series, covering)?.positions(grid))
    }

    /// The bound described in [`crate::gap_knowledge`] for `shots` played as
    /// `series` (each series' first shot, after no gap, left out), over
    /// `grid`; `covering` makes it hold for every pose in the grid's area.
    /// `progress` is called once per position of the grid and its margin.
    ///
    /// # Errors
    /// A bad grid or series setting, a rolled-back ball or a carried motion,
    /// a grid of more than two million cells with its margin.
    pub fn kick_point_bound(
        &self,
        shots: &[Shot],
        series: &SeriesConfig,
        grid: PoseGrid,
        covering: bool,
        progress: &(dyn Fn() + Sync),
    ) -> Result<KickPointBound, ExperimentError> {
        let reach = Reach::new(self, grid, series, covering)?;
        let (r, dh, spread) = (reach.r, reach.dh, reach.spread);
        let h_step = grid.heading_step_rad();
        let oracle = self.bounds().drive_covering(&self.setup, spread)?;
        // Per heading of the cell, the cells within the gap's reach: the
        // offset's projection on each direction (relative to the heading) no
        // more than the support there.
        let disc: Vec<[isize; 2]> = (-r..=r)
            .flat_map(|i| (-r..=r).map(move |j| [i, j]))
            .filter(|&[i, j]| grid.step_m * (i as f64).hypot(j as f64) <= reach.near_m + 1e-9)
            .collect();
        let offsets: Vec<Vec<[isize; 2]>> = (0..grid.headings)
            .map(|h| {
                let heading = h as f64 * h_step;
                disc.iter()
                    .copied()
                    .filter(|&[i, j]| {
                        let (x, y) = (i as f64 * grid.step_m, j as f64 * grid.step_m);
                        reach.support.iter().enumerate().all(|(k, &d)| {
                            let psi =
                                heading + std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
                            x * psi.cos() + y * psi.sin() <= d + 1e-9
                        })
                    })
                    .collect()
            })
            .collect();
        // The state grid: the pose grid with a margin of r cells.
        let [nx, ny] = grid.counts();
        let (sx, sy) = (nx + 2 * r as usize, ny + 2 * r as usize);
        let nh = grid.headings;
        let centre = |i: usize, j: usize| grid.centre(i as isize - r, j as isize - r);
        // Shots by kick point, with when the drive bound knows each.
        let mut groups: BTreeMap<[u64; 2], Vec<(usize, f64)>> = BTreeMap::new();
        // A series' first shot starts on its arc, after no gap.
        let per_series = series.shots_per_series.max(1);
        for (n, shot) in shots
            .iter()
            .enumerate()
            .filter(|(n, _)| n % per_series != 0)
        {
            let seed = shot_seed(self.config().seed, n as u64);
            groups
                .entry([shot.start.x.to_bits(), shot.start.y.to_bits()])
                .or_default()
                .push((n, self.bounds().frames_knowledge_s(&self.setup, seed)));
        }
        let groups: Vec<Vec<(usize, f64)>> = groups.into_values().collect();
        let (radius, friction) = (self.setup.ball.radius_m, self.setup.ball.friction_mps2);
        let threat = |n: usize| {
            oracle
                .can_save(
                    &ShotQuery::new(&shots[n], radius, friction, 0.0),
                    Pose2::default(),
                )
                .is_some()
        };
        let threats = groups.iter().flatten().filter(|&&(n, _)| threat(n)).count();
        let gap_shots = groups.iter().map(Vec::len).sum();
        // saved[((i · sy + j) · nh + h) · groups + g]: group g's shots saved
        // from cell (i, j, h).
        let g_count = groups.len();
        let saved: Vec<u16> = (0..sx * sy)
            .into_par_iter()
            .flat_map_iter(|ij| {
                let (i, j) = (ij / sy, ij % sy);
                let p = centre(i, j);
                let (oracle, groups) = (&oracle, &groups);
                let row: Vec<u16> = (0..nh)
                    .flat_map(|h| {
                        let pose = Pose2::new(p, h as f64 * h_step);
                        groups.iter().map(move |group| {
                            group
                                .iter()
                                .filter(|&&(n, knows_s)| {
                                    oracle.can_save(
                                        &ShotQuery::new(&shots[n], radius, friction, knows_s),
                                        pose,
                                    ) == Some(true)
                                })
                                .count() as u16
                        })
                    })
                    .collect();
                progress();
                row
            })
            .collect();
        let cell = |i: usize, j: usize, h: usize| ((i * sy + j) * nh + h) * g_count;
        let bound_at = |i: usize, j: usize, h: usize| -> usize {
            (0..g_count)
                .map(|g| {
                    let mut best = 0;
                    for &[di, dj] in &offsets[h] {
                        let (a, b) = (i as isize + r + di, j as isize + r + dj);
                        for k in -dh..=dh {
                            let hk = (h as isize + k).rem_euclid(nh as isize) as usize;
                            best = best.max(saved[cell(a as usize, b as usize, hk) + g]);
                        }
                    }
                    usize::from(best)
                })
                .sum()
        };
        let pose_of = |c: usize| {
            let (i, j, h) = (c / (ny * nh), (c / nh) % ny, c % nh);
            (i + r as usize, j + r as usize, h)
        };
        let bounds_at: Vec<usize> = (0..nx * ny * nh)
            .into_par_iter()
            .map(|c| {
                let (i, j, h) = pose_of(c);
                bound_at(i - r as usize, j - r as usize, h)
            })
            .collect();
        let bound = |c: usize| {
            let (i, j, h) = pose_of(c);
            PoseBound {
                pose: Pose2::new(centre(i, j), h as f64 * h_step),
                saved: bounds_at[c],
            }
        };
        let map = bounds_at
            .chunks(nh)
            .enumerate()
            .map(|(ij, hs)| {
                let p = bound(ij * nh).pose.position;
                (p.x, p.y, hs.iter().copied().max().unwrap_or(0))
            })
            .collect();
        // Best first, ties in grid order.
        let mut order: Vec<usize> = (0..bounds_at.len()).collect();
        order.sort_by(|&a, &b| bounds_at[b].cmp(&bounds_at[a]));
        // `counts` gives every grid a cell at least.
        bounds::require("grid", 0.0, !order.is_empty(), "must have a cell")?;
        let top = order[0];
        // The best cell's own count: standing there through the gap.
        let standing = {
            let (i, j, h) = pose_of(top);
            PoseBound {
                pose: bound(top).pose,
                saved: (0..g_count)
                    .map(|g| usize::from(saved[cell(i, j, h) + g]))
                    .sum(),
            }
        };
        let all: Vec<PoseBound> = order.iter().take(10).map(|&c| bound(c)).collect();
        Ok(KickPointBound {
            grid,
            covering,
            gap_s: reach.gap_s,
            gap_reach_m: reach.reach_m,
            gap_turn_rad: reach.turn_rad,
            gap_shots,
            threats,
            kick_points: g_count,
            standing,
            best: all,
            map,
        })
    }
}

impl KickPointBound {
    /// The best position of the map whose cell does not lie inside `area`.
    #[must_use]
    pub fn best_outside(&self, area: [[f64; 2]; 2]) -> Option<(f64, f64, usize)> {
        self.map
            .iter()
            .filter(|&&(x, y, _)| !self.grid.cell_inside(x, y, area))
            .copied()
            .max_by_key(|&(_, _, saved)| saved)
    }
}

/// Bounds on nested grids, coarse to fine ([`Experiment::kick_point_bound_nested`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NestedBound {
    /// Each grid's bound (covering).
    pub levels: Vec<KickPointBound>,
    /// Per grid but the last, its best position outside the next grid's
    /// area: (x, y, saved).
    pub outside_next: Vec<Option<(f64, f64, usize)>>,
    /// The bound for every pose of the first grid's area: the largest of the
    /// last grid's best and every `outside_next`.
    pub saved: usize,
}

impl Experiment {
    /// [`Self::kick_point_bound`] covering each of `grids`, coarse to fine:
    /// each grid's cells that do not lie inside the next one's area, and all
    /// of the last one's, bound every pose of the first grid's area between
    /// them, with each cell as small as where it matters needs.
    ///
    /// # Errors
    /// No grid; as [`Self::kick_point_bound`].
    pub fn kick_point_bound_nested(
        &self,
        shots: &[Shot],
        series: &SeriesConfig,
        grids: &[PoseGrid],
        progress: &(dyn Fn() + Sync),
    ) -> Result<NestedBound, ExperimentError> {
        let levels = grids
            .iter()
            .map(|&g| self.kick_point_bound(shots, series, g, true, progress))
            .collect::<Result<Vec<_>, _>>()?;
        let outside_next: Vec<_> = levels
            .windows(2)
            .map(|w| w[0].best_outside(w[1].grid.covered_m()))
            .collect();
        bounds::require(
            "grids",
            grids.len() as f64,
            !grids.is_empty(),
            "must name a grid",
        )?;
        let last = levels
            .last()
            .and_then(|l| l.best.first())
            .map_or(0, |b| b.saved);
        let saved = outside_next
            .iter()
            .flatten()
            .map(|&(_, _, s)| s)
            .fold(last, usize::max);
        Ok(NestedBound {
            levels,
            outside_next,
            saved,
        })
    }
}
