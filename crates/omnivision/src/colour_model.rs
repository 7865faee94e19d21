//! Colour classes from models fitted at a venue (`calibrate` writes them): per
//! class a mean colour, its spread across the surface and its range of
//! brightness, and the pixels that blend two surfaces at their edges.
//!
//! A surface's colour under one light is its mean colour times a brightness
//! (gain, vignetting), give or take its spread: a colour is scored by how far
//! it lies from the class's ray through the origin in RGB (in the class's
//! spreads) and how far its brightness lies outside the class's range. Blur
//! and the pixel's own area blend two surfaces at their edges linearly in RGB:
//! such a colour lies between two classes' rays, and is given the class that
//! holds most of it. Without this, the orange ball's rim on a yellowish-green
//! carpet, the carpet's colour in brightness and the goal's in hue, is taken
//! for the yellow goal, and the carpet's edge along a line for nothing.
//!
//! The models are baked into the same 32³ lookup table as the thresholds
//! ([`crate::ColourTable`]); the table marks the colours of blends the
//! thresholds would class otherwise, which [`crate::ClassMap`] confirms
//! against the pixels around them.

use serde::{Deserialize, Serialize};

use crate::colour::ColourClass;

/// Per-axis standard deviation, RGB levels, of what the lookup table's cells
/// (8 levels wide: 2.3 levels) and a frame noisier than the calibration's add
/// to a colour.
const CELL_SIGMA: f64 = 3.0;
/// Relative colour change, per axis across a class's ray, of a light whose
/// colour differs from the few the calibration frames show: a tint of up to
/// ±10 % per channel (the fixed thresholds' stated tolerance), a standard
/// deviation of 0.058 per channel, about 0.05 across the ray.
const TINT_SIGMA: f64 = 0.05;
/// Log-brightness spread beyond a class's range: vignetting and a light the
/// frames do not show move brightness by a fifth without changing the colour.
const BRIGHTNESS_SIGMA: f64 = 0.2;
/// A blend of two surfaces costs this much more than a surface alone: most
/// pixels show one surface (−2 ln 0.05: one pixel in twenty a blend of a
/// given two).
const BLEND_COST: f64 = 6.0;
/// A colour that costs more than this under every model is no class the
/// models know (a squared distance: beyond 4 σ).
const MAX_COST: f64 = 16.0;
/// What the thresholds' class costs where it has no model (a class the
/// calibration frames do not show): a flat density over the thresholds'
/// region, which a blend's explanation beats only when it fits within 1 σ.
/// Where a kept class's colours lie on the blend of two fitted ones (a far
/// goal's yellow on the ball's rim on a yellowish carpet) this trades the
/// kept class's recall against its precision: docs/vision.md.
const KEPT_COST: f64 = BLEND_COST + 1.0;
/// Two classes whose mean colours are this close in direction (the sine of
/// their angle) have no blend of their own: white, grey and black differ in
/// brightness only, which their ranges decide.
const MIN_BLEND_SINE: f64 = 0.05;

/// One class's colour at the venue.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassModel {
    /// Mean colour, RGB levels 0–255 (not black: at least 1 level in
    /// brightness). Required.
    pub rgb: [f64; 3],
    /// Relative spread of the colour across the class's pixels, per axis
    /// across its ray (a standard deviation, in (0, 1]). Required.
    pub spread: f64,
    /// Range of brightness relative to `rgb`, [low, high] with
    /// 0 < low ≤ high ≤ 10. Required.
    pub brightness: [f64; 2],
}

/// The fitted models: a class without one is left to the thresholds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ColourModels {
    /// Carpet. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub green: Option<ClassModel>,
    /// Lines, goals' outer faces, pole tops. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub white: Option<ClassModel>,
    /// Blue goal. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blue: Option<ClassModel>,
    /// Yellow goal. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yellow: Option<ClassModel>,
    /// Ball. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orange: Option<ClassModel>,
    /// Pole bases, robots. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub black: Option<ClassModel>,
    /// What is no class but shows in the frames: the floor beyond the carpet.
    /// Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other: Option<ClassModel>,
}

