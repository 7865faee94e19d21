//! The polar sampling grid, goal segmentation, contour and the centre-constrained
//! Hough accumulator (stages 1 and 2).

use std::f64::consts::PI;

use omnivision::{Calibration, ClassMap, ColourClass};

/// Marks a grid cell that falls outside the image.
const OUTSIDE: u32 = u32::MAX;

/// A polar grid of `columns` bearings × `rows` radii, one pixel apart radially.
#[derive(Clone, Debug)]
pub(crate) struct PolarGrid {
    pub columns: usize,
    pub rows: usize,
    /// Radius of row 0, pixels.
    pub rho0_px: f64,
    /// Pixel index (v·width + u) of each cell, column-major (a column is
    /// contiguous); `OUTSIDE` beyond the frame or the classified annulus.
    offsets: Vec<u32>,
    /// (sin, cos) of each column's bearing.
    column_sin_cos: Vec<(f64, f64)>,
    /// Floor distance of each row's radius (NaN beyond the table).
    pub row_distance_m: Vec<f64>,
    /// dD/dρ at each row, metres per pixel.
    pub row_slope_m_per_px: Vec<f64>,
    /// Leading rows of each column that repeat the previous column: near the
    /// centre neighbouring columns are less than a pixel apart, so row j is sampled
    /// only every s_j columns (s_j a power of two, at most 4).
    repeated_rows: Vec<usize>,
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
                offsets.push(if inside && cal.pixel_in_annulus(u as u32, v as u32) {
                    v as u32 * w + u as u32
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
        let step = 2.0 * PI / columns as f64;
        let stride = |j: usize| {
            let arc = (rho0 + j as f64) * step;
            [4usize, 2]
                .into_iter()
                .find(|&s| s as f64 * arc <= 1.0)
                .unwrap_or(1)
        };
        let repeated_rows = (0..columns)
            .map(|k| (0..rows).take_while(|&j| k % stride(j) != 0).count())
            .collect();
        let column_sin_cos = (0..columns)
            .map(|k| Self::bearing_of(columns, k).sin_cos())
            .collect();
        Self {
            columns,
            rows,
            rho0_px: rho0,
            column_sin_cos,
            offsets,
            repeated_rows,
            row_distance_m,
            row_slope_m_per_px,
        }
    }

    /// Robot-frame bearing of column `k`'s centre.
    pub fn bearing_of(columns: usize, k: usize) -> f64 {
        -PI + (k as f64 + 0.5) * (2.0 * PI / columns as f64)
    }

    /// (sin, cos) of column `k`'s bearing ((0, 1) beyond the grid).
    pub fn column_sin_cos(&self, k: usize) -> (f64, f64) {
        self.column_sin_cos.get(k).copied().unwrap_or((0.0, 1.0))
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
}

/// Buffers of stages 1–2, reused across frames.
#[derive(Clone, Debug)]
pub(crate) struct Segmentation {
    /// Rows per column.
    rows: usize,
    /// The goal colour of the last frame.
    goal: ColourClass,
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
            rows: grid.rows,
            goal: ColourClass::Blue,
            classes: vec![ColourClass::Unknown; grid.columns * grid.rows],
            stats: vec![ColumnStats::default(); grid.columns],
            votes_ccw: vec![0; grid.columns],
            votes_cw: vec![0; grid.columns],
        }
    }

    /// Stage 1a: read every cell's class from the classified frame and summarize
    /// each column. Returns the number of goal cells.
    pub fn segment(&mut self, grid: &PolarGrid, classes: &ClassMap, goal: ColourClass) -> u32 {
        let rows = grid.rows;
        self.goal = goal;
        // One tight pass: gather the classes, and count goal cells per column.
        // Everything else about a column is looked up on demand, for the few
        // columns that need it.
        let mut total = 0;
        for k in 0..grid.columns {
            let col = k * rows;
            let repeated = grid.repeated_rows[k];
            if repeated > 0 {
                self.classes
                    .copy_within(col - rows..col - rows + repeated, col);
            }
            let mut goal_cells = self.classes[col..col + repeated]
                .iter()
                .filter(|&&c| c == goal)
                .count() as u32;
            let cells = &mut self.classes[col + repeated..col + rows];
            for (cell, &off) in cells
                .iter_mut()
                .zip(&grid.offsets[col + repeated..col + rows])
            {
                let class = classes.at(off as usize);
                goal_cells += u32::from(class == goal);
                *cell = class;
            }
            self.stats[k] = ColumnStats { goal_cells };
            total += goal_cells;
        }
        total
    }

    /// The classes of column `k`, row 0 first (empty beyond the grid).
    pub fn column(&self, k: usize) -> &[ColourClass] {
        self.classes
            .get(k * self.rows..(k + 1) * self.rows)
            .unwrap_or_default()
    }

    /// The goal's foot in column `k`: the first row of two goal cells.
    pub fn first_goal_row(&self, k: usize) -> Option<u16> {
        self.first_pair(k, self.goal)
    }

    /// First row of two consecutive cells of `class` in column `k`.
    pub fn first_pair(&self, k: usize, class: ColourClass) -> Option<u16> {
        self.column(k)
            .windows(2)
            .position(|w| w[0] == class && w[1] == class)
            .map(|j| j as u16)
    }

    /// Cells of `class` in column `k`.
    pub fn count(&self, k: usize, class: ColourClass) -> u32 {
        self.column(k).iter().filter(|&&c| c == class).count() as u32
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
            // One pass counts the cell pairs that differ in goal-ness; which
            // way each differs needs no second look: ccw − cw is the columns'
            // difference in goal cells (every goal cell of `next` beside a
            // non-goal one adds one, and the other way round takes one).
            let g = goal as u8;
            let differ: u32 = a
                .iter()
                .zip(b)
                .map(|(&x, &y)| u32::from((x as u8 == g) != (y as u8 == g)))
                .sum();
            let (here, there) = (self.stats[k].goal_cells, self.stats[next].goal_cells);
            // differ + there − here = 2·ccw ≥ 0 exactly.
            let ccw = (differ + there).saturating_sub(here) / 2;
            let cw = differ - ccw.min(differ);
            self.votes_ccw[k] = ccw;
            self.votes_cw[k] = cw;
            total += ccw + cw;
        }
        total
    }

    /// The class of cell (k, j).
    pub fn class(&self, k: usize, j: usize) -> ColourClass {
        if j >= self.rows {
            return ColourClass::Unknown;
        }
        self.classes
            .get(k * self.rows + j)
            .copied()
            .unwrap_or_default()
    }
}
