//! How well a colour table classifies a rendered set: every pixel's class
//! against the renderer's own class of it (the set's `labels/`, written by
//! `render-set --labels`).

use std::fmt::Write as _;

use omnirender::Surface;
use omnivision::{ClassMap, ColourClass, ColourTable, RgbView};

use crate::dataset::Dataset;

/// Counts for one class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ClassCounts {
    /// Pixels that truly are the class.
    pub truth: u64,
    /// Pixels the table gives the class.
    pub given: u64,
    /// Pixels that are the class and are given it.
    pub both: u64,
}

impl ClassCounts {
    /// Share of the class's pixels given the class.
    #[must_use]
    pub fn recall(&self) -> f64 {
        self.both as f64 / self.truth.max(1) as f64
    }

    /// Share of the pixels given the class that are the class.
    #[must_use]
    pub fn precision(&self) -> f64 {
        self.both as f64 / self.given.max(1) as f64
    }

    /// The class's pixels not given it plus the pixels wrongly given it.
    #[must_use]
    pub fn errors(&self) -> u64 {
        self.truth.saturating_sub(self.both) + self.given.saturating_sub(self.both)
    }

    /// F1 (Dice): 2·both / (truth + given), both kinds of error at once, so a
    /// table cannot win it by a bias that takes every doubtful pixel (recall
    /// up, precision down) or refuses them all. `None` for a class neither
    /// present nor given.
    #[must_use]
    pub fn f1(&self) -> Option<f64> {
        let n = self.truth + self.given;
        (n > 0).then(|| 2.0 * self.both as f64 / n as f64)
    }

    /// Whether these counts classify the class at least as well as `other`'s
    /// by F1 (a class absent from both is no loss).
    #[must_use]
    pub fn at_least_as_well_as(&self, other: &Self) -> bool {
        match (self.f1(), other.f1()) {
            (Some(a), Some(b)) => a >= b,
            (None, _) => true,
            (Some(_), None) => self.given == 0,
        }
    }
}

/// Per scored class, over the set's frames.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Score {
    /// Counts, in the order of [`ColourClass::KNOWN`].
    pub classes: [ClassCounts; ColourClass::KNOWN.len()],
    /// Pixels of each surface (by number) given each class (by number).
    pub confusion: [[u64; ColourClass::ALL.len()]; Surface::ALL.len()],
    /// Of those, the pixels with another surface within `EDGE_PX` (blur and
    /// the pixel's own area blend the two there), by that other surface (a
    /// pixel beside two surfaces counts for both).
    pub beside: Box<[[[u64; Surface::ALL.len()]; ColourClass::ALL.len()]; Surface::ALL.len()]>,
    /// Of the pixels given another class than their own, those with any
    /// other surface within `EDGE_PX`, by surface and class given.
    pub at_edge: [[u64; ColourClass::ALL.len()]; Surface::ALL.len()],
    /// Of the pixels given another class than their own, those within
    /// `RIM_PX` of the mirror's rim (the set's calibration), by surface and
    /// class given: vignetting dims the rim most, and beyond it the image is
    /// dark.
    pub at_rim: [[u64; ColourClass::ALL.len()]; Surface::ALL.len()],
    /// Frames scored.
    pub frames: usize,
}

/// How near another surface a pixel counts as at its edge, pixels (Chebyshev).
pub const EDGE_PX: i64 = 2;

/// How near the rim (in radius) a pixel counts as at the rim, pixels.
pub const RIM_PX: f64 = 2.0;

/// The surfaces other than its own within `EDGE_PX` of pixel (u, v), as a
/// set of surface numbers.
fn neighbours(labels: &image::GrayImage, u: u32, v: u32) -> [bool; Surface::ALL.len()] {
    let mut out = [false; Surface::ALL.len()];
    let own = labels.get_pixel(u, v).0[0];
    let (w, h) = (i64::from(labels.width()), i64::from(labels.height()));
    for dv in -EDGE_PX..=EDGE_PX {
        for du in -EDGE_PX..=EDGE_PX {
            let (x, y) = (i64::from(u) + du, i64::from(v) + dv);
            if (0..w).contains(&x) && (0..h).contains(&y) {
                let l = labels.get_pixel(x as u32, y as u32).0[0];
                if l != own
                    && let Some(k) = out.get_mut(usize::from(l))
                {
                    *k = true;
                }
            }
        }
    }
    out
}