/// The setting names of each model's fields, by class slot.
const NAMES: [[&str; 3]; 7] = [
    [
        "colours.fitted.green.rgb",
        "colours.fitted.green.spread",
        "colours.fitted.green.brightness",
    ],
    [
        "colours.fitted.white.rgb",
        "colours.fitted.white.spread",
        "colours.fitted.white.brightness",
    ],
    [
        "colours.fitted.blue.rgb",
        "colours.fitted.blue.spread",
        "colours.fitted.blue.brightness",
    ],
    [
        "colours.fitted.yellow.rgb",
        "colours.fitted.yellow.spread",
        "colours.fitted.yellow.brightness",
    ],
    [
        "colours.fitted.orange.rgb",
        "colours.fitted.orange.spread",
        "colours.fitted.orange.brightness",
    ],
    [
        "colours.fitted.black.rgb",
        "colours.fitted.black.spread",
        "colours.fitted.black.brightness",
    ],
    [
        "colours.fitted.other.rgb",
        "colours.fitted.other.spread",
        "colours.fitted.other.brightness",
    ],
];

/// Which classes (by slot: green, white, blue, yellow, orange, black, other)
/// blend at edges, from the field's layout: every surface touches the carpet;
/// the goals' inner faces meet their white outer faces and posts, the ball
/// may lie on a line; robots and poles stand in front of anything; the grey
/// floor lies behind the goals, the poles and the carpet's margin. Not the
/// ball with a goal or the grey floor, nor the two goals: a blend of
/// opposite hues passes through grey, and would take a tinted grey for one.
const BLENDS: [[bool; 7]; 7] = {
    let pairs: [(usize, usize); 16] = [
        (0, 1),
        (0, 2),
        (0, 3),
        (0, 4),
        (0, 5),
        (0, 6),
        (1, 2),
        (1, 3),
        (1, 4),
        (1, 5),
        (1, 6),
        (2, 5),
        (2, 6),
        (3, 5),
        (3, 6),
        (4, 5),
    ];
    let mut out = [[false; 7]; 7];
    let mut k = 0;
    while k < pairs.len() {
        let (a, b) = pairs[k];
        out[a][b] = true;
        out[b][a] = true;
        k += 1;
    }
    out
};

