//! What the field model predicts a calibrated camera sees: the surface of
//! every pixel (through `omnirender`'s ray caster, built on the calibration's
//! own rays), and how far each pixel lies from the edge of its surface.

use field::{Field, Point2, Pose2, World};
use omnirender::{Palette, Renderer, Scene, Surface};
use omnivision::{Calibration, ImagePoint};

/// The predicted surfaces of one frame and each pixel's distance from the
/// nearest pixel of another surface.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// Width, pixels.
    pub width: u32,
    /// Surface of every pixel, row-major.
    pub surfaces: Vec<Surface>,
    /// Chamfer distance (pixels, ≈ Euclidean) to a pixel of another surface.
    pub interior_px: Vec<f32>,
}

impl Prediction {
    /// The surface at pixel index `i` when it lies more than `margin_px` inside
    /// its surface.
    #[must_use]
    pub fn certain(&self, i: usize, margin_px: f32) -> Option<Surface> {
        let d = *self.interior_px.get(i)?;
        (d > margin_px).then(|| self.surfaces[i])
    }
}

/// The field model seen through one calibration.
pub struct FieldView {
    renderer: Renderer,
    field: Field,
    calibration: Calibration,
}

impl FieldView {
    /// The model seen through `calibration`.
    #[must_use]
    pub fn new(calibration: &Calibration, field: Field) -> Self {
        Self {
            renderer: Renderer::through_calibration(calibration, Palette::NOMINAL),
            field,
            calibration: calibration.clone(),
        }
    }

    /// The calibration seen through.
    #[must_use]
    pub const fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// The predicted surfaces with the robot at `pose` and a ball at `ball`.
    #[must_use]
    pub fn predict(&self, pose: Pose2<World>, ball: Option<Point2<World>>) -> Option<Prediction> {
        let scene = Scene {
            field: self.field,
            robot: pose,
            obstacles: vec![],
            ball,
        };
        let surfaces = self.renderer.surfaces(&scene).ok()?;
        let width = self.calibration.width_px();
        let interior_px = chamfer(&surfaces, width as usize);
        Some(Prediction {
            width,
            surfaces,
            interior_px,
        })
    }

    /// The world floor point pixel (u, v) sees from `pose`, when inside the
    /// table.
    #[must_use]
    pub fn floor_point(&self, pose: Pose2<World>, u: u32, v: u32) -> Option<Point2<World>> {
        let p = self.calibration.pixel_to_floor(ImagePoint {
            u: f64::from(u),
            v: f64::from(v),
        })?;
        Some(pose.robot_to_frame().point(p))
    }
}

/// Two-pass chamfer distance (weights 1 and √2) from every pixel to the
/// nearest pixel whose surface differs from its own.
fn chamfer(surfaces: &[Surface], w: usize) -> Vec<f32> {
    let n = surfaces.len();
    if w == 0 || n == 0 {
        return Vec::new();
    }
    let h = n / w;
    let far = 1e6f32;
    let mut d = vec![far; n];
    // Seeds: pixels with a 4-neighbour of another surface are at distance 0.5
    // from the edge between them.
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let s = surfaces[i];
            let differs = (x > 0 && surfaces[i - 1] != s)
                || (x + 1 < w && surfaces[i + 1] != s)
                || (y > 0 && surfaces[i - w] != s)
                || (y + 1 < h && surfaces[i + w] != s);
            if differs {
                d[i] = 0.5;
            }
        }
    }
    let diag = std::f32::consts::SQRT_2;
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let mut v = d[i];
            if x > 0 {
                v = v.min(d[i - 1] + 1.0);
            }
            if y > 0 {
                v = v.min(d[i - w] + 1.0);
                if x > 0 {
                    v = v.min(d[i - w - 1] + diag);
                }
                if x + 1 < w {
                    v = v.min(d[i - w + 1] + diag);
                }
            }
            d[i] = v;
        }
    }
    for y in (0..h).rev() {
        for x in (0..w).rev() {
            let i = y * w + x;
            let mut v = d[i];
            if x + 1 < w {
                v = v.min(d[i + 1] + 1.0);
            }
            if y + 1 < h {
                v = v.min(d[i + w] + 1.0);
                if x + 1 < w {
                    v = v.min(d[i + w + 1] + diag);
                }
                if x > 0 {
                    v = v.min(d[i + w - 1] + diag);
                }
            }
            d[i] = v;
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chamfer_measures_the_distance_to_another_surface() {
        // A 9 × 9 image: carpet, with a line in column 4.
        let w = 9;
        let s: Vec<Surface> = (0..81)
            .map(|i| {
                if i % w == 4 {
                    Surface::Line
                } else {
                    Surface::Carpet
                }
            })
            .collect();
        let d = chamfer(&s, w);
        assert!((d[4] - 0.5).abs() < 1e-6);
        assert!((d[3] - 0.5).abs() < 1e-6);
        assert!((d[1] - 2.5).abs() < 1e-6, "{}", d[1]);
        assert!((d[0] - 3.5).abs() < 1e-6);
    }
}
