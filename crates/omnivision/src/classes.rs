//! The colour class of every pixel of the mirror annulus, classified once per
//! frame and read by every consumer (ball, robots, self-localization).
//!
//! One row-major pass over the annulus: the frame streams through the cache in
//! memory order (a fresh camera frame is not in the cache; a polar or blob-wise
//! walk over its RGB bytes waits on a cache miss at almost every pixel), and the
//! byte per pixel it leaves is a third of the frame's size for the readers.
//!
//! A colour the fitted models take for a blend of two surfaces (the ball's
//! rim on the carpet) is one only beside them: the pixels of such colours
//! (the table's blend codes, a few per cent of the annulus at the edges) are
//! checked after the pass for a pixel of each of the two surfaces (each
//! classified as no blend) within `BLEND_REACH_PX`; where one is missing,
//! the pixel gets the thresholds' class (or a class without a model a
//! degree or two beside its hue: `ColourThresholds::fallback`). A far goal at the mirror's rim,
//! whose yellow lies on the ball's blend with a yellowish carpet, stays the
//! goal where no ball is near (docs/vision.md).

use crate::calib::Calibration;
use crate::colour::{ColourClass, ColourTable};
use crate::view::{ImageSize, RgbView};

/// How near, pixels (Chebyshev), a blend's two surfaces must both show for
/// the blend to stand: blur and the pixel's own area blend surfaces within
/// about a pixel of their edge. Chosen on venue seeds 2412–2414
/// (docs/vision.md).
const BLEND_REACH_PX: i64 = 2;

/// The classes of one frame's annulus, in buffers reused from frame to frame.
#[derive(Clone, Debug)]
pub struct ClassMap {
    size: ImageSize,
    /// Row-major, one class per pixel; `Unknown` outside the annulus.
    classes: Vec<ColourClass>,
    /// Pixel-index ranges [start, end) covering the annulus, in row-major order.
    spans: Vec<(u32, u32)>,
    /// The pixels of blend colours of the last frame: index, table code,
    /// class decided.
    blends: Vec<(u32, u8, ColourClass)>,
}

impl ClassMap {
    /// An empty map (every pixel `Unknown`) for frames of `calibration`'s size.
    #[must_use]
    pub fn new(calibration: &Calibration) -> Self {
        Self::masked(calibration, |_, _| false)
    }

    /// The same, never classifying the pixels (u, v) that `hidden` says are
    /// covered (the kicker in front of the mirror): to every reader they are
    /// `Unknown`, as if outside the annulus, so nothing is found behind them.
    #[must_use]
    pub fn masked(calibration: &Calibration, hidden: impl Fn(u32, u32) -> bool) -> Self {
        let (w, h) = (calibration.width_px(), calibration.height_px());
        let mut spans = Vec::new();
        for v in 0..h {
            let mut open: Option<u32> = None;
            for u in 0..=w {
                let inside = u < w && calibration.pixel_in_annulus(u, v) && !hidden(u, v);
                match (open, inside) {
                    (None, true) => open = Some(v * w + u),
                    (Some(start), false) => {
                        spans.push((start, v * w + u));
                        open = None;
                    }
                    _ => {}
                }
            }
        }
        Self::with_spans(calibration.size(), spans)
    }

    /// A map of every pixel of frames of `size` (for scoring a table against
    /// a renderer's labels).
    #[must_use]
    pub fn whole(size: ImageSize) -> Self {
        let w = size.width;
        Self::with_spans(
            size,
            (0..size.height).map(|v| (v * w, (v + 1) * w)).collect(),
        )
    }

    fn with_spans(size: ImageSize, spans: Vec<(u32, u32)>) -> Self {
        Self {
            size,
            classes: vec![ColourClass::Unknown; size.width as usize * size.height as usize],
            spans,
            blends: Vec::new(),
        }
    }

