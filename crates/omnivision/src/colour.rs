//! Colour classes through a 32³ lookup table built from HSV thresholds.
//!
//! Hue does not change with a global gain and changes little with a moderate tint,
//! and the value/saturation tests are loose, so one table serves bright and dim
//! frames. Each table cell covers 8 × 8 × 8 RGB levels and holds the class of the
//! cell's centre colour. With fitted models a cell holds the class of its eight
//! half-size sub-cells' centres (a 64³ table), stored once where they agree and
//! per sub-cell where they do not: where the classes crowd (a dark goal beside
//! black, a blend at a class's floor) a cell of 8 levels is as wide as the
//! colour's distance from the next class, and the class of its centre is the
//! wrong one for much of it (docs/vision.md).

use serde::{Deserialize, Serialize};

use crate::colour_model::{ColourModels, Explanation};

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
    /// Every class, by its number (`Unknown` first).
    pub const ALL: [Self; 7] = [
        Self::Unknown,
        Self::Green,
        Self::White,
        Self::Blue,
        Self::Yellow,
        Self::Orange,
        Self::Black,
    ];

    /// The classes a table can give besides `Unknown`, in their numbers' order
    /// (what a calibration fits and a score counts).
    pub const KNOWN: [Self; 6] = {
        let mut out = [Self::Unknown; 6];
        let mut k = 0;
        while k < out.len() {
            out[k] = Self::ALL[k + 1];
            k += 1;
        }
        out
    };

    /// The class of a goal colour.
    #[must_use]
    pub const fn of_goal(colour: field::GoalColour) -> Self {
        match colour {
            field::GoalColour::Blue => Self::Blue,
            field::GoalColour::Yellow => Self::Yellow,
        }
    }
}

/// A chromatic class: a hue interval in degrees, [from, to], wrapping through 0
/// when from > to, and optionally the class's own saturation and value floors
/// (a goal or a ball is far more saturated and brighter than the carpet: a
/// tinted grey that a dim carpet's floor lets in is no ball, and a dim carpet
/// pixel that a tint turns yellow is no goal).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HueRange {
    /// Start, degrees in [0, 360). Required.
    pub from_deg: f64,
    /// End, degrees in [0, 360). Required.
    pub to_deg: f64,
    /// The class needs at least this saturation; none: the thresholds'
    /// `min_saturation`. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_saturation: Option<f64>,
    /// The class needs at least this value (brightness); none: no floor but
    /// `black_max_value`. Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_value: Option<f64>,
}

impl HueRange {
    /// Hues `from_deg`..`to_deg` with the thresholds' common saturation floor.
    #[must_use]
    pub const fn new(from_deg: f64, to_deg: f64) -> Self {
        Self {
            from_deg,
            to_deg,
            min_saturation: None,
            min_value: None,
        }
    }

    /// How far `hue_deg` lies outside the range, degrees (0 inside).
    #[must_use]
    pub fn distance_deg(&self, hue_deg: f64) -> f64 {
        if self.contains(hue_deg) {
            return 0.0;
        }
        let around = |a: f64, b: f64| {
            let d = (a - b).rem_euclid(360.0);
            d.min(360.0 - d)
        };
        around(hue_deg, self.from_deg).min(around(hue_deg, self.to_deg))
    }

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
    /// A chromatic class needs at least this saturation, unless its hue range
    /// sets its own floor. Default: 0.4.
    pub min_saturation: f64,
    /// Hue of the carpet. Default: `from_deg = 80.0`, `to_deg = 170.0`.
    pub green: HueRange,
    /// Hue of the blue goal. Default: `from_deg = 190.0`, `to_deg = 265.0`.
    pub blue: HueRange,
    /// Hue of the yellow goal. Default: `from_deg = 38.0`, `to_deg = 75.0`.
    pub yellow: HueRange,
    /// Hue of the ball. Default: `from_deg = 5.0`, `to_deg = 37.0`.
    pub orange: HueRange,
    /// Colour models fitted at a venue (`calibrate` writes them): a class
    /// with a model is decided by the models, blends of two surfaces at their
    /// edges included; the thresholds decide the classes without one, where
    /// no model explains the colour. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fitted: Option<ColourModels>,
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
            green: HueRange::new(80.0, 170.0),
            blue: HueRange::new(190.0, 265.0),
            yellow: HueRange::new(38.0, 75.0),
            orange: HueRange::new(5.0, 37.0),
            fitted: None,
        }
    }
}

