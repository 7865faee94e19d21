//! Seeded noise for the scenario tests.
#![allow(dead_code)]

use behaviour::scenarios::Noise;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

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
