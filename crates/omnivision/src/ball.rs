//! Ball detection: the largest orange blob inside the mirror annulus.

use field::{Point2, Robot};
use image::{GrayImage, Luma};
use imageproc::region_labelling::{Connectivity, connected_components};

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

/// Finds the ball. Keeps its mask buffer between frames; the labelling itself
/// (imageproc's connected components) allocates its label image per call.
#[derive(Clone, Debug)]
pub struct BallDetector {
    calibration: Calibration,
    table: ColourTable,
    ball_radius_m: f64,
    min_pixels: u32,
    mask: GrayImage,
    stats: Vec<(u32, f64, f64)>,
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
        let mask = GrayImage::new(calibration.width_px(), calibration.height_px());
        Self {
            calibration,
            table,
            ball_radius_m,
            min_pixels,
            mask,
            stats: Vec::new(),
        }
    }

    /// The largest orange blob's centroid, mapped to the floor below the ball centre;
    /// `None` when no blob is large enough, the frame has the wrong size, or the
    /// centroid lies beyond the radial table.
    pub fn detect(&mut self, frame: RgbView<'_>) -> Option<BallObservation> {
        let cal = &self.calibration;
        if frame.width() != cal.width_px() || frame.height() != cal.height_px() {
            return None;
        }
        let c = cal.centre();
        for (u, v, m) in self.mask.enumerate_pixels_mut() {
            let rho = (f64::from(u) - c.u).hypot(f64::from(v) - c.v);
            let orange = cal.in_annulus(rho)
                && frame
                    .pixel(u, v)
                    .is_some_and(|[r, g, b]| self.table.class(r, g, b) == ColourClass::Orange);
            *m = Luma([u8::from(orange)]);
        }
        let labels = connected_components(&self.mask, Connectivity::Eight, Luma([0u8]));
        self.stats.clear();
        for (u, v, l) in labels.enumerate_pixels() {
            let label = l.0[0] as usize;
            if label == 0 {
                continue;
            }
            if self.stats.len() < label {
                self.stats.resize(label, (0, 0.0, 0.0));
            }
            let s = &mut self.stats[label - 1];
            s.0 += 1;
            s.1 += f64::from(u);
            s.2 += f64::from(v);
        }
        let &(count, su, sv) = self.stats.iter().max_by_key(|s| s.0)?;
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