impl ColourThresholds {
    /// Checks every value is finite and in range.
    pub fn validate(&self) -> Result<(), bounds::BoundError> {
        bounds::fields!(self, "colours.", probability: black_max_value, achromatic_max_saturation,
            white_min_value, min_saturation)?;
        bounds::fields!(self.green, "colours.green.", finite_in(0.0..360.0): from_deg, to_deg)?;
        bounds::fields!(self.blue, "colours.blue.", finite_in(0.0..360.0): from_deg, to_deg)?;
        bounds::fields!(self.yellow, "colours.yellow.", finite_in(0.0..360.0): from_deg, to_deg)?;
        bounds::fields!(self.orange, "colours.orange.", finite_in(0.0..360.0): from_deg, to_deg)?;
        for (names, range) in [
            (
                ["colours.green.min_saturation", "colours.green.min_value"],
                self.green,
            ),
            (
                ["colours.blue.min_saturation", "colours.blue.min_value"],
                self.blue,
            ),
            (
                ["colours.yellow.min_saturation", "colours.yellow.min_value"],
                self.yellow,
            ),
            (
                ["colours.orange.min_saturation", "colours.orange.min_value"],
                self.orange,
            ),
        ] {
            for (name, floor) in names
                .into_iter()
                .zip([range.min_saturation, range.min_value])
            {
                if let Some(f) = floor {
                    bounds::probability(name, f)?;
                }
            }
        }
        self.fitted.as_ref().map_or(Ok(()), ColourModels::validate)
    }

    /// The class of one colour: the fitted models', else the thresholds' when
    /// that class has no model.
    #[must_use]
    pub fn classify(&self, rgb: [u8; 3]) -> ColourClass {
        self.explain(rgb).class
    }

    /// The same, and whether the models take the colour for a blend of two
    /// surfaces ([`ColourModels::explain`]; never without models).
    #[must_use]
    pub fn explain(&self, rgb: [u8; 3]) -> Explanation {
        let thresholds = self.classify_hsv(hsv(rgb));
        match &self.fitted {
            Some(models) => models.explain_with_hue(rgb, thresholds, self.hue_class(hsv(rgb))),
            None => Explanation {
                class: thresholds,
                blend: None,
                edge: None,
            },
        }
    }

    /// Whether saturation `s` and value `v` meet `range`'s floors (the
    /// common saturation floor where it sets none).
    fn floors_met(&self, range: &HueRange, s: f64, v: f64) -> bool {
        s >= range.min_saturation.unwrap_or(self.min_saturation)
            && v >= range.min_value.unwrap_or(0.0)
    }

    /// The chromatic classes' hue ranges, in the order they are tried.
    const fn hue_ranges(&self) -> [(HueRange, ColourClass); 4] {
        [
            (self.orange, ColourClass::Orange),
            (self.yellow, ColourClass::Yellow),
            (self.green, ColourClass::Green),
            (self.blue, ColourClass::Blue),
        ]
    }

    /// The class of a colour the models take for a blend where the image
    /// shows none (one of its two surfaces is not in sight): the thresholds',
    /// or where those give a class with a model (or none), a chromatic class
    /// without one whose hue range lies within `KEPT_REACH_DEG` (its floors
    /// met). A kept range is the start's guess, its edge no sharper than a
    /// tint moves a hue: a dim orange-yellow goal at the rim, the carpet's
    /// blend with the ball by colour alone, lies a degree or two below the
    /// kept yellow range, where the ball's range ends.
    pub(crate) fn fallback(&self, rgb: [u8; 3]) -> ColourClass {
        self.fallback_within(rgb, KEPT_REACH_DEG)
    }

