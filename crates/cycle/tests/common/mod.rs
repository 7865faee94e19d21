//! Test support: the scripted scenarios and seeded noise for them.
#![allow(dead_code)]

pub mod scenarios;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use scenarios::Noise;

/// ChaCha8 noise from a seed.
pub struct Seeded(pub ChaCha8Rng);

impl Seeded {
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }
}

impl Noise for Seeded {
    fn gaussian(&mut self) -> f64 {
        self.0.sample(StandardNormal)
    }
    fn uniform(&mut self) -> f64 {
        self.0.random::<f64>()
    }
}
