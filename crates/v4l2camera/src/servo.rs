//! Holding a white reference at a level (CAMBADA's approach: their camera's
//! exposure, gain and white balance are servoed on reference regions of the
//! image, a white patch seen on the robot itself among them).
//!
//! The reference is the robot's own white marking (a fixed region of the
//! image) or the field lines (the brightest grey-white pixels of the mirror's
//! annulus). Every few frames its mean colour is measured:
//! - its level (the mean of the three channels) is brought towards the target
//!   by a share (`rate`) of the error in the logarithm: exposure first when
//!   brightening, up to `max_exposure_100us` (longer smears a moving ball),
//!   then gain; gain first when darkening, then exposure;
//! - its red and blue are brought towards its green by the red and blue
//!   balance (a white reference is grey), when the device has them.
//!
//! A clipped reference (a fifth of its pixels at 250 or more in some channel)
//! reads as half again as bright as it measures, so an overexposed camera comes
//! down. Pure: the capture thread hands frames in and sets what comes out.

use image::RgbImage;
use serde::{Deserialize, Serialize};

use crate::controls::{Control, ControlRange, SettingsError};

/// What white the servo holds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Reference {
    /// The robot's own white marking: the image rectangle [u0, v0, u1, v1]
    /// (pixels, inclusive) it is seen in.
    Marking([u32; 4]),
    /// The field lines: the brightest grey-white pixels of the annulus.
    Lines,
}

/// The servo's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoConfig {
    /// What white to hold. Default: `lines`.
    pub reference: Reference,
    /// The level to hold it at: the mean of its three channels, 1–254. Default: 200.0.
    pub target_level: f64,
    /// Frames between adjustments (a control takes a frame or two to act). Default: 3.
    pub every_frames: u32,
    /// Share of the error (in the logarithm) corrected per adjustment, (0, 1]. Default: 0.6.
    pub rate: f64,
    /// Longest exposure the servo sets, 100 µs (longer smears a moving ball). Default: 200.
    pub max_exposure_100us: i64,
    /// Also hold the reference grey with the red and blue balance. Default: true.
    pub white_balance: bool,
}

impl Default for ServoConfig {
    fn default() -> Self {
        Self {
            reference: Reference::Lines,
            target_level: 200.0,
            every_frames: 3,
            rate: 0.6,
            max_exposure_100us: 200,
            white_balance: true,
        }
    }
}

impl ServoConfig {
    /// Checks every value.
    ///
    /// # Errors
    /// The first setting out of range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let bad = |name, value: f64, reason| {
            Err(SettingsError {
                name,
                value,
                reason,
            })
        };
        if !(1.0..=254.0).contains(&self.target_level) {
            return bad("servo.target_level", self.target_level, "must be 1–254");
        }
        if !(1..=1000).contains(&self.every_frames) {
            return bad(
                "servo.every_frames",
                f64::from(self.every_frames),
                "must be 1–1000",
            );
        }
        if !(self.rate > 0.0 && self.rate <= 1.0) {
            return bad("servo.rate", self.rate, "must lie in (0, 1]");
        }
        if !(1..=100_000).contains(&self.max_exposure_100us) {
            return bad(
                "servo.max_exposure_100us",
                self.max_exposure_100us as f64,
                "must be 1–100000",
            );
        }
        if let Reference::Marking([u0, v0, u1, v1]) = self.reference
            && (u1 < u0 || v1 < v0)
        {
            return bad(
                "servo.reference.marking",
                f64::from(u1),
                "must be [u0, v0, u1, v1] with u0 ≤ u1, v0 ≤ v1",
            );
        }
        Ok(())
    }
}

/// Where the field lines are sought: the mirror's annulus, pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Annulus {
    /// Centre, column.
    pub centre_u: f64,
    /// Centre, row.
    pub centre_v: f64,
    /// Inner radius (the robot's body).
    pub inner: f64,
    /// Outer radius (the rim).
    pub outer: f64,
}

/// The reference's mean colour, its pixel count and the share clipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// Mean R, G, B.
    pub rgb: [f64; 3],
    /// Pixels measured.
    pub pixels: usize,
    /// Share with some channel at 250 or more.
    pub clipped: f64,
}

impl Measured {
    /// The level: the mean of the three channels.
    #[must_use]
    pub fn level(&self) -> f64 {
        (self.rgb[0] + self.rgb[1] + self.rgb[2]) / 3.0
    }
}

