//! The colour classes from the pixels whose class the fitted model predicts.
//!
//! Through the fitted calibration at the refined poses the model says what
//! each pixel shows. Only pixels well inside their surface are sampled (3 px
//! from any other surface, 1.5 px for the thin lines; carpet only inside the
//! field's border lines, where the model knows it is carpet), so edges, blur
//! and a small geometry error stay out. Within each class, pixels far from the
//! class's median colour are dropped as occluders (a robot, a person, the ball
//! on a line). The ball is where it was placed, give or take 5 cm: its pixels
//! are the saturated ones near the predicted ball that are not carpet, 2 px
//! inside their blob (its rim mixes with the carpet into yellow hues).
//!
//! The thresholds then follow from robust percentiles, with room for what
//! three to five frames do not show (other tints of the light, dimmer noisy
//! pixels, vignetting):
//! - each hue range spans its class's 0.5–99.5 % of hues and grows 30° past
//!   it; two fitted neighbours without that much room share the gap where
//!   each is as many of its own hue spreads from its data (a dim carpet's hues
//!   scatter far wider than a goal's); a fitted class grows up to a kept
//!   neighbour's starting range, at least 8° and its 0.05–99.95 % into it;
//! - white's saturation ceiling sits 0.04 above its samples' and no lower
//!   than the start's (clipped lines show no saturation at all), giving way
//!   down to halfway to the chromatic classes' lowest;
//! - each chromatic class has its own saturation floor: halfway from white's
//!   ceiling to its lowest (a quarter of the way for the carpet, the
//!   background that mixes with everything and dims with the light), raised
//!   to 0.08 above the saturation of the grey things far beyond the field (a
//!   tinted light colours grey) up to halfway;
//! - a goal or the ball clearly brighter than the carpet gets a value floor
//!   between them (the carpet's dim pixels scatter in hue);
//! - white starts at 0.65 of its darkest values (vignetting dims the rim),
//!   raised to a tenth and two noise deviations above the grey things the
//!   frames show far beyond the field, where that is below 0.8 of white;
//! - black ends halfway (geometrically) between the pole bases' brightest
//!   values and the darkest of the other classes.
//!
//! A class not seen keeps its starting range and floor, trimmed where a
//! fitted one needs the hues.

use field::{Field, Pose2, World};
use omnirender::Surface;
use omnivision::{
    Calibration, ClassModel, ColourClass, ColourModels, ColourThresholds, HueRange, hsv,
};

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
/// How far from white's saturation ceiling towards its lowest saturation a
/// fitted object's (goal's, ball's) floor lies: halfway, the widest margin on
/// both sides, because a false goal or ball pixel misleads the goal contour
/// and the ball blob.
const FLOOR_SHARE: f64 = 0.5;
/// The same for the carpet: a quarter of the way, because the background
/// mixes with every other surface at its edges and dims with the light, and
/// a false carpet pixel (a tinted grey beyond the field) misleads nothing.
const CARPET_FLOOR_SHARE: f64 = 0.25;
/// Two standard deviations of a noisy frame's noise (4 grey levels), in value.
const NOISE_ROOM: f64 = 0.03;
/// The carpet's brightest in other frames, relative to the frames'.
const CARPET_VALUE_ROOM: f64 = 1.2;
/// An object's darkest in other frames, relative to the frames'.
const OBJECT_VALUE_ROOM: f64 = 0.65;
/// Ball pixels are sampled this far inside the blob of ball-like pixels.
const BALL_CORE_PX: usize = 2;
/// How far around the predicted ball its pixels are sought, pixels.
const BALL_SEARCH_PX: f32 = 6.0;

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
    ColourClass::KNOWN
        .iter()
        .position(|c| *c == class)
        .unwrap_or(0)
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
fn drop_occluders(class: ColourClass, colours: &mut Vec<[u8; 3]>) -> usize {
    if colours.len() < MIN_SAMPLES {
        return 0;
    }
    let samples: Vec<Hsv> = colours.iter().map(|c| hsv(*c)).collect();
    let samples = &samples[..];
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
    let mut keep = samples.iter().map(|x| {
        let s_ok = (x.1 - ms).abs() <= (5.0 * sv).max(0.15);
        let v_ok = (x.2 / mv.max(1e-3)).ln().abs() <= (5.0 * vv).max(0.5);
        let h_ok = !chromatic || hue_diff(x.0, mh).abs() <= (5.0 * hv).max(10.0);
        s_ok && v_ok && h_ok
    });
    colours.retain(|_| keep.next().unwrap_or(false));
    before - colours.len()
}