/// Scores `table` on `set`, each frame classified as the vision does
/// ([`ClassMap`] over the annulus of the set's calibration, the fitted one
/// with `--calibration`; blends checked against their neighbours): a pixel
/// beyond that annulus is `Unknown`, as the vision never classifies it, and
/// no blend is confirmed by the dark beyond the rim. Every pixel that shows a classified surface (not
/// the own body, beyond the rim or the grey floor) counts for its class; a
/// pixel given a class counts for that class's precision whatever it shows
/// (the grey floor included).
///
/// # Errors
/// A frame or its label image that cannot be read, or of another size.
pub fn score(set: &Dataset, table: &ColourTable) -> Result<Score, String> {
    let mut out = Score::default();
    for entry in &set.entries {
        let img = set.load_frame(entry).map_err(|e| e.to_string())?;
        let path = set.dir.join("labels").join(&entry.file);
        let labels = image::open(&path)
            .map_err(|e| format!("{}: {e} (render the set with --labels)", path.display()))?
            .to_luma8();
        if labels.dimensions() != img.dimensions() {
            return Err(format!("{}: not the frame's size", path.display()));
        }
        let mut map = ClassMap::new(&set.calibration);
        if !map.classify(RgbView::from(&img), table) {
            return Err(format!("{}: not the calibration's size", entry.file));
        }
        let (centre, rim) = (set.calibration.centre(), set.calibration.rim_radius_px());
        for ((u, v, _), given) in img.enumerate_pixels().zip((0..).map(|i| map.at(i))) {
            let l = labels.get_pixel(u, v);
            let surface = Surface::from_u8(l.0[0])
                .ok_or_else(|| format!("{}: {} is no surface", path.display(), l.0[0]))?;
            if matches!(
                surface,
                Surface::OwnBody | Surface::OutsideMirror | Surface::Kicker
            ) {
                continue;
            }
            let truth = surface.class();
            out.confusion[surface as usize][given as usize] += 1;
            if given != truth {
                let near = neighbours(&labels, u, v);
                out.at_edge[surface as usize][given as usize] += u64::from(near.contains(&true));
                let rho = (f64::from(u) - centre.u).hypot(f64::from(v) - centre.v);
                out.at_rim[surface as usize][given as usize] += u64::from(rho > rim - RIM_PX);
                let row = &mut out.beside[surface as usize][given as usize];
                for (n, b) in row.iter_mut().zip(near) {
                    *n += u64::from(b);
                }
            }
            for (k, c) in ColourClass::KNOWN.iter().enumerate() {
                let counts = &mut out.classes[k];
                counts.truth += u64::from(truth == *c);
                counts.given += u64::from(given == *c);
                counts.both += u64::from(truth == *c && given == *c);
            }
        }
        out.frames += 1;
    }
    Ok(out)
}

