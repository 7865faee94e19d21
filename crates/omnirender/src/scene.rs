//! Scene description and the ray caster.

use std::f64::consts::TAU;

use field::{BlindSector, Field, GoalSide, Point2, Pose2, Vector2, World};
use image::{Rgb, RgbImage};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use omnivision::{Calibration, ImagePoint};

use crate::camera::CameraModel;
use crate::palette::{Palette, Surface};

/// Radius of another robot's cylinder, metres.
pub const OBSTACLE_RADIUS_M: f64 = 0.25;
/// Height of another robot's cylinder, metres.
pub const OBSTACLE_HEIGHT_M: f64 = 0.6;

/// What stands on the field when a frame is taken.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Field and goals.
    pub field: Field,
    /// Pose of the camera's robot.
    pub robot: Pose2<World>,
    /// Centres of other robots.
    pub obstacles: Vec<Point2<World>>,
    /// Ball position on the floor, if on the field.
    pub ball: Option<Point2<World>>,
}

/// A scene that cannot be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// A pose or position is NaN or infinite.
    #[error("scene holds a non-finite {0}")]
    NotFinite(&'static str),
    /// The camera would sit inside another body.
    #[error("the camera's robot overlaps obstacle {0}")]
    CameraInsideObstacle(usize),
    /// A lighting setting is out of its bound (named `lighting.…`).
    #[error(transparent)]
    Lighting(#[from] bounds::BoundError),
}

/// Lighting and sensor effects, applied in this order: gain × tint × vignetting,
/// blur, noise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Lighting {
    /// Global gain. Default: 1.0.
    pub gain: f64,
    /// Per-channel multipliers (R, G, B). Default: `[1.0,1.0,1.0]`.
    pub tint: [f64; 3],
    /// Brightness loss at the rim: factor 1 − vignetting·(ρ/ρ_max)². Default: 0.0.
    pub vignetting: f64,
    /// Standard deviation of the Gaussian blur, pixels (0 = none). Default: 0.0.
    pub blur_sigma_px: f64,
    /// Standard deviation of additive Gaussian noise per channel, grey levels. Default: 0.0.
    pub noise_sigma: f64,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            gain: 1.0,
            tint: [1.0; 3],
            vignetting: 0.0,
            blur_sigma_px: 0.0,
            noise_sigma: 0.0,
        }
    }
}

impl Lighting {
    fn validate(&self) -> Result<(), SceneError> {
        bounds::fields!(self, "lighting.", non_negative: gain, blur_sigma_px, noise_sigma)?;
        for t in self.tint {
            bounds::non_negative("lighting.tint", t)?;
        }
        bounds::fields!(self, "lighting.", probability: vignetting)?;
        Ok(())
    }
}

/// The noise seed of frame `index` of a series seeded `seed` (the rendered
/// sets on disk were made with it: it cannot change without re-rendering them).
#[must_use]
pub const fn frame_seed(seed: u64, index: u64) -> u64 {
    seed.wrapping_add(index)
}

/// What a pixel sees.
#[derive(Clone, Copy, Debug)]
pub(crate) enum PixelRay {
    Body,
    /// The own kicker covers the ray.
    Kicker,
    OutsideMirror,
    /// Robot-frame horizontal direction, the floor distance where the ray lands,
    /// and ρ/ρ_max for vignetting.
    Ray {
        cos: f64,
        sin: f64,
        floor_m: f64,
        rim_fraction: f64,
    },
}

/// A vertical wall of zero thickness from `a` to `b`; `inner` is the surface seen
/// from the side its `inner_normal` points to.
#[derive(Clone, Copy, Debug)]
struct Wall {
    a: Point2<World>,
    b: Point2<World>,
    inner_normal: Vector2<World>,
    height_m: f64,
    inner: Surface,
    outer: Surface,
}

/// A vertical cylinder standing on the floor.
#[derive(Clone, Copy, Debug)]
struct Cylinder {
    centre: Point2<World>,
    radius_m: f64,
    height_m: f64,
    /// Below this height the side is `low`, above it `high`.
    split_m: f64,
    low: Surface,
    high: Surface,
    top: Surface,
}

