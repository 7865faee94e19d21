//! The colour classes from the pixels whose class the fitted model predicts.
//!
//! Through the fitted calibration at the refined poses the model says what
//! each pixel shows. Only pixels well inside their surface are sampled (3 px
//! from any other surface, 1.5 px for the thin lines; carpet only inside the
//! field's border lines, where the model knows it is carpet), so edges, blur
//! and a small geometry error stay out. Within each class, pixels far from the
//! class's median colour are dropped as occluders (a robot, a person, the ball
//! on a line). The ball is where it was placed, give or take 5 cm: its pixels
//! are the saturated ones near the predicted ball that are not carpet.
//!
//! The thresholds then follow from robust percentiles, with room for what
//! three to five frames do not show (other tints of the light, dimmer noisy
//! pixels):
//! - each hue range spans its class's 0.5–99.5 % of hues and grows 30° past
//!   it, or halfway to a fitted neighbour, or up to a kept neighbour's
//!   starting range (and at least 8° into it), when nearer;
//! - white's saturation ceiling sits 0.04 above its samples', the chromatic
//!   classes' floor a quarter of the way from it to their lowest, raised to
//!   0.08 above the saturation of the grey things far beyond the field (a
//!   tinted light colours grey) up to halfway;
//! - white starts at 0.65 of its darkest values (vignetting dims the rim),
//!   raised to halfway between white and the grey things the frames show far
//!   beyond the field, where that is below 0.8 of white;
//! - black ends halfway (geometrically) between the pole bases' brightest
//!   values and the darkest of the other classes.
//!
//! A class not seen keeps its starting range, trimmed where a fitted one needs
//! the hues.

use field::{Field, Pose2, World};
use omnirender::Surface;
use omnivision::{Calibration, ColourClass, ColourThresholds, HueRange, hsv};

use crate::calibrate::Shot;
use crate::model::FieldView;

/// Pixels this far inside their surface are sampled.
const MARGIN_PX: f32 = 3.0;
/// Lines are thin: their pixels are sampled this far inside.
const LINE_MARGIN_PX: f32 = 1.5;
/// Hue ranges reach this far past their class's 0.5–99.5 % of hues (or
/// halfway to a fitted neighbour): three to five frames show a few tints of
/// the light and a few levels of noise only.
const HUE_REACH_DEG: f64 = 30.0;
/// A fitted class's hues reach at least this far past its data.
const HUE_MARGIN_DEG: f64 = 8.0;
/// Floor this far outside the border lines is no carpet anywhere: what shows
/// there must not be white (the venue's floor, walls, people).
const BEYOND_M: f64 = 2.0;
/// Fewest samples to fit a class.
const MIN_SAMPLES: usize = 50;
/// How far around the predicted ball its pixels are sought, pixels.
const BALL_SEARCH_PX: f32 = 6.0;

/// The classes fitted, in the order reported.
pub const CLASSES: [ColourClass; 6] = [
    ColourClass::Green,
    ColourClass::White,
    ColourClass::Blue,
    ColourClass::Yellow,
    ColourClass::Orange,
    ColourClass::Black,
];

/// One class's samples and how the fitted thresholds treat them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassFit {
    /// The class.
    pub class: ColourClass,
    /// Pixels sampled (after dropping occluders).
    pub samples: usize,
    /// Pixels dropped as not the class's colour.
    pub dropped: usize,
    /// Share of the samples the fitted thresholds give this class.
    pub recall: f64,
    /// Whether the class was fitted (else its starting range was kept).
    pub fitted: bool,
}

/// The fitted colour thresholds and what they rest on.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourFit {
    /// The thresholds.
    pub thresholds: ColourThresholds,
    /// Per class.
    pub classes: Vec<ClassFit>,
}

/// A sample: hue (degrees), saturation, value.
type Hsv = (f64, f64, f64);

fn class_of(surface: Surface) -> Option<ColourClass> {
    match surface {
        Surface::Carpet => Some(ColourClass::Green),
        Surface::Line | Surface::GoalOuter | Surface::PoleTop => Some(ColourClass::White),
        Surface::BlueGoal => Some(ColourClass::Blue),
        Surface::YellowGoal => Some(ColourClass::Yellow),
        Surface::Ball => Some(ColourClass::Orange),
        Surface::PoleBase => Some(ColourClass::Black),
        Surface::Robot
        | Surface::GreyFloor
        | Surface::OwnBody
        | Surface::OutsideMirror
        | Surface::Kicker => None,
    }
}

