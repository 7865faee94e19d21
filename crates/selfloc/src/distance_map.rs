//! The field lines' distance map: the distance from every floor point to the
//! nearest line centre, sampled once on a grid (the Tribots / CAMBADA approach),
//! so the tracker matches a line point by a bilinear look-up instead of a search
//! over the line segments.

use field::{Point2, Vector2, World};

use crate::field_lines::FieldLines;

/// Grid spacing, metres: a quarter of the narrowest line, so the interpolated
/// distance is off by well under a centimetre away from the lines' centres.
const CELL_M: f64 = 0.02;

/// Distances to the nearest line centre on a regular grid over the field and its
/// surroundings; outside the grid the distance is unknown.
#[derive(Clone, Debug)]
pub(crate) struct DistanceMap {
    x0: f64,
    y0: f64,
    columns: usize,
    rows: usize,
    distance_m: Vec<f32>,
}

impl DistanceMap {
    /// Samples `lines` over x ∈ ±`half_x_m`, y ∈ ±`half_y_m`.
    pub fn new(lines: &FieldLines, half_x_m: f64, half_y_m: f64) -> Self {
        let columns = (2.0 * half_x_m / CELL_M).ceil() as usize + 1;
        let rows = (2.0 * half_y_m / CELL_M).ceil() as usize + 1;
        let (x0, y0) = (-half_x_m, -half_y_m);
        let mut distance_m = Vec::with_capacity(columns * rows);
        for j in 0..rows {
            for i in 0..columns {
                let w = Point2::new(x0 + i as f64 * CELL_M, y0 + j as f64 * CELL_M);
                distance_m.push(lines.residual(w).0.abs() as f32);
            }
        }
        Self {
            x0,
            y0,
            columns,
            rows,
            distance_m,
        }
    }

    /// Distance of `w` from the nearest line centre (bilinear), and its gradient;
    /// `None` outside the map or for a non-finite point.
    pub fn distance(&self, w: Point2<World>) -> Option<(f64, Vector2<World>)> {
        let (u, v) = ((w.x - self.x0) / CELL_M, (w.y - self.y0) / CELL_M);
        if !(u >= 0.0 && v >= 0.0) {
            return None;
        }
        let (i, j) = (u.floor() as usize, v.floor() as usize);
        if i + 1 >= self.columns || j + 1 >= self.rows {
            return None;
        }
        let (fu, fv) = (u - i as f64, v - j as f64);
        let at = |i: usize, j: usize| f64::from(self.distance_m[j * self.columns + i]);
        let (d00, d10, d01, d11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        let d = d00 * (1.0 - fu) * (1.0 - fv)
            + d10 * fu * (1.0 - fv)
            + d01 * (1.0 - fu) * fv
            + d11 * fu * fv;
        let gx = ((d10 - d00) * (1.0 - fv) + (d11 - d01) * fv) / CELL_M;
        let gy = ((d01 - d00) * (1.0 - fu) + (d11 - d10) * fu) / CELL_M;
        Some((d, Vector2::new(gx, gy)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use field::Field;

    #[test]
    fn map_agrees_with_the_exact_distance_away_from_the_line_centres() {
        let field = Field::default();
        let lines = FieldLines::new(&field);
        let map = DistanceMap::new(&lines, 6.5, 4.0);
        for (x, y) in [
            (-4.8, 0.2),
            (-3.3, 1.7),
            (0.3, 0.4),
            (2.2, -2.9),
            (-4.7, -1.3),
        ] {
            let w = Point2::new(x, y);
            let exact = lines.residual(w).0.abs();
            let (d, g) = map.distance(w).unwrap();
            assert_abs_diff_eq!(d, exact, epsilon = 0.01);
            // A step along the gradient changes the distance by the step.
            if exact > 0.05 {
                let (d2, _) = map.distance(w + g * 0.01).unwrap();
                assert_abs_diff_eq!(d2 - d, 0.01 * g.norm() * g.norm(), epsilon = 0.002);
                assert_abs_diff_eq!(g.norm(), 1.0, epsilon = 0.05);
            }
        }
        assert!(map.distance(Point2::new(7.0, 0.0)).is_none());
        assert!(map.distance(Point2::new(f64::NAN, 0.0)).is_none());
    }
}
