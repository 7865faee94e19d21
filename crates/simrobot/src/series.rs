//! A [`Series`] in play: the gap before each kick, the keeper's pose carried
//! from one run to the next, the ghosts its camera sees.

use field::{Goal, Point2, Pose2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{SimSetup, shot_seed};

use crate::SimRobotError;
use crate::script::Series;

/// Distinguishes the gap's and the ghosts' random streams from the shot's.
pub(crate) const GAP_SEED: u64 = 0x6761_7073;
const GHOST_SEED: u64 = 0x6768_6f73;

/// The state of a series between and across its runs.
#[derive(Debug)]
pub(crate) struct InGame {
    /// Physics steps of each gap.
    gap_steps: u64,
    /// Steps left of the gap before the next kick: `None` before it began,
    /// 0 once it is over.
    pub(crate) gap_left: Option<u64>,
    /// Where the keeper's body stood when the last run ended (`None` before
    /// the first shot: that one places it).
    pub(crate) keeper: Option<Pose2<Goal>>,
    ghost_rate: f64,
    ghosts: ChaCha8Rng,
    /// The own half, goal frame: x within ± this, y in [0, `half_length_m`).
    half_width_m: f64,
    half_length_m: f64,
}

impl InGame {
    /// `series` on `setup`'s physics; the ghosts seeded from `seed` (the
    /// world's) and the series' first index.
    pub(crate) fn new(series: &Series, setup: &SimSetup, seed: u64) -> Result<Self, SimRobotError> {
        let gap_s = bounds::finite_in("series.gap_s", series.gap_s, 0.0..=60.0)?;
        let ghost_rate = bounds::finite_in("series.ghost_rate", series.ghost_rate, 0.0..=1.0)?;
        Ok(Self {
            gap_steps: (gap_s / setup.dt_s).round() as u64,
            gap_left: None,
            keeper: None,
            ghost_rate,
            ghosts: ChaCha8Rng::seed_from_u64(shot_seed(
                seed ^ GHOST_SEED,
                series.first_index as u64,
            )),
            half_width_m: setup.ball.half_width_m,
            half_length_m: 0.5 * setup.ball.length_m,
        })
    }

    /// Whether the gap before the next kick is still to play: begins it if so.
    pub(crate) fn begin_gap(&mut self) -> bool {
        if self.gap_left.is_none() && self.gap_steps > 0 {
            self.gap_left = Some(self.gap_steps);
            true
        } else {
            self.gap_left = None;
            false
        }
    }

    /// A physics step of the gap in play (if one is) is done; true when that
    /// ended the gap.
    pub(crate) fn gap_stepped(&mut self) -> bool {
        match self.gap_left {
            Some(n) if n > 0 => {
                self.gap_left = Some(n - 1);
                n == 1
            }
            _ => false,
        }
    }

    /// A ghost for this measurement, at the configured rate.
    pub(crate) fn ghost(&mut self) -> Option<Point2<Goal>> {
        if self.ghost_rate > 0.0 && self.ghosts.random_range(0.0..1.0) < self.ghost_rate {
            Some(Point2::new(
                self.ghosts
                    .random_range(-self.half_width_m..self.half_width_m),
                self.ghosts.random_range(0.0..self.half_length_m),
            ))
        } else {
            None
        }
    }
}