fn index(class: ColourClass) -> usize {
    CLASSES.iter().position(|c| *c == class).unwrap_or(0)
}

/// Signed difference a − b of two hues, degrees in (−180, 180].
fn hue_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((q * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1);
    sorted[i]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// The circular median of hues (the hue minimizing the summed absolute
/// difference, searched on the samples themselves, thinned).
fn hue_median(h: &[f64]) -> f64 {
    let step = (h.len() / 200).max(1);
    let candidates: Vec<f64> = h.iter().step_by(step).copied().collect();
    candidates
        .iter()
        .copied()
        .min_by(|a, b| {
            let cost = |c: f64| {
                h.iter()
                    .step_by(step)
                    .map(|x| hue_diff(*x, c).abs())
                    .sum::<f64>()
            };
            cost(*a).total_cmp(&cost(*b))
        })
        .unwrap_or(0.0)
}

/// Drops the samples far from the class's median colour; returns how many.
fn drop_occluders(class: ColourClass, samples: &mut Vec<Hsv>) -> usize {
    if samples.len() < MIN_SAMPLES {
        return 0;
    }
    let before = samples.len();
    let chromatic = !matches!(class, ColourClass::White | ColourClass::Black);
    let med = |f: fn(&Hsv) -> f64, s: &[Hsv]| quantile(&sorted(s.iter().map(f).collect()), 0.5);
    let (ms, mv) = (med(|x| x.1, samples), med(|x| x.2, samples));
    let mad = |f: &dyn Fn(&Hsv) -> f64, s: &[Hsv]| {
        quantile(&sorted(s.iter().map(|x| f(x).abs()).collect()), 0.5) * 1.4826
    };
    let sv = mad(&|x: &Hsv| x.1 - ms, samples).max(0.02);
    let vv = mad(&|x: &Hsv| (x.2 / mv.max(1e-3)).ln(), samples).max(0.05);
    let mh = if chromatic {
        hue_median(&samples.iter().map(|x| x.0).collect::<Vec<_>>())
    } else {
        0.0
    };
    let hv = if chromatic {
        mad(&|x: &Hsv| hue_diff(x.0, mh), samples).max(2.0)
    } else {
        0.0
    };
    // Vignetting and the light's fall-off spread a surface's brightness: only
    // a factor beyond 1.65 (and five spreads) marks another object.
    samples.retain(|x| {
        let s_ok = (x.1 - ms).abs() <= (5.0 * sv).max(0.15);
        let v_ok = (x.2 / mv.max(1e-3)).ln().abs() <= (5.0 * vv).max(0.5);
        let h_ok = !chromatic || hue_diff(x.0, mh).abs() <= (5.0 * hv).max(10.0);
        s_ok && v_ok && h_ok
    });
    before - samples.len()
}

/// The samples of every class over the shots, and of the floor far beyond the
/// field (no class).
fn collect(
    shots: &[Shot<'_>],
    calibration: &Calibration,
    poses: &[Pose2<World>],
    field: &Field,
) -> (Vec<Vec<Hsv>>, Vec<Hsv>) {
    let view = FieldView::new(calibration, *field);
    let (hx, hy) = (field.half_length_m(), field.half_width_m());
    let mut out = vec![Vec::new(); CLASSES.len()];
    let mut beyond = Vec::new();
    for (shot, pose) in shots.iter().zip(poses) {
        let Some(pred) = view.predict(*pose, shot.ball) else {
            continue;
        };
        let w = pred.width;
        for (i, surface) in pred.surfaces.iter().enumerate() {
            let (u, v) = (i as u32 % w, i as u32 / w);
            if !calibration.pixel_in_annulus(u, v) {
                continue;
            }
            let Some(rgb) = shot.frame.pixel(u, v) else {
                continue;
            };
            let d = pred.interior_px[i];
            if matches!(
                surface,
                Surface::Carpet | Surface::GreyFloor | Surface::Line
            ) && d > MARGIN_PX
                && view
                    .floor_point(*pose, u, v)
                    .is_some_and(|p| p.x.abs() > hx + BEYOND_M || p.y.abs() > hy + BEYOND_M)
            {
                beyond.push(hsv(rgb));
                continue;
            }
            let class = match surface {
                Surface::Ball => {
                    // Where the ball was placed, give or take: sought below.
                    continue;
                }
                Surface::Line if d > LINE_MARGIN_PX => ColourClass::White,
                Surface::Carpet if d > MARGIN_PX => {
                    let inside = view
                        .floor_point(*pose, u, v)
                        .is_some_and(|p| p.x.abs() < hx && p.y.abs() < hy);
                    if !inside {
                        continue;
                    }
                    ColourClass::Green
                }
                s if d > MARGIN_PX && *s != Surface::Line && *s != Surface::Carpet => {
                    match class_of(*s) {
                        Some(c) => c,
                        None => continue,
                    }
                }
                _ => continue,
            };
            out[index(class)].push(hsv(rgb));
        }
        if shot.ball.is_some() {
            let mut ball = std::mem::take(&mut out[index(ColourClass::Orange)]);
            ball_samples(shot, &pred, &out[index(ColourClass::Green)], &mut ball);
            out[index(ColourClass::Orange)] = ball;
        }
    }
    (out, beyond)
}

/// The ball's pixels: near where the model puts it, saturated, and not the
/// carpet's hue.
fn ball_samples(
    shot: &Shot<'_>,
    pred: &crate::model::Prediction,
    carpet: &[Hsv],
    out: &mut Vec<Hsv>,
) {
    let w = pred.width as i64;
    let balls: Vec<usize> = pred
        .surfaces
        .iter()
        .enumerate()
        .filter(|(_, s)| **s == Surface::Ball)
        .map(|(i, _)| i)
        .collect();
    if balls.is_empty() {
        return;
    }
    let carpet_hues = sorted(carpet.iter().map(|x| x.0).collect());
    let (lo, hi) = (quantile(&carpet_hues, 0.01), quantile(&carpet_hues, 0.99));
    let r = BALL_SEARCH_PX as i64;
    let (mut u0, mut u1, mut v0, mut v1) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
    for &i in &balls {
        let (u, v) = (i as i64 % w, i as i64 / w);
        u0 = u0.min(u - r);
        u1 = u1.max(u + r);
        v0 = v0.min(v - r);
        v1 = v1.max(v + r);
    }
    let (bw, bh) = ((u1 - u0 + 1).max(0) as usize, (v1 - v0 + 1).max(0) as usize);
    let mut candidate = vec![None; bw * bh];
    for (k, c) in candidate.iter_mut().enumerate() {
        let (u, v) = (u0 + (k % bw) as i64, v0 + (k / bw) as i64);
        if u < 0 || v < 0 {
            continue;
        }
        let Some(rgb) = shot.frame.pixel(u as u32, v as u32) else {
            continue;
        };
        let x = hsv(rgb);
        let carpet_hue = carpet_hues.is_empty() || (x.0 >= lo - 5.0 && x.0 <= hi + 5.0);
        if x.1 > 0.45 && x.2 > 0.15 && !carpet_hue {
            *c = Some(x);
        }
    }
    // The blob's core: candidates whose eight neighbours are candidates too
    // (its rim mixes with the carpet).
    for y in 1..bh.saturating_sub(1) {
        for x in 1..bw.saturating_sub(1) {
            let all = (0..9).all(|n| candidate[(y + n / 3 - 1) * bw + x + n % 3 - 1].is_some());
            if let (true, Some(c)) = (all, candidate[y * bw + x]) {
                out.push(c);
            }
        }
    }
}

/// A class's hue interval as (centre, low offset, high offset), degrees.
fn hue_span(samples: &[Hsv]) -> (f64, f64, f64) {
    let hues: Vec<f64> = samples.iter().map(|x| x.0).collect();
    let c = hue_median(&hues);
    let off = sorted(hues.iter().map(|h| hue_diff(*h, c)).collect());
    (c, quantile(&off, 0.005), quantile(&off, 0.995))
}

fn range(from: f64, to: f64) -> HueRange {
    HueRange {
        from_deg: from.rem_euclid(360.0),
        to_deg: to.rem_euclid(360.0),
    }
}

/// The hue range `t` gives a chromatic class.
const fn range_of(t: &ColourThresholds, c: ColourClass) -> HueRange {
    match c {
        ColourClass::Green => t.green,
        ColourClass::Blue => t.blue,
        ColourClass::Yellow => t.yellow,
        _ => t.orange,
    }
}

/// A class's hues, degrees (`hi` may pass 360, `lo` go below 0).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Span {
    class: ColourClass,
    lo: f64,
    hi: f64,
    fitted: bool,
}

/// How far `b` starts after `a` ends, degrees in (−180, 180] (negative:
/// they overlap).
fn gap(a: &Span, b: &Span) -> f64 {
    hue_diff(b.lo, a.hi)
}

/// The hue ranges: each fitted class grows `HUE_REACH_DEG` past its data, or
/// halfway to a fitted neighbour when that is nearer (two fitted ones that
/// overlap meet halfway), or up to a kept neighbour's range (the start's
/// guess) and at least `HUE_MARGIN_DEG` past its data into it; then every kept
/// range gives way to the fitted ones.
fn hue_ranges(spans: &[Span]) -> Vec<Span> {
    let mut order: Vec<Span> = spans.to_vec();
    order.sort_by(|a, b| a.lo.rem_euclid(360.0).total_cmp(&b.lo.rem_euclid(360.0)));
    let n = order.len();
    let reach = |mine: &Span, theirs: &Span, g: f64| -> f64 {
        match (theirs.fitted, g < 0.0) {
            (true, true) => g / 2.0,
            (true, false) => HUE_REACH_DEG.min(g / 2.0),
            // A kept range is the start's guess, as good as any where the
            // data say nothing: a fitted class grows up to it, and
            // `HUE_MARGIN_DEG` into it where its data come nearer.
            (false, _) => HUE_REACH_DEG.min(g.max(HUE_MARGIN_DEG)),
        }
        .min(if mine.fitted { f64::INFINITY } else { 0.0 })
    };
    let mut out: Vec<Span> = (0..n)
        .map(|k| {
            let me = order[k];
            if !me.fitted {
                return me;
            }
            let (prev, next) = (order[(k + n - 1) % n], order[(k + 1) % n]);
            Span {
                lo: me.lo - reach(&me, &prev, gap(&prev, &me)),
                hi: me.hi + reach(&me, &next, gap(&me, &next)),
                ..me
            }
        })
        .collect();
    // Kept ranges give way.
    for k in 0..n {
        if out[k].fitted {
            continue;
        }
        for j in 0..n {
            if !out[j].fitted {
                continue;
            }
            let (f, mut me) = (out[j], out[k]);
            let into_start = gap(&f, &me); // < 0: the fitted range covers my start
            if into_start < 0.0 && hue_diff(f.lo, me.lo) < 0.0 {
                me.lo -= into_start;
            }
            let into_end = gap(&me, &f); // < 0: it covers my end
            if into_end < 0.0 && hue_diff(f.hi, me.hi) > 0.0 {
                me.hi += into_end;
            }
            out[k] = me;
        }
    }
    for s in &mut out {
        if s.hi - s.lo < 1.0 {
            let mid = 0.5 * (s.lo + s.hi);
            (s.lo, s.hi) = (mid - 0.5, mid + 0.5);
        }
    }
    out
}

/// Fits the thresholds from the shots through the fitted `calibration` at the
/// refined `poses`; `start` supplies what cannot be fitted.
#[must_use]
pub fn fit_colours(
    shots: &[Shot<'_>],
    calibration: &Calibration,
    poses: &[Pose2<World>],
    field: &Field,
    start: ColourThresholds,
) -> ColourFit {
    let (mut samples, beyond) = collect(shots, calibration, poses, field);
    let mut dropped = [0usize; 6];
    for (k, class) in CLASSES.iter().enumerate() {
        dropped[k] = drop_occluders(*class, &mut samples[k]);
    }
    let enough = |c: ColourClass| samples[index(c)].len() >= MIN_SAMPLES;
    let mut t = start;
    // Hues: the fitted classes' data intervals grow into the hues beside them,
    // then the kept classes give way to them.
    let chromatic = [
        ColourClass::Green,
        ColourClass::Blue,
        ColourClass::Yellow,
        ColourClass::Orange,
    ];
    let spans: Vec<Span> = chromatic
        .iter()
        .map(|&c| {
            if enough(c) {
                let (m, lo, hi) = hue_span(&samples[index(c)]);
                Span {
                    class: c,
                    lo: m + lo,
                    hi: m + hi,
                    fitted: true,
                }
            } else {
                let r = range_of(&start, c);
                let to = if r.to_deg < r.from_deg {
                    r.to_deg + 360.0
                } else {
                    r.to_deg
                };
                Span {
                    class: c,
                    lo: r.from_deg,
                    hi: to,
                    fitted: false,
                }
            }
        })
        .collect();
    for span in hue_ranges(&spans) {
        let r = range(span.lo, span.hi);
        match span.class {
            ColourClass::Green => t.green = r,
            ColourClass::Blue => t.blue = r,
            ColourClass::Yellow => t.yellow = r,
            _ => t.orange = r,
        }
    }
    // Saturation: white below, the chromatic classes above.
    let sat = |c: ColourClass, q: f64| {
        quantile(&sorted(samples[index(c)].iter().map(|x| x.1).collect()), q)
    };
    let chroma_low = chromatic
        .iter()
        .filter(|c| enough(**c))
        .map(|c| sat(*c, 0.005))
        .fold(f64::INFINITY, f64::min);
    if enough(ColourClass::White) {
        let white_high = sat(ColourClass::White, 0.995);
        let mut achromatic = (white_high + 0.04).clamp(0.08, 0.5);
        // The chromatic classes start a quarter of the way from white's
        // ceiling to their lowest saturation: a tint or dim noisy pixels in
        // other frames spread the carpet's saturation further down than three
        // frames show, and an unknown carpet pixel breaks the line runs.
        let mut min_sat = if chroma_low.is_finite() {
            (achromatic + 0.25 * (chroma_low - achromatic)).clamp(0.1, 0.9)
        } else {
            start.min_saturation
        };
        // The floor far beyond the field is no class: the chromatic classes
        // start 0.08 above its grey's saturation (a tinted light colours grey,
        // and three frames show three tints only) where they can, up to
        // halfway from white's ceiling to their lowest.
        if chroma_low.is_finite() && beyond.len() >= MIN_SAMPLES {
            let grey_sat = quantile(&sorted(beyond.iter().map(|x| x.1).collect()), 0.995);
            let ceiling = achromatic + 0.5 * (chroma_low - achromatic);
            min_sat = min_sat.max((grey_sat + 0.08).min(ceiling));
        }
        if achromatic > min_sat {
            let mid = 0.5 * (white_high + chroma_low.min(1.0));
            achromatic = mid;
            min_sat = mid;
        }
        t.achromatic_max_saturation = achromatic;
        t.min_saturation = min_sat;
        let white_low = quantile(
            &sorted(
                samples[index(ColourClass::White)]
                    .iter()
                    .map(|x| x.2)
                    .collect(),
            ),
            0.005,
        );
        // The samples come mostly from lines near the robot; farther out
        // vignetting and the light's fall-off dim white by up to a third. But
        // white must stay above the grey things beyond the field where it
        // can: halfway between their 99.5th percentile of brightness and
        // white's darkest, when that is below 0.8 of white.
        let grey: Vec<f64> = beyond
            .iter()
            .filter(|x| x.1 <= achromatic)
            .map(|x| x.2)
            .collect();
        let grey_high = if grey.len() >= MIN_SAMPLES {
            quantile(&sorted(grey), 0.995)
        } else {
            0.0
        };
        let between = 0.5 * (grey_high + white_low);
        t.white_min_value = (0.65 * white_low)
            .max(between.min(0.8 * white_low))
            .clamp(0.05, 0.95);
    } else if chroma_low.is_finite() {
        let a = t.achromatic_max_saturation;
        t.min_saturation = (a + 0.25 * (chroma_low - a)).clamp(a, 0.9);
    }
    // Black: below the darkest of the other classes.
    let dark = CLASSES
        .iter()
        .filter(|c| **c != ColourClass::Black && enough(**c))
        .map(|c| {
            quantile(
                &sorted(samples[index(*c)].iter().map(|x| x.2).collect()),
                0.005,
            )
        })
        .fold(f64::INFINITY, f64::min);
    if dark.is_finite() {
        let black = if enough(ColourClass::Black) {
            let b = quantile(
                &sorted(
                    samples[index(ColourClass::Black)]
                        .iter()
                        .map(|x| x.2)
                        .collect(),
                ),
                0.995,
            );
            if b < dark {
                (b * dark).sqrt()
            } else {
                0.5 * dark
            }
        } else {
            start.black_max_value.min(0.6 * dark)
        };
        t.black_max_value = black.clamp(0.02, 0.5);
    }
    let thresholds = if t.validate().is_ok() { t } else { start };
    let classes = CLASSES
        .iter()
        .enumerate()
        .map(|(k, &class)| {
            let s = &samples[k];
            let hits = s
                .iter()
                .filter(|x| thresholds.classify_hsv(**x) == class)
                .count();
            ClassFit {
                class,
                samples: s.len(),
                dropped: dropped[k],
                recall: if s.is_empty() {
                    f64::NAN
                } else {
                    hits as f64 / s.len() as f64
                },
                fitted: enough(class),
            }
        })
        .collect();
    ColourFit {
        thresholds,
        classes,
    }
}