    /// The same with a reach of `reach_deg`.
    fn fallback_within(&self, rgb: [u8; 3], reach_deg: f64) -> ColourClass {
        let (h, s, v) = hsv(rgb);
        let thresholds = self.classify_hsv((h, s, v));
        let Some(models) = &self.fitted else {
            return thresholds;
        };
        if thresholds != ColourClass::Unknown && !models.has(thresholds) {
            return thresholds;
        }
        if v < self.black_max_value || s <= self.achromatic_max_saturation {
            return thresholds;
        }
        self.hue_ranges()
            .into_iter()
            .filter(|(range, class)| !models.has(*class) && self.floors_met(range, s, v))
            .map(|(range, class)| (range.distance_deg(h), class))
            .filter(|(d, _)| *d <= reach_deg)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(thresholds, |(_, class)| class)
    }

    /// The chromatic class whose hue range holds a colour's hue, given as
    /// (hue degrees, saturation, value), when it is chromatic (saturation
    /// above white's ceiling, not black), the classes' own floors not
    /// applied: where a blend of a goal with a white surface turns from
    /// white to the goal's colour. `Unknown` otherwise.
    #[must_use]
    pub fn hue_class(&self, (h, s, v): (f64, f64, f64)) -> ColourClass {
        if v < self.black_max_value || s <= self.achromatic_max_saturation {
            return ColourClass::Unknown;
        }
        self.hue_ranges()
            .into_iter()
            .find(|(range, _)| range.contains(h))
            .map_or(ColourClass::Unknown, |(_, c)| c)
    }

    /// The class of a colour given as (hue degrees, saturation, value) by the
    /// thresholds alone.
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
        self.hue_ranges()
            .into_iter()
            .find(|(range, _)| range.contains(h))
            .filter(|(range, _)| self.floors_met(range, s, v))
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

/// How far in hue, degrees, a blend the image does not confirm may lie
/// outside the range of a class without a model and still be given it
/// (`ColourThresholds::fallback`): about what a tint of 5 % moves a
/// saturated hue. Chosen on venue seeds 2412–2415 (docs/vision.md): at 2.5°
/// and more the carpet's recall falls.
const KEPT_REACH_DEG: f64 = 2.0;

/// How far in hue the ball's blend the image does not confirm (no ball
/// alone beside it) may lie outside the range of a class without a model
/// and be given it: what a tint of ±10 % per channel (the thresholds'
/// stated tolerance) moves a saturated yellow.
const TINT_REACH_DEG: f64 = 10.0;

const BITS: u32 = 5;
const LEVELS: usize = 1 << BITS;
const CELLS: usize = LEVELS * LEVELS * LEVELS;
/// A cell's code below this is its class's number; from it on, an entry of
/// the table's blends.
const FIRST_BLEND: usize = ColourClass::ALL.len();
/// The code of a cell whose sub-cells differ: the colour's code is its
/// sub-cell's (`ColourTable::fine`).
const REFINED: u8 = u8::MAX;

/// The class of each code: its class's for the first, `Unknown` for blends.
const CLASS_OF_CODE: [ColourClass; 256] = {
    let mut out = [ColourClass::Unknown; 256];
    let mut k = 0;
    while k < FIRST_BLEND {
        out[k] = ColourClass::ALL[k];
        k += 1;
    }
    out
};

/// A 32³ lookup table from quantized RGB to [`ColourClass`].
#[derive(Clone, Debug)]
pub struct ColourTable {
    /// A fixed-size array: the masked index needs no bounds check per pixel.
    classes: Box<[ColourClass; CELLS]>,
    /// Per cell, its class's number, or `FIRST_BLEND` + its entry in
    /// `blends` where the models take its colour for a blend whose class the
    /// image must confirm ([`crate::ClassMap`]): one the thresholds give
    /// another class (not `Unknown`).
    codes: Box<[u8; CELLS]>,
    /// Per cell, one bit: whether the models take its colour for one surface
    /// alone (no blend, though the ball's rim may be checked; every cell of a
    /// table without models), which may confirm a blend beside it
    /// ([`crate::ClassMap`]): a blend of the ball's class beside another
    /// blend is no ball's rim.
    alone: Box<[u64; CELLS / 64]>,
    /// The distinct blends of the cells (at most 17 pairs × 2 classes × 7
    /// fallbacks < 248).
    blends: Vec<BlendCell>,
    /// The cells coded `REFINED` (only with fitted models): each one's
    /// eight sub-cells.
    fine: Vec<FineCell>,
    /// Per cell, its entry in `fine` (empty without refined cells).
    fine_at: Vec<u16>,
    thresholds: ColourThresholds,
}

/// What the table holds for one colour: its class by colour alone, its code
/// and whether it is one surface alone (see `ColourTable`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Entry {
    class: ColourClass,
    code: u8,
    alone: bool,
}

