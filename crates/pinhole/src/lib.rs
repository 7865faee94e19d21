//! The front camera as a pinhole camera on the robot.
//!
//! - [`PinholeConfig`]: intrinsics (image size, focal lengths and optical centre
//!   in pixels, one radial distortion term) and the [`Mounting`] (where the
//!   optical centre sits in the robot frame, how high, which way it looks and
//!   how far it is tilted down), as written in a TOML calibration file.
//! - [`Pinhole`]: a validated calibration; projects robot-frame points at a
//!   height into the image and pixels back onto a horizontal plane (a ball's
//!   centre lies on the plane z = ball radius).
//! - [`PinholeConfig::philips_740k`]: the report's front camera, a Philips
//!   ToUcam Pro 740K with a 3 mm lens; its field of view is derived there.
//!
//! Camera axes: z along the optical axis, x to the image's right (+u), y to its
//! bottom (+v). Robot frame: +x driving direction, +y left, +z up. Pure: no I/O.

use field::{Point2, Robot};
use serde::{Deserialize, Serialize};

/// A position in the front image, pixels (u right, v down, pixel centres at integers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel {
    /// Column, pixels.
    pub u: f64,
    /// Row, pixels.
    pub v: f64,
}

/// Where the camera sits on the robot and where it looks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mounting {
    /// Optical centre, robot frame x, m. Default: 0.0.
    pub x_m: f64,
    /// Optical centre, robot frame y, m. Default: 0.15.
    pub y_m: f64,
    /// Optical centre above the floor, m. Default: 0.3.
    pub height_m: f64,
    /// Bearing of the optical axis in the robot frame, rad (+π/2: the robot's
    /// left, where the keeper's kicker faces). Default: 1.5708 (90°).
    pub yaw_rad: f64,
    /// Optical axis below the horizontal, rad. Default: 0.6109.
    pub tilt_rad: f64,
}

/// A front-camera calibration as written in its TOML file (see docs/robot.md
/// "The front camera"); a key left out is the 740K's. Validate it with
/// [`Pinhole::new`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PinholeConfig {
    /// Image width, pixels. Default: 640.
    pub width_px: u32,
    /// Image height, pixels. Default: 480.
    pub height_px: u32,
    /// Focal length in pixel widths (f / pixel pitch). Default: 535.7143.
    pub focal_u_px: f64,
    /// Focal length in pixel heights. Default: 535.7143.
    pub focal_v_px: f64,
    /// Optical centre, column, pixels. Default: 319.5.
    pub centre_u_px: f64,
    /// Optical centre, row, pixels. Default: 239.5.
    pub centre_v_px: f64,
    /// Radial distortion: a normalized image point (x, y) at radius r is seen at
    /// (x, y)·(1 + k1·r²) (negative: barrel, as short lenses show). 0: none. Default: 0.0.
    pub k1: f64,
    /// The camera on the robot.
    pub mounting: Mounting,
}

/// The 740K's pixel pitch, µm: Sony's 1/4" ICX098 CCD, 640 × 480 active pixels
/// of 5.6 µm (3.58 × 2.69 mm). ASSUMPTION: the report names a "1/4" CCD" only;
/// the ICX098 is the CCD these Philips webcams are known to carry.
pub const PHILIPS_740K_PIXEL_UM: f64 = 5.6;
/// The report's lens: "a 3 mm. lens", mm.
pub const PHILIPS_740K_FOCAL_MM: f64 = 3.0;

impl PinholeConfig {
    /// The report's front camera: a Philips ToUcam Pro 740K, 1/4" CCD, 3 mm lens,
    /// at 640 × 480. f = 3 mm / 5.6 µm = 535.7 px, so the field of view is
    /// 2·atan(320/535.7) = 61.7° across and 2·atan(240/535.7) = 48.3° high
    /// (73.5° diagonal). With the nominal 1/4" format (3.2 × 2.4 mm) instead it
    /// would be 56.1° × 43.6°. No distortion (uncalibrated).
    ///
    /// Mounting (ASSUMPTIONS, "placed in the middle of the robot", facing where
    /// the kicker faces): on the robot's left face, 0.15 m from the centre,
    /// 0.30 m high, looking along +y, tilted 35° down, so that a ball's centre
    /// (0.11 m up) straight ahead is in view from 0.26 m to 1.13 m from the
    /// robot centre: from the kicker's face to past the 0.7 m blind sector.
    #[must_use]
    pub fn philips_740k() -> Self {
        let focal = PHILIPS_740K_FOCAL_MM * 1000.0 / PHILIPS_740K_PIXEL_UM;
        Self {
            width_px: 640,
            height_px: 480,
            focal_u_px: focal,
            focal_v_px: focal,
            centre_u_px: 319.5,
            centre_v_px: 239.5,
            k1: 0.0,
            mounting: Mounting {
                x_m: 0.0,
                y_m: 0.15,
                height_m: 0.30,
                yaw_rad: std::f64::consts::FRAC_PI_2,
                tilt_rad: 35f64.to_radians(),
            },
        }
    }
}

