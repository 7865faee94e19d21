//! How well a colour table classifies a rendered set: every pixel's class
//! against the renderer's own class of it (the set's `labels/`, written by
//! `render-set --labels`).

use std::fmt::Write as _;

use omnirender::Surface;
use omnivision::{ColourClass, ColourTable};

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
}

/// Per scored class, over the set's frames.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Score {
    /// Counts, in the order of [`ColourClass::KNOWN`].
    pub classes: [ClassCounts; ColourClass::KNOWN.len()],
    /// Pixels of each surface (by number) given each class (by number).
    pub confusion: [[u64; ColourClass::ALL.len()]; Surface::ALL.len()],
    /// Frames scored.
    pub frames: usize,
}

/// Scores `table` on `set`: every pixel that shows a classified surface (not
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
        for (p, l) in img.pixels().zip(labels.pixels()) {
            let surface = Surface::from_u8(l.0[0])
                .ok_or_else(|| format!("{}: {} is no surface", path.display(), l.0[0]))?;
            if matches!(
                surface,
                Surface::OwnBody | Surface::OutsideMirror | Surface::Kicker
            ) {
                continue;
            }
            let truth = surface.class();
            let given = table.class(p.0[0], p.0[1], p.0[2]);
            out.confusion[surface as usize][given as usize] += 1;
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
    // when that is at least 0.01 % of the scored pixels.
    let total: u64 = score.classes.iter().map(|c| c.truth).sum();
    for (surface, row) in Surface::ALL.iter().zip(&score.confusion) {
        for (class, n) in ColourClass::ALL.iter().zip(row) {
            if *class != surface.class() && *n * 10_000 >= total && *n > 0 {
                let _ = writeln!(s, "  {surface:?} given {class:?}: {n} pixels");
            }
        }
    }
    s
}
