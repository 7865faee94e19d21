//! The ball on a front-camera frame: the largest orange blob, its silhouette's
//! viewing cone, the cone's axis down to the plane of a ball's centre.

use field::{Point2, Robot};
use image::{GrayImage, Luma};
use imageproc::region_labelling::{Connectivity, connected_components};
use nalgebra::{Matrix3, Vector3};
use omnivision::{ColourClass, ColourTable, ColourThresholds, RgbView};
use pinhole::{Pinhole, Pixel};

/// Smallest orange blob taken for the ball, pixels (the 740K sees a ball
/// 1.1 m away, the far edge of its view, about 100 pixels across).
pub const MIN_BALL_PIXELS: u32 = 20;

/// How the position was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BallFit {
    /// From the blob's outline: the cone of rays tangent to the ball, its
    /// axis through the ball's centre (exact for a sphere, unbiased by the
    /// image's edges cutting the blob).
    Silhouette,
    /// From the blob's centroid (its visible outline too short for the cone).
    Centroid,
}

/// The ball in one front frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontBall {
    /// The ball centre, robot frame, on the plane a ball radius above the floor.
    pub position: Point2<Robot>,
    /// The blob's centroid in the image.
    pub centroid: Pixel,
    /// The blob's size, pixels.
    pub pixels: u32,
    /// How `position` was found.
    pub fit: BallFit,
}

/// The front camera's detector could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum FrontVisionError {
    /// A colour threshold or the ball radius is out of its bound.
    #[error(transparent)]
    Setting(#[from] bounds::BoundError),
}

/// Finds the ball on frames of one calibrated front camera.
#[derive(Clone, Debug)]
pub struct FrontBallDetector {
    camera: Pinhole,
    table: ColourTable,
    ball_radius_m: f64,
    /// 255 where orange, reused from frame to frame.
    mask: GrayImage,
    /// Rays (unit, robot frame) of the outline pixels, reused.
    outline: Vec<Vector3<f64>>,
}

/// The smallest spread of the outline's rays across the cone's axis (the
/// normal matrix's smallest eigenvalue over that of a whole circle) for the
/// cone to be trusted: below it the outline is a very short arc. (A ball 1 m
/// out whose centre is 30° off the axis, a sliver at the image's edge,
/// spreads 0.01 and is still placed within 2 mm on rendered frames.)
const MIN_OUTLINE_SPREAD: f64 = 0.005;

/// The cone's own distance to the ball (radius / sin α) and the distance to
/// where its axis meets the plane of a ball's centre must agree this well
/// (relative); else the blob is no whole ball (merged with something orange,
/// or not round) and its centroid is taken instead.
const MAX_DISTANCE_DISAGREEMENT: f64 = 0.25;

impl FrontBallDetector {
    /// A detector for `camera`'s frames, orange as `colours` says, for a
    /// ball of `ball_radius_m`.
    ///
    /// # Errors
    /// Invalid thresholds; a radius outside (0, 1] m.
    pub fn new(
        camera: Pinhole,
        colours: ColourThresholds,
        ball_radius_m: f64,
    ) -> Result<Self, FrontVisionError> {
        bounds::positive_at_most("ball_radius_m", ball_radius_m, 1.0)?;
        let table = ColourTable::new(colours)?;
        let c = camera.config();
        Ok(Self {
            mask: GrayImage::new(c.width_px, c.height_px),
            camera,
            table,
            ball_radius_m,
            outline: Vec::new(),
        })
    }

    /// The camera this detector measures through.
    #[must_use]
    pub const fn camera(&self) -> &Pinhole {
        &self.camera
    }