/// The samples of every class over the shots, and of the floor far beyond the
/// field (no class).
fn collect(
    shots: &[Shot<'_>],
    calibration: &Calibration,
    poses: &[Pose2<World>],
    field: &Field,
) -> (Vec<Vec<[u8; 3]>>, Vec<[u8; 3]>) {
    let view = FieldView::new(calibration, *field);
    let (hx, hy) = (field.half_length_m(), field.half_width_m());
    let mut out = vec![Vec::new(); ColourClass::KNOWN.len()];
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
                beyond.push(rgb);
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
            out[index(class)].push(rgb);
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
    carpet: &[[u8; 3]],
    out: &mut Vec<[u8; 3]>,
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
    let carpet_hues = sorted(carpet.iter().map(|x| hsv(*x).0).collect());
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
            *c = Some(rgb);
        }
    }
    // The blob's core: candidates with only candidates within `BALL_CORE_PX`
    // (its rim mixes with the carpet and the lines through a blur of up to a
    // pixel, and a mixed orange-green pixel has a yellow hue).
    let r = BALL_CORE_PX;
    for y in r..bh.saturating_sub(r) {
        for x in r..bw.saturating_sub(r) {
            let all = (y - r..=y + r)
                .all(|yy| (x - r..=x + r).all(|xx| candidate[yy * bw + xx].is_some()));
            if let (true, Some(c)) = (all, candidate[y * bw + x]) {
                out.push(c);
            }
        }
    }
}

/// A class's colour model from its samples: the per-channel median colour,
/// the spread across its ray (the 95th percentile of the samples' relative
/// distances from it, as a per-axis standard deviation: a distance in a plane
/// is Rayleigh-distributed, its 95th percentile 2.45 σ) and the 0.5–99.5 %
/// range of their brightness along it, its low end times `dim_room` (the
/// goals and the ball: `OBJECT_VALUE_ROOM`, the room the thresholds' value
/// floors leave them, since the frames show a far goal at one or two
/// brightnesses and the game's frames at the rim's vignetting too); none
/// from fewer than `MIN_SAMPLES`.
fn model(samples: &[[u8; 3]], dim_room: f64) -> Option<ClassModel> {
    if samples.len() < MIN_SAMPLES {
        return None;
    }
    let channel = |k: usize| {
        quantile(
            &sorted(samples.iter().map(|c| f64::from(c[k])).collect()),
            0.5,
        )
    };
    let rgb = [channel(0), channel(1), channel(2)];
    let aa: f64 = rgb.iter().map(|x| x * x).sum();
    if aa < 1.0 {
        return None;
    }
    let (mut gains, mut offs) = (Vec::new(), Vec::new());
    for c in samples {
        let c = c.map(f64::from);
        let g = (c[0] * rgb[0] + c[1] * rgb[1] + c[2] * rgb[2]) / aa;
        if g <= 0.0 {
            continue;
        }
        let r2: f64 = (0..3).map(|k| (c[k] - g * rgb[k]).powi(2)).sum();
        gains.push(g);
        offs.push(r2.sqrt() / (g * aa.sqrt()));
    }
    let (gains, offs) = (sorted(gains), sorted(offs));
    Some(ClassModel {
        rgb,
        spread: (quantile(&offs, 0.95) / 2.45).clamp(1e-3, 1.0),
        brightness: [
            (dim_room * quantile(&gains, 0.005)).clamp(1e-3, 10.0),
            quantile(&gains, 0.995).clamp(1e-3, 10.0),
        ],
    })
}

