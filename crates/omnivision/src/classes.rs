//! The colour class of every pixel of the mirror annulus, classified once per
//! frame and read by every consumer (ball, robots, self-localization).
//!
//! One row-major pass over the annulus: the frame streams through the cache in
//! memory order (a fresh camera frame is not in the cache; a polar or blob-wise
//! walk over its RGB bytes waits on a cache miss at almost every pixel), and the
//! byte per pixel it leaves is a third of the frame's size for the readers.

use crate::calib::Calibration;
use crate::colour::{ColourClass, ColourTable};
use crate::view::{ImageSize, RgbView};

/// The classes of one frame's annulus, in buffers reused from frame to frame.
#[derive(Clone, Debug)]
pub struct ClassMap {
    size: ImageSize,
    /// Row-major, one class per pixel; `Unknown` outside the annulus.
    classes: Vec<ColourClass>,
    /// Pixel-index ranges [start, end) covering the annulus, in row-major order.
    spans: Vec<(u32, u32)>,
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
        Self {
            size: calibration.size(),
            classes: vec![ColourClass::Unknown; w as usize * h as usize],
            spans,
        }
    }

    /// Classifies the annulus of `frame` through `table`. A frame of another
    /// size leaves every pixel `Unknown` (nothing is seen) and returns `false`.
    pub fn classify(&mut self, frame: RgbView<'_>, table: &ColourTable) -> bool {
        let fits = frame.size() == self.size;
        let data = frame.data();
        for &(start, end) in &self.spans {
            let (a, b) = (start as usize, end as usize);
            let Some(cells) = self.classes.get_mut(a..b) else {
                continue;
            };
            match data.get(3 * a..3 * b).filter(|_| fits) {
                Some(rgb) => {
                    for (cell, p) in cells.iter_mut().zip(rgb.chunks_exact(3)) {
                        *cell = table.class(p[0], p[1], p[2]);
                    }
                }
                None => cells.fill(ColourClass::Unknown),
            }
        }
        fits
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
