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
    seeds: Vec<u32>,
    stack: Vec<u32>,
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
            seeds: Vec::new(),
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
        let (w, h) = (classes.width(), classes.height());
        if (w, h) != (self.width, self.height) {
            return false;
        }
        self.seeds.clear();
        for &(start, end) in classes.spans() {
            for (i, &c) in (start..end).zip(classes.run(start, end)) {
                if c == class {
                    self.mask[i as usize] = 1;
                    self.seeds.push(i);
                }
            }
        }
        for k in 0..self.seeds.len() {
            let seed = self.seeds[k];
            if self.mask[seed as usize] != 1 {
                continue;
            }
            self.mask[seed as usize] = 2;
            self.stack.clear();
            self.members.clear();
            self.stack.push(seed);
            while let Some(i) = self.stack.pop() {
                self.members.push(i);
                let (u, v) = (i % w, i / w);
                for dv in -1i64..=1 {
                    for du in -1i64..=1 {
                        let (nu, nv) = (i64::from(u) + du, i64::from(v) + dv);
                        if nu < 0 || nv < 0 || nu >= i64::from(w) || nv >= i64::from(h) {
                            continue;
                        }
                        let j = (nv * i64::from(w) + nu) as usize;
                        if self.mask[j] == 1 {
                            self.mask[j] = 2;
                            self.stack.push(j as u32);
                        }
                    }
                }
            }
            blob(&self.members);
        }
        for &i in &self.seeds {
            self.mask[i as usize] = 0;
        }
        true
    }
}
