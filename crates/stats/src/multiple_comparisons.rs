//! Adjusted p-values for a family of tests: Holm's step-down (family-wise error) and
//! Benjamini–Hochberg's step-up (false discovery rate) procedures, exactly as statsmodels'
//! `multipletests(p, method="holm")` and `method="fdr_bh"` compute them (ties, the running
//! maximum / minimum that keeps them monotone, and the clip at 1). The paper's Table 3 reports
//! its rank-sum p-values unadjusted; `feedfreq` uses one condition's table as the family.
//!
//! Both return adjusted values in input order. The p-values should lie in [0, 1]; a NaN makes
//! every adjusted value NaN (there is no order to step through).

/// Indices of `p` in ascending order of value (ties keep input order).
fn ascending(p: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    order
}

/// Holm–Bonferroni: the i-th smallest of m p-values (i from 0) is multiplied by m − i, the
/// products made non-decreasing by a running maximum, then clipped at 1.
pub fn holm(p: &[f64]) -> Vec<f64> {
    if p.iter().any(|v| v.is_nan()) {
        return vec![f64::NAN; p.len()];
    }
    let m = p.len();
    let mut out = vec![0.0; m];
    let mut running = f64::NEG_INFINITY;
    for (i, &k) in ascending(p).iter().enumerate() {
        running = running.max((m - i) as f64 * p[k]);
        out[k] = running.min(1.0);
    }
    out
}

/// Benjamini–Hochberg: the i-th smallest of m p-values (i from 1) is multiplied by m / i, the
/// products made non-decreasing by a running minimum from the largest down, then clipped at 1.
pub fn benjamini_hochberg(p: &[f64]) -> Vec<f64> {
    if p.iter().any(|v| v.is_nan()) {
        return vec![f64::NAN; p.len()];
    }
    let m = p.len();
    let order = ascending(p);
    let mut out = vec![0.0; m];
    let mut running = f64::INFINITY;
    for (i, &k) in order.iter().enumerate().rev() {
        // statsmodels divides by the ECDF factor i/m rather than multiplying by m/i.
        running = running.min(p[k] / ((i + 1) as f64 / m as f64));
        out[k] = running.min(1.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_families() {
        let p = [0.01, 0.04, 0.03, 0.005];
        // Sorted 0.005, 0.01, 0.03, 0.04 → ×4, ×3, ×2, ×1 = 0.02, 0.03, 0.06, 0.04 → max-acc.
        let h = holm(&p);
        let want = [0.03, 0.06, 0.06, 0.02];
        for (a, b) in h.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{h:?}");
        }
        // ×4/1, ×4/2, ×4/3, ×4/4 = 0.02, 0.02, 0.04, 0.04 → min-acc from the top.
        let bh = benjamini_hochberg(&p);
        let want = [0.02, 0.04, 0.04, 0.02];
        for (a, b) in bh.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{bh:?}");
        }
        assert_eq!(holm(&[0.6, 0.7]), [1.0, 1.0]);
        assert!(holm(&[]).is_empty() && benjamini_hochberg(&[]).is_empty());
        assert!(holm(&[0.1, f64::NAN]).iter().all(|v| v.is_nan()));
    }
}