/// The score as a table.
#[must_use]
pub fn table(score: &Score) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "colour classes over {} frames, against the renderer's class of each pixel:",
        score.frames
    );
    let _ = writeln!(
        s,
        "{:<8} {:>10} {:>9} {:>10}",
        "class", "pixels", "recall%", "precision%"
    );
    for (c, n) in ColourClass::KNOWN.iter().zip(&score.classes) {
        let _ = writeln!(
            s,
            "{:<8} {:>10} {:>9.2} {:>10.2}",
            format!("{c:?}"),
            n.truth,
            100.0 * n.recall(),
            100.0 * n.precision()
        );
    }
    // Where the mistakes are: each surface given another class than its own,
    // when that is at least 0.01 % of the scored pixels, or 1 % of the pixels
    // given that class or of those that are the surface's class (a small
    // class's precision and recall turn on a few hundred pixels).
    let total: u64 = score.classes.iter().map(|c| c.truth).sum();
    let counts = |c: ColourClass| {
        ColourClass::KNOWN
            .iter()
            .position(|k| *k == c)
            .map(|k| score.classes[k])
    };
    for (surface, row) in Surface::ALL.iter().zip(&score.confusion) {
        for (class, n) in ColourClass::ALL.iter().zip(row) {
            let small = counts(*class).is_some_and(|c| *n * 100 >= c.given)
                || counts(surface.class()).is_some_and(|c| *n * 100 >= c.truth);
            if *class != surface.class() && (*n * 10_000 >= total || small) && *n > 0 {
                let beside = &score.beside[*surface as usize][*class as usize];
                let near: Vec<String> = Surface::ALL
                    .iter()
                    .zip(beside)
                    .filter(|(_, b)| **b > 0)
                    .map(|(o, b)| format!("{o:?} {b}"))
                    .collect();
                let _ = write!(s, "  {surface:?} given {class:?}: {n} pixels");
                if !near.is_empty() {
                    let _ = write!(
                        s,
                        ", {} at an edge (within {EDGE_PX} px of: {})",
                        score.at_edge[*surface as usize][*class as usize],
                        near.join(", ")
                    );
                }
                let _ = writeln!(s);
            }
        }
    }
    // The goals' missed pixels, every one (a goal is small: its recall
    // turns on tens of pixels), by the class given, how many of those lie
    // at the rim, and the surfaces beside them.
    for surface in [Surface::BlueGoal, Surface::YellowGoal] {
        let (k, own) = (surface as usize, surface.class());
        let given: Vec<String> = ColourClass::ALL
            .iter()
            .filter(|c| **c != own && score.confusion[k][**c as usize] > 0)
            .map(|c| {
                let (n, rim) = (
                    score.confusion[k][*c as usize],
                    score.at_rim[k][*c as usize],
                );
                format!("{c:?} {n} ({rim} at the rim)")
            })
            .collect();
        if given.is_empty() {
            continue;
        }
        let near: Vec<String> = Surface::ALL
            .iter()
            .map(|o| {
                let n: u64 = ColourClass::ALL
                    .iter()
                    .filter(|c| **c != own)
                    .map(|c| score.beside[k][*c as usize][*o as usize])
                    .sum();
                (o, n)
            })
            .filter(|(_, n)| *n > 0)
            .map(|(o, n)| format!("{o:?} {n}"))
            .collect();
        let missed: u64 = ColourClass::ALL
            .iter()
            .filter(|c| **c != own)
            .map(|c| score.confusion[k][*c as usize])
            .sum();
        let _ = writeln!(
            s,
            "  {surface:?} missed {missed}: given {}; within {EDGE_PX} px of: {}",
            given.join(", "),
            if near.is_empty() {
                "none".to_owned()
            } else {
                near.join(", ")
            }
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f1_counts_both_kinds_of_error() {
        // The fixed thresholds' kind of table: few missed, many wrongly given.
        let biased = ClassCounts {
            truth: 10_000,
            given: 10_900,
            both: 9_990,
        };
        // Four times the misses, a tenth of the wrongly given.
        let fitted = ClassCounts {
            truth: 10_000,
            given: 10_051,
            both: 9_960,
        };
        assert_eq!((biased.errors(), fitted.errors()), (920, 131));
        assert!(fitted.recall() < biased.recall());
        assert!(fitted.at_least_as_well_as(&biased));
        assert!(!biased.at_least_as_well_as(&fitted));
        // Worse both ways loses.
        let worse = ClassCounts {
            truth: 10_000,
            given: 11_000,
            both: 9_900,
        };
        assert!(!worse.at_least_as_well_as(&biased));
        let f = biased.f1().unwrap_or(f64::NAN);
        assert!((f - 2.0 * 9_990.0 / 20_900.0).abs() < 1e-12, "{f}");
        // A class absent and never given is no loss; given where absent is.
        let none = ClassCounts::default();
        assert_eq!(none.f1(), None);
        assert!(none.at_least_as_well_as(&biased));
        assert!(none.at_least_as_well_as(&none));
        let stray = ClassCounts {
            truth: 0,
            given: 5,
            both: 0,
        };
        assert!(!stray.at_least_as_well_as(&none));
    }

    #[test]
    fn the_goals_missed_pixels_are_listed_with_the_rim_and_their_neighbours() {
        let mut score = Score::default();
        let (goal, black, unknown) = (
            Surface::BlueGoal as usize,
            ColourClass::Black as usize,
            ColourClass::Unknown as usize,
        );
        score.classes[2].truth = 1000;
        score.confusion[goal][ColourClass::Blue as usize] = 995;
        score.confusion[goal][black] = 3;
        score.confusion[goal][unknown] = 2;
        score.at_rim[goal][black] = 2;
        score.beside[goal][black][Surface::OutsideMirror as usize] = 2;
        score.beside[goal][unknown][Surface::GoalOuter as usize] = 2;
        score.beside[goal][black][Surface::Robot as usize] = 1;
        let text = table(&score);
        assert!(
            text.contains(
                "BlueGoal missed 5: given Unknown 2 (0 at the rim), Black 3 (2 at the rim); within 2 px of: OutsideMirror 2, GoalOuter 2, Robot 1"
            ),
            "{text}"
        );
        // A goal with none missed gets no line.
        assert!(!text.contains("YellowGoal missed"), "{text}");
    }

    #[test]
    fn an_edge_pixel_knows_the_surfaces_beside_it() {
        // Carpet with a ball pixel at (4, 4) and a line from column 8.
        let mut labels = image::GrayImage::from_pixel(10, 10, image::Luma([Surface::Carpet as u8]));
        labels.put_pixel(4, 4, image::Luma([Surface::Ball as u8]));
        for v in 0..10 {
            labels.put_pixel(8, v, image::Luma([Surface::Line as u8]));
            labels.put_pixel(9, v, image::Luma([Surface::Line as u8]));
        }
        let near = neighbours(&labels, 6, 4);
        assert!(near[Surface::Ball as usize] && near[Surface::Line as usize]);
        assert!(!near[Surface::Carpet as usize]);
        let near = neighbours(&labels, 1, 9);
        assert!(!near.contains(&true), "{near:?}");
        let near = neighbours(&labels, 4, 4);
        assert!(near[Surface::Carpet as usize] && !near[Surface::Ball as usize]);
    }
}