/// A cell of 8 levels a side split into its eight sub-cells of 4 (index:
/// the third bit of red, green and blue, in that order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct FineCell {
    classes: [ColourClass; 8],
    codes: [u8; 8],
    /// One bit per sub-cell.
    alone: u8,
}

impl FineCell {
    /// The sub-cell of an RGB colour.
    #[inline]
    const fn sub(r: u8, g: u8, b: u8) -> usize {
        let bit = 7 - BITS;
        ((((r >> bit) & 1) << 2) | (((g >> bit) & 1) << 1) | ((b >> bit) & 1)) as usize
    }
}

/// A colour the fitted models take for a blend of two surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BlendCell {
    /// Its class where both surfaces show nearby (the one holding most of it).
    pub(crate) class: ColourClass,
    /// The two surfaces' classes (`Unknown` for the floor beyond the carpet).
    pub(crate) of: [ColourClass; 2],
    /// Its class where one of them does not: the thresholds', or a class
    /// without a model within reach (`ColourThresholds::fallback`); none
    /// for the floor's colour (`Explanation::edge`).
    pub(crate) otherwise: ColourClass,
}

impl ColourTable {
    /// Builds the table from validated thresholds.
    pub fn new(thresholds: ColourThresholds) -> Result<Self, bounds::BoundError> {
        thresholds.validate()?;
        Ok(Self::build(thresholds))
    }

    fn build(thresholds: ColourThresholds) -> Self {
        let step = 256 / LEVELS;
        let centre = |i: usize| (i * step + step / 2) as u8;
        let mut classes = Box::new([ColourClass::Unknown; CELLS]);
        let mut codes = Box::new([0u8; CELLS]);
        let mut blends: Vec<BlendCell> = Vec::new();
        let mut alone = Box::new([0u64; CELLS / 64]);
        let mut fine = Vec::new();
        let mut fine_at = Vec::new();
        let refine = thresholds.fitted.is_some();
        if refine {
            fine_at = vec![0u16; CELLS];
        }
        for i in 0..CELLS {
            let channels = [i >> (2 * BITS), (i >> BITS) % LEVELS, i % LEVELS];
            let entry = if refine {
                // The sub-cells' centres, a quarter of a cell from its own.
                let at =
                    |k: usize, j: usize| (channels[k] * step + step / 4 + (j & 1) * step / 2) as u8;
                let sub: [Entry; 8] = std::array::from_fn(|j| {
                    let rgb = [at(0, j >> 2), at(1, j >> 1), at(2, j)];
                    Self::entry(&thresholds, rgb, &mut blends)
                });
                if sub.iter().all(|e| *e == sub[0]) {
                    sub[0]
                } else if let (Ok(k), Some(at)) = (u16::try_from(fine.len()), fine_at.get_mut(i)) {
                    *at = k;
                    fine.push(FineCell {
                        classes: sub.map(|e| e.class),
                        codes: sub.map(|e| e.code),
                        alone: sub
                            .iter()
                            .enumerate()
                            .fold(0, |bits, (j, e)| bits | (u8::from(e.alone) << j)),
                    });
                    Entry {
                        class: sub[0].class,
                        code: REFINED,
                        alone: false,
                    }
                } else {
                    // Never: there are fewer cells than a u16 counts.
                    sub[0]
                }
            } else {
                Self::entry(&thresholds, channels.map(centre), &mut blends)
            };
            classes[i] = entry.class;
            codes[i] = entry.code;
            if entry.alone {
                alone[i / 64] |= 1 << (i % 64);
            }
        }
        Self {
            classes,
            codes,
            alone,
            blends,
            fine,
            fine_at,
            thresholds,
        }
    }

