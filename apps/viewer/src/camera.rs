//! The camera page's data: the omni frames of a set (or a live camera) and,
//! for each frame and each calibration given (before and after a
//! calibration), its colour classes and the features the vision finds
//! through that calibration: the optical centre and the annulus, the own
//! posts' bearings, the goal's foot points, the white line points, the ball and
//! the other robots, and the single-frame pose or why there is none.

use std::io::Cursor;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use field::{BlindSector, Field, Point2, Robot};
use frameset::Dataset;
use hardware::Camera;
use image::RgbImage;
use omnivision::{
    BallDetector, Calibration, CameraCalibration, ClassMap, ColourClass, ColourTable,
    ColourThresholds, RgbView, RobotDetector, RobotDetectorConfig,
};
use selfloc::{Localizer, LocalizerConfig};
use serde::Serialize;

/// Smallest orange blob taken for the ball, pixels (as the robot's vision).
const MIN_BALL_PIXELS: u32 = 6;

/// Where the page's frames come from.
pub enum Frames {
    /// A recorded or rendered set, stepped through by the page.
    Set(Box<Dataset>),
    /// A camera: the page is shown its newest frame.
    Live(Mutex<LiveFrames>),
}

/// A live camera and the frame the page was last shown (kept so the frame and
/// its overlay belong together).
pub struct LiveFrames {
    camera: Box<dyn Camera + Send>,
    last: Option<(u64, Arc<RgbImage>)>,
}

impl LiveFrames {
    /// Shows `camera`'s frames.
    #[must_use]
    pub fn new(camera: Box<dyn Camera + Send>) -> Self {
        Self { camera, last: None }
    }
}

/// One calibration's pipeline: what the robot's vision runs on a frame.
struct Pipeline {
    calibration: Calibration,
    table: ColourTable,
    classes: ClassMap,
    ball: BallDetector,
    robots: RobotDetector,
    localizer: Localizer,
}

impl Pipeline {
    fn new(
        camera: &CameraCalibration,
        fallback: ColourThresholds,
        field: Field,
        blind: Option<BlindSector>,
    ) -> Result<Self, String> {
        let calibration = camera.geometry.clone();
        let ball_r = field.config().ball_radius_m;
        // The kicker's pixels are never classified, as on the robot.
        let classes = match blind {
            Some(sector) => ClassMap::masked(&calibration, |u, v| {
                omnipercept::kicker_hides(&calibration, sector, ball_r, u, v)
            }),
            None => ClassMap::new(&calibration),
        };
        let table = ColourTable::new(camera.colours_or(fallback)).map_err(|e| e.to_string())?;
        Ok(Self {
            ball: BallDetector::new(
                calibration.clone(),
                field.config().ball_radius_m,
                MIN_BALL_PIXELS,
            ),
            robots: RobotDetector::new(calibration.clone(), RobotDetectorConfig::default())
                .map_err(|e| e.to_string())?,
            classes,
            localizer: Localizer::new(
                calibration.clone(),
                field,
                table.clone(),
                LocalizerConfig::default(),
            )
            .map_err(|e| e.to_string())?,
            table,
            calibration,
        })
    }
}

/// The frames, the calibrations and their pipelines.
pub struct CameraPage {
    /// What is shown.
    pub source: String,
    frames: Frames,
    names: Vec<String>,
    pipelines: Vec<Mutex<Pipeline>>,
    blind: Option<BlindSector>,
    ball_radius_m: f64,
}

impl std::fmt::Debug for CameraPage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CameraPage")
            .field("source", &self.source)
            .field("calibrations", &self.names)
            .finish_non_exhaustive()
    }
}

/// What the page is told first.
#[derive(Clone, Debug, Serialize)]
pub struct Info {
    /// The source, for the title.
    pub source: String,
    /// Frames in the set; `None` for a live camera.
    pub frames: Option<usize>,
    /// The calibrations' names, in order ("before", "after").
    pub calibrations: Vec<String>,
    /// Frame size, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
}

/// A post seen: its bearing drawn as the ray it images along.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PostMark {
    /// Robot-frame bearing, degrees.
    pub bearing_deg: f64,
    /// The ray from the body to the rim, pixels.
    pub from: [f64; 2],
    /// Its end at the rim.
    pub to: [f64; 2],
    /// Floor distance of the goal's foot beside it, when seen, metres.
    pub range_m: Option<f64>,
}

/// Something on the floor: where the page draws it and where it is.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FloorMark {
    /// Pixel.
    pub pixel: [f64; 2],
    /// Robot-frame floor position, metres.
    pub floor: [f64; 2],
}