/// Blends (by class slot) of opposite hues, which pass through grey: the
/// ball in front of the blue goal. By colour alone such a blend is the grey
/// floor's (or the goal's blend with it), so it never explains a colour by
/// itself; it is only the alternative to the floor that the image confirms
/// beside both its surfaces ([`crate::ClassMap`]). Without it the ball's rim
/// over the own goal is no class where the venue's goal is dark (docs/vision.md).
const THROUGH_GREY: [(usize, usize); 1] = [(2, 4)];

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl ClassModel {
    fn validate(
        &self,
        [rgb, spread, brightness]: [&'static str; 3],
    ) -> Result<(), bounds::BoundError> {
        for c in self.rgb {
            bounds::finite_in(rgb, c, 0.0..=255.0)?;
        }
        bounds::require(
            rgb,
            dot(self.rgb, self.rgb).sqrt(),
            dot(self.rgb, self.rgb) >= 1.0,
            "must not be black (at least 1 level)",
        )?;
        bounds::positive_at_most(spread, self.spread, 1.0)?;
        bounds::range_in(
            brightness,
            self.brightness,
            bounds::Interval::above(0.0, 10.0),
        )
        .map(|_| ())
    }

    /// The cost of brightness `g` (relative to `rgb`) against `[lo, hi]`.
    fn brightness_cost(g: f64, [lo, hi]: [f64; 2]) -> f64 {
        let d = if g < lo {
            (lo / g.max(1e-6)).ln()
        } else if g > hi {
            (g / hi).ln()
        } else {
            0.0
        };
        (d / BRIGHTNESS_SIGMA).powi(2)
    }

    /// Squared distance of `c` from this class alone.
    fn cost(&self, c: [f64; 3]) -> f64 {
        let aa = dot(self.rgb, self.rgb);
        let g = dot(c, self.rgb) / aa;
        if g <= 0.0 {
            return f64::INFINITY;
        }
        let r = [
            c[0] - g * self.rgb[0],
            c[1] - g * self.rgb[1],
            c[2] - g * self.rgb[2],
        ];
        let sigma2 = variance(self.spread, g * aa.sqrt());
        dot(r, r) / sigma2 + Self::brightness_cost(g, self.brightness)
    }
}

/// Per-axis variance of a colour of length `len` with relative spread `spread`.
fn variance(spread: f64, len: f64) -> f64 {
    (spread.powi(2) + TINT_SIGMA.powi(2)) * len.powi(2) + CELL_SIGMA.powi(2)
}

/// Squared distance of `c` from a blend of `a` and `b`, and the share of `a`
/// in it; none when `c` is no blend of the two (a negative share) or the two
/// differ in brightness only.
fn blend_cost(a: &ClassModel, b: &ClassModel, c: [f64; 3]) -> Option<(f64, f64)> {
    let (aa, bb, ab) = (dot(a.rgb, a.rgb), dot(b.rgb, b.rgb), dot(a.rgb, b.rgb));
    let det = aa * bb - ab * ab;
    if det <= (MIN_BLEND_SINE * MIN_BLEND_SINE) * aa * bb {
        return None;
    }
    let (ca, cb) = (dot(c, a.rgb), dot(c, b.rgb));
    let p = (bb * ca - ab * cb) / det;
    let q = (aa * cb - ab * ca) / det;
    if p <= 0.0 || q <= 0.0 {
        return None;
    }
    let r = [
        c[0] - p * a.rgb[0] - q * b.rgb[0],
        c[1] - p * a.rgb[1] - q * b.rgb[1],
        c[2] - p * a.rgb[2] - q * b.rgb[2],
    ];
    let share = p / (p + q);
    let spread = share * a.spread + (1.0 - share) * b.spread;
    let sigma2 = variance(spread, dot(c, c).sqrt());
    let range = [
        share * a.brightness[0] + (1.0 - share) * b.brightness[0],
        share * a.brightness[1] + (1.0 - share) * b.brightness[1],
    ];
    Some((
        dot(r, r) / sigma2 + ClassModel::brightness_cost(p + q, range) + BLEND_COST,
        share,
    ))
}

impl ColourModels {
    /// The models with their classes (`Unknown` for `other`).
    fn each(&self) -> impl Iterator<Item = (usize, ColourClass, &ClassModel)> {
        [
            (ColourClass::Green, &self.green),
            (ColourClass::White, &self.white),
            (ColourClass::Blue, &self.blue),
            (ColourClass::Yellow, &self.yellow),
            (ColourClass::Orange, &self.orange),
            (ColourClass::Black, &self.black),
            (ColourClass::Unknown, &self.other),
        ]
        .into_iter()
        .enumerate()
        .filter_map(|(k, (c, m))| m.as_ref().map(|m| (k, c, m)))
    }

    /// The models present, each with its key in `[colours.fitted]`.
    pub fn named(&self) -> impl Iterator<Item = (&'static str, &ClassModel)> {
        const KEYS: [&str; 7] = [
            "green", "white", "blue", "yellow", "orange", "black", "other",
        ];
        self.each().map(|(k, _, m)| (KEYS[k], m))
    }

    /// Whether `class` has a model.
    #[must_use]
    pub fn has(&self, class: ColourClass) -> bool {
        self.each().any(|(_, c, _)| c == class)
    }

    /// Checks every model's values.
    pub fn validate(&self) -> Result<(), bounds::BoundError> {
        for (k, _, m) in self.each() {
            m.validate(NAMES[k])?;
        }
        Ok(())
    }

    /// The class of `rgb`: the cheapest class alone or blend of two (the
    /// class holding most of it; a goal's blend with the carpet or the floor
    /// that the thresholds give the goal: the goal), against `thresholds` (the thresholds'
    /// class): that class at `KEPT_COST` when it has no model, else no class
    /// (`Unknown`) when every model costs more than `MAX_COST`.
    #[must_use]
    pub fn classify(&self, rgb: [u8; 3], thresholds: ColourClass) -> ColourClass {
        self.explain(rgb, thresholds).class
    }

    /// The same, and when the cheapest explanation is a blend, which two
    /// classes it blends: a blend lies at the edge between its two surfaces,
    /// which the image can confirm ([`crate::ClassMap`]). The thresholds'
    /// class stands for the colour's hue class too ([`Self::explain_with_hue`]).
    #[must_use]
    pub fn explain(&self, rgb: [u8; 3], thresholds: ColourClass) -> Explanation {
        self.explain_with_hue(rgb, thresholds, thresholds)
    }

    /// The same, given also the class whose hue range holds the colour
    /// where it is chromatic (`hue`: [`crate::ColourThresholds::hue_class`]):
    /// a goal's blend with a white surface (its outer faces, a pole's top,
    /// a line) of the goal's hue and chromatic is the goal's.
    #[must_use]
    pub fn explain_with_hue(
        &self,
        rgb: [u8; 3],
        thresholds: ColourClass,
        hue: ColourClass,
    ) -> Explanation {
        let c = rgb.map(f64::from);
        let mut best = if thresholds == ColourClass::Unknown || self.has(thresholds) {
            (MAX_COST, ColourClass::Unknown, None)
        } else {
            (KEPT_COST, thresholds, None)
        };
        let mut cheapest_blend = (f64::INFINITY, ColourClass::Unknown, None);
        let mut grey_blend = (f64::INFINITY, ColourClass::Unknown, None);
        let mut models = [None; 7];
        for (k, class, m) in self.each() {
            models[k] = Some((class, m));
        }
        for (i, (class, m)) in models
            .iter()
            .enumerate()
            .filter_map(|(i, m)| Some((i, (*m)?)))
        {
            let cost = m.cost(c);
            if cost < best.0 {
                best = (cost, class, None);
            }
            for (j, (other, n)) in models
                .iter()
                .enumerate()
                .skip(i + 1)
                .filter_map(|(j, m)| Some((j, (*m)?)))
            {
                let through_grey = THROUGH_GREY.contains(&(i, j));
                if !BLENDS[i][j] && !through_grey {
                    continue;
                }
                if let Some((cost, share)) = blend_cost(m, n, c) {
                    let of = [class, other];
                    let blend = (cost, of[usize::from(share < 0.5)], Some(of));
                    if through_grey {
                        if cost < grey_blend.0 {
                            grey_blend = blend;
                        }
                        continue;
                    }
                    if cost < cheapest_blend.0 {
                        cheapest_blend = blend;
                    }
                    if cost < best.0 {
                        best = blend;
                    }
                }
            }
        }
        // A goal's edge on the carpet (its foot, its rim at the mirror's
        // edge) or on the floor beyond the field (its top and sides seen
        // from afar) that the thresholds give the goal is the goal's: a blend
        // near half and half is the goal at its centre about half the time;
        // the goal, small beside the carpet, loses a larger share of itself
        // by the call than the carpet gains, and the floor is no class. The
        // thresholds' hue boundary between the two sets how far: no constant
        // of ours. Not its edges at robots, lines or its white faces: tried
        // on the tuning seeds, the robots' blends cost the own goal's
        // precision many times what they gave its recall (docs/vision.md).
        if matches!(thresholds, ColourClass::Blue | ColourClass::Yellow)
            && best.2.is_some_and(|of| {
                of.contains(&thresholds)
                    && (of.contains(&ColourClass::Green) || of.contains(&ColourClass::Unknown))
            })
        {
            best.1 = thresholds;
        }
        // Likewise its edge on a white surface, its outer faces above all
        // (the goal's sides seen edge-on at the rim are a pixel wide): where
        // the colour is chromatic and of the goal's hue. White's saturation
        // ceiling is where a blend with white turns from white to a colour;
        // the goal's own saturation floor, set for tinted greys, would keep
        // most of its edge out. No constant of ours.
        if matches!(hue, ColourClass::Blue | ColourClass::Yellow)
            && best
                .2
                .is_some_and(|of| of.contains(&hue) && of.contains(&ColourClass::White))
        {
            best.1 = hue;
        }
        // The floor beyond the field (alone, or a blend it holds most of),
        // or a class alone where the ball's blend gives another, by a margin
        // smaller than a blend's prior: beside both its surfaces a blend
        // needs none. The ball is small and round, its rim much of it, and
        // its rim on the carpet passes through the far goal's hues; other
        // blends keep their prior (for every pair, the lines', goals' and
        // carpet's recall fell: docs/vision.md). Where the floor's other
        // blends give no class either, the alternative is a blend through
        // grey (`THROUGH_GREY`): the ball's rim over the own goal.
        let alone = best.2.is_none() && best.0 < MAX_COST;
        let floor = best.0 < MAX_COST && best.1 == ColourClass::Unknown;
        let ball_rim = alone
            && cheapest_blend.1 != best.1
            && cheapest_blend
                .2
                .is_some_and(|of| of.contains(&ColourClass::Orange));
        let alternative = if floor && cheapest_blend.1 == ColourClass::Unknown {
            grey_blend
        } else {
            cheapest_blend
        };
        let edge = alternative
            .2
            .filter(|_| (floor || ball_rim) && alternative.0 <= best.0 + BLEND_COST)
            .map(|of| (alternative.1, of));
        Explanation {
            class: best.1,
            blend: best.2,
            edge,
        }
    }
}

/// The cheapest explanation of a colour under the fitted models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Explanation {
    /// Its class (of a blend: the class holding most of it; of a goal's
    /// blend with the carpet or the floor beyond the field that the
    /// thresholds give the goal: the goal).
    pub class: ColourClass,
    /// When it is a blend of two surfaces: their classes (`Unknown` for
    /// the floor beyond the carpet).
    pub blend: Option<[ColourClass; 2]>,
    /// When it is the floor beyond the field (`other`, alone or a blend it
    /// holds most of), or a class alone where a blend with the ball gives
    /// another class, and that blend costs at most `BLEND_COST` more: the
    /// blend's class and its two classes. Under a dim light the carpet's
    /// blend with a line has the grey floor's colour, the ball's rim over a
    /// dark blue goal too, and the ball's rim on a yellowish carpet the far
    /// goal's; beside both its surfaces the blend needs no prior
    /// ([`crate::ClassMap`] checks).
    pub edge: Option<(ColourClass, [ColourClass; 2])>,
}

