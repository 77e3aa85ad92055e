//! The robust statistics against the reference libraries, on the cases that
//! `tests/data/robust_cases.py` generated with NumPy, SciPy, statsmodels and rliable (versions
//! in the JSON): iqm, probability of improvement, Holm and BH adjusted p-values and NumPy's
//! percentile to 1e-12; the stratified-bootstrap intervals against rliable's own within
//! Monte-Carlo error (its generator is not ours).

use feedfreq_stats::{
    Bootstrap, benjamini_hochberg, holm, iqm, percentile, probability_of_improvement,
};
use serde_json::Value;

fn doc() -> Value {
    serde_json::from_str(include_str!("data/robust_cases.json")).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-12 * want.abs().max(1.0)
}

#[test]
fn iqm_is_scipys_trim_mean_and_rliables_aggregate_iqm() {
    let doc = doc();
    let cases = doc["iqm"].as_array().unwrap();
    assert_eq!(cases.len(), 48);
    for (i, c) in cases.iter().enumerate() {
        let x = floats(&c["x"]);
        let got = iqm(&x);
        for key in ["trim_mean", "rliable_iqm"] {
            let want = c[key].as_f64().unwrap();
            assert!(
                close(got, want),
                "case {i} (n = {}): {got} vs {key} {want}",
                x.len()
            );
        }
    }
}

#[test]
fn probability_of_improvement_is_rliables() {
    let doc = doc();
    let cases = doc["probability_of_improvement"].as_array().unwrap();
    assert_eq!(cases.len(), 33);
    for (i, c) in cases.iter().enumerate() {
        let (x, y) = (floats(&c["x"]), floats(&c["y"]));
        let (got, want) = (
            probability_of_improvement(&x, &y),
            c["poi"].as_f64().unwrap(),
        );
        assert!(close(got, want), "case {i}: {got} vs {want}");
    }
}

#[test]
fn holm_and_bh_are_statsmodels_multipletests() {
    let doc = doc();
    let cases = doc["multipletests"].as_array().unwrap();
    assert_eq!(cases.len(), 32);
    for (i, c) in cases.iter().enumerate() {
        let p = floats(&c["p"]);
        for (got, key) in [(holm(&p), "holm"), (benjamini_hochberg(&p), "fdr_bh")] {
            let want = floats(&c[key]);
            assert_eq!(got.len(), want.len());
            for (j, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(close(*g, *w), "case {i} {key}[{j}]: {g} vs {w} (p = {p:?})");
            }
        }
    }
}

#[test]
fn percentile_is_numpys() {
    let doc = doc();
    for (i, c) in doc["percentile"].as_array().unwrap().iter().enumerate() {
        let sorted = floats(&c["sorted"]);
        for (q, want) in floats(&c["q"]).iter().zip(floats(&c["numpy"])) {
            let got = percentile(&sorted, *q);
            assert!(close(got, want), "case {i} q = {q}: {got} vs {want}");
        }
    }
}

#[test]
fn bootstrap_intervals_agree_with_rliables_within_monte_carlo_error() {
    let doc = doc();
    let b = Bootstrap::default();
    for (i, c) in doc["bootstrap"].as_array().unwrap().iter().enumerate() {
        let (x, y) = (floats(&c["x"]), floats(&c["y"]));
        let ours = [
            ("poi", b.probability_of_improvement(&x, &y).unwrap()),
            (
                "mean",
                b.interval(&[&x], |s| s[0].iter().sum::<f64>() / s[0].len() as f64)
                    .unwrap(),
            ),
            ("iqm", b.interval(&[&x], |s| iqm(s[0])).unwrap()),
        ];
        for (key, got) in ours {
            let want = c[key].as_f64().unwrap();
            let interval = floats(&c[format!("{key}_interval").as_str()]);
            assert!(
                close(got.estimate, want),
                "case {i} {key}: {} vs {want}",
                got.estimate
            );
            // Two independent 2,000-resample estimates of one percentile differ by a few
            // percent of the interval's width; 15 % leaves room without letting a wrong
            // interval (another level, a shifted or unstratified resample) pass.
            let width = interval[1] - interval[0];
            for (g, w) in [(got.low, interval[0]), (got.high, interval[1])] {
                assert!(
                    (g - w).abs() <= 0.15 * width,
                    "case {i} {key}: ours [{}, {}] vs rliable {interval:?}",
                    got.low,
                    got.high
                );
            }
        }
    }
}

#[test]
fn rank_sum_power_on_normal_data_needs_pi_over_three_times_the_t_tests_agents() {
    use statrs::distribution::{ContinuousCDF, Normal};
    let doc = doc();
    let normal = Normal::standard();
    // A smooth standard normal sample: its 2,000 quantiles, no randomness.
    let x: Vec<f64> = (0..2000)
        .map(|i| normal.inverse_cdf((f64::from(i) + 0.5) / 2000.0))
        .collect();
    for c in doc["power"].as_array().unwrap() {
        let d = c["effect_size"].as_f64().unwrap();
        let y: Vec<f64> = x.iter().map(|v| v + d).collect();
        let cfg = feedfreq_stats::PowerConfig::default();
        let n = feedfreq_stats::agents_for_power(&x, &y, &cfg)
            .unwrap()
            .unwrap() as f64;
        let want = c["ttest_agents"].as_f64().unwrap() * std::f64::consts::PI / 3.0;
        assert!(
            (n - want).abs() <= 0.12 * want + 1.0,
            "d = {d}: {n} agents per group, statsmodels' t-test × π/3 = {want:.1}"
        );
    }
}