/// A renderer for one camera: every pixel's ray precomputed.
#[derive(Clone, Debug)]
pub struct Renderer {
    width_px: u32,
    height_px: u32,
    viewpoint_height_m: f64,
    palette: Palette,
    rays: Vec<PixelRay>,
}

/// Angular bins (world frame) for culling cylinders per pixel.
const BINS: usize = 720;

/// Per-frame scene geometry in the world frame.
pub(crate) struct Prepared<'a> {
    field: &'a Field,
    origin: Point2<World>,
    heading: (f64, f64),
    heading_rad: f64,
    walls: Vec<Wall>,
    cylinders: Vec<Cylinder>,
    bins: Vec<Vec<u16>>,
    ball: Option<(Point2<World>, f64)>,
    h: f64,
}

impl Renderer {
    /// Precomputes the rays of `camera`; surfaces in the nominal colours.
    #[must_use]
    pub fn new(camera: CameraModel) -> Self {
        Self::with_palette(camera, Palette::NOMINAL)
    }

    /// Precomputes the rays of `camera`; surfaces drawn in `palette`.
    #[must_use]
    pub fn with_palette(camera: CameraModel, palette: Palette) -> Self {
        let (w, h) = (camera.width_px, camera.height_px);
        let mut rays = Vec::with_capacity(w as usize * h as usize);
        for v in 0..h {
            for u in 0..w {
                let du = f64::from(u) - camera.centre_u_px;
                let dv = f64::from(v) - camera.centre_v_px;
                let rho = du.hypot(dv);
                let ray = if rho > camera.rim_radius_px {
                    PixelRay::OutsideMirror
                } else if rho < camera.body_radius_px {
                    PixelRay::Body
                } else {
                    // Robot +x is image up, +y image left (right when mirrored).
                    let x = -dv / rho;
                    let y = if camera.mirrored { du / rho } else { -du / rho };
                    PixelRay::Ray {
                        cos: x,
                        sin: y,
                        floor_m: camera.profile.distance_at(rho, camera.rim_radius_px),
                        rim_fraction: rho / camera.rim_radius_px,
                    }
                };
                rays.push(ray);
            }
        }
        Self {
            width_px: w,
            height_px: h,
            viewpoint_height_m: camera.viewpoint_height_m,
            palette,
            rays,
        }
    }

    /// The same camera with the robot's kicker in front of the mirror: every
    /// pixel whose ray passes over `sector` at the height of a ball's centre
    /// (`ball_radius_m`) sees the kicker instead of what lies behind
    /// (`field::BlindSector`: a ball whose centre is in the sector is hidden).
    #[must_use]
    pub fn with_kicker(mut self, sector: BlindSector, ball_radius_m: f64) -> Self {
        let h = self.viewpoint_height_m;
        for ray in &mut self.rays {
            if let PixelRay::Ray {
                cos, sin, floor_m, ..
            } = *ray
            {
                // Where the ray is at the ball centre's height.
                let s = floor_m * (h - ball_radius_m) / h;
                if s.is_finite() && sector.hides(Point2::new(s * cos, s * sin)) {
                    *ray = PixelRay::Kicker;
                }
            }
        }
        self
    }

    /// What a camera would see if `calibration` were its exact geometry: every
    /// pixel's ray from the calibration's centre, rotation, mirroring and radial
    /// table (beyond the table: the horizon). Rendered through a fitted
    /// calibration, [`Self::surfaces`] is what the fitted model predicts.
    #[must_use]
    pub fn through_calibration(calibration: &Calibration, palette: Palette) -> Self {
        let (w, h) = (calibration.width_px(), calibration.height_px());
        let rim = calibration.rim_radius_px();
        let mut rays = Vec::with_capacity(w as usize * h as usize);
        for v in 0..h {
            for u in 0..w {
                let (rho, bearing) = calibration.pixel_polar(ImagePoint {
                    u: f64::from(u),
                    v: f64::from(v),
                });
                let ray = if rho > rim {
                    PixelRay::OutsideMirror
                } else if rho < calibration.body_radius_px() {
                    PixelRay::Body
                } else {
                    let (sin, cos) = bearing.sin_cos();
                    PixelRay::Ray {
                        cos,
                        sin,
                        floor_m: calibration.distance_at_radius(rho).unwrap_or(f64::INFINITY),
                        rim_fraction: rho / rim,
                    }
                };
                rays.push(ray);
            }
        }
        Self {
            width_px: w,
            height_px: h,
            viewpoint_height_m: calibration.viewpoint_height_m(),
            palette,
            rays,
        }
    }

