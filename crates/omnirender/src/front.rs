//! The front camera's frames: the same scene, ray-cast through a pinhole
//! (`pinhole::Pinhole`) from where the camera is mounted on the robot.
//!
//! Conventions as the omni renderer's (field, goals, poles, other robots, the
//! ball, [`Lighting`]), with these of the front camera's own:
//! - the viewpoint is the pinhole's optical centre (its mounting offset from
//!   the robot centre and its height), each pixel's ray from its calibration
//!   (intrinsics and the radial term `k1`);
//! - above the horizon, where a ray meets nothing, the hall: grey, as the
//!   floor beyond the carpet ([`Surface::GreyFloor`]);
//! - the own robot and its kicker are not drawn (ASSUMPTION: the camera looks
//!   over the kicker; the 740K's lowest ray meets the floor 0.33 m from the
//!   robot centre, past the Scout's body);
//! - vignetting grows with the distance from the optical centre, 1 at the
//!   image's corners.

use field::{Point2, World};
use image::RgbImage;
use pinhole::{Pinhole, Pixel};

use crate::palette::{Palette, Surface};
use crate::scene::{Lighting, Prepared, Rays, Scene, SceneError, frame_seed, render, surfaces};

/// One pixel's viewing ray, robot frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrontRay {
    /// Horizontal direction (unit).
    cos: f64,
    sin: f64,
    /// Drop per horizontal metre (negative: the ray rises).
    slope: f64,
    /// Horizontal distance to the floor (infinite: never reaches it).
    floor_m: f64,
    /// Distance from the optical centre over the centre-to-corner distance.
    rim_fraction: f64,
}

/// A renderer for the front camera: every pixel's ray precomputed.
#[derive(Clone, Debug)]
pub struct FrontRenderer {
    camera: Pinhole,
    palette: Palette,
    rays: Vec<FrontRay>,
}

impl FrontRenderer {
    /// Precomputes the rays of `camera`; surfaces in the nominal colours.
    #[must_use]
    pub fn new(camera: Pinhole) -> Self {
        Self::with_palette(camera, Palette::NOMINAL)
    }

    /// Precomputes the rays of `camera`; surfaces drawn in `palette`.
    #[must_use]
    pub fn with_palette(camera: Pinhole, palette: Palette) -> Self {
        let c = camera.config();
        let (w, h) = (c.width_px, c.height_px);
        let corner = (f64::from(w) / 2.0).hypot(f64::from(h) / 2.0).max(1.0);
        let height = camera.centre()[2];
        let mut rays = Vec::with_capacity(w as usize * h as usize);
        for v in 0..h {
            for u in 0..w {
                let (u, v) = (f64::from(u), f64::from(v));
                let d = camera.ray(Pixel { u, v });
                let across = d[0].hypot(d[1]);
                let (cos, sin, slope) = if across > 1e-12 {
                    (d[0] / across, d[1] / across, -d[2] / across)
                } else {
                    // Straight down (no mounting allows it): the floor below.
                    (1.0, 0.0, 1e12)
                };
                rays.push(FrontRay {
                    cos,
                    sin,
                    slope,
                    floor_m: if slope > 0.0 {
                        height / slope
                    } else {
                        f64::INFINITY
                    },
                    rim_fraction: (u - c.centre_u_px).hypot(v - c.centre_v_px) / corner,
                });
            }
        }
        Self {
            camera,
            palette,
            rays,
        }
    }

    /// The camera this renderer sees through.
    #[must_use]
    pub const fn camera(&self) -> &Pinhole {
        &self.camera
    }

    /// The colours surfaces are drawn in.
    #[must_use]
    pub const fn palette(&self) -> &Palette {
        &self.palette
    }

    /// What every pixel of `scene` shows, row-major, before lighting.
    ///
    /// # Errors
    /// A non-finite pose or position, the robot inside another.
    pub fn surfaces(&self, scene: &Scene) -> Result<Vec<Surface>, SceneError> {
        surfaces(self, scene)
    }

    /// Renders frame `index` of a series seeded `seed` (noise seeded with
    /// [`frame_seed`], as the omni renderer's frames).
    ///
    /// # Errors
    /// As [`Self::render`].
    pub fn render_frame(
        &self,
        scene: &Scene,
        lighting: &Lighting,
        seed: u64,
        index: u64,
    ) -> Result<RgbImage, SceneError> {
        self.render(scene, lighting, frame_seed(seed, index))
    }

    /// Renders `scene` under `lighting`; `seed` drives the noise.
    ///
    /// # Errors
    /// A lighting setting out of its bound; as [`Self::surfaces`].
    pub fn render(
        &self,
        scene: &Scene,
        lighting: &Lighting,
        seed: u64,
    ) -> Result<RgbImage, SceneError> {
        render(self, scene, lighting, seed)
    }
}

