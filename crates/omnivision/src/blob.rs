//! 8-connected blobs of one colour class inside the mirror annulus, found in
//! reused buffers (no allocation after the first frames): one pass classifies
//! the annulus through the colour table, then a flood fill runs over the
//! class's pixels only (few in any frame).

use crate::calib::Calibration;
use crate::colour::{ColourClass, ColourTable};
use crate::view::RgbView;

/// Reused buffers of the blob search.
#[derive(Clone, Debug)]
pub(crate) struct BlobFinder {
    /// 1 = of the class and unvisited, 2 = visited, 0 = anything else; reset after each frame.
    mask: Vec<u8>,
    seeds: Vec<u32>,
    stack: Vec<u32>,
    members: Vec<u32>,
}

impl BlobFinder {
    /// Buffers for frames of `calibration`'s size.
    pub(crate) fn new(calibration: &Calibration) -> Self {
        let n = calibration.width_px() as usize * calibration.height_px() as usize;
        Self {
            mask: vec![0; n],
            seeds: Vec::new(),
            stack: Vec::new(),
            members: Vec::new(),
        }
    }

    /// Calls `blob` with the pixel indices (v·width + u) of every 8-connected
    /// blob of `class` in the annulus [ρ_body, ρ_rim]. `false` (no call) when
    /// the frame does not have the calibration's size.
    pub(crate) fn for_each(
        &mut self,
        frame: RgbView<'_>,
        cal: &Calibration,
        table: &ColourTable,
        class: ColourClass,
        mut blob: impl FnMut(&[u32]),
    ) -> bool {
        let (w, h) = (cal.width_px(), cal.height_px());
        if frame.width() != w || frame.height() != h || self.mask.len() != (w * h) as usize {
            return false;
        }
        let c = cal.centre();
        let (body2, rim2) = (cal.body_radius_px().powi(2), cal.rim_radius_px().powi(2));
        self.seeds.clear();
        for v in 0..h {
            let dv2 = (f64::from(v) - c.v).powi(2);
            if dv2 > rim2 {
                continue;
            }
            for u in 0..w {
                let rho2 = (f64::from(u) - c.u).powi(2) + dv2;
                if rho2 < body2 || rho2 > rim2 {
                    continue;
                }
                if frame
                    .pixel(u, v)
                    .is_some_and(|[r, g, b]| table.class(r, g, b) == class)
                {
                    let i = v * w + u;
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