    /// Frame width, pixels.
    #[must_use]
    pub const fn width_px(&self) -> u32 {
        self.width_px
    }

    /// Frame height, pixels.
    #[must_use]
    pub const fn height_px(&self) -> u32 {
        self.height_px
    }

    /// The colours surfaces are drawn in.
    #[must_use]
    pub const fn palette(&self) -> &Palette {
        &self.palette
    }

    /// What every pixel of `scene` shows, row-major: the renderer's own class
    /// of each pixel, before lighting, blur and noise.
    pub fn surfaces(&self, scene: &Scene) -> Result<Vec<Surface>, SceneError> {
        surfaces(self, scene)
    }

    /// Renders frame `index` of a series seeded `seed`: `scene` under
    /// `lighting`, the noise seeded with [`frame_seed`]. Every series of
    /// frames (a rendered set, a driven sequence, the simulated camera, the
    /// tests' scenes) renders through it, so a frame's noise depends only on
    /// its series' seed and its index.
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
    pub fn render(
        &self,
        scene: &Scene,
        lighting: &Lighting,
        seed: u64,
    ) -> Result<RgbImage, SceneError> {
        render(self, scene, lighting, seed)
    }
}

impl Rays for Renderer {
    type Ray = PixelRay;

    fn size(&self) -> (u32, u32) {
        (self.width_px, self.height_px)
    }

    fn rays(&self) -> &[PixelRay] {
        &self.rays
    }

    fn palette(&self) -> &Palette {
        &self.palette
    }

    fn viewpoint(&self, scene: &Scene) -> (Point2<World>, f64) {
        (scene.robot.position, self.viewpoint_height_m)
    }

    fn surface(prepared: &Prepared<'_>, ray: PixelRay) -> Surface {
        prepared.surface(ray)
    }

    fn rim_fraction(ray: &PixelRay) -> f64 {
        match *ray {
            PixelRay::Ray { rim_fraction, .. } => rim_fraction,
            PixelRay::Body | PixelRay::Kicker | PixelRay::OutsideMirror => 0.0,
        }
    }
}

