//! Percentile confidence intervals by stratified bootstrap, as rliable computes them (Agarwal et
//! al. 2021, section 4; rliable's `StratifiedBootstrap` / `StratifiedIndependentBootstrap` with
//! arch's percentile interval): every stratum — the agents of one cell — is resampled with
//! replacement to its own size, independently of the others, the statistic is recomputed on each
//! resample, and the interval is the two tail percentiles of those values (NumPy's linear
//! interpolation). The resamples are drawn from a seeded ChaCha8 stream, so an interval is the
//! same for the same data, seed and number of resamples on every machine.

use crate::aggregate::{iqm, trimmed_mean_of_sorted};
use crate::improvement::probability_of_improvement;
use crate::rank_sum::RankedPool;
use crate::summary::{StatsError, check};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// rliable's default number of bootstrap resamples.
pub const RLIABLE_RESAMPLES: usize = 2_000;

/// A point estimate and its percentile interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// The statistic on the observed samples.
    pub estimate: f64,
    /// Lower end of the interval.
    pub low: f64,
    /// Upper end of the interval.
    pub high: f64,
}

/// How to bootstrap: the number of resamples, the seed of the stream, the confidence level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bootstrap {
    /// Bootstrap resamples drawn.
    pub resamples: usize,
    /// Seed of the resampling stream.
    pub seed: u64,
    /// Two-sided confidence level, e.g. 0.95.
    pub level: f64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Bootstrap {
            resamples: RLIABLE_RESAMPLES,
            seed: 0,
            level: 0.95,
        }
    }
}

