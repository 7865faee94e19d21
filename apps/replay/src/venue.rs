//! A venue for rendered sets: a camera whose stated calibration is off (the
//! mirror's centre elsewhere, the floor distances stated too long) and the
//! venue's own carpet and goal shades under its own light. Each part is drawn
//! from its own seed, so a calibration set and an evaluation set can share a
//! venue while their scenes differ, and a nominal set can share the scenes.

use omnirender::{Lighting, Miscalibration, Palette};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How a venue departs from the nominal camera and colours.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Venue {
    /// How the stated calibration departs from the true camera. Required.
    pub miscalibration: Miscalibration,
    /// The surfaces' colours. Required.
    pub palette: Palette,
    /// The light's gain on every frame (times ±5 % per frame); `None`: each
    /// frame draws its own gain as a nominal set does. Default: none.
    pub gain: Option<f64>,
    /// The camera's exposure relative to the nominal camera's: it scales the
    /// light before the sensor clips (`venue-trial --servo` sets it as the
    /// servo of `[camera_settings.servo]` does). Default: 1.0.
    #[serde(default = "unit_exposure")]
    pub exposure: f64,
}

const fn unit_exposure() -> f64 {
    1.0
}

impl Venue {
    /// The exact calibration and the nominal colours.
    pub const NOMINAL: Self = Self {
        miscalibration: Miscalibration::EXACT,
        palette: Palette::NOMINAL,
        gain: None,
        exposure: 1.0,
    };

    /// This venue with a miscalibrated camera drawn from `seed`: the true
    /// mirror centre 3–6 px from the stated one in any direction, the stated
    /// radial table 3–7 % too long.
    #[must_use]
    pub fn miscalibrated(self, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6d69_7363_616c);
        let r = rng.random_range(3.0..6.0);
        let a: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        Self {
            miscalibration: Miscalibration {
                centre_offset_px: [r * a.cos(), r * a.sin()],
                table_scale: rng.random_range(1.03..1.07),
            },
            ..self
        }
    }

    /// This venue with its own carpet and goal shades and a light gain of
    /// 0.5–1.4, drawn from `seed`.
    #[must_use]
    pub fn colour_shifted(self, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x636f_6c6f_7572);
        let mut hsv =
            |h: std::ops::Range<f64>, s: std::ops::Range<f64>, v: std::ops::Range<f64>| {
                hsv_to_rgb(
                    rng.random_range(h),
                    rng.random_range(s),
                    rng.random_range(v),
                )
            };
        let carpet = hsv(95.0..150.0, 0.5..0.8, 0.35..0.6);
        let blue = hsv(205.0..235.0, 0.7..0.92, 0.55..0.8);
        let yellow = hsv(42.0..58.0, 0.8..0.95, 0.8..0.95);
        Self {
            palette: Palette {
                carpet,
                blue,
                yellow,
                ..self.palette
            },
            gain: Some(rng.random_range(0.5..1.4)),
            ..self
        }
    }

    /// A frame's lighting at this venue: `drawn` as a nominal frame draws it,
    /// its gain replaced by the venue's ±5 % when the venue sets one, times
    /// the camera's exposure.
    #[must_use]
    pub fn lighting(&self, drawn: Lighting) -> Lighting {
        let gain = match self.gain {
            // The nominal draw is uniform in 0.7–1.3: (g − 1)/6 is ±5 %.
            Some(g) => g * (1.0 + (drawn.gain - 1.0) / 6.0),
            None => drawn.gain,
        };
        Lighting {
            gain: gain * self.exposure,
            ..drawn
        }
    }
}

impl Default for Venue {
    fn default() -> Self {
        Self::NOMINAL
    }
}

/// RGB of hue (degrees), saturation and value in [0, 1].
fn hsv_to_rgb(h: f64, s: f64, v: f64) -> [u8; 3] {
    let c = v * s;
    let hp = (h.rem_euclid(360.0)) / 60.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    let q = |t: f64| ((t + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    [q(r), q(g), q(b)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use omnivision::{ColourClass, ColourThresholds};

    #[test]
    fn draws_lie_in_their_ranges_and_nominal_changes_nothing() {
        let drawn = Lighting {
            gain: 1.3,
            ..Lighting::default()
        };
        assert_eq!(Venue::NOMINAL.lighting(drawn), drawn);
        for seed in 0..50 {
            let v = Venue::NOMINAL.miscalibrated(seed).colour_shifted(seed);
            let [du, dv] = v.miscalibration.centre_offset_px;
            assert!((3.0..6.0).contains(&du.hypot(dv)));
            assert!((1.03..1.07).contains(&v.miscalibration.table_scale));
            let g = v.gain.unwrap();
            assert!((0.5..1.4).contains(&g));
            let lit = v.lighting(drawn).gain / g;
            assert!((0.95..=1.05).contains(&lit), "{lit}");
            // The shades stay what they are: a carpet, a blue and a yellow goal.
            let t = ColourThresholds::default();
            assert_eq!(t.classify(v.palette.carpet), ColourClass::Green, "{v:?}");
            assert_eq!(t.classify(v.palette.blue), ColourClass::Blue, "{v:?}");
            assert_eq!(t.classify(v.palette.yellow), ColourClass::Yellow, "{v:?}");
        }
        assert_eq!(hsv_to_rgb(120.0, 1.0, 1.0), [0, 255, 0]);
        assert_eq!(hsv_to_rgb(0.0, 0.0, 0.5), [128, 128, 128]);
    }
}