    /// Classifies the annulus of `frame` through `table`. A frame of another
    /// size leaves every pixel `Unknown` (nothing is seen) and returns `false`.
    pub fn classify(&mut self, frame: RgbView<'_>, table: &ColourTable) -> bool {
        let fits = frame.size() == self.size;
        let data = frame.data();
        self.blends.clear();
        for &(start, end) in &self.spans {
            let (a, b) = (start as usize, end as usize);
            let Some(cells) = self.classes.get_mut(a..b) else {
                continue;
            };
            match data.get(3 * a..3 * b).filter(|_| fits) {
                // Without blends or refined cells (no fitted models), the
                // table's classes.
                Some(rgb) if !table.has_codes() => {
                    for (cell, p) in cells.iter_mut().zip(rgb.chunks_exact(3)) {
                        *cell = table.coarse_class(p[0], p[1], p[2]);
                    }
                }
                Some(rgb) => {
                    for ((cell, p), i) in cells.iter_mut().zip(rgb.chunks_exact(3)).zip(start..) {
                        let code = table.code(p[0], p[1], p[2]);
                        // A blend is Unknown until checked: it confirms no other.
                        *cell = ColourTable::class_of_code(code);
                        if ColourTable::is_blend(code) {
                            self.blends.push((i, code, ColourClass::Unknown));
                        }
                    }
                }
                None => cells.fill(ColourClass::Unknown),
            }
        }
        // A frame that does not fit left no blend to confirm.
        self.confirm_blends(table, if fits { data } else { &[] });
        fits
    }

    /// Gives every blend pixel its class: the blend's where both its
    /// surfaces show within `BLEND_REACH_PX`, else its fallback.
    fn confirm_blends(&mut self, table: &ColourTable, rgb: &[u8]) {
        let mut blends = std::mem::take(&mut self.blends);
        for (i, code, class) in &mut blends {
            if let Some(blend) = table.blend_of_code(*code) {
                let confirmed = blend
                    .of
                    .iter()
                    .all(|c| self.within_reach(*i, *c, table, rgb));
                *class = if confirmed {
                    blend.class
                } else {
                    blend.otherwise
                };
            }
        }
        for &(i, _, class) in &blends {
            if let Some(cell) = self.classes.get_mut(i as usize) {
                *cell = class;
            }
        }
        self.blends = blends;
    }

    /// Whether a pixel of `class` whose colour is that surface alone
    /// ([`ColourTable::alone`]) lies within `BLEND_REACH_PX` of pixel index
    /// `i` in the frame `rgb` (blend pixels not yet decided count as none).
    /// The floor beyond the field (`Unknown`) always counts as near: it is
    /// also what lies outside the annulus.
    fn within_reach(&self, i: u32, class: ColourClass, table: &ColourTable, rgb: &[u8]) -> bool {
        if class == ColourClass::Unknown {
            return true;
        }
        let (w, h) = (i64::from(self.size.width), i64::from(self.size.height));
        let (u, v) = (i64::from(i) % w, i64::from(i) / w);
        (v - BLEND_REACH_PX..=v + BLEND_REACH_PX)
            .filter(|y| (0..h).contains(y))
            .any(|y| {
                let row = y * w;
                let (a, b) = ((u - BLEND_REACH_PX).max(0), (u + BLEND_REACH_PX).min(w - 1));
                let (a, b) = ((row + a) as usize, (row + b) as usize);
                self.classes.get(a..=b).is_some_and(|cells| {
                    cells.iter().zip(a..).any(|(c, j)| {
                        *c == class
                            && rgb
                                .get(3 * j..3 * j + 3)
                                .is_some_and(|p| table.alone(p[0], p[1], p[2]))
                    })
                })
            })
    }

    /// The frame size it classifies (its calibration's).
    #[must_use]
    pub const fn size(&self) -> ImageSize {
        self.size
    }

    /// The class of pixel index `v·width + u` (`Unknown` outside the frame or
    /// the annulus).
    #[inline]
    #[must_use]
    pub fn at(&self, index: usize) -> ColourClass {
        self.classes.get(index).copied().unwrap_or_default()
    }