/// A class's hues as (centre, low and high offsets of its 0.5–99.5 %, and
/// of its 0.05–99.95 %, and the spread: the 16–84 % half-width), degrees.
fn hue_span(samples: &[Hsv]) -> (f64, [f64; 2], [f64; 2], f64) {
    let hues: Vec<f64> = samples.iter().map(|x| x.0).collect();
    let c = hue_median(&hues);
    let off = sorted(hues.iter().map(|h| hue_diff(*h, c)).collect());
    let q = |p: f64| quantile(&off, p);
    let spread = (0.5 * (q(0.84) - q(0.16))).max(0.5);
    (c, [q(0.005), q(0.995)], [q(0.0005), q(0.9995)], spread)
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

/// The hue range (and floor) of a chromatic class in `t`.
fn class_range(t: &mut ColourThresholds, c: ColourClass) -> &mut HueRange {
    match c {
        ColourClass::Green => &mut t.green,
        ColourClass::Blue => &mut t.blue,
        ColourClass::Yellow => &mut t.yellow,
        _ => &mut t.orange,
    }
}

/// A fitted chromatic class's saturation floor: `FLOOR_SHARE` (the carpet's
/// `CARPET_FLOOR_SHARE`) of the way from
/// white's ceiling `achromatic` to the class's lowest saturation `low` (a
/// tint or dim noisy pixels in other frames spread a class's saturation
/// further down than three frames show), raised to 0.08 above the grey
/// things far beyond the field (`grey`: a tinted light colours grey, and
/// three frames show three tints only) up to halfway. Each class has its own:
/// a saturated ball or goal needs no floor as low as a dim carpet's, and a
/// floor that low lets tinted grey in.
fn class_floor(class: ColourClass, achromatic: f64, low: f64, grey: Option<f64>) -> f64 {
    let share = if class == ColourClass::Green {
        CARPET_FLOOR_SHARE
    } else {
        FLOOR_SHARE
    };
    let floor = achromatic + share * (low - achromatic);
    let floor = grey.map_or(floor, |g| {
        floor.max((g + 0.08).min(achromatic + 0.5 * (low - achromatic)))
    });
    floor.clamp(achromatic.max(0.1), 0.9)
}

/// A class's hues, degrees (`hi` may pass 360, `lo` go below 0).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Span {
    class: ColourClass,
    lo: f64,
    hi: f64,
    /// How far below `lo` and above `hi` the class's 0.05 and 99.95 % lie
    /// (0 for a kept range).
    tails: [f64; 2],
    /// The hues' spread, degrees (1 for a kept range).
    spread: f64,
    fitted: bool,
}

/// How far `b` starts after `a` ends, degrees in (−180, 180] (negative:
/// they overlap).
fn gap(a: &Span, b: &Span) -> f64 {
    hue_diff(b.lo, a.hi)
}

