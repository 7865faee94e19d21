//! Ball detection: the largest orange blob inside the mirror annulus.

use field::{Point2, Robot};

use crate::calib::{Calibration, ImagePoint};
use crate::colour::{ColourClass, ColourTable};
use crate::view::RgbView;

/// A detected ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallObservation {
    /// Centroid of the blob, pixels.
    pub centroid: ImagePoint,
    /// Blob size, pixels.
    pub pixel_count: u32,
    /// The ball centre's floor position (below its centre), robot frame.
    pub position: Point2<Robot>,
}

/// Finds the ball without allocating after the first frame: one pass classifies
/// the annulus through the colour table, then an 8-connected flood fill runs over
/// the orange pixels only (few in any frame), in reused buffers.
#[derive(Clone, Debug)]
pub struct BallDetector {
    calibration: Calibration,
    table: ColourTable,
    ball_radius_m: f64,
    min_pixels: u32,
    /// 1 = orange and unvisited, 2 = visited, 0 = anything else; reset after each frame.
    mask: Vec<u8>,
    orange: Vec<u32>,
    stack: Vec<u32>,
}

impl BallDetector {
    /// A detector for a ball of radius `ball_radius_m` (its centre is that high),
    /// needing at least `min_pixels` orange pixels.
    #[must_use]
    pub fn new(
        calibration: Calibration,
        table: ColourTable,
        ball_radius_m: f64,
        min_pixels: u32,
    ) -> Self {
        let n = calibration.width_px() as usize * calibration.height_px() as usize;
        Self {
            calibration,
            table,
            ball_radius_m,
            min_pixels,
            mask: vec![0; n],
            orange: Vec::new(),
            stack: Vec::new(),
        }
    }

    /// The largest orange blob's centroid, mapped to the floor below the ball centre;
    /// `None` when no blob is large enough, the frame has the wrong size, or the
    /// centroid lies beyond the radial table.
    pub fn detect(&mut self, frame: RgbView<'_>) -> Option<BallObservation> {
        let cal = &self.calibration;
        let (w, h) = (cal.width_px(), cal.height_px());
        if frame.width() != w || frame.height() != h {
            return None;
        }
        let c = cal.centre();
        let (body2, rim2) = (cal.body_radius_px().powi(2), cal.rim_radius_px().powi(2));
        self.orange.clear();
        for v in 0..h {
            let dv2 = (f64::from(v) - c.v).powi(2);
            if dv2 > rim2 {
                continue;
            }
            for u in 0..w {
                let rho2 = (f64::from(u) - c.u).powi(2) + dv2;
                if rho2 < body2 || rho2 > rim2 {
                    continue;
                }
                if frame
                    .pixel(u, v)
                    .is_some_and(|[r, g, b]| self.table.class(r, g, b) == ColourClass::Orange)
                {
                    let i = v * w + u;
                    self.mask[i as usize] = 1;
                    self.orange.push(i);
                }
            }
        }
        // Largest 8-connected component: (count, Σu, Σv).
        let mut best = (0u32, 0.0f64, 0.0f64);
        for k in 0..self.orange.len() {
            let seed = self.orange[k];
            if self.mask[seed as usize] != 1 {
                continue;
            }
            self.mask[seed as usize] = 2;
            self.stack.clear();
            self.stack.push(seed);
            let mut blob = (0u32, 0.0f64, 0.0f64);
            while let Some(i) = self.stack.pop() {
                let (u, v) = (i % w, i / w);
                blob = (blob.0 + 1, blob.1 + f64::from(u), blob.2 + f64::from(v));
                for dv in -1i64..=1 {
                    for du in -1i64..=1 {
                        let (nu, nv) = (i64::from(u) + du, i64::from(v) + dv);
                        if nu < 0 || nv < 0 || nu >= i64::from(w) || nv >= i64::from(h) {
                            continue;
                        }
                        let j = (nv * i64::from(w) + nu) as usize;
                        if self.mask[j] == 1 {
                            self.mask[j] = 2;
                            self.stack.push(j as u32);
                        }
                    }
                }
            }
            if blob.0 > best.0 {
                best = blob;
            }
        }
        for &i in &self.orange {
            self.mask[i as usize] = 0;
        }
        let (count, su, sv) = best;
        if count < self.min_pixels.max(1) {
            return None;
        }
        let centroid = ImagePoint {
            u: su / f64::from(count),
            v: sv / f64::from(count),
        };
        let (rho, bearing) = cal.pixel_polar(centroid);
        let d_eq = cal.distance_at_radius(rho)?;
        let d = cal.distance_from_equivalent(d_eq, self.ball_radius_m)?;
        Some(BallObservation {
            centroid,
            pixel_count: count,
            position: Point2::new(d * bearing.cos(), d * bearing.sin()),
        })
    }
}
