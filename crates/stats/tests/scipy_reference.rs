//! `rank_sum` and `mann_whitney_u` against every case of `shared/reference/ranksum_cases.json`
//! (copied to `tests/data/`; computed with SciPy 1.17.1), to 1e-9 relative; `spearman` against SciPy too.

use feedfreq_stats::{mann_whitney_u, rank_sum};
use serde_json::Value;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-9 * want.abs().max(1e-300) || (got == 0.0 && want == 0.0)
}

#[test]
fn every_scipy_case() {
    let doc: Value = serde_json::from_str(include_str!("data/ranksum_cases.json")).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 25);
    for (i, case) in cases.iter().enumerate() {
        let (x, y) = (floats(&case["x"]), floats(&case["y"]));
        let rs = rank_sum(&x, &y).unwrap();
        let mw = mann_whitney_u(&x, &y).unwrap();
        let want = |k: &str| case[k].as_f64().unwrap();
        assert!(
            close(rs.statistic, want("ranksums_z")),
            "case {i}: z {} vs {}",
            rs.statistic,
            want("ranksums_z")
        );
        assert!(
            close(rs.p_value, want("ranksums_p")),
            "case {i}: p {} vs {}",
            rs.p_value,
            want("ranksums_p")
        );
        assert!(
            close(mw.statistic, want("mannwhitneyu_u")),
            "case {i}: U {} vs {}",
            mw.statistic,
            want("mannwhitneyu_u")
        );
        assert!(
            close(mw.p_value, want("mannwhitneyu_p")),
            "case {i} ({} vs {}): p {} vs {}",
            x.len(),
            y.len(),
            mw.p_value,
            want("mannwhitneyu_p")
        );
    }
}

/// `spearman` against `scipy.stats.spearmanr` (`data/spearman_cases.json`, written by
/// `data/spearman_cases.py`): ρ to 1e-12 absolute, p to 1e-9 relative.
#[test]
fn every_spearman_case() {
    let doc: Value = serde_json::from_str(include_str!("data/spearman_cases.json")).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 32);
    for (i, case) in cases.iter().enumerate() {
        let (x, y) = (floats(&case["x"]), floats(&case["y"]));
        let c = feedfreq_stats::spearman(&x, &y).unwrap();
        let (rho, p) = (case["rho"].as_f64().unwrap(), case["p"].as_f64().unwrap());
        assert!(
            (c.rho - rho).abs() <= 1e-12,
            "case {i}: rho {} vs {rho}",
            c.rho
        );
        assert!(
            close(c.p_value, p),
            "case {i} (n {}): p {} vs {p}",
            x.len(),
            c.p_value
        );
        assert_eq!(c.n, x.len());
    }
}