impl Default for Mounting {
    fn default() -> Self {
        PinholeConfig::philips_740k().mounting
    }
}

impl Default for PinholeConfig {
    fn default() -> Self {
        Self::philips_740k()
    }
}

/// A calibration that cannot be used, or a file that does not parse.
#[derive(Debug, thiserror::Error)]
pub enum PinholeError {
    /// The TOML text does not parse (the message names line and column).
    #[error("front camera calibration does not parse: {0}")]
    Toml(#[from] toml::de::Error),
    /// A setting is out of its range (named as in the file: `mounting.tilt_rad`).
    #[error("front camera calibration {0}")]
    Bound(#[from] bounds::BoundError),
}

/// A 3-vector in the robot frame (x forward, y left, z up).
type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A validated front-camera calibration with its axes precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    config: PinholeConfig,
    centre: V3,
    forward: V3,
    right: V3,
    down: V3,
}

/// The widest and tallest image, pixels: past any camera a robot carries (a
/// frame is rendered and classified per pixel; 4096² is already 50 MB of RGB).
pub const MAX_SIDE_PX: u32 = 4096;

/// The longest focal length, pixels: a telephoto lens past any robot camera.
pub const MAX_FOCAL_PX: f64 = 1e5;

/// Fixed-point steps that undo the radial distortion (converges for |k1·r²| < 0.5).
const UNDISTORT_STEPS: usize = 20;

impl Pinhole {
    /// Validates `config`: sizes in [1, [`MAX_SIDE_PX`]], focal lengths in (0,
    /// [`MAX_FOCAL_PX`]], the centre inside the image, |k1| ≤ 1, the camera 1 cm
    /// to 3 m high and within 1 m of the robot centre, a yaw within one turn
    /// either way, a tilt in (−90°, 90°).
    ///
    /// # Errors
    /// The first setting out of range, by name.
    pub fn new(config: PinholeConfig) -> Result<Self, PinholeError> {
        use bounds::Interval;
        use std::f64::consts::{FRAC_PI_2, TAU};
        let c = &config;
        let m = &c.mounting;
        let max_side = u64::from(MAX_SIDE_PX);
        bounds::count_in("width_px", c.width_px.into(), 1..=max_side)?;
        bounds::count_in("height_px", c.height_px.into(), 1..=max_side)?;
        let (w, h) = (f64::from(c.width_px), f64::from(c.height_px));
        bounds::positive_at_most("focal_u_px", c.focal_u_px, MAX_FOCAL_PX)?;
        bounds::positive_at_most("focal_v_px", c.focal_v_px, MAX_FOCAL_PX)?;
        // Inside the image.
        bounds::finite_in("centre_u_px", c.centre_u_px, 0.0..=w - 1.0)?;
        bounds::finite_in("centre_v_px", c.centre_v_px, 0.0..=h - 1.0)?;
        bounds::finite_in("k1", c.k1, -1.0..=1.0)?;
        bounds::finite_in("mounting.height_m", m.height_m, 0.01..=3.0)?;
        bounds::finite_in("mounting.x_m", m.x_m, -1.0..=1.0)?;
        bounds::finite_in("mounting.y_m", m.y_m, -1.0..=1.0)?;
        // One turn either way, as every other mounting angle.
        bounds::finite_in("mounting.yaw_rad", m.yaw_rad, -TAU..=TAU)?;
        bounds::finite_in(
            "mounting.tilt_rad",
            m.tilt_rad,
            Interval::open(-FRAC_PI_2, FRAC_PI_2),
        )?;
        let (sy, cy) = m.yaw_rad.sin_cos();
        let (st, ct) = m.tilt_rad.sin_cos();
        Ok(Self {
            config,
            centre: [m.x_m, m.y_m, m.height_m],
            forward: [ct * cy, ct * sy, -st],
            right: [sy, -cy, 0.0],
            down: [-st * cy, -st * sy, -ct],
        })
    }

    /// Parses and validates a TOML calibration.
    ///
    /// # Errors
    /// A parse error (with its line), an unknown key, a setting out of range.
    pub fn from_toml_str(text: &str) -> Result<Self, PinholeError> {
        Self::new(toml::from_str(text)?)
    }

