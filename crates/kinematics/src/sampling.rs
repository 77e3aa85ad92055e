//! Seeded, portable random draws in joint space.
//!
//! Generator: ChaCha8 (`rand_chacha`), which is value-stable across versions and platforms
//! (unlike `StdRng`). Each purpose draws from its own stream of the run seed, so adding a draw in
//! one place never shifts another. Floats are made here from raw `u64`s (53 random mantissa
//! bits), so the values do not depend on a distribution crate's algorithm either.

use crate::condition::Condition;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// The generator used for every seeded draw of this crate.
pub type SeedRng = ChaCha8Rng;

/// Stream `stream_id` of the generator seeded with `seed`.
pub fn stream(seed: u64, stream_id: u64) -> SeedRng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream_id);
    rng
}

/// A uniform draw from [0, 1) with 53 random bits.
#[inline]
pub fn unit_interval<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Draws joint configurations uniformly within a condition's limits.
#[derive(Debug, Clone)]
pub struct JointSampler {
    rng: SeedRng,
}

impl JointSampler {
    pub fn new(rng: SeedRng) -> Self {
        JointSampler { rng }
    }

    /// Writes one configuration of the moving joints of `cond` into `q` (length `cond.dof()`).
    pub fn sample(&mut self, cond: &Condition, q: &mut [f64]) {
        for (x, &(lo, hi)) in q.iter_mut().zip(cond.limits()) {
            *x = lo + (hi - lo) * unit_interval(&mut self.rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_independent_and_reproducible() {
        let a: Vec<u64> = (0..4).map(|_| stream(1, 0).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(stream(1, 0).next_u64(), stream(1, 1).next_u64());
        assert_ne!(stream(1, 0).next_u64(), stream(2, 0).next_u64());
    }

    #[test]
    fn unit_interval_stays_in_range_and_has_the_right_mean() {
        let mut rng = stream(3, 0);
        let xs: Vec<f64> = (0..100_000).map(|_| unit_interval(&mut rng)).collect();
        assert!(xs.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
    }
}
