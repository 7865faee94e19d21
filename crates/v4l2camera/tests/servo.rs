//! Camera settings and the white servo through the `Device` trait: a fake
//! camera that applies exposure, gain and the red and blue balance to a
//! rendered omni frame under a warm, dim light, and hands it to the capture
//! thread as YUYV like a real device.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use field::{Field, Pose2};
use hardware::{Camera, CameraId, MonotonicClock};
use image::RgbImage;
use omnirender::{CameraModel, Lighting, Renderer, Scene};
use v4l2camera::servo::{Annulus, Reference, ServoConfig, measure};
use v4l2camera::{
    CameraSettings, CaptureCamera, Control, ControlRange, Device, DeviceError, PixelFormat,
    RawFrame, StreamFormat,
};

/// The controls as the fake holds them, shared with the test.
#[derive(Clone, Debug)]
struct Controls {
    exposure: i64,
    gain: i64,
    red: i64,
    blue: i64,
    /// Every set, in order.
    log: Vec<(Control, i64)>,
}

/// A camera seeing `scene` (linear radiance, 0–1 per channel) through a light
/// tinted `light`: pixel = radiance · light · exposure/100 · (1 + gain/64) ·
/// balance/500, clipped at 255.
struct Fake {
    radiance: Vec<[f32; 3]>,
    width: u32,
    height: u32,
    light: [f32; 3],
    controls: Arc<Mutex<Controls>>,
}

const RANGES: [(Control, i64, i64); 4] = [
    (Control::ExposureAbsolute, 1, 2000),
    (Control::Gain, 0, 255),
    (Control::RedBalance, 1, 1000),
    (Control::BlueBalance, 1, 1000),
];

impl Fake {
    fn new(img: &RgbImage, light: [f32; 3], controls: Controls) -> (Self, Arc<Mutex<Controls>>) {
        let controls = Arc::new(Mutex::new(controls));
        let radiance = img
            .pixels()
            .map(|p| p.0.map(|c| f32::from(c) / 255.0))
            .collect();
        (
            Self {
                radiance,
                width: img.width(),
                height: img.height(),
                light,
                controls: Arc::clone(&controls),
            },
            controls,
        )
    }

    /// The frame the sensor sees now, RGB.
    fn exposed(&self) -> Vec<[u8; 3]> {
        let c = self.controls.lock().unwrap().clone();
        let k = c.exposure as f32 / 100.0 * (1.0 + c.gain as f32 / 64.0);
        let balance = [c.red as f32 / 500.0, 1.0, c.blue as f32 / 500.0];
        self.radiance
            .iter()
            .map(|r| {
                std::array::from_fn(|i| {
                    (255.0 * r[i] * self.light[i] * k * balance[i])
                        .round()
                        .clamp(0.0, 255.0) as u8
                })
            })
            .collect()
    }
}

/// RGB to YUYV (BT.601, studio range), two pixels per four bytes: what a UVC
/// camera sends.
fn yuyv(rgb: &[[u8; 3]]) -> Vec<u8> {
    let yuv = |p: [u8; 3]| {
        let (r, g, b) = (f32::from(p[0]), f32::from(p[1]), f32::from(p[2]));
        let y = 16.0 + 0.257 * r + 0.504 * g + 0.098 * b;
        let u = 128.0 - 0.148 * r - 0.291 * g + 0.439 * b;
        let v = 128.0 + 0.439 * r - 0.368 * g - 0.071 * b;
        [y, u, v].map(|x| x.round().clamp(0.0, 255.0) as u8)
    };
    rgb.chunks(2)
        .flat_map(|pair| {
            let a = yuv(pair[0]);
            let b = yuv(*pair.get(1).unwrap_or(&pair[0]));
            [
                a[0],
                ((u16::from(a[1]) + u16::from(b[1])) / 2) as u8,
                b[0],
                ((u16::from(a[2]) + u16::from(b[2])) / 2) as u8,
            ]
        })
        .collect()
}

impl Device for Fake {
    fn open(&mut self) -> Result<StreamFormat, DeviceError> {
        Ok(StreamFormat {
            format: PixelFormat::Yuyv,
            width: self.width,
            height: self.height,
        })
    }

