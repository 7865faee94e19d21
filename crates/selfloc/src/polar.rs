//! The polar sampling grid, goal segmentation, contour and the centre-constrained
//! Hough accumulator (stages 1 and 2).

use std::f64::consts::PI;

use omnivision::{Calibration, ColourClass, ColourTable, RgbView};

/// Marks a grid cell that falls outside the image.
const OUTSIDE: u32 = u32::MAX;

/// Rows at the rim where the distant (opponent) goal is looked for.
pub(crate) const RIM_ROWS: usize = 6;

/// A polar grid of `columns` bearings × `rows` radii, one pixel apart radially.
#[derive(Clone, Debug)]
pub(crate) struct PolarGrid {
    pub columns: usize,
    pub rows: usize,
    /// Radius of row 0, pixels.
    pub rho0_px: f64,
    /// Byte offset of each cell's pixel, column-major (a column is contiguous).
    offsets: Vec<u32>,
    /// Floor distance of each row's radius (NaN beyond the table).
    pub row_distance_m: Vec<f64>,
    /// dD/dρ at each row, metres per pixel.
    pub row_slope_m_per_px: Vec<f64>,
}

impl PolarGrid {
    pub fn new(cal: &Calibration, columns: usize) -> Self {
        let rho0 = cal.body_radius_px() + 1.0;
        let rho_end = cal.rim_radius_px() - 1.5;
        let rows = ((rho_end - rho0).floor().max(0.0) as usize) + 1;
        let (w, h) = (cal.width_px(), cal.height_px());
        let mut offsets = Vec::with_capacity(columns * rows);
        for k in 0..columns {
            let bearing = Self::bearing_of(columns, k);
            for j in 0..rows {
                let p = cal.polar_pixel(rho0 + j as f64, bearing);
                let (u, v) = (p.u.round(), p.v.round());
                let inside = u >= 0.0 && v >= 0.0 && u < f64::from(w) && v < f64::from(h);
                offsets.push(if inside {
                    3 * (v as u32 * w + u as u32)
                } else {
                    OUTSIDE
                });
            }
        }
        let row_distance_m = (0..rows)
            .map(|j| cal.distance_at_radius(rho0 + j as f64).unwrap_or(f64::NAN))
            .collect();
        let row_slope_m_per_px = (0..rows)
            .map(|j| cal.metres_per_pixel_at(rho0 + j as f64).unwrap_or(f64::NAN))
            .collect();
        Self {
            columns,
            rows,
            rho0_px: rho0,
            offsets,
            row_distance_m,
            row_slope_m_per_px,
        }
    }

    /// Robot-frame bearing of column `k`'s centre.
    pub fn bearing_of(columns: usize, k: usize) -> f64 {
        -PI + (k as f64 + 0.5) * (2.0 * PI / columns as f64)
    }

    /// Column width, radians.
    pub fn step_rad(&self) -> f64 {
        2.0 * PI / self.columns as f64
    }

    /// Floor distance at a fractional row (linear between rows); NaN outside.
    pub fn distance_at_row(&self, row: f64) -> f64 {
        let j = row.floor();
        if j < 0.0 || (j as usize + 1) >= self.rows {
            return f64::NAN;
        }
        let (a, b) = (
            self.row_distance_m[j as usize],
            self.row_distance_m[j as usize + 1],
        );
        a + (row - j) * (b - a)
    }
}

/// Per-column results of the segmentation pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ColumnStats {
    /// Cells of the own goal's colour.
    pub goal_cells: u32,
    /// First row of two consecutive goal cells (the goal's foot), if any.
    pub first_goal_row: Option<u16>,
    /// Black cells (robots, pole bases).
    pub black_cells: u32,
    /// First row of two consecutive black cells, if any.
    pub first_black_row: Option<u16>,
    /// Cells of the opponent goal's colour among the rim rows.
    pub far_goal_rim_cells: u32,
}

/// Buffers of stages 1–2, reused across frames.
#[derive(Clone, Debug)]
pub(crate) struct Segmentation {
    /// Class of each cell, column-major.
    pub classes: Vec<ColourClass>,
    pub stats: Vec<ColumnStats>,
    /// Hough votes for the line between column k and k+1 with the goal on the
    /// counter-clockwise side (k+1), and on the clockwise side (k).
    pub votes_ccw: Vec<u32>,
    pub votes_cw: Vec<u32>,
}

impl Segmentation {
    pub fn new(grid: &PolarGrid) -> Self {
        Self {
            classes: vec![ColourClass::Unknown; grid.columns * grid.rows],
            stats: vec![ColumnStats::default(); grid.columns],
            votes_ccw: vec![0; grid.columns],
            votes_cw: vec![0; grid.columns],
        }
    }

    /// Stage 1a: classify every cell and summarize each column. Returns the number
    /// of goal cells.
    pub fn segment(
        &mut self,
        grid: &PolarGrid,
        table: &ColourTable,
        frame: RgbView<'_>,
        goal: ColourClass,
        far_goal: ColourClass,
    ) -> u32 {
        let data = frame.data();
        let rows = grid.rows;
        let mut total = 0;
        for ((cells, offsets), stats) in self
            .classes
            .chunks_exact_mut(rows)
            .zip(grid.offsets.chunks_exact(rows))
            .zip(self.stats.iter_mut())
        {
            let mut s = ColumnStats::default();
            let mut previous_goal = false;
            let mut previous_black = false;
            for (j, (cell, &off)) in cells.iter_mut().zip(offsets).enumerate() {
                let class = match data.get(off as usize..off as usize + 3) {
                    Some(&[r, g, b]) => table.class(r, g, b),
                    _ => ColourClass::Unknown,
                };
                *cell = class;
                let is_goal = class == goal;
                if is_goal {
                    s.goal_cells += 1;
                    if previous_goal && s.first_goal_row.is_none() {
                        s.first_goal_row = Some((j - 1) as u16);
                    }
                } else if class == ColourClass::Black {
                    s.black_cells += 1;
                    if previous_black && s.first_black_row.is_none() {
                        s.first_black_row = Some((j - 1) as u16);
                    }
                } else if class == far_goal && j + RIM_ROWS >= rows {
                    s.far_goal_rim_cells += 1;
                }
                previous_goal = is_goal;
                previous_black = class == ColourClass::Black;
            }
            total += s.goal_cells;
            *stats = s;
        }
        total
    }

    /// Stage 1b + 2: the contour (goal cells whose angular neighbour is not goal)
    /// voting for the line through the centre between the two columns. Returns the
    /// number of contour cells.
    pub fn vote(&mut self, grid: &PolarGrid, goal: ColourClass) -> u32 {
        let rows = grid.rows;
        let n = grid.columns;
        let mut total = 0;
        for k in 0..n {
            let next = (k + 1) % n;
            let (a, b) = (
                &self.classes[k * rows..(k + 1) * rows],
                &self.classes[next * rows..(next + 1) * rows],
            );
            let (mut ccw, mut cw) = (0, 0);
            for (&x, &y) in a.iter().zip(b) {
                let (gx, gy) = (x == goal, y == goal);
                ccw += u32::from(!gx && gy);
                cw += u32::from(gx && !gy);
            }
            self.votes_ccw[k] = ccw;
            self.votes_cw[k] = cw;
            total += ccw + cw;
        }
        total
    }

    /// The class of cell (k, j).
    pub fn class(&self, grid: &PolarGrid, k: usize, j: usize) -> ColourClass {
        self.classes
            .get(k * grid.rows + j)
            .copied()
            .unwrap_or_default()
    }
}
