//! Ball detection: the largest orange blob inside the mirror annulus.

use field::{Point2, Robot};

use crate::blob::BlobFinder;
use crate::calib::{Calibration, ImagePoint};
use crate::classes::ClassMap;
use crate::colour::ColourClass;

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

/// Finds the ball without allocating after the first frame (see [`BlobFinder`]).
#[derive(Clone, Debug)]
pub struct BallDetector {
    calibration: Calibration,
    ball_radius_m: f64,
    min_pixels: u32,
    blobs: BlobFinder,
}

impl BallDetector {
    /// A detector for a ball of radius `ball_radius_m` (its centre is that high),
    /// needing at least `min_pixels` orange pixels.
    #[must_use]
    pub fn new(calibration: Calibration, ball_radius_m: f64, min_pixels: u32) -> Self {
        Self {
            blobs: BlobFinder::new(&calibration),
            calibration,
            ball_radius_m,
            min_pixels,
        }
    }

    /// The largest orange blob's centroid, mapped to the floor below the ball centre;
    /// `None` when no blob is large enough, the map has the wrong size, or the
    /// centroid lies beyond the radial table.
    pub fn detect(&mut self, classes: &ClassMap) -> Option<BallObservation> {
        let cal = &self.calibration;
        let w = cal.width_px();
        // Largest 8-connected component: (count, Σu, Σv).
        let mut best = (0u32, 0.0f64, 0.0f64);
        self.blobs
            .for_each(classes, ColourClass::Orange, |members| {
                if members.len() as u32 > best.0 {
                    let (su, sv) = members.iter().fold((0.0, 0.0), |(su, sv), &i| {
                        (su + f64::from(i % w), sv + f64::from(i / w))
                    });
                    best = (members.len() as u32, su, sv);
                }
            });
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