fn mean_of(pixels: impl Iterator<Item = [u8; 3]>) -> Option<Measured> {
    let (mut sum, mut n, mut clipped) = ([0.0f64; 3], 0usize, 0usize);
    for p in pixels {
        for k in 0..3 {
            sum[k] += f64::from(p[k]);
        }
        n += 1;
        clipped += usize::from(p.iter().any(|c| *c >= 250));
    }
    (n > 0).then(|| Measured {
        rgb: sum.map(|s| s / n as f64),
        pixels: n,
        clipped: clipped as f64 / n as f64,
    })
}

/// The reference's colour in `frame`; `None` when nothing of it is seen.
#[must_use]
pub fn measure(
    frame: &RgbImage,
    reference: Reference,
    annulus: Option<Annulus>,
) -> Option<Measured> {
    let (w, h) = frame.dimensions();
    match reference {
        Reference::Marking([u0, v0, u1, v1]) => mean_of(
            (v0..=v1.min(h.saturating_sub(1)))
                .flat_map(|v| (u0..=u1.min(w.saturating_sub(1))).map(move |u| (u, v)))
                .map(|(u, v)| frame.get_pixel(u, v).0),
        ),
        Reference::Lines => {
            // Grey-white pixels (channels within a quarter of each other) of
            // the annulus, every third row and column of a 640-wide frame
            // (every one of a quarter-size frame); the reference is those
            // at least 0.8 of the 99th percentile's level: the lines, the goals'
            // outer faces, the poles' tops, not the grey beyond the field.
            let inside = |u: u32, v: u32| {
                annulus.is_none_or(|a| {
                    let r = (f64::from(u) - a.centre_u).hypot(f64::from(v) - a.centre_v);
                    r >= a.inner && r <= a.outer
                })
            };
            let step = (w as usize / 213).max(1);
            let grey: Vec<[u8; 3]> = (0..h)
                .step_by(step)
                .flat_map(|v| (0..w).step_by(step).map(move |u| (u, v)))
                .filter(|&(u, v)| inside(u, v))
                .map(|(u, v)| frame.get_pixel(u, v).0)
                .filter(|p| {
                    let (max, min) = (*p.iter().max().unwrap_or(&0), *p.iter().min().unwrap_or(&0));
                    max > 20 && f64::from(max - min) <= 0.25 * f64::from(max)
                })
                .collect();
            let level =
                |p: &[u8; 3]| (u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])) as f64 / 3.0;
            let mut levels: Vec<f64> = grey.iter().map(level).collect();
            if levels.len() < 20 {
                return None;
            }
            levels.sort_by(f64::total_cmp);
            let top = levels[(levels.len() * 99 / 100).min(levels.len() - 1)];
            mean_of(grey.into_iter().filter(|p| level(p) >= 0.8 * top))
        }
    }
}

/// The controls the servo may move, with their ranges (`None`: the device
/// does not have it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Knobs {
    /// Exposure time.
    pub exposure: Option<ControlRange>,
    /// Gain.
    pub gain: Option<ControlRange>,
    /// Red balance.
    pub red: Option<ControlRange>,
    /// Blue balance.
    pub blue: Option<ControlRange>,
}

/// The servo: frames in, control settings out.
#[derive(Clone, Debug)]
pub struct Servo {
    config: ServoConfig,
    annulus: Option<Annulus>,
    knobs: Knobs,
    frames: u32,
}

/// Errors below this (in the logarithm, ≈ 3 %) are left alone.
const DEAD_BAND: f64 = 0.03;

impl Servo {
    /// A servo over `knobs` (their values now), seeking the lines in `annulus`.
    #[must_use]
    pub const fn new(config: ServoConfig, annulus: Option<Annulus>, knobs: Knobs) -> Self {
        Self {
            config,
            annulus,
            knobs,
            frames: 0,
        }
    }

    /// The controls' values as the servo last set them.
    #[must_use]
    pub const fn knobs(&self) -> &Knobs {
        &self.knobs
    }

