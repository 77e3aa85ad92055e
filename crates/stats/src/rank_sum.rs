//! Two-sample rank tests: the Wilcoxon rank-sum test the paper uses, and the Mann–Whitney U test,
//! each as SciPy computes it (`scipy.stats.ranksums`, `scipy.stats.mannwhitneyu`).
//!
//! When they differ: both rank the pooled sample with mid-ranks, and U of x equals the rank sum
//! of x minus n₁(n₁+1)/2, so they measure the same thing. `rank_sum` always uses the normal
//! approximation of the rank sum *without* tie or continuity correction; `mann_whitney_u` uses
//! the exact null distribution when either sample has at most 8 values and there are no ties,
//! and otherwise the normal approximation *with* tie and continuity correction. For 20 vs 20
//! agents with ties (failure rates are multiples of 1/N) the two p-values typically differ in
//! the second digit; for small samples the exact p-value can differ a lot.
//!
//! Written here because no crate of the dependency list has `ranksums`, and statrs'
//! `mannwhitneyu` enumerates combinations in its exact path (it hangs for 5 vs 1000 values) and
//! takes p as `1 − cdf`, losing precision below 1e-16. Distributions come from statrs.

use crate::bootstrap::draw_index;
use crate::summary::{StatsError, check};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ContinuousCDF, Normal};

/// A test statistic and its two-sided p-value, named as SciPy names them.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestResult {
    /// The test statistic (z for the rank-sum test, U of x for Mann–Whitney).
    pub statistic: f64,
    /// Two-sided p-value.
    pub p_value: f64,
}

/// Mid-ranks (1-based) of the pooled sample `x ++ y`, and the tie group sizes.
pub(crate) fn pooled_ranks(x: &[f64], y: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
    let mut order: Vec<usize> = (0..pooled.len()).collect();
    order.sort_by(|&a, &b| pooled[a].total_cmp(&pooled[b]));
    let mut ranks = vec![0.0; pooled.len()];
    let mut ties = Vec::new();
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && pooled[order[j]] == pooled[order[i]] {
            j += 1;
        }
        // Positions i..j (0-based) share the mean of ranks i+1 ..= j.
        let mid = (i + 1 + j) as f64 / 2.0;
        for &k in &order[i..j] {
            ranks[k] = mid;
        }
        ties.push(j - i);
        i = j;
    }
    (ranks, ties)
}

/// Two fixed samples pooled and ranked once, for rank statistics of many draws with replacement
/// from them (power simulation, bootstrap resamples): each drawn value is counted in its tie
/// group of the pool, and the rank sum of the x draws is read off the counts, O(draws + groups)
/// per draw and no allocation, where [`pooled_ranks`] sorts every draw.
///
/// Equal to [`pooled_ranks`] on the drawn values bit for bit: both group values by `==` after a
/// `total_cmp` sort, give group members the mid-rank of its positions, and every partial sum of
/// mid-ranks is a multiple of ½ far below 2⁵³, so the order of summation cannot change it.
pub(crate) struct RankedPool {
    /// The tie group (in ascending order of value) of each value of x, then of each of y.
    group_of_x: Vec<usize>,
    group_of_y: Vec<usize>,
    /// Draws of x and of y per group since the last [`RankedPool::clear`].
    drawn_x: Vec<u64>,
    drawn_y: Vec<u64>,
}

impl RankedPool {
    pub(crate) fn new(x: &[f64], y: &[f64]) -> Self {
        let pooled: Vec<f64> = x.iter().chain(y).copied().collect();
        let mut order: Vec<usize> = (0..pooled.len()).collect();
        order.sort_by(|&a, &b| pooled[a].total_cmp(&pooled[b]));
        let mut group = vec![0; pooled.len()];
        let mut groups = 0;
        for (pos, &k) in order.iter().enumerate() {
            if pos > 0 && pooled[k] != pooled[order[pos - 1]] {
                groups += 1;
            }
            group[k] = groups;
        }
        let groups = if pooled.is_empty() { 0 } else { groups + 1 };
        let group_of_y = group.split_off(x.len());
        RankedPool {
            group_of_x: group,
            group_of_y,
            drawn_x: vec![0; groups],
            drawn_y: vec![0; groups],
        }
    }

    /// Forgets the draws, then draws `n` values of x and then `m` of y with replacement from
    /// `rng` (in that order, each as `bootstrap::draw_index`).
    pub(crate) fn redraw(&mut self, rng: &mut ChaCha8Rng, n: usize, m: usize) {
        self.clear();
        let (nx, ny) = (self.group_of_x.len(), self.group_of_y.len());
        for _ in 0..n {
            self.draw_x(draw_index(rng, nx));
        }
        for _ in 0..m {
            self.draw_y(draw_index(rng, ny));
        }
    }

    /// Forgets the draws.
    pub(crate) fn clear(&mut self) {
        self.drawn_x.fill(0);
        self.drawn_y.fill(0);
    }

    /// Draws the value `x[i]`.
    pub(crate) fn draw_x(&mut self, i: usize) {
        self.drawn_x[self.group_of_x[i]] += 1;
    }