    fn capture(&mut self, frame: &mut dyn FnMut(RawFrame<'_>)) -> Result<(), DeviceError> {
        std::thread::sleep(Duration::from_millis(5));
        let bytes = yuyv(&self.exposed());
        frame(RawFrame {
            data: &bytes,
            age: None,
        });
        Ok(())
    }

    fn close(&mut self) {}

    fn control(&mut self, control: Control) -> Result<ControlRange, DeviceError> {
        let c = self.controls.lock().unwrap();
        let value = match control {
            Control::ExposureAbsolute => c.exposure,
            Control::Gain => c.gain,
            Control::RedBalance => c.red,
            Control::BlueBalance => c.blue,
            Control::AutoExposure | Control::AutoWhiteBalance => 0,
            Control::WhiteBalanceTemperature => {
                return Err(DeviceError::ControlUnsupported {
                    path: "fake".into(),
                    control: control.name(),
                });
            }
        };
        let (min, max) = RANGES
            .iter()
            .find(|r| r.0 == control)
            .map_or((0, 3), |r| (r.1, r.2));
        Ok(ControlRange {
            min,
            max,
            step: 1,
            value,
        })
    }

    fn set_control(&mut self, control: Control, value: i64) -> Result<(), DeviceError> {
        let mut c = self.controls.lock().unwrap();
        c.log.push((control, value));
        match control {
            Control::ExposureAbsolute => c.exposure = value,
            Control::Gain => c.gain = value,
            Control::RedBalance => c.red = value,
            Control::BlueBalance => c.blue = value,
            Control::AutoExposure | Control::AutoWhiteBalance => {}
            Control::WhiteBalanceTemperature => {
                return Err(DeviceError::ControlUnsupported {
                    path: "fake".into(),
                    control: control.name(),
                });
            }
        }
        Ok(())
    }
}

/// The scene: the keeper in front of its goal, lines around it; with a white
/// marking on its body (a patch inside the body radius).
fn scene() -> (RgbImage, Annulus, [u32; 4]) {
    // A quarter-size camera keeps the debug build's conversions quick.
    let mut camera = CameraModel::default_2002();
    (camera.width_px, camera.height_px) = (160, 120);
    (camera.centre_u_px, camera.centre_v_px) = (79.5, 59.5);
    camera.rim_radius_px = 58.0;
    camera.body_radius_px = camera.profile.radius_at(0.25, 58.0);
    let renderer = Renderer::new(camera);
    let scene = Scene {
        field: Field::default(),
        robot: Pose2::from_xy_heading(-4.3, 0.4, 0.3),
        obstacles: vec![],
        ball: None,
    };
    let mut img = renderer.render(&scene, &Lighting::default(), 1).unwrap();
    let marking = [76, 62, 83, 65];
    for v in marking[1]..=marking[3] {
        for u in marking[0]..=marking[2] {
            img.put_pixel(u, v, image::Rgb([230, 230, 230]));
        }
    }
    let annulus = Annulus {
        centre_u: camera.centre_u_px,
        centre_v: camera.centre_v_px,
        inner: camera.body_radius_px,
        outer: camera.rim_radius_px,
    };
    (img, annulus, marking)
}

fn run(reference: Reference, settings: CameraSettings, frames: usize) -> (Controls, RgbImage) {
    let (img, annulus, _) = scene();
    let start = Controls {
        exposure: 100,
        gain: 0,
        red: 500,
        blue: 500,
        log: vec![],
    };
    // A dim warm light: the white reads about 75 at the start, reddish.
    let (fake, controls) = Fake::new(&img, [0.4, 0.33, 0.24], start);
    let settings = CameraSettings {
        servo: settings.servo.map(|s| ServoConfig { reference, ..s }),
        ..settings
    };
    let mut cam = CaptureCamera::spawn_with(
        fake,
        CameraId::Omni,
        Arc::new(MonotonicClock::new()),
        Duration::from_millis(50),
        settings,
        Some(annulus),
    )
    .unwrap();
    let mut last = None;
    for _ in 0..frames {
        last = Some(cam.next_frame(Duration::from_secs(2)).unwrap());
    }
    drop(cam);
    let c = controls.lock().unwrap().clone();
    let f = last.unwrap();
    (c, (*f.image).clone())
}

fn servo() -> CameraSettings {
    CameraSettings {
        servo: Some(ServoConfig {
            target_level: 190.0,
            every_frames: 2,
            max_exposure_100us: 300,
            ..ServoConfig::default()
        }),
        ..CameraSettings::default()
    }
}

#[test]
fn the_servo_brings_the_field_lines_to_their_level_and_makes_them_grey() {
    let (_, annulus, _) = scene();
    let (c, frame) = run(Reference::Lines, servo(), 60);
    let m = measure(&frame, Reference::Lines, Some(annulus)).unwrap();
    let [r, g, b] = m.rgb;
    eprintln!(
        "lines: level {:.1}, rgb {:?}, controls {c:?}",
        m.level(),
        m.rgb
    );
    assert!(
        (m.level() / 190.0 - 1.0).abs() < 0.08,
        "level {}",
        m.level()
    );
    assert!(
        (r / g - 1.0).abs() < 0.06 && (b / g - 1.0).abs() < 0.06,
        "{:?}",
        m.rgb
    );
    // Exposure first: the gain moves only once exposure is at its cap (30 ms).
    assert!(c.gain == 0 || c.exposure == 300, "{c:?}");
    assert!(c.exposure > 150, "{c:?}");
}

#[test]
fn the_servo_holds_the_robots_own_marking() {
    let (_, _, marking) = scene();
    let (_, frame) = run(Reference::Marking(marking), servo(), 60);
    let m = measure(&frame, Reference::Marking(marking), None).unwrap();
    eprintln!("marking: level {:.1}, rgb {:?}", m.level(), m.rgb);
    assert!(
        (m.level() / 190.0 - 1.0).abs() < 0.08,
        "level {}",
        m.level()
    );
    let [r, g, b] = m.rgb;
    assert!(
        (r / g - 1.0).abs() < 0.06 && (b / g - 1.0).abs() < 0.06,
        "{:?}",
        m.rgb
    );
}

#[test]
fn settings_are_set_at_open_clamped_to_the_device_and_a_missing_control_is_no_failure() {
    let settings = CameraSettings {
        exposure_100us: Some(150),
        gain: Some(900),
        white_balance_k: Some(4500),
        red_balance: Some(420),
        ..CameraSettings::default()
    };
    let (c, _) = run(Reference::Lines, settings, 3);
    assert_eq!(
        c.log,
        vec![
            (Control::AutoExposure, 1),
            (Control::ExposureAbsolute, 150),
            (Control::Gain, 255),
            (Control::AutoWhiteBalance, 0),
            (Control::RedBalance, 420),
        ],
        "the temperature the fake lacks is skipped, the gain clamped"
    );
}