    /// The calibration as a TOML document.
    ///
    /// # Errors
    /// Only if the serializer fails, which it does not for these plain numbers.
    pub fn to_toml_string(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&self.config)
    }

    /// The validated settings.
    #[must_use]
    pub const fn config(&self) -> &PinholeConfig {
        &self.config
    }

    /// Full horizontal field of view through the optical centre, rad (without distortion).
    #[must_use]
    pub fn horizontal_fov_rad(&self) -> f64 {
        let c = &self.config;
        (c.centre_u_px + 0.5).atan2(c.focal_u_px)
            + (f64::from(c.width_px) - 0.5 - c.centre_u_px).atan2(c.focal_u_px)
    }

    /// Full vertical field of view through the optical centre, rad (without distortion).
    #[must_use]
    pub fn vertical_fov_rad(&self) -> f64 {
        let c = &self.config;
        (c.centre_v_px + 0.5).atan2(c.focal_v_px)
            + (f64::from(c.height_px) - 0.5 - c.centre_v_px).atan2(c.focal_v_px)
    }

    /// The pixel that sees the point `height_m` above robot-frame `p`; `None`
    /// behind the camera, outside the image, or for non-finite input.
    #[must_use]
    pub fn project(&self, p: Point2<Robot>, height_m: f64) -> Option<Pixel> {
        let px = self.project_unbounded(p, height_m)?;
        self.in_image(px, 0.0).then_some(px)
    }

    /// As [`Self::project`], but also for pixels outside the image.
    #[must_use]
    pub fn project_unbounded(&self, p: Point2<Robot>, height_m: f64) -> Option<Pixel> {
        if !(p.is_finite() && height_m.is_finite()) {
            return None;
        }
        let q = [
            p.x - self.centre[0],
            p.y - self.centre[1],
            height_m - self.centre[2],
        ];
        let z = dot(q, self.forward);
        if z <= 1e-6 {
            return None;
        }
        let (x, y) = (dot(q, self.right) / z, dot(q, self.down) / z);
        let k = 1.0 + self.config.k1 * (x * x + y * y);
        let c = &self.config;
        Some(Pixel {
            u: c.centre_u_px + c.focal_u_px * x * k,
            v: c.centre_v_px + c.focal_v_px * y * k,
        })
    }

    /// True when `px` lies in the image, at least `margin_px` inside its edges
    /// (pixel edges at −0.5 and size − 0.5).
    #[must_use]
    pub fn in_image(&self, px: Pixel, margin_px: f64) -> bool {
        let c = &self.config;
        let inside = |x: f64, n: u32| x >= margin_px - 0.5 && x <= f64::from(n) - 0.5 - margin_px;
        inside(px.u, c.width_px) && inside(px.v, c.height_px)
    }

    /// The viewing ray of pixel `px` in the robot frame (not normalized; its
    /// component along the optical axis is 1).
    #[must_use]
    pub fn ray(&self, px: Pixel) -> [f64; 3] {
        let c = &self.config;
        let (xd, yd) = (
            (px.u - c.centre_u_px) / c.focal_u_px,
            (px.v - c.centre_v_px) / c.focal_v_px,
        );
        let (mut x, mut y) = (xd, yd);
        for _ in 0..UNDISTORT_STEPS {
            let k = 1.0 + c.k1 * (x * x + y * y);
            if k.abs() < 1e-6 {
                break;
            }
            (x, y) = (xd / k, yd / k);
        }
        std::array::from_fn(|i| self.forward[i] + x * self.right[i] + y * self.down[i])
    }

    /// The optical centre, robot frame (x, y, height), m.
    #[must_use]
    pub const fn centre(&self) -> [f64; 3] {
        self.centre
    }

    /// Where the ray of `px` meets the horizontal plane `height_m` above the
    /// floor, robot frame; `None` when it never does (it runs parallel to the
    /// plane or away from it) or for non-finite input.
    #[must_use]
    pub fn on_plane(&self, px: Pixel, height_m: f64) -> Option<Point2<Robot>> {
        if !(px.u.is_finite() && px.v.is_finite()) {
            return None;
        }
        self.along_to_plane(self.ray(px), height_m)
    }