    /// Draws the value `y[j]`.
    pub(crate) fn draw_y(&mut self, j: usize) {
        self.drawn_y[self.group_of_y[j]] += 1;
    }

    /// The sum of the mid-ranks of the x draws among all draws.
    pub(crate) fn rank_sum_of_x(&self) -> f64 {
        let (mut below, mut r1) = (0u64, 0.0);
        for (&a, &b) in self.drawn_x.iter().zip(&self.drawn_y) {
            let tied = a + b;
            if tied > 0 {
                // Positions below..below+tied (0-based) share the mean of ranks below+1 ..= below+tied.
                let mid = (2 * below + 1 + tied) as f64 / 2.0;
                r1 += a as f64 * mid;
                below += tied;
            }
        }
        r1
    }
}

/// z of the rank sum `r1` of n₁ values among n₁ + n₂ (no tie or continuity correction).
pub(crate) fn rank_sum_z(r1: f64, n1: usize, n2: usize) -> f64 {
    let (n1, n2) = (n1 as f64, n2 as f64);
    let expected = n1 * (n1 + n2 + 1.0) / 2.0;
    (r1 - expected) / (n1 * n2 * (n1 + n2 + 1.0) / 12.0).sqrt()
}

/// Two-sided p-value of a standard normal statistic: `2 · sf(|z|)` (the survival function keeps
/// precision in the far tail).
pub(crate) fn two_sided_normal(z: f64) -> f64 {
    (2.0 * Normal::standard().sf(z.abs())).min(1.0)
}

/// The Wilcoxon rank-sum test, as `scipy.stats.ranksums(x, y)`: z of the rank sum of x
/// (mid-ranks), normal approximation, no tie or continuity correction, two-sided.
///
/// `z = (R₁ − n₁(n₁+n₂+1)/2) / √(n₁n₂(n₁+n₂+1)/12)`
pub fn rank_sum(x: &[f64], y: &[f64]) -> Result<TestResult, StatsError> {
    check(x, "x")?;
    check(y, "y")?;
    let (ranks, _) = pooled_ranks(x, y);
    let r1: f64 = ranks[..x.len()].iter().sum();
    let z = rank_sum_z(r1, x.len(), y.len());
    Ok(TestResult {
        statistic: z,
        p_value: two_sided_normal(z),
    })
}

/// The Mann–Whitney U test, as `scipy.stats.mannwhitneyu(x, y)` with its defaults
/// (two-sided, `method="auto"`, continuity correction): `statistic` is U of x.
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> Result<TestResult, StatsError> {
    check(x, "x")?;
    check(y, "y")?;
    let (n1, n2) = (x.len(), y.len());
    let (ranks, ties) = pooled_ranks(x, y);
    let r1: f64 = ranks[..n1].iter().sum();
    let u1 = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let u2 = (n1 * n2) as f64 - u1;
    let u = u1.max(u2);
    let has_ties = ties.iter().any(|&t| t > 1);
    let p_value = if (n1 <= 8 || n2 <= 8) && !has_ties {
        (2.0 * exact_sf(u.round() as usize, n1, n2)).min(1.0)
    } else {
        let (n1, n2) = (n1 as f64, n2 as f64);
        let n = n1 + n2;
        let tie_term: f64 = ties.iter().map(|&t| (t * t * t - t) as f64).sum();
        let s = (n1 * n2 / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)))).sqrt();
        if s == 0.0 {
            1.0 // every value tied: no evidence either way
        } else {
            let z = (u - n1 * n2 / 2.0 - 0.5) / s;
            (2.0 * Normal::standard().sf(z)).clamp(0.0, 1.0)
        }
    };
    Ok(TestResult {
        statistic: u1,
        p_value,
    })
}

