//! Colour classes through a 32³ lookup table built from HSV thresholds.
//!
//! Hue does not change with a global gain and changes little with a moderate tint,
//! and the value/saturation tests are loose, so one table serves bright and dim
//! frames. Each table cell covers 8 × 8 × 8 RGB levels and holds the class of the
//! cell's centre colour.

use serde::{Deserialize, Serialize};

/// The colour classes of the field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[repr(u8)]
pub enum ColourClass {
    /// None of the others (grey floor, shadows, mixed pixels).
    #[default]
    Unknown = 0,
    /// Green carpet.
    Green,
    /// White lines, goal outer faces, pole tops.
    White,
    /// Blue goal.
    Blue,
    /// Yellow goal.
    Yellow,
    /// Orange ball.
    Orange,
    /// Black robots and pole bases.
    Black,
}

impl ColourClass {
    /// The class of a goal colour.
    #[must_use]
    pub const fn of_goal(colour: field::GoalColour) -> Self {
        match colour {
            field::GoalColour::Blue => Self::Blue,
            field::GoalColour::Yellow => Self::Yellow,
        }
    }
}

/// A hue interval in degrees, [from, to], wrapping through 0 when from > to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HueRange {
    /// Start, degrees in [0, 360). Required.
    pub from_deg: f64,
    /// End, degrees in [0, 360). Required.
    pub to_deg: f64,
}

impl HueRange {
    /// True when `hue_deg` lies in the range.
    #[must_use]
    pub fn contains(&self, hue_deg: f64) -> bool {
        if self.from_deg <= self.to_deg {
            (self.from_deg..=self.to_deg).contains(&hue_deg)
        } else {
            hue_deg >= self.from_deg || hue_deg <= self.to_deg
        }
    }
}

/// Thresholds in HSV (hue degrees, saturation and value in [0, 1]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ColourThresholds {
    /// Below this value a pixel is black, whatever its hue. Default: 0.16.
    pub black_max_value: f64,
    /// At or below this saturation a pixel is achromatic (white or unknown). Default: 0.25.
    pub achromatic_max_saturation: f64,
    /// An achromatic pixel at least this bright is white. Default: 0.6.
    pub white_min_value: f64,
    /// A chromatic class needs at least this saturation. Default: 0.4.
    pub min_saturation: f64,
    /// Hue of the carpet. Default: `from_deg = 80.0`, `to_deg = 170.0`.
    pub green: HueRange,
    /// Hue of the blue goal. Default: `from_deg = 190.0`, `to_deg = 265.0`.
    pub blue: HueRange,
    /// Hue of the yellow goal. Default: `from_deg = 38.0`, `to_deg = 75.0`.
    pub yellow: HueRange,
    /// Hue of the ball. Default: `from_deg = 5.0`, `to_deg = 37.0`.
    pub orange: HueRange,
}

impl Default for ColourThresholds {
    /// Tuned for the renderer's base colours under gains 0.6–1.4, ±15 % tints and
    /// noise; see docs/vision.md.
    fn default() -> Self {
        Self {
            black_max_value: 0.16,
            achromatic_max_saturation: 0.25,
            white_min_value: 0.6,
            min_saturation: 0.4,
            green: HueRange {
                from_deg: 80.0,
                to_deg: 170.0,
            },
            blue: HueRange {
                from_deg: 190.0,
                to_deg: 265.0,
            },
            yellow: HueRange {
                from_deg: 38.0,
                to_deg: 75.0,
            },
            orange: HueRange {
                from_deg: 5.0,
                to_deg: 37.0,
            },
        }
    }
}

/// Threshold settings that cannot classify.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("colour threshold {name} = {value}: {reason}")]
pub struct ThresholdError {
    /// Setting name.
    pub name: &'static str,
    /// Value given.
    pub value: f64,
    /// What is wrong.
    pub reason: &'static str,
}

impl ColourThresholds {
    /// Checks every value is finite and in range.
    pub fn validate(&self) -> Result<(), ThresholdError> {
        let unit = [
            ("black_max_value", self.black_max_value),
            ("achromatic_max_saturation", self.achromatic_max_saturation),
            ("white_min_value", self.white_min_value),
            ("min_saturation", self.min_saturation),
        ];
        for (name, value) in unit {
            if !(0.0..=1.0).contains(&value) {
                return Err(ThresholdError {
                    name,
                    value,
                    reason: "must lie in [0, 1]",
                });
            }
        }
        let hues = [
            ("green", self.green),
            ("blue", self.blue),
            ("yellow", self.yellow),
            ("orange", self.orange),
        ];
        for (name, h) in hues {
            for value in [h.from_deg, h.to_deg] {
                if !(0.0..360.0).contains(&value) {
                    return Err(ThresholdError {
                        name,
                        value,
                        reason: "hue must lie in [0, 360)",
                    });
                }
            }
        }
        Ok(())
    }

    /// The class of one colour.
    #[must_use]
    pub fn classify(&self, rgb: [u8; 3]) -> ColourClass {
        self.classify_hsv(hsv(rgb))
    }

    /// The class of a colour given as (hue degrees, saturation, value).
    #[must_use]
    pub fn classify_hsv(&self, (h, s, v): (f64, f64, f64)) -> ColourClass {
        if v < self.black_max_value {
            return ColourClass::Black;
        }
        if s <= self.achromatic_max_saturation {
            return if v >= self.white_min_value {
                ColourClass::White
            } else {
                ColourClass::Unknown
            };
        }
        if s < self.min_saturation {
            return ColourClass::Unknown;
        }
        [
            (self.orange, ColourClass::Orange),
            (self.yellow, ColourClass::Yellow),
            (self.green, ColourClass::Green),
            (self.blue, ColourClass::Blue),
        ]
        .into_iter()
        .find(|(range, _)| range.contains(h))
        .map_or(ColourClass::Unknown, |(_, c)| c)
    }
}