    /// The ball on `frame`, or `None`: no orange blob of [`MIN_BALL_PIXELS`],
    /// a frame of another size than the calibration's, or a blob whose rays
    /// never meet the plane of a ball's centre (above the horizon).
    pub fn detect(&mut self, frame: RgbView<'_>) -> Option<FrontBall> {
        let (w, h) = self.mask.dimensions();
        if frame.width() != w || frame.height() != h {
            return None;
        }
        for (m, p) in self.mask.iter_mut().zip(frame.data().chunks_exact(3)) {
            *m = if self.table.class(p[0], p[1], p[2]) == ColourClass::Orange {
                255
            } else {
                0
            };
        }
        let labels = connected_components(&self.mask, Connectivity::Eight, Luma([0u8]));
        let mut sizes: Vec<u32> = Vec::new();
        for l in labels.pixels() {
            let l = l.0[0] as usize;
            if l > 0 {
                if sizes.len() < l {
                    sizes.resize(l, 0);
                }
                sizes[l - 1] += 1;
            }
        }
        let (best, &pixels) = sizes.iter().enumerate().max_by_key(|(_, n)| **n)?;
        if pixels < MIN_BALL_PIXELS {
            return None;
        }
        let label = best as u32 + 1;
        let of_ball = |u: i64, v: i64| {
            u >= 0
                && v >= 0
                && u < i64::from(w)
                && v < i64::from(h)
                && labels.get_pixel(u as u32, v as u32).0[0] == label
        };
        let in_image = |u: i64, v: i64| u >= 0 && v >= 0 && u < i64::from(w) && v < i64::from(h);
        let (mut su, mut sv) = (0.0, 0.0);
        self.outline.clear();
        for (u, v, l) in labels.enumerate_pixels() {
            if l.0[0] != label {
                continue;
            }
            su += f64::from(u);
            sv += f64::from(v);
            let (iu, iv) = (i64::from(u), i64::from(v));
            // An outline pixel borders something else inside the image (the
            // image's own edge is not the ball's).
            let edge = [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|(du, dv)| in_image(iu + du, iv + dv) && !of_ball(iu + du, iv + dv));
            if edge {
                let r = Vector3::from(self.camera.ray(Pixel {
                    u: f64::from(u),
                    v: f64::from(v),
                }));
                if let Some(unit) = r.try_normalize(1e-12) {
                    self.outline.push(unit);
                }
            }
        }
        let n = f64::from(pixels);
        let centroid = Pixel {
            u: su / n,
            v: sv / n,
        };
        let cone = self.silhouette_axis().and_then(|(axis, distance_m)| {
            let p = self
                .camera
                .along_to_plane(axis.into(), self.ball_radius_m)?;
            let [x, y, h] = self.camera.centre();
            let along = (p.x - x).hypot(p.y - y).hypot(self.ball_radius_m - h);
            ((distance_m / along - 1.0).abs() <= MAX_DISTANCE_DISAGREEMENT).then_some(p)
        });
        let (position, fit) = match cone {
            Some(p) => (p, BallFit::Silhouette),
            None => (
                self.camera.on_plane(centroid, self.ball_radius_m)?,
                BallFit::Centroid,
            ),
        };
        Some(FrontBall {
            position,
            centroid,
            pixels,
            fit,
        })
    }

    /// The axis of the cone of rays tangent to the ball, from the outline's
    /// rays r: every r makes the same angle α with the axis a, so r·b = 1 for
    /// b = a / cos α, solved in the least-squares sense. The axis (unit)
    /// and the distance to the ball's centre the cone's angle implies;
    /// `None` when the outline is too short an arc to fix the cone (or
    /// degenerate).
    fn silhouette_axis(&self) -> Option<(Vector3<f64>, f64)> {
        let k = self.outline.len();
        if k < 8 {
            return None;
        }
        let mut normal = Matrix3::zeros();
        let mut rhs = Vector3::zeros();
        for r in &self.outline {
            normal += r * r.transpose();
            rhs += r;
        }
        let b = normal.cholesky()?.solve(&rhs);
        let cos_alpha = 1.0 / b.norm();
        if !(cos_alpha.is_finite() && cos_alpha > 0.0 && cos_alpha < 1.0) {
            return None;
        }
        // A whole circle of rays spreads sin²α / 2 across the axis in every
        // direction; a short arc spreads far less in one.
        let sin2 = 1.0 - cos_alpha * cos_alpha;
        let smallest = normal.symmetric_eigenvalues().min() / k as f64;
        (smallest >= MIN_OUTLINE_SPREAD * sin2 / 2.0)
            .then(|| (b * cos_alpha, self.ball_radius_m / sin2.sqrt()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pinhole::PinholeConfig;

    fn detector() -> FrontBallDetector {
        let cam = Pinhole::new(PinholeConfig::philips_740k()).unwrap();
        FrontBallDetector::new(cam, ColourThresholds::default(), 0.11).unwrap()
    }

    #[test]
    fn a_frame_of_another_size_or_without_orange_has_no_ball() {
        let mut d = detector();
        let green = vec![[40u8, 130, 40]; 640 * 480].concat();
        assert!(d.detect(RgbView::new(640, 480, &green).unwrap()).is_none());
        let small = [255u8, 110, 0].repeat(32 * 24);
        assert!(d.detect(RgbView::new(32, 24, &small).unwrap()).is_none());
        // A few orange pixels are no ball.
        let mut speck = green.clone();
        for i in 0..(MIN_BALL_PIXELS as usize - 1) {
            speck[3 * (1000 + i)..3 * (1000 + i) + 3].copy_from_slice(&[255, 110, 0]);
        }
        assert!(d.detect(RgbView::new(640, 480, &speck).unwrap()).is_none());
    }

    #[test]
    fn a_bad_radius_or_threshold_is_named() {
        let cam = Pinhole::new(PinholeConfig::philips_740k()).unwrap();
        let e = FrontBallDetector::new(cam, ColourThresholds::default(), f64::NAN).unwrap_err();
        assert!(e.to_string().contains("ball_radius_m"), "{e}");
    }
}
