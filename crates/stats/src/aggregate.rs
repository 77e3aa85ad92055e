//! Robust aggregates of one sample: the interquartile mean that rliable recommends over the mean
//! and the median for a handful of runs (Agarwal et al. 2021, "Deep RL at the edge of the
//! statistical precipice", section 4).

/// The interquartile mean, exactly as `scipy.stats.trim_mean(x, 0.25)` (which rliable's
/// `aggregate_iqm` calls): sort, cut `floor(0.25 n)` values from each end, average the rest.
/// For n < 4 nothing is cut and it is the mean. An empty sample gives NaN, as SciPy does; a NaN
/// anywhere gives NaN.
pub fn iqm(x: &[f64]) -> f64 {
    let cut = x.len() / 4;
    trimmed_mean(x, cut)
}

/// Mean of `x` without its `cut` smallest and `cut` largest values (NaN if nothing is left).
pub(crate) fn trimmed_mean(x: &[f64], cut: usize) -> f64 {
    if x.iter().any(|v| v.is_nan()) || x.len() <= 2 * cut {
        return f64::NAN;
    }
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    trimmed_mean_of_sorted(&sorted, cut)
}

/// [`trimmed_mean`] of a sample already sorted by `total_cmp` (and free of NaN).
pub(crate) fn trimmed_mean_of_sorted(sorted: &[f64], cut: usize) -> f64 {
    if sorted.len() <= 2 * cut {
        return f64::NAN;
    }
    let kept = &sorted[cut..sorted.len() - cut];
    kept.iter().sum::<f64>() / kept.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_a_quarter_from_each_end() {
        // n = 8: cut 2 each side, mean of 3, 4, 5, 6.
        assert_eq!(iqm(&[8.0, 1.0, 7.0, 2.0, 6.0, 3.0, 5.0, 4.0]), 4.5);
        // n = 7: floor(1.75) = 1 cut each side: mean of 2..=6.
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 100.0]), 4.0);
        // n = 3: nothing cut.
        assert_eq!(iqm(&[1.0, 2.0, 6.0]), 3.0);
        assert!(iqm(&[]).is_nan());
        assert!(iqm(&[1.0, f64::NAN, 2.0, 3.0]).is_nan());
    }
}