    /// The pixel-index ranges [start, end) of the annulus, row-major.
    #[must_use]
    pub fn spans(&self) -> &[(u32, u32)] {
        &self.spans
    }

    /// The classes of pixel indices `start..end` (empty when out of range).
    #[must_use]
    pub fn run(&self, start: u32, end: u32) -> &[ColourClass] {
        self.classes
            .get(start as usize..end as usize)
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::CalibrationConfig;

    fn calibration() -> Calibration {
        Calibration::new(CalibrationConfig {
            width_px: 64,
            height_px: 48,
            centre_u_px: 31.5,
            centre_v_px: 23.5,
            mirrored: true,
            viewpoint_height_m: 0.7,
            body_radius_px: 5.0,
            rim_radius_px: 20.0,
            radial_table: vec![[5.0, 0.25], [20.0, 6.0]],
            image_rotation_deg: 0.0,
        })
        .unwrap()
    }

    const CARPET: [f64; 3] = [53.0, 103.0, 26.0];
    const BALL: [f64; 3] = [255.0, 110.0, 0.0];

    /// Carpet and ball fitted, the yellow goal left to the thresholds.
    fn table() -> ColourTable {
        table_with(None)
    }

    /// Carpet, ball and, when given, the far goal fitted.
    fn table_with(yellow: Option<[f64; 3]>) -> ColourTable {
        use crate::colour::ColourThresholds;
        use crate::colour_model::{ClassModel, ColourModels};
        let model = |rgb| ClassModel {
            rgb,
            spread: 0.03,
            brightness: [0.8, 1.2],
        };
        ColourTable::new(ColourThresholds {
            fitted: Some(ColourModels {
                green: Some(model(CARPET)),
                orange: Some(model(BALL)),
                yellow: yellow.map(model),
                ..ColourModels::default()
            }),
            ..ColourThresholds::default()
        })
        .unwrap()
    }

    fn at(u: usize, v: usize) -> usize {
        v * 64 + u
    }

    /// `ball_and_sliver(rim)` classified through `table` over the annulus,
    /// with the sliver's classes.
    fn classified(rim: [u8; 3], table: &ColourTable) -> (ClassMap, Vec<ColourClass>) {
        let data = ball_and_sliver(rim);
        let mut map = ClassMap::new(&calibration());
        assert!(map.classify(RgbView::new(64, 48, &data).unwrap(), table));
        let sliver = (20..=24).map(|u| map.at(at(u, 10))).collect();
        (map, sliver)
    }

    /// Asserts that in `ball_and_sliver(rim)` the sliver is yellow and the
    /// ball, rim and core, orange.
    fn sliver_yellow_and_ball_orange(rim: [u8; 3], table: &ColourTable) {
        let (map, sliver) = classified(rim, table);
        assert_eq!(sliver, [ColourClass::Yellow; 5]);
        for (u, v) in [(38, 21), (40, 21), (42, 23), (40, 25), (42, 25), (40, 23)] {
            assert_eq!(map.at(at(u, v)), ColourClass::Orange, "ball at ({u}, {v})");
        }
    }

    /// A carpet frame with a ball of 3 × 3 pixels at (40, 23) with a rim of
    /// `rim`, and a sliver of the same colour at (20..=24, 10), no ball near.
    fn ball_and_sliver(rim: [u8; 3]) -> Vec<u8> {
        let mut frame = vec![CARPET.map(|c| c as u8); 64 * 48];
        for v in 21..=25 {
            for u in 38..=42 {
                let core = (39..=41).contains(&u) && (22..=24).contains(&v);
                frame[at(u, v)] = if core { BALL.map(|c| c as u8) } else { rim };
            }
        }
        for u in 20..=24 {
            frame[at(u, 10)] = rim;
        }
        frame.concat()
    }

    #[test]
    fn a_blend_colour_is_a_blend_only_beside_both_its_surfaces() {
        let table = table();
        // Four tenths ball on carpet: the thresholds' yellow (hue 46°), by
        // colour alone the carpet's blend with the ball.
        let mix = [0, 1, 2].map(|k| (0.4 * BALL[k] + 0.6 * CARPET[k]).round() as u8);
        assert_eq!(table.class(mix[0], mix[1], mix[2]), ColourClass::Green);
        let (map, sliver) = classified(mix, &table);
        assert_eq!(sliver, [ColourClass::Yellow; 5]);
        for (u, v) in [(38, 21), (40, 21), (42, 23), (40, 25), (42, 25)] {
            assert_eq!(map.at(at(u, v)), ColourClass::Green, "rim at ({u}, {v})");
        }
        assert_eq!(map.at(at(40, 23)), ColourClass::Orange);
        // The whole frame classifies the same way.
        let data = ball_and_sliver(mix);
        let mut whole = ClassMap::whole(ImageSize {
            width: 64,
            height: 48,
        });
        assert!(whole.classify(RgbView::new(64, 48, &data).unwrap(), &table));
        assert_eq!(whole.at(at(22, 10)), ColourClass::Yellow);
        assert_eq!(whole.at(at(38, 21)), ColourClass::Green);
        assert_eq!(whole.at(0), ColourClass::Green);
    }

    #[test]
    fn a_blend_is_confirmed_by_a_surface_alone_not_by_another_blend() {
        // The far goal fitted too (its yellow far from these blends): no
        // class is kept but the blue goal.
        let table = table_with(Some([230.0, 200.0, 20.0]));
        let mix = |share: f64| {
            [0, 1, 2].map(|k| (share * BALL[k] + (1.0 - share) * CARPET[k]).round() as u8)
        };
        // Four tenths ball: the carpet's by the models, the thresholds'
        // yellow; six tenths dimmed by a fifth: the ball's blend with the
        // carpet, hue about 35°, the ball's class by the models and the
        // thresholds both (no check: no kept class near), but not the ball
        // alone.
        let (carpet_side, ball_side) = (
            mix(0.4),
            mix(0.62).map(|c| (0.8 * f64::from(c)).round() as u8),
        );
        let code = table.code(ball_side[0], ball_side[1], ball_side[2]);
        assert_eq!(ColourTable::class_of_code(code), ColourClass::Orange);
        assert!(!table.alone(ball_side[0], ball_side[1], ball_side[2]));
        assert!(table.alone(BALL[0] as u8, BALL[1] as u8, BALL[2] as u8));
        // A sliver of both colours, no ball near: its carpet-side pixels
        // get the thresholds' yellow (with any pixel of the ball's class
        // confirming the blend, they were the carpet's).
        let mut data = ball_and_sliver(carpet_side);
        for u in [21, 23] {
            data[3 * at(u, 11)..3 * at(u, 11) + 3].copy_from_slice(&ball_side);
        }
        let mut map = ClassMap::new(&calibration());
        assert!(map.classify(RgbView::new(64, 48, &data).unwrap(), &table));
        let sliver: Vec<_> = (20..=24).map(|u| map.at(at(u, 10))).collect();
        assert_eq!(sliver, [ColourClass::Yellow; 5]);
        assert_eq!(map.at(at(21, 11)), ColourClass::Orange);
        // Around the ball, whose core is the ball alone, the same colour is
        // the carpet's.
        assert_eq!(map.at(at(38, 21)), ColourClass::Green);
    }

    #[test]
    fn the_balls_blend_with_no_ball_near_is_a_kept_class_within_a_tints_reach() {
        let table = table();
        // Six tenths ball on carpet, dimmed by a fifth: hue about 35°, 3°
        // below the kept yellow range, by the models the ball's blend with
        // the carpet; a far goal tinted towards red at the rim looks the
        // same (venue 2714: its yellow at 35–38°).
        let rim = [0, 1, 2].map(|k| (0.8 * (0.62 * BALL[k] + 0.38 * CARPET[k])).round() as u8);
        let hue = crate::colour::hsv(rim).0;
        assert!((33.0..36.0).contains(&hue), "hue {hue}");
        let e = table.thresholds().explain(rim);
        assert_eq!(
            (e.class, e.blend),
            (
                ColourClass::Orange,
                Some([ColourClass::Green, ColourClass::Orange])
            )
        );
        sliver_yellow_and_ball_orange(rim, &table);
    }

    #[test]
    fn the_kept_yellow_around_a_ball_is_its_rim_and_yellow_elsewhere() {
        let table = table();
        // Half ball on carpet, dimmed to six tenths: the thresholds' yellow
        // and, with no yellow model, the kept yellow alone; the ball's blend
        // with the carpet explains it nearly as well.
        let rim = [0, 1, 2].map(|k| (0.6 * (0.5 * BALL[k] + 0.5 * CARPET[k])).round() as u8);
        let e = table.thresholds().explain(rim);
        assert_eq!((e.class, e.blend), (ColourClass::Yellow, None));
        let (blend, of) = e.edge.expect("the ball's rim");
        assert_eq!(of, [ColourClass::Green, ColourClass::Orange]);
        assert_ne!(blend, ColourClass::Yellow);
        let (map, sliver) = classified(rim, &table);
        assert_eq!(sliver, [ColourClass::Yellow; 5]);
        for (u, v) in [(38, 21), (40, 21), (42, 23), (40, 25), (42, 25)] {
            assert_eq!(map.at(at(u, v)), blend, "rim at ({u}, {v})");
        }
    }

    #[test]
    fn a_blend_with_no_ball_near_a_degree_below_the_kept_yellow_is_yellow() {
        let table = table();
        // Six tenths ball on carpet (a table cell's centre colour): hue
        // 36.5°, the thresholds' orange a degree below their yellow, by
        // colour alone the ball's blend with the carpet; a dim orange-yellow
        // goal at the rim looks the same.
        let rim = [196, 124, 12];
        let hsv = crate::colour::hsv(rim);
        assert!((36.0..37.0).contains(&hsv.0), "hue {}", hsv.0);
        let thresholds = table.thresholds();
        assert_eq!(thresholds.classify_hsv(hsv), ColourClass::Orange);
        assert!(thresholds.explain(rim).blend.is_some());
        assert_eq!(table.class(rim[0], rim[1], rim[2]), ColourClass::Orange);
        sliver_yellow_and_ball_orange(rim, &table);
    }

    #[test]
    fn the_floors_colour_beside_a_line_and_the_carpet_is_their_blend() {
        use crate::colour::ColourThresholds;
        use crate::colour_model::{ClassModel, ColourModels};
        // A dim venue (venue seed 2421): carpet, lines and the grey floor
        // beyond the field as fitted there.
        let model = |rgb, spread, brightness| ClassModel {
            rgb,
            spread,
            brightness,
        };
        let (carpet, line, floor) = ([35u8, 69, 40], [117u8, 114, 115], [52u8, 51, 51]);
        let table = ColourTable::new(ColourThresholds {
            fitted: Some(ColourModels {
                green: Some(model(carpet.map(f64::from), 0.039, [0.81, 1.14])),
                white: Some(model(line.map(f64::from), 0.021, [0.82, 1.23])),
                other: Some(model(floor.map(f64::from), 0.041, [0.82, 1.14])),
                ..ColourModels::default()
            }),
            ..ColourThresholds::default()
        })
        .unwrap();
        // Six tenths carpet, four tenths line: by colour the grey floor.
        let mix = [62, 80, 65];
        let e = table.thresholds().explain(mix);
        assert_eq!(e.class, ColourClass::Unknown);
        assert_eq!(e.blend, None);
        // Carpet with a line at columns 30..=32, its edges (29, 33) of the
        // blend; the grey floor from row 40 with a pixel of it at (10, 44).
        let mut frame = vec![carpet; 64 * 48];
        for v in 0..40 {
            frame[at(29, v)] = mix;
            frame[at(33, v)] = mix;
            for u in 30..=32 {
                frame[at(u, v)] = line;
            }
        }
        for px in &mut frame[at(0, 40)..] {
            *px = floor;
        }
        frame[at(10, 44)] = mix;
        let data = frame.concat();
        let mut map = ClassMap::whole(ImageSize {
            width: 64,
            height: 48,
        });
        assert!(map.classify(RgbView::new(64, 48, &data).unwrap(), &table));
        for v in [0, 10, 30] {
            assert_eq!(map.at(at(29, v)), ColourClass::Green, "edge at (29, {v})");
            assert_eq!(map.at(at(33, v)), ColourClass::Green, "edge at (33, {v})");
            assert_eq!(map.at(at(31, v)), ColourClass::White);
        }
        assert_eq!(map.at(at(10, 44)), ColourClass::Unknown);
        assert_eq!(map.at(at(50, 44)), ColourClass::Unknown);
    }

    #[test]
    fn the_balls_rim_over_a_dark_blue_goal_is_the_goal_beside_both_and_the_floor_elsewhere() {
        use crate::colour::ColourThresholds;
        // Venue seed 2413's models; the goal above row 30, the grey floor
        // below; a ball of 3 × 3 pixels at (40, 15) in front of the goal, its
        // rim a fifth ball (frame 33 of that venue's set), and a sliver of
        // the same colour on the floor at (20..=24, 40), no ball near.
        let table = ColourTable::new(ColourThresholds {
            fitted: Some(crate::colour_model::venue_2413()),
            ..ColourThresholds::default()
        })
        .unwrap();
        let (goal, floor, ball, rim) = (
            [33u8, 73, 122],
            [92u8, 93, 94],
            [224u8, 106, 0],
            [67u8, 79, 100],
        );
        let mut frame = vec![goal; 64 * 48];
        for px in &mut frame[at(0, 30)..] {
            *px = floor;
        }
        for v in 13..=17 {
            for u in 38..=42 {
                let core = (39..=41).contains(&u) && (14..=16).contains(&v);
                frame[at(u, v)] = if core { ball } else { rim };
            }
        }
        for u in 20..=24 {
            frame[at(u, 40)] = rim;
        }
        let data = frame.concat();
        let mut map = ClassMap::whole(ImageSize {
            width: 64,
            height: 48,
        });
        assert!(map.classify(RgbView::new(64, 48, &data).unwrap(), &table));
        for (u, v) in [(38, 13), (40, 13), (42, 15), (40, 17), (38, 17)] {
            assert_eq!(map.at(at(u, v)), ColourClass::Blue, "rim at ({u}, {v})");
        }
        assert_eq!(map.at(at(40, 15)), ColourClass::Orange);
        assert_eq!(map.at(at(10, 10)), ColourClass::Blue);
        for u in 20..=24 {
            assert_eq!(
                map.at(at(u, 40)),
                ColourClass::Unknown,
                "floor at ({u}, 40)"
            );
        }
    }

    #[test]
    fn classifies_the_annulus_only_and_nothing_for_a_frame_of_another_size() {
        let cal = calibration();
        let mut map = ClassMap::new(&cal);
        // Green everywhere: the annulus turns green, the body and the corners stay Unknown.
        let green = vec![[40u8, 130, 40]; 64 * 48].concat();
        let table = ColourTable::default();
        assert!(map.classify(RgbView::new(64, 48, &green).unwrap(), &table));
        for v in 0..48 {
            for u in 0..64 {
                let want = if cal.pixel_in_annulus(u, v) {
                    ColourClass::Green
                } else {
                    ColourClass::Unknown
                };
                assert_eq!(map.at((v * 64 + u) as usize), want, "({u}, {v})");
            }
        }
        let covered: u32 = map.spans().iter().map(|(a, b)| b - a).sum();
        assert!(covered > 900, "annulus of {covered} px");
        let small = vec![40u8; 32 * 24 * 3];
        assert!(!map.classify(RgbView::new(32, 24, &small).unwrap(), &table));
        assert!((0..64 * 48).all(|i| map.at(i) == ColourClass::Unknown));
    }
}
