//! Power of the two-sided rank-sum test by simulation from observed samples: for n agents per
//! group, draw n agents with replacement from each observed cell, test, and count how often
//! p < α. The number of agents a cell's observed effect needs for a given power is the smallest
//! such n. The paper runs 20 agents per L; this says which of its cells that number detects
//! reliably.

use crate::rank_sum::{RankedPool, rank_sum_z, two_sided_normal};
use crate::summary::{StatsError, check};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;

/// How to estimate power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerConfig {
    /// Significance level of the two-sided test.
    pub alpha: f64,
    /// Power sought by [`agents_for_power`].
    pub target: f64,
    /// Simulated experiments per sample size.
    pub simulations: usize,
    /// Seed of the simulation stream.
    pub seed: u64,
    /// Largest number of agents per group [`agents_for_power`] tries.
    pub max_agents: usize,
}

impl Default for PowerConfig {
    fn default() -> Self {
        PowerConfig {
            alpha: 0.05,
            target: 0.8,
            simulations: 1_000,
            seed: 0,
            max_agents: 200,
        }
    }
}

/// The share of `config.simulations` simulated experiments with `n` agents per group, drawn
/// with replacement from `x` and from `y`, in which `scipy.stats.ranksums` gives p < α. Every
/// n uses the same seed (common random numbers), so power is smooth in n.
pub fn rank_sum_power(
    x: &[f64],
    y: &[f64],
    n: usize,
    config: &PowerConfig,
) -> Result<f64, StatsError> {
    check(x, "x")?;
    check(y, "y")?;
    if n == 0 || config.simulations == 0 {
        return Err(StatsError::Shape(
            "power needs n > 0 and simulations > 0".into(),
        ));
    }
    // Each experiment is `scipy.stats.ranksums` of n draws from x against n from y, drawn in
    // that order from one stream; the pool ranks them by counting (the same bits as ranking
    // the drawn values, `RankedPool`).
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut pool = RankedPool::new(x, y);
    let mut hits = 0usize;
    for _ in 0..config.simulations {
        pool.redraw(&mut rng, n, n);
        let z = rank_sum_z(pool.rank_sum_of_x(), n, n);
        if two_sided_normal(z) < config.alpha {
            hits += 1;
        }
    }
    Ok(hits as f64 / config.simulations as f64)
}

/// The smallest number of agents per group (2 ..= `config.max_agents`) whose simulated power
/// reaches `config.target`, found by doubling and bisection (power is taken as non-decreasing
/// in n); `None` if even `max_agents` falls short.
pub fn agents_for_power(
    x: &[f64],
    y: &[f64],
    config: &PowerConfig,
) -> Result<Option<usize>, StatsError> {
    let enough = |n: usize| -> Result<bool, StatsError> {
        Ok(rank_sum_power(x, y, n, config)? >= config.target)
    };
    let max = config.max_agents.max(2);
    let (mut lo, mut hi) = (1usize, 2usize);
    while !enough(hi)? {
        if hi >= max {
            return Ok(None);
        }
        lo = hi;
        hi = (hi * 2).min(max);
    }
    // enough(hi), and not enough(lo) unless lo = 1 (never tested).
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if enough(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bootstrap::draw_index;
    use crate::rank_sum::rank_sum;

    /// The simulation as written first: draw the values, then rank them with `rank_sum`.
    fn power_by_sorting(x: &[f64], y: &[f64], n: usize, config: &PowerConfig) -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let mut hits = 0usize;
        for _ in 0..config.simulations {
            let a: Vec<f64> = (0..n).map(|_| x[draw_index(&mut rng, x.len())]).collect();
            let b: Vec<f64> = (0..n).map(|_| y[draw_index(&mut rng, y.len())]).collect();
            if rank_sum(&a, &b).unwrap().p_value < config.alpha {
                hits += 1;
            }
        }
        hits as f64 / config.simulations as f64
    }

    #[test]
    fn counting_ranks_gives_the_power_of_ranking_the_drawn_values() {
        // Failure rates with ties (multiples of 1/20), a signed zero, and distinct values.
        let x: Vec<f64> = (0..20).map(|i| f64::from(i % 6) / 20.0).collect();
        let mut y: Vec<f64> = (0..17).map(|i| f64::from(i % 9 + 2) / 20.0).collect();
        y.extend([-0.0, 0.0, 0.123]);
        for (n, seed) in [(2, 0), (7, 1), (20, 2), (53, 3)] {
            let config = PowerConfig {
                simulations: 300,
                seed,
                ..PowerConfig::default()
            };
            let want = power_by_sorting(&x, &y, n, &config);
            assert_eq!(rank_sum_power(&x, &y, n, &config).unwrap(), want, "n = {n}");
        }
    }

    #[test]
    fn no_effect_has_power_alpha_and_separated_samples_need_few_agents() {
        let x: Vec<f64> = (0..20).map(|i| f64::from(i) / 20.0).collect();
        let cfg = PowerConfig::default();
        let null = rank_sum_power(&x, &x, 20, &cfg).unwrap();
        assert!((0.02..0.09).contains(&null), "{null}");
        let y: Vec<f64> = x.iter().map(|v| v + 10.0).collect();
        // Complete separation: n = 3 per group gives |z| = 4.5 / √5.25 = 1.96, p = 0.0495 < 0.05;
        // n = 2 gives |z| = 1.55, p = 0.12.
        assert_eq!(agents_for_power(&x, &y, &cfg).unwrap(), Some(3));
        assert_eq!(
            agents_for_power(
                &x,
                &x,
                &PowerConfig {
                    max_agents: 50,
                    ..cfg
                }
            )
            .unwrap(),
            None
        );
        assert_eq!(
            rank_sum_power(&x, &y, 7, &cfg).unwrap(),
            rank_sum_power(&x, &y, 7, &cfg).unwrap()
        );
    }
}