impl Rays for FrontRenderer {
    type Ray = FrontRay;

    fn size(&self) -> (u32, u32) {
        let c = self.camera.config();
        (c.width_px, c.height_px)
    }

    fn rays(&self) -> &[FrontRay] {
        &self.rays
    }

    fn palette(&self) -> &Palette {
        &self.palette
    }

    fn viewpoint(&self, scene: &Scene) -> (Point2<World>, f64) {
        let [x, y, h] = self.camera.centre();
        (scene.robot.robot_to_frame().point(Point2::new(x, y)), h)
    }

    fn surface(prepared: &Prepared<'_>, r: FrontRay) -> Surface {
        prepared.trace(r.cos, r.sin, r.floor_m, r.slope)
    }

    fn rim_fraction(ray: &FrontRay) -> f64 {
        ray.rim_fraction
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use field::{Field, Pose2};
    use pinhole::PinholeConfig;

    fn small_740k() -> Pinhole {
        // The 740K at a quarter of its pixels (same field of view).
        let mut c = PinholeConfig::philips_740k();
        c.width_px = 160;
        c.height_px = 120;
        c.focal_u_px /= 4.0;
        c.focal_v_px /= 4.0;
        c.centre_u_px = 79.5;
        c.centre_v_px = 59.5;
        Pinhole::new(c).unwrap()
    }

    fn scene(robot: Pose2<field::World>, ball: Option<Point2<field::World>>) -> Scene {
        Scene {
            field: Field::default(),
            robot,
            obstacles: vec![],
            ball,
        }
    }

    #[test]
    fn the_ball_appears_where_the_pinhole_projects_it_and_the_carpet_below() {
        let cam = small_740k();
        let r = FrontRenderer::new(cam);
        // Robot at the field centre facing +x: the camera looks along world +y.
        let robot = Pose2::from_xy_heading(1.0, -1.0, 0.0);
        let ball_robot = Point2::new(0.1, 0.6);
        let ball = robot.robot_to_frame().point(ball_robot);
        let s = r.surfaces(&scene(robot, Some(ball))).unwrap();
        let px = cam.project(ball_robot, 0.11).unwrap();
        let at = |u: f64, v: f64| s[v.round() as usize * 160 + u.round() as usize];
        assert_eq!(at(px.u, px.v), Surface::Ball);
        // Without the ball: carpet there; the top row looks over the field to the hall.
        let empty = r.surfaces(&scene(robot, None)).unwrap();
        assert_eq!(
            empty[px.v.round() as usize * 160 + px.u.round() as usize],
            Surface::Carpet
        );
        assert!(!empty.contains(&Surface::Ball));
        // A ball behind the camera is never drawn.
        let behind = robot.robot_to_frame().point(Point2::new(0.0, -0.6));
        assert!(
            !r.surfaces(&scene(robot, Some(behind)))
                .unwrap()
                .contains(&Surface::Ball)
        );
    }

    #[test]
    fn it_sees_the_goal_it_looks_at_and_lines_where_they_lie() {
        let r = FrontRenderer::new(small_740k());
        // Just in front of the own (blue) goal, the camera (robot +y) looking
        // into it: robot heading +π/2 turns robot +y to world −x.
        let robot = Pose2::from_xy_heading(-4.6, 0.0, std::f64::consts::FRAC_PI_2);
        let s = r.surfaces(&scene(robot, None)).unwrap();
        assert!(
            s.contains(&Surface::BlueGoal),
            "the blue goal's inner faces"
        );
        assert!(!s.contains(&Surface::YellowGoal));
        // On the halfway line, looking along it: the line runs up the image's middle.
        let on_line = Pose2::from_xy_heading(0.0, -2.0, 0.0);
        let s = r.surfaces(&scene(on_line, None)).unwrap();
        assert_eq!(s[100 * 160 + 80], Surface::Line);
        assert_eq!(s[100 * 160 + 20], Surface::Carpet);
    }

    #[test]
    fn frames_are_seeded_and_a_bad_scene_is_an_error() {
        let r = FrontRenderer::new(small_740k());
        let s = scene(Pose2::from_xy_heading(0.0, 0.0, 0.3), None);
        let l = Lighting {
            noise_sigma: 4.0,
            vignetting: 0.3,
            ..Lighting::default()
        };
        let a = r.render_frame(&s, &l, 5, 1).unwrap();
        assert_eq!(a, r.render_frame(&s, &l, 5, 1).unwrap());
        assert_ne!(a, r.render_frame(&s, &l, 5, 2).unwrap());
        let bad = scene(Pose2::from_xy_heading(f64::NAN, 0.0, 0.0), None);
        assert!(r.render(&bad, &l, 0).is_err());
    }
}