/// The models fitted at venue seed 2413 (a dark blue goal), rounded: a
/// test fixture.
#[cfg(test)]
pub(crate) fn venue_2413() -> ColourModels {
    let m = |rgb, spread, brightness| {
        Some(ClassModel {
            rgb,
            spread,
            brightness,
        })
    };
    ColourModels {
        green: m([45.0, 88.0, 21.0], 0.023, [0.935, 1.134]),
        white: m([200.0, 203.0, 202.0], 0.015, [0.944, 1.053]),
        blue: m([33.0, 62.0, 121.0], 0.019, [0.628, 1.090]),
        orange: m([225.0, 95.0, 0.0], 0.016, [0.629, 1.037]),
        black: m([17.0, 17.0, 17.0], 0.075, [0.804, 1.196]),
        other: m([92.0, 93.0, 94.0], 0.020, [0.957, 1.054]),
        ..ColourModels::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(rgb: [f64; 3]) -> ClassModel {
        ClassModel {
            rgb,
            spread: 0.03,
            brightness: [0.8, 1.2],
        }
    }

    #[test]
    fn a_blend_goes_to_the_class_holding_most_of_it() {
        let carpet = [53.0, 103.0, 26.0];
        let ball = [255.0, 110.0, 0.0];
        let models = ColourModels {
            green: Some(model(carpet)),
            orange: Some(model(ball)),
            ..ColourModels::default()
        };
        let mix = |share: f64| {
            [0, 1, 2].map(|k| (share * ball[k] + (1.0 - share) * carpet[k]).round() as u8)
        };
        let yellow = ColourClass::Yellow;
        assert_eq!(models.classify(mix(0.0), yellow), ColourClass::Green);
        assert_eq!(models.classify(mix(0.3), yellow), ColourClass::Green);
        assert_eq!(models.classify(mix(0.7), yellow), ColourClass::Orange);
        assert_eq!(models.classify(mix(1.0), yellow), ColourClass::Orange);
        // Far from both and from their blends: no class.
        assert_eq!(
            models.classify([30, 60, 200], ColourClass::Unknown),
            ColourClass::Unknown
        );
        // What the thresholds give a class without a model stays that class.
        assert_eq!(
            models.classify([30, 60, 200], ColourClass::Blue),
            ColourClass::Blue
        );
        // Too dark for the carpet's range.
        assert_eq!(
            models.classify([13, 26, 6], ColourClass::Green),
            ColourClass::Unknown
        );
    }

    #[test]
    fn a_goals_blend_with_the_carpet_or_floor_is_the_goal_where_the_thresholds_say_so() {
        let (carpet, goal, line) = (
            [53.0, 103.0, 26.0],
            [230.0, 200.0, 20.0],
            [230.0, 230.0, 230.0],
        );
        let models = ColourModels {
            green: Some(model(carpet)),
            yellow: Some(model(goal)),
            white: Some(model(line)),
            ..ColourModels::default()
        };
        let thresholds = crate::colour::ColourThresholds::default();
        let mix = |share: f64, other: [f64; 3]| {
            [0, 1, 2].map(|k| (share * goal[k] + (1.0 - share) * other[k]).round() as u8)
        };
        let class_by = |models: &ColourModels, rgb| {
            models.classify(rgb, thresholds.classify_hsv(crate::colour::hsv(rgb)))
        };
        let class = |rgb| class_by(&models, rgb);
        // Four tenths goal: a blend mostly of the carpet, which the
        // thresholds give the goal (hue 69°), and the goal's; a fifth goal
        // is past the thresholds' yellow (hue 80°), the carpet's.
        let foot = mix(0.4, carpet);
        assert_eq!(
            models.explain(foot, ColourClass::Green).blend,
            Some([ColourClass::Green, ColourClass::Yellow])
        );
        assert_eq!(class(foot), ColourClass::Yellow);
        assert_eq!(class(mix(0.2, carpet)), ColourClass::Green);
        assert_eq!(class(mix(0.7, carpet)), ColourClass::Yellow);
        // Its blend with the floor beyond the field likewise: four tenths
        // goal, the thresholds' yellow.
        let with_floor = ColourModels {
            other: Some(model([110.0, 110.0, 110.0])),
            ..models
        };
        let top = mix(0.4, [110.0, 110.0, 110.0]);
        assert_eq!(
            with_floor.explain(top, ColourClass::Unknown).blend,
            Some([ColourClass::Yellow, ColourClass::Unknown])
        );
        assert_eq!(class_by(&with_floor, top), ColourClass::Yellow);
        // Its blend with a line, which the line holds most of: the goal's
        // where it is chromatic, the line's where it is not (a sixth goal,
        // saturation 0.14).
        let edge = mix(0.47, line);
        assert_eq!(
            models.explain(edge, ColourClass::Unknown).blend,
            Some([ColourClass::White, ColourClass::Yellow])
        );
        assert_eq!(
            models.explain(edge, ColourClass::Unknown).class,
            ColourClass::White
        );
        assert_eq!(class(edge), ColourClass::Yellow);
        let faint = mix(0.15, line);
        assert_eq!(class(faint), ColourClass::White);
    }

    #[test]
    fn a_goals_edge_on_its_white_face_is_the_goal_where_it_is_chromatic() {
        use crate::colour::{ColourThresholds, HueRange};
        // Venue seed 2433 (5 spots, with the servo) as fitted there,
        // rounded: its goal's side seen edge-on at the rim, a pixel wide
        // beside its white outer face (frame 32 of that venue's set), is
        // the goal's blend with the face that the face holds most of, and
        // below the goal's own saturation floor (0.39 against 0.49).
        let m = |rgb, spread, brightness| {
            Some(ClassModel {
                rgb,
                spread,
                brightness,
            })
        };
        let thresholds = ColourThresholds {
            blue: HueRange {
                min_saturation: Some(0.486),
                ..HueRange::new(176.6, 248.1)
            },
            white_min_value: 0.471,
            fitted: Some(ColourModels {
                white: m([168.0, 167.0, 183.0], 0.029, [0.839, 1.203]),
                blue: m([33.0, 91.0, 151.0], 0.027, [0.459, 1.044]),
                other: m([73.0, 73.0, 80.0], 0.031, [0.889, 1.309]),
                ..ColourModels::default()
            }),
            ..ColourThresholds::default()
        };
        let side = [82, 111, 135];
        let hsv = crate::colour::hsv(side);
        assert_eq!(thresholds.classify_hsv(hsv), ColourClass::Unknown);
        assert_eq!(thresholds.hue_class(hsv), ColourClass::Blue);
        let e = thresholds.explain(side);
        assert_eq!(e.blend, Some([ColourClass::White, ColourClass::Blue]));
        assert_eq!(e.class, ColourClass::Blue);
        // Without the hue's class (the thresholds' alone) it is the face's.
        let models = thresholds.fitted.unwrap_or_default();
        assert_eq!(
            models.classify(side, ColourClass::Unknown),
            ColourClass::White
        );
        // The face itself, and a blend too faint to be chromatic, are white.
        assert_eq!(thresholds.classify([168, 167, 183]), ColourClass::White);
        assert_eq!(thresholds.classify([140, 148, 170]), ColourClass::White);
    }

    #[test]
    fn the_balls_rim_over_the_blue_goal_is_an_edge_to_confirm_never_a_class_by_colour() {
        let models = super::venue_2413();
        // The ball's rim over the goal at that venue (frame 33 of its set,
        // the goal's pixels (33, 73, 122), the ball's (224, 106, 0)): about a
        // fifth ball, greyish; by colour the goal's blend with the floor,
        // which the floor holds most of, and no hue threshold calls it blue.
        let rim = [67, 79, 100];
        let thresholds = crate::colour::ColourThresholds::default();
        assert_ne!(
            thresholds.classify_hsv(crate::colour::hsv(rim)),
            ColourClass::Blue
        );
        let e = models.explain(rim, ColourClass::Unknown);
        assert_eq!(
            (e.class, e.blend),
            (
                ColourClass::Unknown,
                Some([ColourClass::Blue, ColourClass::Unknown])
            )
        );
        // Beside the ball and the goal both, the goal's.
        assert_eq!(
            e.edge,
            Some((ColourClass::Blue, [ColourClass::Blue, ColourClass::Orange]))
        );
        // The ball with the goal is no blend by colour alone, half of each
        // included.
        let half = [129, 84, 61];
        assert_ne!(
            models.explain(half, ColourClass::Unknown).blend,
            Some([ColourClass::Blue, ColourClass::Orange])
        );
    }

    #[test]
    fn brightness_decides_between_classes_of_one_colour() {
        let models = ColourModels {
            white: Some(model([230.0, 230.0, 230.0])),
            other: Some(model([110.0, 110.0, 110.0])),
            ..ColourModels::default()
        };
        let white = ColourClass::White;
        assert_eq!(models.classify([220, 222, 219], white), ColourClass::White);
        assert_eq!(
            models.classify([120, 118, 121], white),
            ColourClass::Unknown
        );
        assert!(models.has(ColourClass::White) && !models.has(ColourClass::Green));
    }

    #[test]
    fn rejects_bad_models_by_name() {
        let bad = |m: ClassModel| {
            ColourModels {
                yellow: Some(m),
                ..ColourModels::default()
            }
            .validate()
            .unwrap_err()
            .name
        };
        let good = model([230.0, 200.0, 20.0]);
        assert_eq!(
            bad(ClassModel {
                rgb: [0.0, 0.0, 0.2],
                ..good
            }),
            "colours.fitted.yellow.rgb"
        );
        assert_eq!(
            bad(ClassModel {
                rgb: [300.0, 0.0, 0.0],
                ..good
            }),
            "colours.fitted.yellow.rgb"
        );
        assert_eq!(
            bad(ClassModel {
                spread: f64::NAN,
                ..good
            }),
            "colours.fitted.yellow.spread"
        );
        assert_eq!(
            bad(ClassModel {
                brightness: [1.2, 0.8],
                ..good
            }),
            "colours.fitted.yellow.brightness"
        );
        assert_eq!(
            bad(ClassModel {
                brightness: [0.0, 0.8],
                ..good
            }),
            "colours.fitted.yellow.brightness"
        );
    }
}