/// An index in `0..n` from 64 random bits (multiply-shift; the bias, below 2⁻⁵⁰ for any sample
/// size here, is far under the bootstrap's own noise).
pub(crate) fn draw_index(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

/// Fills `out` with a resample of `x` with replacement (same length).
fn resample_into(rng: &mut ChaCha8Rng, x: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.extend((0..x.len()).map(|_| x[draw_index(rng, x.len())]));
}

/// A sample sorted once, for statistics of the sorted order of many resamples: a resample of
/// indices is counted per sorted position and read off in order, which is the resample sorted
/// by `total_cmp` (values that compare equal there are the same bits).
struct SortedDraws {
    /// The sorted position of each value of the sample.
    position: Vec<usize>,
    sorted: Vec<f64>,
    /// Draws per sorted position since the last resample.
    drawn: Vec<usize>,
    /// The last resample, sorted.
    resample: Vec<f64>,
}

impl SortedDraws {
    fn new(x: &[f64]) -> Self {
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let mut position = vec![0; x.len()];
        for (pos, &i) in order.iter().enumerate() {
            position[i] = pos;
        }
        SortedDraws {
            position,
            sorted: order.iter().map(|&i| x[i]).collect(),
            drawn: vec![0; x.len()],
            resample: Vec::with_capacity(x.len()),
        }
    }

    /// [`iqm`] of a resample of the sample (same size) drawn from `rng` as `resample_into`.
    fn resample_iqm(&mut self, rng: &mut ChaCha8Rng) -> f64 {
        let n = self.sorted.len();
        self.drawn.fill(0);
        for _ in 0..n {
            self.drawn[self.position[draw_index(rng, n)]] += 1;
        }
        self.resample.clear();
        for (&v, &k) in self.sorted.iter().zip(&self.drawn) {
            self.resample.extend(std::iter::repeat_n(v, k));
        }
        trimmed_mean_of_sorted(&self.resample, n / 4)
    }
}

impl Bootstrap {
    /// The percentile interval of `statistic` over stratified resamples of `strata` (each
    /// stratum resampled to its own size, in order, from one stream).
    pub fn interval(
        &self,
        strata: &[&[f64]],
        statistic: impl Fn(&[&[f64]]) -> f64,
    ) -> Result<Interval, StatsError> {
        let mut buffers: Vec<Vec<f64>> =
            strata.iter().map(|s| Vec::with_capacity(s.len())).collect();
        self.interval_of_draws(strata, statistic(strata), |rng| {
            for (b, s) in buffers.iter_mut().zip(strata) {
                resample_into(rng, s, b);
            }
            let views: Vec<&[f64]> = buffers.iter().map(Vec::as_slice).collect();
            statistic(&views)
        })
    }

    /// The percentile interval around `estimate` of the values `resample` gives, each call
    /// drawing one stratified resample of `strata` from the stream it is handed (after the
    /// strata and the configuration are checked).
    fn interval_of_draws(
        &self,
        strata: &[&[f64]],
        estimate: f64,
        mut resample: impl FnMut(&mut ChaCha8Rng) -> f64,
    ) -> Result<Interval, StatsError> {
        for s in strata {
            check(s, "stratum")?;
        }
        if self.resamples == 0 || !(self.level > 0.0 && self.level < 1.0) {
            return Err(StatsError::Shape(format!(
                "bootstrap needs resamples > 0 and a level in (0, 1), got {} and {}",
                self.resamples, self.level
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut values: Vec<f64> = (0..self.resamples).map(|_| resample(&mut rng)).collect();
        values.sort_by(f64::total_cmp);
        let tail = (1.0 - self.level) / 2.0;
        Ok(Interval {
            estimate,
            low: percentile(&values, 100.0 * tail),
            high: percentile(&values, 100.0 * (1.0 - tail)),
        })
    }

    /// Interval of mean(x) − mean(y).
    pub fn difference_of_means(&self, x: &[f64], y: &[f64]) -> Result<Interval, StatsError> {
        let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
        self.interval(&[x, y], |s| mean(s[0]) - mean(s[1]))
    }

    /// Interval of iqm(x) − iqm(y).
    ///
    /// Each resample is counted over the sorted sample and read off in order (`SortedDraws`:
    /// the same bits as [`Bootstrap::interval`] with [`iqm`] of the resampled values, without
    /// sorting each resample).
    pub fn difference_of_iqms(&self, x: &[f64], y: &[f64]) -> Result<Interval, StatsError> {
        let (mut dx, mut dy) = (SortedDraws::new(x), SortedDraws::new(y));
        self.interval_of_draws(&[x, y], iqm(x) - iqm(y), |rng| {
            dx.resample_iqm(rng) - dy.resample_iqm(rng)
        })
    }

    /// Interval of [`probability_of_improvement`]`(x, y)`.
    ///
    /// Each resample's U is counted in the pooled ranks of x and y (`RankedPool`: the same bits
    /// as [`Bootstrap::interval`] with [`probability_of_improvement`] of the resampled values,
    /// without sorting each resample).
    pub fn probability_of_improvement(&self, x: &[f64], y: &[f64]) -> Result<Interval, StatsError> {
        let (n, m) = (x.len(), y.len());
        let mut pool = RankedPool::new(x, y);
        self.interval_of_draws(&[x, y], probability_of_improvement(x, y), |rng| {
            pool.redraw(rng, n, m);
            let u1 = pool.rank_sum_of_x() - (n * (n + 1)) as f64 / 2.0;
            u1 / (n * m) as f64
        })
    }
}

/// The `q`-th percentile (0–100) of an ascending `sorted` sample, as `numpy.percentile` with
/// its default linear interpolation: position q/100 · (n − 1) between neighbours. NaN if empty.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = (q / 100.0).clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let t = pos - lo as f64;
    let (a, b) = (sorted[lo], sorted[hi]);
    // NumPy's `_lerp`: a + t (b − a), computed from b's side when t ≥ 0.5.
    if t >= 0.5 {
        b - (b - a) * (1.0 - t)
    } else {
        a + (b - a) * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_iqm_difference_by_counting_is_the_generic_intervals() {
        // Ties, a signed zero, unequal sizes (n = 3 cuts nothing, 13 and 21 cut 3 and 5).
        let x: Vec<f64> = (0..21).map(|i| f64::from(i % 6) / 20.0 - 0.1).collect();
        let mut y: Vec<f64> = (0..11).map(|i| f64::from(i % 9 + 2) / 20.0).collect();
        y.extend([-0.0, 0.0]);
        let z = [0.3, 0.1, 0.2];
        for (a, b) in [(&x[..], &y[..]), (&y, &x), (&z, &x), (&x, &x)] {
            for seed in 0..3 {
                let boot = Bootstrap {
                    seed,
                    resamples: 500,
                    ..Bootstrap::default()
                };
                let generic = boot.interval(&[a, b], |s| iqm(s[0]) - iqm(s[1])).unwrap();
                assert_eq!(boot.difference_of_iqms(a, b).unwrap(), generic);
                assert!(generic.low < generic.high, "{generic:?}");
            }
        }
    }

    #[test]
    fn the_probability_of_improvement_by_counting_is_the_generic_intervals() {
        // Ties (multiples of 1/20), unequal sizes, and identical samples (0.5 by definition).
        let x: Vec<f64> = (0..20).map(|i| f64::from(i % 6) / 20.0).collect();
        let y: Vec<f64> = (0..13).map(|i| f64::from(i % 9 + 2) / 20.0).collect();
        for (a, b) in [(&x, &y), (&y, &x), (&x, &x)] {
            for seed in 0..3 {
                let boot = Bootstrap {
                    seed,
                    resamples: 500,
                    ..Bootstrap::default()
                };
                let generic = boot
                    .interval(&[a, b], |s| probability_of_improvement(s[0], s[1]))
                    .unwrap();
                assert_eq!(boot.probability_of_improvement(a, b).unwrap(), generic);
                assert!(generic.low < generic.high, "{generic:?}");
            }
        }
        let boot = Bootstrap::default();
        assert!(boot.probability_of_improvement(&[], &y).is_err());
        assert!(boot.probability_of_improvement(&[f64::NAN], &y).is_err());
    }

    #[test]
    fn intervals_are_deterministic_cover_the_estimate_and_narrow_with_data() {
        let x: Vec<f64> = (0..20).map(|i| 0.02 * f64::from(i % 7) + 0.1).collect();
        let y: Vec<f64> = (0..20).map(|i| 0.03 * f64::from(i % 5) + 0.15).collect();
        let b = Bootstrap::default();
        let a1 = b.difference_of_means(&x, &y).unwrap();
        assert_eq!(a1, b.difference_of_means(&x, &y).unwrap());
        assert!(a1.low <= a1.estimate && a1.estimate <= a1.high, "{a1:?}");
        let other = Bootstrap { seed: 1, ..b }
            .difference_of_means(&x, &y)
            .unwrap();
        assert_ne!(a1, other);
        // Four times the agents: about half the width.
        let x4: Vec<f64> = x.iter().cycle().take(80).copied().collect();
        let y4: Vec<f64> = y.iter().cycle().take(80).copied().collect();
        let a4 = b.difference_of_means(&x4, &y4).unwrap();
        let ratio = (a4.high - a4.low) / (a1.high - a1.low);
        assert!((0.4..0.6).contains(&ratio), "{ratio}");
        let p = b.probability_of_improvement(&y, &x).unwrap();
        assert!(
            p.low <= p.estimate && p.estimate <= p.high && p.high <= 1.0,
            "{p:?}"
        );
        assert!(b.difference_of_means(&[], &y).is_err());
        assert!(
            Bootstrap { resamples: 0, ..b }
                .difference_of_means(&x, &y)
                .is_err()
        );
    }

    #[test]
    fn percentile_interpolates_linearly() {
        let s = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(percentile(&s, 0.0), 1.0);
        assert_eq!(percentile(&s, 100.0), 8.0);
        assert_eq!(percentile(&s, 50.0), 3.0);
        assert!((percentile(&s, 2.5) - 1.075).abs() < 1e-15);
        assert!(percentile(&[], 50.0).is_nan());
    }
}