/// `P(U ≥ k)` under the null for samples of sizes `m` and `n` without ties.
///
/// The number of arrangements with U = j is the coefficient of qʲ in the Gaussian binomial
/// `[m+n choose m]_q = Π_{i=1..s} (1 − q^{L+i}) / (1 − q^i)` with s = min(m, n), L = max(m, n);
/// each factor is applied in place (multiply, then divide by a geometric series), so the cost
/// is O(s · m n) and unbalanced sizes such as 5 vs 1000 stay fast.
fn exact_sf(k: usize, m: usize, n: usize) -> f64 {
    let (small, large) = (m.min(n), m.max(n));
    let len = small * large + 1;
    let mut c = vec![0.0f64; len];
    c[0] = 1.0;
    for i in 1..=small {
        let up = large + i;
        for j in (up..len).rev() {
            c[j] -= c[j - up];
        }
        for j in i..len {
            c[j] += c[j - i];
        }
    }
    let total: f64 = c.iter().sum();
    if k >= len {
        return 0.0;
    }
    c[k..].iter().sum::<f64>() / total
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn exact_distribution_of_three_against_three() {
        // U for m = n = 3 takes 0..=9 with counts 1,1,2,3,3,3,3,2,1,1 (20 arrangements).
        let counts = [1.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0, 2.0, 1.0, 1.0];
        for k in 0..10 {
            let want: f64 = counts[k..].iter().sum::<f64>() / 20.0;
            assert!((exact_sf(k, 3, 3) - want).abs() < 1e-15, "k = {k}");
        }
    }

    #[test]
    fn exact_path_is_fast_for_unbalanced_samples() {
        let x: Vec<f64> = (0..5).map(|i| i as f64 * 0.5 + 1000.0).collect();
        let y: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let start = std::time::Instant::now();
        let r = mann_whitney_u(&x, &y).unwrap();
        assert!(start.elapsed().as_secs_f64() < 1.0);
        // x lies above every y: U = 5000, and P(U = 5000) = 1 / C(1005, 5).
        assert_eq!(r.statistic, 5000.0);
        let combos = (0..5).fold(1.0, |acc, i| acc * (1005 - i) as f64 / (i + 1) as f64);
        assert!((r.p_value - 2.0 / combos).abs() / (2.0 / combos) < 1e-9);
    }

    #[test]
    fn mid_ranks_for_ties() {
        let (ranks, ties) = pooled_ranks(&[1.0, 2.0, 2.0], &[2.0, 3.0]);
        assert_eq!(ranks, [1.0, 3.0, 3.0, 3.0, 5.0]);
        assert_eq!(ties, [1, 3, 1]);
    }

    #[test]
    fn all_tied_samples_give_p_one() {
        let r = mann_whitney_u(&[0.5; 10], &[0.5; 12]).unwrap();
        assert_eq!(r.p_value, 1.0);
        let r = rank_sum(&[0.5; 10], &[0.5; 12]).unwrap();
        assert_eq!((r.statistic, r.p_value), (0.0, 1.0));
    }

    fn samples() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
        (
            proptest::collection::vec(-100.0f64..100.0, 1..30),
            proptest::collection::vec(-100.0f64..100.0, 1..30),
        )
    }

    proptest! {
        #[test]
        fn p_values_are_probabilities((x, y) in samples()) {
            for r in [rank_sum(&x, &y).unwrap(), mann_whitney_u(&x, &y).unwrap()] {
                prop_assert!((0.0..=1.0).contains(&r.p_value), "{r:?}");
            }
        }

        #[test]
        fn a_ranked_pool_counts_the_rank_sum_of_sorting_its_draws(
            (x, y) in samples(),
            picks in proptest::collection::vec((0usize..1000, 0usize..1000), 1..60),
        ) {
            // Rounded to a coarse grid, so that draws tie often.
            let coarse = |v: &Vec<f64>| v.iter().map(|a| (a / 25.0).round()).collect::<Vec<_>>();
            let (x, y) = (coarse(&x), coarse(&y));
            let mut pool = RankedPool::new(&x, &y);
            let split = picks.len() / 2 + 1;
            let (a, b): (Vec<f64>, Vec<f64>) = (
                picks[..split].iter().map(|&(i, _)| x[i % x.len()]).collect(),
                picks[split..].iter().map(|&(_, j)| y[j % y.len()]).collect(),
            );
            for _ in 0..2 {
                pool.clear();
                picks[..split].iter().for_each(|&(i, _)| pool.draw_x(i % x.len()));
                picks[split..].iter().for_each(|&(_, j)| pool.draw_y(j % y.len()));
                let (ranks, _) = pooled_ranks(&a, &b);
                let want: f64 = ranks[..a.len()].iter().sum();
                prop_assert_eq!(pool.rank_sum_of_x().to_bits(), want.to_bits());
            }
        }

        #[test]
        fn swapping_negates_z_and_keeps_p((x, y) in samples()) {
            let (a, b) = (rank_sum(&x, &y).unwrap(), rank_sum(&y, &x).unwrap());
            prop_assert!((a.statistic + b.statistic).abs() < 1e-9);
            prop_assert!((a.p_value - b.p_value).abs() < 1e-12);
            let (a, b) = (mann_whitney_u(&x, &y).unwrap(), mann_whitney_u(&y, &x).unwrap());
            prop_assert!((a.statistic + b.statistic - (x.len() * y.len()) as f64).abs() < 1e-9);
            prop_assert!((a.p_value - b.p_value).abs() < 1e-12);
        }

        #[test]
        fn a_far_shift_drives_p_towards_zero(x in proptest::collection::vec(0.0f64..1.0, 12..30)) {
            let y: Vec<f64> = x.iter().map(|v| v + 1e6).collect();
            let n = x.len() as f64;
            // Complete separation: R₁ − E = −n²/2, z = −(n²/2) / √(n²(2n+1)/12); at n = 12,
            // z = −4.16 and p = 3.2e-5, and p only falls as n grows.
            prop_assert!(rank_sum(&x, &y).unwrap().p_value < 4e-5);
            prop_assert!(mann_whitney_u(&x, &y).unwrap().p_value < 1e-4);
            let r = rank_sum(&x, &y).unwrap();
            prop_assert!((r.statistic + n * n / 2.0 / (n * n * (2.0 * n + 1.0) / 12.0).sqrt()).abs() < 1e-9);
        }
    }
}