/// One frame through one calibration.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Analysis {
    /// Frame index (a set) or sequence number (live).
    pub frame: u64,
    /// Its file, for a set.
    pub file: Option<String>,
    /// The calibration's name.
    pub calibration: String,
    /// Optical centre, pixels.
    pub centre: [f64; 2],
    /// Body and rim radii, pixels.
    pub annulus_px: [f64; 2],
    /// Image rotation, degrees; mirrored.
    pub rotation_deg: f64,
    /// Whether the image is mirrored.
    pub mirrored: bool,
    /// Pixels of each class in the annulus: green, white, blue, yellow,
    /// orange, black, unknown.
    pub class_pixels: [u64; 7],
    /// The own goal's posts.
    pub posts: Vec<PostMark>,
    /// The goal's foot points.
    pub feet: Vec<[f64; 2]>,
    /// White line points.
    pub lines: Vec<[f64; 2]>,
    /// The ball.
    pub ball: Option<FloorMark>,
    /// Other robots (their centres; the pixel is where the centre's floor point
    /// images).
    pub robots: Vec<FloorMark>,
    /// The kicker's blind sector as it images at a ball centre's height (an
    /// outline, pixels), when the robot has one.
    pub blind: Option<Vec<[f64; 2]>>,
    /// The single-frame pose (world x, y metres, heading degrees), when given.
    pub pose: Option<[f64; 3]>,
    /// Why there is no pose.
    pub failure: Option<String>,
}

/// The colour the page paints each class in (RGBA; unknown and outside the
/// annulus transparent).
const fn paint(c: ColourClass) -> [u8; 4] {
    match c {
        ColourClass::Green => [0, 200, 0, 255],
        ColourClass::White => [255, 255, 255, 255],
        ColourClass::Blue => [0, 80, 255, 255],
        ColourClass::Yellow => [255, 220, 0, 255],
        ColourClass::Orange => [255, 120, 0, 255],
        ColourClass::Black => [200, 0, 200, 255],
        ColourClass::Unknown => [0, 0, 0, 0],
    }
}