    /// What the table holds for `rgb`, its blend added to `blends` when new.
    fn entry(thresholds: &ColourThresholds, rgb: [u8; 3], blends: &mut Vec<BlendCell>) -> Entry {
        let e = thresholds.explain(rgb);
        let mut otherwise = thresholds.fallback(rgb);
        // The ball's rim with no ball beside it is no ball: a class
        // without a model within a tint's reach, if any.
        if e.class == ColourClass::Orange && otherwise == ColourClass::Orange && e.blend.is_some() {
            otherwise = thresholds.fallback_within(rgb, TINT_REACH_DEG);
        }
        // A blend whose fallback is its class too, or no class, needs
        // no check: the check decides between two classes. The floor's
        // colour that is also a blend (`Explanation::edge`) is checked
        // too, and a class alone that the ball's blend explains nearly as
        // well: the blend's class beside both its surfaces, else the
        // cell's own.
        let cell = e
            .blend
            .filter(|_| otherwise != e.class && otherwise != ColourClass::Unknown)
            .map(|of| BlendCell {
                class: e.class,
                of,
                otherwise,
            })
            .or(e.edge.map(|(class, of)| BlendCell {
                class,
                of,
                otherwise: e.class,
            }));
        let mut code = e.class as u8;
        if let Some(cell) = cell {
            let k = blends.iter().position(|b| *b == cell).unwrap_or_else(|| {
                blends.push(cell);
                blends.len() - 1
            });
            // Past the blends' codes (never, by the count above) the blend
            // keeps its class unconfirmed.
            if let Some(c) = u8::try_from(FIRST_BLEND + k).ok().filter(|c| *c < REFINED) {
                code = c;
            }
        }
        Entry {
            class: e.class,
            code,
            alone: e.blend.is_none(),
        }
    }

    /// The sub-cells of cell `i` when it is refined.
    #[inline]
    fn fine_cell(&self, i: usize) -> Option<&FineCell> {
        if self.codes[i] != REFINED {
            return None;
        }
        self.fine.get(usize::from(*self.fine_at.get(i)?))
    }

    /// Whether the models take an RGB colour for one surface alone (see
    /// `alone`).
    #[inline]
    pub(crate) fn alone(&self, r: u8, g: u8, b: u8) -> bool {
        let i = Self::index(r, g, b);
        match self.fine_cell(i) {
            Some(f) => f.alone & (1 << FineCell::sub(r, g, b)) != 0,
            None => self.alone[i / 64] & (1 << (i % 64)) != 0,
        }
    }

    /// The code of an RGB colour (see `codes`; a refined cell's sub-cell's).
    #[inline]
    pub(crate) fn code(&self, r: u8, g: u8, b: u8) -> u8 {
        let i = Self::index(r, g, b);
        match self.codes[i] {
            REFINED => self.fine_cell(i).map_or(ColourClass::Unknown as u8, |f| {
                f.codes[FineCell::sub(r, g, b)]
            }),
            code => code,
        }
    }

    /// The class a code stands for, `Unknown` for a blend's code.
    #[inline]
    pub(crate) const fn class_of_code(code: u8) -> ColourClass {
        CLASS_OF_CODE[code as usize]
    }

    /// Whether a code stands for a blend.
    #[inline]
    pub(crate) const fn is_blend(code: u8) -> bool {
        code as usize >= FIRST_BLEND
    }

