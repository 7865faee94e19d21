//! 8-connected blobs of one colour class inside the mirror annulus, found in
//! reused buffers (no allocation after the first frames): one pass over the
//! classified annulus ([`ClassMap`]) finds the class's pixels, then a flood fill
//! runs over those only (few in any frame).

use crate::calib::Calibration;
use crate::classes::ClassMap;
use crate::colour::ColourClass;

/// Reused buffers of the blob search.
#[derive(Clone, Debug)]
pub(crate) struct BlobFinder {
    width: u32,
    height: u32,
    /// 1 = of the class and unvisited, 2 = visited, 0 = anything else; reset after each frame.
    mask: Vec<u8>,
    /// Pixels (u, v) waiting to be visited.
    stack: Vec<(u32, u32)>,
    members: Vec<u32>,
}

impl BlobFinder {
    /// Buffers for frames of `calibration`'s size.
    pub(crate) fn new(calibration: &Calibration) -> Self {
        let (width, height) = (calibration.width_px(), calibration.height_px());
        Self {
            width,
            height,
            mask: vec![0; width as usize * height as usize],
            stack: Vec::new(),
            members: Vec::new(),
        }
    }

    /// Calls `blob` with the pixel indices (v·width + u) of every 8-connected
    /// blob of `class` in the classified annulus. `false` (no call) when the map
    /// does not have the finder's size.
    pub(crate) fn for_each(
        &mut self,
        classes: &ClassMap,
        class: ColourClass,
        mut blob: impl FnMut(&[u32]),
    ) -> bool {
        let crate::ImageSize {
            width: w,
            height: h,
        } = classes.size();
        if (w, h) != (self.width, self.height) {
            return false;
        }
        // Mark the class's pixels without a branch per pixel (how many there
        // are, and how scattered, then costs nothing), then start a fill at
        // every marked pixel not yet visited, in row-major order.
        for &(start, end) in classes.spans() {
            if let Some(mask) = self.mask.get_mut(start as usize..end as usize) {
                for (m, &c) in mask.iter_mut().zip(classes.run(start, end)) {
                    *m = u8::from(c == class);
                }
            }
        }
        for &(start, end) in classes.spans() {
            for seed in start..end {
                if self.mask.get(seed as usize) != Some(&1) {
                    continue;
                }
                self.mask[seed as usize] = 2;
                self.stack.clear();
                self.members.clear();
                // The stack holds (u, v): no division per pixel, one per blob.
                self.stack.push((seed % w, seed / w));
                while let Some((u, v)) = self.stack.pop() {
                    self.members.push(v * w + u);
                    let (u0, u1) = (u.saturating_sub(1), (u + 1).min(w - 1));
                    for nv in v.saturating_sub(1)..=(v + 1).min(h - 1) {
                        let row = nv as usize * w as usize;
                        for nu in u0..=u1 {
                            if let Some(m) = self.mask.get_mut(row + nu as usize)
                                && *m == 1
                            {
                                *m = 2;
                                self.stack.push((nu, nv));
                            }
                        }
                    }
                }
                blob(&self.members);
            }
        }
        for &(start, end) in classes.spans() {
            if let Some(mask) = self.mask.get_mut(start as usize..end as usize) {
                mask.fill(0);
            }
        }
        true
    }
}
