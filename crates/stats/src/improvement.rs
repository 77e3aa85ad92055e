//! The probability of improvement (rliable's `probability_of_improvement`; Agarwal et al. 2021,
//! section 4): how likely a run of one algorithm beats a run of another, an effect size with a
//! meaning that a difference of means lacks.
//!
//! In feedfreq's tables lower failure rates are better, so the tables report
//! `probability_of_improvement(baseline, treated)`: the chance that an agent at L = 0 has a
//! *higher* failure rate than an agent at the treated L, i.e. that the treated L improves on it.

use crate::rank_sum::pooled_ranks;

/// P(X > Y) + ½ P(X = Y) for one draw of each sample, = U₁ / (n m) with U₁ the Mann–Whitney
/// statistic of `x` (as `scipy.stats.mannwhitneyu(x, y).statistic / (n m)`), and exactly 0.5
/// when the two samples are identical. NaN if either sample is empty or holds a NaN.
pub fn probability_of_improvement(x: &[f64], y: &[f64]) -> f64 {
    if x.is_empty() || y.is_empty() || x.iter().chain(y).any(|v| v.is_nan()) {
        return f64::NAN;
    }
    if x == y {
        return 0.5;
    }
    let (ranks, _) = pooled_ranks(x, y);
    let (n, m) = (x.len(), y.len());
    let r1: f64 = ranks[..n].iter().sum();
    let u1 = r1 - (n * (n + 1)) as f64 / 2.0;
    u1 / (n * m) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_wins_and_half_ties() {
        assert_eq!(probability_of_improvement(&[3.0, 4.0], &[1.0, 2.0]), 1.0);
        assert_eq!(probability_of_improvement(&[1.0, 2.0], &[3.0, 4.0]), 0.0);
        // x = [2], y = [1, 2, 3]: beats 1, ties 2, loses to 3 → (1 + 0.5) / 3.
        assert_eq!(probability_of_improvement(&[2.0], &[1.0, 2.0, 3.0]), 0.5);
        assert_eq!(
            probability_of_improvement(&[5.0, 1.0, 3.0], &[5.0, 1.0, 3.0]),
            0.5
        );
        // A permutation is not "identical" as an array, but gives 0.5 all the same.
        assert_eq!(
            probability_of_improvement(&[1.0, 3.0, 5.0], &[5.0, 1.0, 3.0]),
            0.5
        );
        assert!(probability_of_improvement(&[], &[1.0]).is_nan());
    }
}