/// A camera whose every pixel's ray is precomputed: what the omni and the
/// front renderer share (the scene's geometry, the tracing, the shading).
pub(crate) trait Rays: Sync {
    /// One pixel's ray.
    type Ray: Copy + Sync;
    /// Frame width and height, pixels.
    fn size(&self) -> (u32, u32);
    /// Every pixel's ray, row-major.
    fn rays(&self) -> &[Self::Ray];
    /// The colours surfaces are drawn in.
    fn palette(&self) -> &Palette;
    /// The viewpoint for `scene`: where it stands (world frame) and how high.
    fn viewpoint(&self, scene: &Scene) -> (Point2<World>, f64);
    /// What `ray` shows in the prepared scene.
    fn surface(prepared: &Prepared<'_>, ray: Self::Ray) -> Surface;
    /// The ray's distance from the image centre, 0 there to 1 at the rim or corner.
    fn rim_fraction(ray: &Self::Ray) -> f64;
}

/// What every pixel of `camera` shows in `scene`, row-major.
pub(crate) fn surfaces<R: Rays>(camera: &R, scene: &Scene) -> Result<Vec<Surface>, SceneError> {
    let (origin, h) = camera.viewpoint(scene);
    let prepared = prepare(scene, origin, h)?;
    let w = (camera.size().0 as usize).max(1);
    let rays = camera.rays();
    let mut out = vec![Surface::OutsideMirror; rays.len()];
    out.par_chunks_mut(w)
        .zip(rays.par_chunks(w))
        .for_each(|(out_row, ray_row)| {
            for (out, ray) in out_row.iter_mut().zip(ray_row) {
                *out = R::surface(&prepared, *ray);
            }
        });
    Ok(out)
}

/// `scene` through `camera` under `lighting`: gain × tint × (1 − vignetting·r²)
/// with r the ray's rim fraction, then blur, then noise seeded `seed`.
pub(crate) fn render<R: Rays>(
    camera: &R,
    scene: &Scene,
    lighting: &Lighting,
    seed: u64,
) -> Result<RgbImage, SceneError> {
    lighting.validate()?;
    let surfaces = surfaces(camera, scene)?;
    let (w, h) = camera.size();
    let rays = camera.rays();
    let mut lit = vec![[0.0f32; 3]; surfaces.len()];
    let row = (w as usize).max(1);
    lit.par_chunks_mut(row)
        .zip(surfaces.par_chunks(row))
        .zip(rays.par_chunks(row))
        .for_each(|((out_row, surface_row), ray_row)| {
            for ((out, surface), ray) in out_row.iter_mut().zip(surface_row).zip(ray_row) {
                let base = camera.palette().colour(*surface);
                let r = R::rim_fraction(ray);
                let vignette = 1.0 - lighting.vignetting * r * r;
                for c in 0..3 {
                    out[c] =
                        (f64::from(base[c]) * lighting.gain * lighting.tint[c] * vignette) as f32;
                }
            }
        });
    let mut img = RgbImage::from_fn(w, h, |u, v| {
        let p = lit.get((v * w + u) as usize).copied().unwrap_or_default();
        Rgb([
            p[0].clamp(0.0, 255.0) as u8,
            p[1].clamp(0.0, 255.0) as u8,
            p[2].clamp(0.0, 255.0) as u8,
        ])
    });
    if lighting.blur_sigma_px > 0.0 {
        img = imageproc::filter::gaussian_blur_f32(&img, lighting.blur_sigma_px as f32);
    }
    if lighting.noise_sigma > 0.0 {
        let normal = Normal::new(0.0, lighting.noise_sigma).map_err(|_| bounds::BoundError {
            name: "lighting.noise_sigma",
            value: lighting.noise_sigma,
            bound: bounds::Bound::Rule("is not a valid standard deviation"),
        })?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for px in img.pixels_mut() {
            for c in &mut px.0 {
                let n: f64 = normal.sample(&mut rng);
                *c = (f64::from(*c) + n).round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    Ok(img)
}

/// The scene's geometry, world frame, for a camera whose single viewpoint is
/// `h` above `origin`.
pub(crate) fn prepare(
    scene: &Scene,
    origin: Point2<World>,
    h: f64,
) -> Result<Prepared<'_>, SceneError> {
    if !scene.robot.is_finite() {
        return Err(SceneError::NotFinite("robot pose"));
    }
    if scene.obstacles.iter().any(|o| !o.is_finite()) {
        return Err(SceneError::NotFinite("obstacle"));
    }
    if scene.ball.is_some_and(|b| !b.is_finite()) {
        return Err(SceneError::NotFinite("ball"));
    }
    let field = &scene.field;
    let cfg = field.config();
    let mut walls = Vec::with_capacity(6);
    for side in [GoalSide::Own, GoalSide::Opponent] {
        let colour = match side {
            GoalSide::Own => cfg.own_goal_colour,
            GoalSide::Opponent => cfg.own_goal_colour.other(),
        };
        let inward = match side {
            GoalSide::Own => 1.0, // towards +x, into the field
            GoalSide::Opponent => -1.0,
        };
        let [p0, p1] = field.posts(side);
        let back = Vector2::new(-inward * cfg.goal.depth_m, 0.0);
        let (b0, b1) = (p0 + back, p1 + back);
        let inner = Surface::goal(colour);
        let wall = |a, b, inner_normal| Wall {
            a,
            b,
            inner_normal,
            height_m: cfg.goal.height_m,
            inner,
            outer: Surface::GoalOuter,
        };
        walls.push(wall(b0, b1, Vector2::new(inward, 0.0)));
        walls.push(wall(p0, b0, Vector2::new(0.0, 1.0)));
        walls.push(wall(p1, b1, Vector2::new(0.0, -1.0)));
    }
    let pole = &cfg.poles;
    let mut cylinders: Vec<Cylinder> = field
        .boundary_poles()
        .into_iter()
        .map(|centre| Cylinder {
            centre,
            radius_m: pole.radius_m,
            height_m: pole.height_m,
            split_m: pole.black_height_m,
            low: Surface::PoleBase,
            high: Surface::PoleTop,
            top: Surface::PoleTop,
        })
        .collect();
    for (i, &centre) in scene.obstacles.iter().enumerate() {
        if centre.distance(scene.robot.position) <= OBSTACLE_RADIUS_M {
            return Err(SceneError::CameraInsideObstacle(i));
        }
        cylinders.push(Cylinder {
            centre,
            radius_m: OBSTACLE_RADIUS_M,
            height_m: OBSTACLE_HEIGHT_M,
            split_m: OBSTACLE_HEIGHT_M,
            low: Surface::Robot,
            high: Surface::Robot,
            top: Surface::Robot,
        });
    }
    let mut bins = vec![Vec::new(); BINS];
    for (i, c) in cylinders.iter().enumerate() {
        let to = c.centre - origin;
        let dist = to.norm();
        if dist <= c.radius_m {
            continue; // the camera stands inside a pole's footprint: it cannot see it
        }
        let half = (c.radius_m / dist).asin();
        let centre_bin = to.angle() / TAU * BINS as f64;
        let spread = half / TAU * BINS as f64 + 1.0;
        let lo = (centre_bin - spread).floor() as i64;
        let hi = (centre_bin + spread).ceil() as i64;
        for b in lo..=hi {
            bins[b.rem_euclid(BINS as i64) as usize].push(i as u16);
        }
    }
    Ok(Prepared {
        field,
        origin,
        heading: scene.robot.heading().sin_cos(),
        heading_rad: scene.robot.heading(),
        walls,
        cylinders,
        bins,
        ball: scene.ball.map(|b| (b, cfg.ball_radius_m)),
        h,
    })
}

impl Prepared<'_> {
    /// What a pixel's ray shows.
    fn surface(&self, ray: PixelRay) -> Surface {
        match ray {
            PixelRay::Body => Surface::OwnBody,
            PixelRay::Kicker => Surface::Kicker,
            PixelRay::OutsideMirror => Surface::OutsideMirror,
            PixelRay::Ray {
                cos, sin, floor_m, ..
            } => {
                // Height of the ray after horizontal distance s: h·(1 − s/floor).
                let slope = if floor_m.is_finite() {
                    self.h / floor_m
                } else {
                    0.0
                };
                self.trace(cos, sin, floor_m, slope)
            }
        }
    }

    /// Surface seen along the robot-frame direction (cos, sin) of a ray from
    /// the viewpoint that drops `slope` metres per metre (negative: it rises)
    /// and lands on the floor at `floor_m` (infinite: never).
    pub(crate) fn trace(&self, cos: f64, sin: f64, floor_m: f64, slope: f64) -> Surface {
        let (hs, hc) = self.heading;
        let d = Vector2::<World>::new(hc * cos - hs * sin, hs * cos + hc * sin);
        let o = self.origin;
        let z_at = |s: f64| self.h - slope * s;
        let mut best = floor_m;
        let mut colour: Option<Surface> = None;
        for w in &self.walls {
            let e = w.b - w.a;
            let denom = d.perp_dot(e);
            if denom.abs() < 1e-12 {
                continue;
            }
            let ao = w.a - o;
            let s = ao.perp_dot(e) / denom;
            let t = ao.perp_dot(d) / denom;
            if s > 1e-9 && s < best && (0.0..=1.0).contains(&t) && z_at(s) <= w.height_m {
                best = s;
                colour = Some(if (o - w.a).dot(w.inner_normal) > 0.0 {
                    w.inner
                } else {
                    w.outer
                });
            }
        }
        let world_angle = self.heading_rad + sin.atan2(cos);
        let bin =
            ((world_angle / TAU * BINS as f64).floor() as i64).rem_euclid(BINS as i64) as usize;
        for &i in &self.bins[bin] {
            let c = &self.cylinders[i as usize];
            let oc = c.centre - o;
            let b = oc.dot(d);
            let disc = b * b - (oc.dot(oc) - c.radius_m * c.radius_m);
            if disc < 0.0 {
                continue;
            }
            let root = disc.sqrt();
            let (s1, s2) = (b - root, b + root);
            if s1 <= 0.0 || s1 >= best {
                continue;
            }
            let z1 = z_at(s1);
            if z1 <= c.height_m {
                best = s1;
                colour = Some(if z1 < c.split_m { c.low } else { c.high });
            } else if slope > 0.0 {
                let s_top = (self.h - c.height_m) / slope;
                if s_top >= s1 && s_top <= s2 && s_top < best {
                    best = s_top;
                    colour = Some(c.top);
                }
            }
        }
        if let Some((ball, r)) = self.ball {
            // |o + s·d − ball|² + (h − r − slope·s)² = r², smallest positive root.
            let oc = o - ball;
            let a = 1.0 + slope * slope;
            let bq = 2.0 * (oc.dot(d) - slope * (self.h - r));
            let cq = oc.dot(oc) + (self.h - r) * (self.h - r) - r * r;
            let disc = bq * bq - 4.0 * a * cq;
            if disc >= 0.0 {
                let s = (-bq - disc.sqrt()) / (2.0 * a);
                if s > 0.0 && s < best {
                    colour = Some(Surface::Ball);
                }
            }
        }
        colour.unwrap_or_else(|| {
            if floor_m.is_finite() {
                floor_surface(self.field, o + d * floor_m)
            } else {
                Surface::GreyFloor
            }
        })
    }
}

/// The floor at `p`: lines, carpet, or the grey floor beyond the carpet.
fn floor_surface(field: &Field, p: Point2<World>) -> Surface {
    let c = field.config();
    let (hx, hy) = (field.half_length_m(), field.half_width_m());
    let (ax, ay) = (p.x.abs(), p.y.abs());
    if ax > hx + c.carpet_margin_m || ay > hy + c.carpet_margin_m {
        return Surface::GreyFloor;
    }
    if ax > hx || ay > hy {
        return Surface::Carpet;
    }
    let bw = c.border_line_width_m;
    let iw = c.inner_line_width_m;
    let border = hx - ax <= bw || hy - ay <= bw;
    let halfway = ax <= iw / 2.0;
    let circle = (p.coords().norm() - c.centre_circle_radius_m).abs() <= iw / 2.0;
    let area_front = hx - c.goal_area.depth_m;
    let half_area = c.goal_area.width_m / 2.0;
    // The goal area's front line and its two side lines, drawn inside the area.
    let in_area = ay <= half_area && ax >= area_front - iw;
    let area = in_area && (ax <= area_front || ay >= half_area - iw);
    if border || halfway || circle || area {
        Surface::Line
    } else {
        Surface::Carpet
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_camera() -> CameraModel {
        // A quarter-size camera keeps debug-mode tests fast.
        let mut cam = CameraModel::default_2002();
        cam.width_px = 160;
        cam.height_px = 120;
        cam.centre_u_px = 79.5;
        cam.centre_v_px = 59.5;
        cam.rim_radius_px = 58.0;
        cam.body_radius_px = cam.profile.radius_at(0.25, 58.0);
        cam
    }

    fn scene_at(x: f64, y: f64, heading: f64) -> Scene {
        Scene {
            field: Field::default(),
            robot: Pose2::from_xy_heading(x, y, heading),
            obstacles: vec![],
            ball: None,
        }
    }

    fn pixel_towards(bearing: f64, rho: f64) -> (u32, u32) {
        let cal = small_camera().calibration().unwrap();
        let p = cal.polar_pixel(rho, bearing);
        (p.u.round() as u32, p.v.round() as u32)
    }

    #[test]
    fn goal_inner_faces_and_conventions() {
        let r = Renderer::new(small_camera());
        // Robot 1 m in front of the own (blue) goal, facing it (heading π).
        let img = r
            .render(
                &scene_at(-4.0, 0.0, std::f64::consts::PI),
                &Lighting::default(),
                0,
            )
            .unwrap();
        let (u, v) = pixel_towards(0.0, 56.0);
        assert_eq!(
            img.get_pixel(u, v).0,
            Palette::NOMINAL.blue,
            "goal straight ahead, high up"
        );
        let (u, v) = pixel_towards(std::f64::consts::PI, 56.0);
        assert_ne!(img.get_pixel(u, v).0, Palette::NOMINAL.blue);
        assert_eq!(img.get_pixel(79, 59).0, Palette::NOMINAL.own_body);
        assert_eq!(img.get_pixel(0, 0).0, Palette::NOMINAL.outside_mirror);
        // Just behind the robot, on the floor: carpet.
        let (u, v) = pixel_towards(std::f64::consts::PI, 20.0);
        assert_eq!(img.get_pixel(u, v).0, Palette::NOMINAL.carpet);
    }

    #[test]
    fn outer_face_is_white_and_obstacles_black() {
        let r = Renderer::new(small_camera());
        // Beside the goal, facing along the goal line (+y): the near side wall's
        // outer face is seen ahead-left.
        let img = r
            .render(
                &scene_at(-5.0 + 0.05, -1.6, std::f64::consts::FRAC_PI_2),
                &Lighting::default(),
                0,
            )
            .unwrap();
        let (u, v) = pixel_towards(0.4, 50.0);
        assert_eq!(img.get_pixel(u, v).0, Palette::NOMINAL.white);
        let mut scene = scene_at(0.0, 0.0, 0.0);
        scene.obstacles.push(Point2::new(1.0, 0.0));
        let img = r.render(&scene, &Lighting::default(), 0).unwrap();
        let cam = small_camera();
        let rho = cam.profile.radius_at(0.9, cam.rim_radius_px);
        let (u, v) = pixel_towards(0.0, rho);
        assert_eq!(img.get_pixel(u, v).0, Palette::NOMINAL.black);
        scene.obstacles[0] = Point2::new(0.1, 0.0);
        assert!(matches!(
            r.render(&scene, &Lighting::default(), 0),
            Err(SceneError::CameraInsideObstacle(0))
        ));
    }

    #[test]
    fn a_renderer_through_the_exact_calibration_sees_what_the_camera_sees() {
        let cam = small_camera();
        let exact = Renderer::new(cam);
        let through = Renderer::through_calibration(&cam.calibration().unwrap(), Palette::NOMINAL);
        let mut scene = scene_at(-4.2, 0.6, 2.5);
        scene.obstacles.push(Point2::new(-3.0, 0.2));
        scene.ball = Some(Point2::new(-3.6, 1.0));
        let (a, b) = (
            exact.surfaces(&scene).unwrap(),
            through.surfaces(&scene).unwrap(),
        );
        // Inside the table's reach (one pixel short of the rim), only a pixel on an
        // edge may differ: the table is sampled every pixel of radius.
        let w = cam.width_px as usize;
        let reach = |i: usize| {
            let (du, dv) = (
                (i % w) as f64 - cam.centre_u_px,
                (i / w) as f64 - cam.centre_v_px,
            );
            du.hypot(dv) <= cam.rim_radius_px - 1.0
        };
        let differ = (0..a.len()).filter(|&i| reach(i) && a[i] != b[i]).count();
        assert!(differ * 500 < a.len(), "{differ} of {} differ", a.len());
        assert!(a.contains(&Surface::Ball) && a.contains(&Surface::Robot));
    }

    #[test]
    fn noise_is_reproducible_from_the_seed() {
        let r = Renderer::new(small_camera());
        let l = Lighting {
            gain: 0.9,
            noise_sigma: 3.0,
            vignetting: 0.2,
            blur_sigma_px: 0.6,
            ..Lighting::default()
        };
        let s = scene_at(-3.0, 0.5, 1.0);
        let a = r.render(&s, &l, 7).unwrap();
        assert_eq!(a, r.render(&s, &l, 7).unwrap());
        assert_ne!(a, r.render(&s, &l, 8).unwrap());
        let bad = Lighting {
            gain: f64::NAN,
            ..l
        };
        assert!(r.render(&s, &bad, 0).is_err());
    }
}
