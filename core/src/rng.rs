//! A small deterministic random number generator for seeded perturbations.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// SplitMix64: small, fast, deterministic; good enough for test perturbations and seeds.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// A generator that is a pure function of `keys` (e.g. seed, step, stable cell id): the same
    /// keys give the same numbers whatever else was drawn, so a process that draws from it keeps
    /// no state a checkpoint would need.
    pub fn keyed(keys: &[u64]) -> Self {
        let mut h = 0x243F_6A88_85A3_08D3_u64;
        for &k in keys {
            h = SplitMix64::new(h ^ k).next_u64();
        }
        Self(h)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [−a, a].
    pub fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * self.uniform() - 1.0)
    }
    /// A vector with components uniform in [−a, a].
    pub fn vector(&mut self, a: f64) -> V3 {
        V3::new(self.symmetric(a), self.symmetric(a), self.symmetric(a))
    }
}