fn order(c: ColourClass) -> usize {
    match c {
        ColourClass::Green => 0,
        ColourClass::White => 1,
        ColourClass::Blue => 2,
        ColourClass::Yellow => 3,
        ColourClass::Orange => 4,
        ColourClass::Black => 5,
        ColourClass::Unknown => 6,
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

fn png(img: &image::DynamicImage) -> Result<Vec<u8>, String> {
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

impl CameraPage {
    /// The page over `frames` with the named calibrations (at least one);
    /// `colours` where a calibration has no `[colours]`.
    ///
    /// # Errors
    /// No calibration, calibrations of another size than each other, or
    /// invalid settings.
    pub fn new(
        source: String,
        frames: Frames,
        calibrations: Vec<(String, CameraCalibration)>,
        colours: ColourThresholds,
        field: Field,
        blind: Option<BlindSector>,
    ) -> Result<Self, String> {
        let first = calibrations
            .first()
            .ok_or("no calibration to show the frames through")?;
        let size = (first.1.geometry.width_px(), first.1.geometry.height_px());
        let mut names = Vec::new();
        let mut pipelines = Vec::new();
        for (name, c) in &calibrations {
            if (c.geometry.width_px(), c.geometry.height_px()) != size {
                return Err(format!(
                    "calibration {name} is for {}x{} frames, not {}x{}",
                    c.geometry.width_px(),
                    c.geometry.height_px(),
                    size.0,
                    size.1
                ));
            }
            names.push(name.clone());
            pipelines.push(Mutex::new(Pipeline::new(c, colours, field, blind)?));
        }
        Ok(Self {
            source,
            frames,
            names,
            pipelines,
            blind,
            ball_radius_m: field.config().ball_radius_m,
        })
    }

    /// What the page needs first.
    #[must_use]
    pub fn info(&self) -> Info {
        let c = &lock(&self.pipelines[0]).calibration;
        Info {
            source: self.source.clone(),
            frames: match &self.frames {
                Frames::Set(s) => Some(s.entries.len()),
                Frames::Live(_) => None,
            },
            calibrations: self.names.clone(),
            width: c.width_px(),
            height: c.height_px(),
        }
    }

    /// Frame `index` of a set, or a live camera's newest frame (`index` 0)
    /// or the one it last showed (`index` its sequence number).
    fn frame(&self, index: u64) -> Result<(u64, Option<String>, Arc<RgbImage>), String> {
        match &self.frames {
            Frames::Set(set) => {
                let entry = usize::try_from(index)
                    .ok()
                    .and_then(|i| set.entries.get(i))
                    .ok_or_else(|| {
                        format!("no frame {index}: the set has {}", set.entries.len())
                    })?;
                let img = set.load_frame(entry).map_err(|e| e.to_string())?;
                Ok((index, Some(entry.file.clone()), Arc::new(img)))
            }
            Frames::Live(live) => {
                let mut live = lock(live);
                if let Some((seq, img)) = &live.last
                    && (index == *seq)
                {
                    return Ok((*seq, None, Arc::clone(img)));
                }
                let f = live
                    .camera
                    .next_frame(Duration::from_secs(2))
                    .map_err(|e| e.to_string())?;
                live.last = Some((f.sequence, Arc::clone(&f.image)));
                Ok((f.sequence, None, f.image))
            }
        }
    }

    fn pipeline(&self, calibration: usize) -> Result<&Mutex<Pipeline>, String> {
        self.pipelines
            .get(calibration)
            .ok_or_else(|| format!("no calibration {calibration}"))
    }

    /// The frame as PNG.
    ///
    /// # Errors
    /// No such frame, or it cannot be read.
    pub fn frame_png(&self, index: u64) -> Result<Vec<u8>, String> {
        let (_, _, img) = self.frame(index)?;
        png(&image::DynamicImage::ImageRgb8((*img).clone()))
    }

    /// The frame's classes through calibration `calibration`, as an RGBA PNG.
    ///
    /// # Errors
    /// No such frame or calibration.
    pub fn classes_png(&self, index: u64, calibration: usize) -> Result<Vec<u8>, String> {
        let (_, _, img) = self.frame(index)?;
        let mut p = lock(self.pipeline(calibration)?);
        let p = &mut *p;
        p.classes.classify(RgbView::from(&*img), &p.table);
        let (w, h) = (img.width(), img.height());
        let out = image::RgbaImage::from_fn(w, h, |u, v| {
            image::Rgba(paint(p.classes.at((v * w + u) as usize)))
        });
        png(&image::DynamicImage::ImageRgba8(out))
    }

    /// What the vision finds in the frame through calibration `calibration`.
    ///
    /// # Errors
    /// No such frame or calibration.
    pub fn analysis(&self, index: u64, calibration: usize) -> Result<Analysis, String> {
        let (frame, file, img) = self.frame(index)?;
        let mut guard = lock(self.pipeline(calibration)?);
        let p = &mut *guard;
        let view = RgbView::from(&*img);
        p.classes.classify(view, &p.table);
        let mut class_pixels = [0u64; 7];
        for &(a, b) in p.classes.spans() {
            for c in p.classes.run(a, b) {
                class_pixels[order(*c)] += 1;
            }
        }
        let cal = p.calibration.clone();
        let pixel = |q: Point2<Robot>| cal.floor_to_pixel(q).map(|px| [px.u, px.v]);
        let ball = p.ball.detect(&p.classes).map(|b| FloorMark {
            pixel: [b.centroid.u, b.centroid.v],
            floor: [b.position.x, b.position.y],
        });
        let robots = p
            .robots
            .detect(&p.classes)
            .iter()
            .filter_map(|r| {
                Some(FloorMark {
                    pixel: pixel(r.centre)?,
                    floor: [r.centre.x, r.centre.y],
                })
            })
            .collect();
        let result = p.localizer.localize(view, None);
        let (pose, failure) = match &result {
            Ok(l) => (
                Some([
                    l.pose.position.x,
                    l.pose.position.y,
                    l.pose.heading().to_degrees(),
                ]),
                None,
            ),
            Err(e) => (None, Some(format!("{}: {e}", e.stage().name()))),
        };
        let trace = p.localizer.trace();
        let (inner, outer) = (cal.body_radius_px(), cal.rim_radius_px());
        let posts = trace
            .posts()
            .iter()
            .flatten()
            .map(|o| {
                let (a, b) = (
                    cal.polar_pixel(inner, o.bearing_rad),
                    cal.polar_pixel(outer, o.bearing_rad),
                );
                PostMark {
                    bearing_deg: o.bearing_rad.to_degrees(),
                    from: [a.u, a.v],
                    to: [b.u, b.v],
                    range_m: o.range_m,
                }
            })
            .collect();
        let feet = trace.foot_points().filter_map(pixel).collect();
        let lines = p.localizer.line_points_shown().filter_map(pixel).collect();
        let blind = self.blind.map(|b| outline(b, &cal, self.ball_radius_m));
        let c = cal.centre();
        Ok(Analysis {
            frame,
            file,
            calibration: self.names.get(calibration).cloned().unwrap_or_default(),
            centre: [c.u, c.v],
            annulus_px: [inner, outer],
            rotation_deg: cal.config().image_rotation_deg,
            mirrored: cal.config().mirrored,
            class_pixels,
            posts,
            feet,
            lines,
            ball,
            robots,
            blind,
            pose,
            failure,
        })
    }
}

/// The blind sector's outline at a ball centre's height, as pixels: along one
/// side from the robot out to the range, round the range's arc, back along the
/// other side (points inside the body or past the rim left out).
fn outline(b: BlindSector, cal: &Calibration, ball_radius_m: f64) -> Vec<[f64; 2]> {
    let (s, c) = b.bearing_rad.sin_cos();
    let w = b.half_width_m.min(b.range_m);
    let end = (b.range_m * b.range_m - w * w).max(0.0).sqrt();
    let sector = |along: f64, across: f64| {
        Point2::<Robot>::new(along * c - across * s, along * s + across * c)
    };
    let mut pts = Vec::new();
    for k in 0..=8 {
        pts.push(sector(end * f64::from(k) / 8.0, -w));
    }
    let half = (w / b.range_m).asin();
    for k in 1..16 {
        let a = -half + 2.0 * half * f64::from(k) / 16.0;
        pts.push(sector(b.range_m * a.cos(), b.range_m * a.sin()));
    }
    for k in (0..=8).rev() {
        pts.push(sector(end * f64::from(k) / 8.0, w));
    }
    pts.into_iter()
        .filter_map(|p| cal.point_to_pixel(p, ball_radius_m).map(|q| [q.u, q.v]))
        .collect()
}