    /// Looks at a frame; every `every_frames` frames, the controls to change.
    pub fn observe(&mut self, frame: &RgbImage) -> Vec<(Control, i64)> {
        self.frames += 1;
        if self.frames < self.config.every_frames {
            return Vec::new();
        }
        self.frames = 0;
        let Some(m) = measure(frame, self.config.reference, self.annulus) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let level = if m.clipped > 0.2 {
            1.5 * m.level()
        } else {
            m.level()
        };
        let error = (self.config.target_level / level.max(1.0))
            .ln()
            .clamp(-1.5, 1.5);
        if error.abs() > DEAD_BAND {
            self.expose(error * self.config.rate, &mut out);
        }
        if self.config.white_balance && m.clipped <= 0.2 {
            let [r, g, b] = m.rgb.map(|c| c.max(1.0));
            for (knob, control, ratio) in [
                (&mut self.knobs.red, Control::RedBalance, g / r),
                (&mut self.knobs.blue, Control::BlueBalance, g / b),
            ] {
                let e = ratio.ln().clamp(-1.0, 1.0);
                if let Some(k) = knob
                    && e.abs() > DEAD_BAND / 2.0
                {
                    let want = k.clamp(
                        (k.value.max(1) as f64 * (self.config.rate * e).exp()).round() as i64,
                    );
                    if want != k.value {
                        k.value = want;
                        out.push((control, want));
                    }
                }
            }
        }
        out
    }

    /// Brightens (`step` > 0) or darkens by e^step: exposure first up, gain
    /// first down.
    fn expose(&mut self, step: f64, out: &mut Vec<(Control, i64)>) {
        let max_exposure = self.config.max_exposure_100us;
        let mut factor = step.exp();
        let mut move_knob =
            |knob: &mut Option<ControlRange>, control: Control, cap: i64, factor: &mut f64| {
                let Some(k) = knob else {
                    return;
                };
                let now = k.value.max(1) as f64;
                let limit = |v: i64| v.min(cap.max(k.min));
                let mut want = k.clamp(limit((now * *factor).round() as i64));
                // A knob with few steps still moves one step when asked to.
                if want == k.value && *factor > 1.05 {
                    want = k.clamp(limit(k.value + k.step.max(1)));
                } else if want == k.value && *factor < 0.95 {
                    want = k.clamp(k.value - k.step.max(1));
                }
                if want != k.value {
                    *factor *= now / want.max(1) as f64;
                    k.value = want;
                    out.push((control, want));
                }
            };
        let order: [(bool, Control); 2] = if factor > 1.0 {
            [(true, Control::ExposureAbsolute), (false, Control::Gain)]
        } else {
            [(false, Control::Gain), (true, Control::ExposureAbsolute)]
        };
        for (exposure, control) in order {
            if (factor.ln()).abs() < DEAD_BAND / 2.0 {
                break;
            }
            if exposure {
                move_knob(&mut self.knobs.exposure, control, max_exposure, &mut factor);
            } else {
                move_knob(&mut self.knobs.gain, control, i64::MAX, &mut factor);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knob(min: i64, max: i64, value: i64) -> Option<ControlRange> {
        Some(ControlRange {
            min,
            max,
            step: 1,
            value,
        })
    }

    #[test]
    fn a_dark_marking_brings_exposure_then_gain_up_and_a_tint_the_balance() {
        let mut frame = RgbImage::new(40, 30);
        for p in frame.pixels_mut() {
            p.0 = [60, 80, 100];
        }
        let config = ServoConfig {
            reference: Reference::Marking([5, 5, 10, 10]),
            every_frames: 1,
            rate: 1.0,
            max_exposure_100us: 100,
            ..ServoConfig::default()
        };
        let knobs = Knobs {
            exposure: knob(1, 5000, 50),
            gain: knob(0, 255, 10),
            red: knob(1, 1000, 100),
            blue: knob(1, 1000, 100),
        };
        let mut servo = Servo::new(config, None, knobs);
        let out = servo.observe(&frame);
        // Level 80 → 200: ×2.5; exposure stops at its cap 100 (×2), gain takes ×1.25.
        assert!(out.contains(&(Control::ExposureAbsolute, 100)), "{out:?}");
        assert!(out.contains(&(Control::Gain, 13)), "{out:?}");
        // Green over red 80/60 and over blue 0.8.
        assert!(out.contains(&(Control::RedBalance, 133)), "{out:?}");
        assert!(out.contains(&(Control::BlueBalance, 80)), "{out:?}");
        // At the target, grey: nothing to do.
        for p in frame.pixels_mut() {
            p.0 = [200, 200, 200];
        }
        assert!(servo.observe(&frame).is_empty());
        // Clipped: reads brighter than it is, so it comes down (gain first).
        for p in frame.pixels_mut() {
            p.0 = [255, 255, 255];
        }
        let out = servo.observe(&frame);
        assert_eq!(out.first().map(|c| c.0), Some(Control::Gain), "{out:?}");
        let bad = ServoConfig {
            rate: 0.0,
            ..ServoConfig::default()
        };
        assert_eq!(bad.validate().unwrap_err().name, "servo.rate");
    }
}