    /// Whether any cell holds a blend or is refined (only a table with
    /// fitted models): then [`Self::code`] decides, not the cells' classes.
    #[must_use]
    pub(crate) const fn has_codes(&self) -> bool {
        !self.blends.is_empty() || !self.fine.is_empty()
    }

    /// The blend a code stands for, none for a class's code.
    pub(crate) fn blend_of_code(&self, code: u8) -> Option<BlendCell> {
        self.blends
            .get(usize::from(code).checked_sub(FIRST_BLEND)?)
            .copied()
    }

    #[inline]
    fn index(r: u8, g: u8, b: u8) -> usize {
        let shift = 8 - BITS;
        let i = (usize::from(r >> shift) << (2 * BITS))
            | (usize::from(g >> shift) << BITS)
            | usize::from(b >> shift);
        // The index is below 2^15 = CELLS by construction; the mask says so.
        i & (CELLS - 1)
    }

    /// The thresholds the table was built from.
    #[must_use]
    pub const fn thresholds(&self) -> &ColourThresholds {
        &self.thresholds
    }

    /// The class of an RGB colour, by its colour alone: a blend of two
    /// surfaces counts as a blend wherever it lies ([`crate::ClassMap`]
    /// checks that its two surfaces are in sight).
    #[inline]
    #[must_use]
    pub fn class(&self, r: u8, g: u8, b: u8) -> ColourClass {
        let i = Self::index(r, g, b);
        if self.fine.is_empty() {
            return self.classes[i];
        }
        self.fine_cell(i)
            .map_or(self.classes[i], |f| f.classes[FineCell::sub(r, g, b)])
    }