/// The hue ranges: each fitted class grows `HUE_REACH_DEG` past its data, or
/// towards a fitted neighbour up to where both are as many of their spreads
/// from their data, when that is nearer (two fitted ones that overlap meet
/// there too), or up to a kept neighbour's range (the start's
/// guess) and at least `HUE_MARGIN_DEG` past its data into it; then every kept
/// range gives way to the fitted ones.
fn hue_ranges(spans: &[Span]) -> Vec<Span> {
    let mut order: Vec<Span> = spans.to_vec();
    order.sort_by(|a, b| a.lo.rem_euclid(360.0).total_cmp(&b.lo.rem_euclid(360.0)));
    let n = order.len();
    let reach = |mine: &Span, theirs: &Span, g: f64| -> f64 {
        // Two fitted classes meet where each is as many of its own spreads
        // from its data: a dim carpet's hues scatter far wider than a goal's.
        let share = mine.spread / (mine.spread + theirs.spread);
        match (theirs.fitted, g < 0.0) {
            (true, true) => g * share,
            // Both grow `HUE_REACH_DEG` where there is room; where there is
            // not, they share the gap, neither growing more than that.
            (true, false) if g >= 2.0 * HUE_REACH_DEG => HUE_REACH_DEG,
            (true, false) => (g * share).clamp(g - HUE_REACH_DEG, HUE_REACH_DEG),
            // A kept range is the start's guess, as good as any where the
            // data say nothing: a fitted class grows up to it, and
            // `HUE_MARGIN_DEG` into it where its data come nearer (its
            // farthest tail, at least, where that is farther still: the
            // carpet's thousandth part can outnumber a small goal).
            (false, _) => HUE_REACH_DEG.min(g.max(HUE_MARGIN_DEG)),
        }
        .min(if mine.fitted { f64::INFINITY } else { 0.0 })
    };
    let tail = |mine: &Span, theirs: &Span, side: usize| -> f64 {
        if mine.fitted && !theirs.fitted {
            mine.tails[side]
        } else {
            0.0
        }
    };
    let mut out: Vec<Span> = (0..n)
        .map(|k| {
            let me = order[k];
            if !me.fitted {
                return me;
            }
            let (prev, next) = (order[(k + n - 1) % n], order[(k + 1) % n]);
            Span {
                lo: me.lo - reach(&me, &prev, gap(&prev, &me)).max(tail(&me, &prev, 0)),
                hi: me.hi + reach(&me, &next, gap(&me, &next)).max(tail(&me, &next, 1)),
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
    let (mut colours, beyond_rgb) = collect(shots, calibration, poses, field);
    let mut dropped = [0usize; 6];
    for (k, class) in ColourClass::KNOWN.iter().enumerate() {
        dropped[k] = drop_occluders(*class, &mut colours[k]);
    }
    let samples: Vec<Vec<Hsv>> = colours
        .iter()
        .map(|c| c.iter().map(|x| hsv(*x)).collect())
        .collect();
    let beyond: Vec<Hsv> = beyond_rgb.iter().map(|x| hsv(*x)).collect();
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
                let (m, [lo, hi], [far_lo, far_hi], spread) = hue_span(&samples[index(c)]);
                Span {
                    class: c,
                    lo: m + lo,
                    hi: m + hi,
                    tails: [lo - far_lo, far_hi - hi],
                    spread,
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
                    tails: [0.0; 2],
                    spread: 1.0,
                    fitted: false,
                }
            }
        })
        .collect();
    for span in hue_ranges(&spans) {
        let r = class_range(&mut t, span.class);
        r.from_deg = span.lo.rem_euclid(360.0);
        r.to_deg = span.hi.rem_euclid(360.0);
    }
    // Saturation: white below, each chromatic class above its own floor.
    let sat = |c: ColourClass, q: f64| {
        quantile(&sorted(samples[index(c)].iter().map(|x| x.1).collect()), q)
    };
    let lows: Vec<(ColourClass, f64)> = chromatic
        .iter()
        .filter(|c| enough(**c))
        .map(|c| (*c, sat(*c, 0.005)))
        .collect();
    let chroma_low = lows.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    let grey_sat = (beyond.len() >= MIN_SAMPLES)
        .then(|| quantile(&sorted(beyond.iter().map(|x| x.1).collect()), 0.995));
    let mut achromatic = start.achromatic_max_saturation;
    if enough(ColourClass::White) {
        // White's ceiling sits 0.04 above its samples', and no lower than the
        // start's: lines clipped by a bright light show no saturation at all,
        // which says nothing of the tints of other frames. It gives way to the
        // chromatic classes, down to halfway between white's samples and
        // their lowest.
        let white_high = sat(ColourClass::White, 0.995);
        let (own, half) = (white_high + 0.04, 0.5 * (white_high + chroma_low));
        achromatic = if own > chroma_low {
            half
        } else {
            own.max(start.achromatic_max_saturation.min(half))
        }
        .clamp(0.08, 0.5);
        t.achromatic_max_saturation = achromatic;
    }
    for &(c, low) in &lows {
        let floor = class_floor(c, achromatic, low, grey_sat);
        class_range(&mut t, c).min_saturation = Some(floor);
    }
    // Value: a goal or the ball brighter than the carpet by more than light
    // and vignetting change (a tint and the venue's gain raise the carpet's
    // brightest by up to a fifth; vignetting the frames do not show dims an
    // object by up to a third) gets a floor between the two, geometrically
    // halfway: the carpet's dim pixels scatter in hue under tints the frames
    // do not show, and reach the goals' and the ball's hues.
    let value = |c: ColourClass, q: f64| {
        quantile(&sorted(samples[index(c)].iter().map(|x| x.2).collect()), q)
    };
    if enough(ColourClass::Green) {
        let dim = CARPET_VALUE_ROOM * value(ColourClass::Green, 0.95);
        for c in [ColourClass::Blue, ColourClass::Yellow, ColourClass::Orange] {
            if enough(c) {
                let bright = OBJECT_VALUE_ROOM * value(c, 0.05);
                class_range(&mut t, c).min_value = (dim < bright).then(|| (dim * bright).sqrt());
            }
        }
    }
    // A kept class keeps its starting floor.
    for c in chromatic {
        if !enough(c) {
            class_range(&mut t, c).min_saturation = Some(
                range_of(&start, c)
                    .min_saturation
                    .unwrap_or(start.min_saturation),
            );
        }
    }
    t.min_saturation = chromatic
        .iter()
        .filter_map(|c| range_of(&t, *c).min_saturation)
        .fold(1.0, f64::min);
    if enough(ColourClass::White) {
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
        // can: a tenth above their 99.5th percentile of brightness (a tint
        // the frames do not show brightens grey's brightest channel by that
        // much) and `NOISE_ROOM` more (a noisier frame), when that is below
        // 0.8 of white's darkest.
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
        t.white_min_value = (0.65 * white_low)
            .max((1.1 * grey_high + NOISE_ROOM).min(0.8 * white_low))
            .clamp(0.05, 0.95);
    }
    // Black: below the darkest of the other classes.
    let dark = ColourClass::KNOWN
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
    let mut t = if t.validate().is_ok() { t } else { start };
    let fitted = ColourModels {
        green: model(&colours[index(ColourClass::Green)], 1.0),
        white: model(&colours[index(ColourClass::White)], 1.0),
        blue: model(&colours[index(ColourClass::Blue)], OBJECT_VALUE_ROOM),
        yellow: model(&colours[index(ColourClass::Yellow)], OBJECT_VALUE_ROOM),
        orange: model(&colours[index(ColourClass::Orange)], OBJECT_VALUE_ROOM),
        black: model(&colours[index(ColourClass::Black)], 1.0),
        other: model(&beyond_rgb, 1.0),
    };
    t.fitted = Some(fitted);
    let thresholds = if t.validate().is_ok() {
        t
    } else {
        ColourThresholds { fitted: None, ..t }
    };
    let classes = ColourClass::KNOWN
        .iter()
        .enumerate()
        .map(|(k, &class)| {
            let s = &colours[k];
            let hits = s
                .iter()
                .filter(|x| thresholds.classify(**x) == class)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_goal_seen_at_one_brightness_keeps_its_class_dimmer() {
        // Venue 2632 from 5 spots: the far goal seen at one brightness in
        // the frames (its range 0.995–1.006), then at the rim of the
        // evaluation frames at 0.4–0.6 of it, vignetted and partly covered:
        // without the room, 0.45 of it is the carpet's blend with the ball.
        let yellow: Vec<[u8; 3]> = (0..200).map(|k| [185, 178, 19 + (k % 2)]).collect();
        // The other classes as fitted there.
        let fitted = |rgb, spread, brightness| {
            Some(ClassModel {
                rgb,
                spread,
                brightness,
            })
        };
        let models = |room| ColourModels {
            yellow: model(&yellow, room),
            black: fitted([16.0, 15.0, 16.0], 0.118, [0.75, 1.42]),
            green: fitted([51.0, 83.0, 42.0], 0.027, [0.87, 1.14]),
            white: fitted([189.0, 187.0, 197.0], 0.028, [0.89, 1.14]),
            blue: fitted([40.0, 85.0, 149.0], 0.021, [0.89, 1.15]),
            orange: fitted([229.0, 92.0, 0.0], 0.023, [0.86, 1.06]),
            other: fitted([87.0, 83.0, 88.0], 0.029, [0.92, 1.12]),
        };
        let dim = [83, 80, 9];
        let with_room = models(OBJECT_VALUE_ROOM);
        assert_eq!(
            with_room.classify(dim, ColourClass::Unknown),
            ColourClass::Yellow
        );
        let low = with_room.yellow.map(|m| m.brightness[0]);
        assert!(low.is_some_and(|l| (l - 0.65).abs() < 0.01), "{low:?}");
    }
}