/// Hue in degrees [0, 360), saturation and value in [0, 1].
#[must_use]
pub fn hsv([r, g, b]: [u8; 3]) -> (f64, f64, f64) {
    let (r, g, b) = (
        f64::from(r) / 255.0,
        f64::from(g) / 255.0,
        f64::from(b) / 255.0,
    );
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let delta = max - min;
    let s = if max > 0.0 { delta / max } else { 0.0 };
    let h = if delta <= 0.0 {
        0.0
    } else if max == r {
        60.0 * ((g - b) / delta).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / delta + 2.0)
    } else {
        60.0 * ((r - g) / delta + 4.0)
    };
    (h, s, max)
}

const BITS: u32 = 5;
const LEVELS: usize = 1 << BITS;
const CELLS: usize = LEVELS * LEVELS * LEVELS;

/// A 32³ lookup table from quantized RGB to [`ColourClass`].
#[derive(Clone, Debug)]
pub struct ColourTable {
    /// A fixed-size array: the masked index needs no bounds check per pixel.
    classes: Box<[ColourClass; CELLS]>,
    thresholds: ColourThresholds,
}

impl ColourTable {
    /// Builds the table from validated thresholds.
    pub fn new(thresholds: ColourThresholds) -> Result<Self, ThresholdError> {
        thresholds.validate()?;
        Ok(Self::build(thresholds))
    }

    fn build(thresholds: ColourThresholds) -> Self {
        let step = 256 / LEVELS;
        let centre = |i: usize| (i * step + step / 2) as u8;
        let mut classes = Box::new([ColourClass::Unknown; CELLS]);
        for (i, class) in classes.iter_mut().enumerate() {
            *class = thresholds.classify([
                centre(i >> (2 * BITS)),
                centre((i >> BITS) % LEVELS),
                centre(i % LEVELS),
            ]);
        }
        Self {
            classes,
            thresholds,
        }
    }

    /// The thresholds the table was built from.
    #[must_use]
    pub const fn thresholds(&self) -> &ColourThresholds {
        &self.thresholds
    }

    /// The class of an RGB colour.
    #[inline]
    #[must_use]
    pub fn class(&self, r: u8, g: u8, b: u8) -> ColourClass {
        let shift = 8 - BITS;
        let i = (usize::from(r >> shift) << (2 * BITS))
            | (usize::from(g >> shift) << BITS)
            | usize::from(b >> shift);
        // The index is below 2^15 = CELLS by construction; the mask says so.
        self.classes[i & (CELLS - 1)]
    }
}

impl Default for ColourTable {
    fn default() -> Self {
        // The default thresholds pass validation (tested below).
        Self::build(ColourThresholds::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scaled(rgb: [u8; 3], gain: [f64; 3]) -> [u8; 3] {
        let f = |c: u8, g: f64| (f64::from(c) * g).round().clamp(0.0, 255.0) as u8;
        [f(rgb[0], gain[0]), f(rgb[1], gain[1]), f(rgb[2], gain[2])]
    }

    #[test]
    fn base_colours_classify_under_lighting_changes() {
        let table = ColourTable::default();
        let cases = [
            ([40, 130, 40], ColourClass::Green),
            ([230, 230, 230], ColourClass::White),
            ([20, 60, 190], ColourClass::Blue),
            ([230, 200, 20], ColourClass::Yellow),
            ([255, 110, 0], ColourClass::Orange),
            ([20, 20, 20], ColourClass::Black),
            ([110, 110, 110], ColourClass::Unknown),
        ];
        for gain in [0.7, 1.0, 1.3] {
            for tint in [[1.1, 1.0, 0.9], [1.0, 1.0, 1.0], [0.9, 1.0, 1.1]] {
                let g = [gain * tint[0], gain * tint[1], gain * tint[2]];
                for (rgb, class) in cases {
                    if class == ColourClass::Unknown && gain > 1.0 {
                        // Grey floor vs white is a brightness call; a strong gain
                        // makes grey as bright as white (documented limit).
                        continue;
                    }
                    let c = scaled(rgb, g);
                    assert_eq!(table.class(c[0], c[1], c[2]), class, "{rgb:?} at {g:?}");
                }
            }
        }
    }

    #[test]
    fn table_matches_direct_classification_at_cell_centres() {
        let t = ColourThresholds::default();
        let table = ColourTable::new(t).unwrap();
        for rgb in [[4u8, 4, 4], [36, 132, 36], [252, 108, 4], [20, 60, 188]] {
            assert_eq!(table.class(rgb[0], rgb[1], rgb[2]), t.classify(rgb));
        }
        assert!(ColourThresholds::default().validate().is_ok());
        assert_eq!(ColourTable::default().classes, table.classes);
    }

    #[test]
    fn rejects_out_of_range_thresholds() {
        let t = ColourThresholds {
            min_saturation: f64::NAN,
            ..ColourThresholds::default()
        };
        assert_eq!(ColourTable::new(t).unwrap_err().name, "min_saturation");
        let t = ColourThresholds {
            blue: HueRange {
                from_deg: 190.0,
                to_deg: 400.0,
            },
            ..ColourThresholds::default()
        };
        assert!(ColourTable::new(t).is_err());
    }
}