    /// The class of an RGB colour by its cell alone: [`Self::class`] for a
    /// table without fitted models.
    #[inline]
    pub(crate) fn coarse_class(&self, r: u8, g: u8, b: u8) -> ColourClass {
        self.classes[Self::index(r, g, b)]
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
    fn a_class_floor_keeps_tinted_grey_out_of_that_class_only() {
        // A dim tinted grey (S 0.32, hue 30°) and a dim carpet (S 0.36).
        let (grey, carpet) = (30.0, 120.0);
        let low = ColourThresholds {
            min_saturation: 0.3,
            ..ColourThresholds::default()
        };
        assert_eq!(low.classify_hsv((grey, 0.32, 0.2)), ColourClass::Orange);
        assert_eq!(low.classify_hsv((carpet, 0.36, 0.2)), ColourClass::Green);
        let floored = ColourThresholds {
            orange: HueRange {
                min_saturation: Some(0.6),
                ..low.orange
            },
            ..low
        };
        assert_eq!(
            floored.classify_hsv((grey, 0.32, 0.2)),
            ColourClass::Unknown
        );
        assert_eq!(floored.classify_hsv((grey, 0.9, 0.8)), ColourClass::Orange);
        assert_eq!(
            floored.classify_hsv((carpet, 0.36, 0.2)),
            ColourClass::Green
        );
        // A value floor keeps a dim pixel of the goal's hue out of the goal.
        let bright = ColourThresholds {
            yellow: HueRange {
                min_value: Some(0.4),
                ..low.yellow
            },
            ..low
        };
        assert_eq!(bright.classify_hsv((70.0, 0.6, 0.3)), ColourClass::Unknown);
        assert_eq!(bright.classify_hsv((70.0, 0.6, 0.5)), ColourClass::Yellow);
        // Every class once in KNOWN, Unknown only in ALL, ALL by number.
        for (k, c) in ColourClass::ALL.iter().enumerate() {
            assert_eq!(*c as usize, k);
            assert_eq!(ColourClass::KNOWN.contains(c), *c != ColourClass::Unknown);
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

    /// The thresholds and models fitted at venue seed 2415 (a dark blue
    /// goal, its black robots; default mirror, 3 spots, with the servo),
    /// rounded.
    fn venue_2415() -> ColourThresholds {
        use crate::colour_model::{ClassModel, ColourModels};
        let m = |rgb, spread, brightness| {
            Some(ClassModel {
                rgb,
                spread,
                brightness,
            })
        };
        let floor = |from_deg, to_deg, s| HueRange {
            min_saturation: Some(s),
            ..HueRange::new(from_deg, to_deg)
        };
        ColourThresholds {
            black_max_value: 0.191,
            white_min_value: 0.479,
            min_saturation: 0.301,
            green: floor(75.4, 151.0, 0.301),
            blue: floor(187.4, 258.0, 0.487),
            orange: floor(355.0, 38.0, 0.609),
            fitted: Some(ColourModels {
                green: m([69.0, 129.0, 58.0], 0.022, [0.805, 1.121]),
                white: m([183.0, 196.0, 195.0], 0.018, [0.824, 1.162]),
                blue: m([29.0, 59.0, 123.0], 0.026, [0.525, 1.134]),
                orange: m([217.0, 99.0, 0.0], 0.009, [0.590, 1.041]),
                black: m([14.0, 15.0, 14.0], 0.102, [0.786, 1.373]),
                other: m([81.0, 87.0, 88.0], 0.024, [0.874, 1.138]),
                ..ColourModels::default()
            }),
            ..ColourThresholds::default()
        }
    }

    #[test]
    fn a_fitted_table_decides_by_half_size_cells_where_the_classes_crowd() {
        let t = venue_2415();
        let table = ColourTable::new(t).unwrap();
        // The goal dimmed at the mirror's rim (frame 1 of that venue's
        // set): the goal by its own colour; the centre of its 8-level cell,
        // (20, 36, 52), the goal's blend with black, which black holds most
        // of. A table of the cells' centres gave it black.
        let rim = [18, 32, 50];
        assert_eq!(t.classify(rim), ColourClass::Blue);
        assert_eq!(t.classify([20, 36, 52]), ColourClass::Black);
        assert_eq!(table.class(18, 32, 50), ColourClass::Blue);
        assert_eq!(table.class(16, 27, 47), ColourClass::Blue);
        // Every colour reads what the centre of its 4-level sub-cell holds:
        // class, code (its blend) and whether it is a surface alone.
        let sub = |c: u8| c / 4 * 4 + 2;
        for r in (0..=255u8).step_by(9) {
            for g in (0..=255u8).step_by(9) {
                for b in (0..=255u8).step_by(9) {
                    let mut blends = Vec::new();
                    let e = ColourTable::entry(&t, [sub(r), sub(g), sub(b)], &mut blends);
                    let at = format!("{:?}", [r, g, b]);
                    assert_eq!(table.class(r, g, b), e.class, "{at}");
                    assert_eq!(table.alone(r, g, b), e.alone, "{at}");
                    let code = table.code(r, g, b);
                    assert_eq!(
                        ColourTable::class_of_code(code),
                        ColourTable::class_of_code(e.code),
                        "{at}"
                    );
                    let blend = usize::from(e.code)
                        .checked_sub(FIRST_BLEND)
                        .map(|k| blends[k]);
                    assert_eq!(table.blend_of_code(code), blend, "{at}");
                }
            }
        }
        // A table of thresholds alone keeps its cells' centres.
        let plain = ColourTable::default();
        assert!(plain.fine.is_empty() && !plain.has_codes());
        assert!(!table.fine.is_empty());
    }

    #[test]
    fn rejects_out_of_range_thresholds() {
        let t = ColourThresholds {
            min_saturation: f64::NAN,
            ..ColourThresholds::default()
        };
        assert_eq!(
            ColourTable::new(t).unwrap_err().name,
            "colours.min_saturation"
        );
        let t = ColourThresholds {
            blue: HueRange::new(190.0, 400.0),
            ..ColourThresholds::default()
        };
        assert!(ColourTable::new(t).is_err());
        let t = ColourThresholds {
            orange: HueRange {
                min_saturation: Some(1.5),
                ..HueRange::new(5.0, 37.0)
            },
            ..ColourThresholds::default()
        };
        assert_eq!(
            ColourTable::new(t).unwrap_err().name,
            "colours.orange.min_saturation"
        );
    }
}