    /// Where the ray from the optical centre along `direction` (robot frame,
    /// any length) meets the horizontal plane `height_m` above the floor;
    /// `None` when it never does or for non-finite input.
    #[must_use]
    pub fn along_to_plane(&self, direction: [f64; 3], height_m: f64) -> Option<Point2<Robot>> {
        let d = direction;
        if !(d.iter().all(|x| x.is_finite()) && height_m.is_finite()) || d[2].abs() < 1e-9 {
            return None;
        }
        let t = (height_m - self.centre[2]) / d[2];
        (t > 0.0).then(|| Point2::new(self.centre[0] + t * d[0], self.centre[1] + t * d[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn the_740k_field_of_view_follows_from_its_sensor_and_lens() {
        let cam = Pinhole::new(PinholeConfig::philips_740k()).unwrap();
        assert_abs_diff_eq!(cam.config().focal_u_px, 535.714, epsilon = 1e-3);
        assert_abs_diff_eq!(cam.horizontal_fov_rad().to_degrees(), 61.70, epsilon = 0.01);
        assert_abs_diff_eq!(cam.vertical_fov_rad().to_degrees(), 48.27, epsilon = 0.01);
    }

    #[test]
    fn it_looks_where_it_is_mounted() {
        let cam = Pinhole::new(PinholeConfig::philips_740k()).unwrap();
        // Straight ahead of the camera (robot +y), on the axis: image centre column.
        let ahead = cam.project(Point2::new(0.0, 1.0), 0.11).unwrap();
        assert_abs_diff_eq!(ahead.u, 319.5, epsilon = 1e-9);
        // Looking along +y, the image's right is robot +x.
        let right = cam.project(Point2::new(0.3, 1.0), 0.11).unwrap();
        assert!(right.u > 319.5);
        // Nearer is lower in the image; behind the camera is never seen.
        let near = cam.project(Point2::new(0.0, 0.5), 0.11).unwrap();
        assert!(near.v > ahead.v);
        assert!(cam.project(Point2::new(0.0, -1.0), 0.11).is_none());
        // A ball's centre is in view from just past the kicker to beyond the
        // blind sector (0.26 to 1.13 m from the robot centre).
        let edge = |v| cam.on_plane(Pixel { u: 319.5, v }, 0.11).unwrap();
        let (near, far) = (edge(479.5), edge(-0.5));
        assert_abs_diff_eq!(near.x, 0.0, epsilon = 1e-9);
        assert!((0.25..0.27).contains(&near.y), "{near:?}");
        assert!((1.1..1.16).contains(&far.y), "{far:?}");
        // A ray above the horizon never meets the floor.
        let up = PinholeConfig {
            mounting: Mounting {
                tilt_rad: 0.0,
                ..PinholeConfig::philips_740k().mounting
            },
            ..PinholeConfig::philips_740k()
        };
        let level = Pinhole::new(up).unwrap();
        assert!(level.on_plane(Pixel { u: 319.5, v: 100.0 }, 0.0).is_none());
        assert!(level.on_plane(Pixel { u: 319.5, v: 300.0 }, 0.0).is_some());
    }

    #[test]
    fn bad_settings_are_named_and_the_file_round_trips() {
        let cam = Pinhole::new(PinholeConfig::philips_740k()).unwrap();
        let text = cam.to_toml_string().unwrap();
        assert_eq!(Pinhole::from_toml_str(&text).unwrap(), cam);
        let msg = Pinhole::from_toml_str(&text.replace("k1", "k_1"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("k_1"), "{msg}");
        for (edit, name) in [
            ("focal_u_px", "focal_u_px"),
            ("height_m", "mounting.height_m"),
            ("tilt_rad", "mounting.tilt_rad"),
            ("width_px", "width_px"),
        ] {
            let mut c = PinholeConfig::philips_740k();
            match edit {
                "focal_u_px" => c.focal_u_px = -1.0,
                "height_m" => c.mounting.height_m = 1e300,
                // A frame of 4 billion columns is refused, not allocated.
                "width_px" => c.width_px = u32::MAX,
                _ => c.mounting.tilt_rad = 2.0,
            }
            match Pinhole::new(c) {
                Err(PinholeError::Bound(b)) => assert_eq!(b.name, name),
                other => panic!("{other:?}"),
            }
        }
        let mut c = PinholeConfig::philips_740k();
        c.centre_u_px = f64::NAN;
        assert!(Pinhole::new(c).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn pixel_plane_pixel_round_trip(u in 0.0f64..639.0, v in 100.0f64..479.0, k1 in -0.2f64..0.2) {
            let cam = Pinhole::new(PinholeConfig { k1, ..PinholeConfig::philips_740k() }).unwrap();
            let px = Pixel { u, v };
            if let Some(p) = cam.on_plane(px, 0.11) {
                let back = cam.project_unbounded(p, 0.11).unwrap();
                prop_assert!((back.u - u).abs() < 1e-6 && (back.v - v).abs() < 1e-6, "{back:?}");
            }
        }
    }
}
