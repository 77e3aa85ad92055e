"""The statistics agree with the Rust crate's reference cases (SciPy, statsmodels, rliable
values in crates/stats/tests/data) and, where SciPy is installed, with SciPy itself."""

import json

import numpy as np
import pytest

from feedfreq import stats
from conftest import REPO

STATS_DATA = REPO / "crates" / "stats" / "tests" / "data"


def close(got, want, rel):
    return abs(got - want) <= rel * max(abs(want), 1e-300) or got == want


def test_rank_sum_and_mann_whitney_match_the_scipy_cases():
    cases = json.loads((STATS_DATA / "ranksum_cases.json").read_text())["cases"]
    assert len(cases) > 20
    for k, c in enumerate(cases):
        rs = stats.rank_sum(c["x"], c["y"])
        mw = stats.mann_whitney_u(c["x"], c["y"])
        assert close(rs.statistic, c["ranksums_z"], 1e-9), k
        assert close(rs.pvalue, c["ranksums_p"], 1e-9), k
        assert close(mw.statistic, c["mannwhitneyu_u"], 1e-9), k
        assert close(mw.pvalue, c["mannwhitneyu_p"], 1e-9), k


def test_the_robust_statistics_match_the_reference_cases():
    doc = json.loads((STATS_DATA / "robust_cases.json").read_text())
    for c in doc["iqm"]:
        assert close(stats.iqm(c["x"]), c["rliable_iqm"], 1e-12)
    for c in doc["probability_of_improvement"]:
        assert close(stats.probability_of_improvement(c["x"], c["y"]), c["poi"], 1e-12)
    for c in doc["multipletests"]:
        np.testing.assert_allclose(stats.holm(c["p"]), c["holm"], rtol=1e-12)
        np.testing.assert_allclose(stats.benjamini_hochberg(c["p"]), c["fdr_bh"], rtol=1e-12)


def test_probability_of_improvement_counts_how_often_x_is_higher():
    """P(X > Y) + P(X = Y)/2, by hand: x = [0.2, 0.5] against y = [0.1, 0.5, 0.9] has six pairs;
    X > Y in two (0.2 > 0.1, 0.5 > 0.1), X = Y in one (0.5, 0.5): (2 + 0.5) / 6. With failure
    rates (lower is better) that is how likely y's agent beats x's."""
    assert stats.probability_of_improvement([0.2, 0.5], [0.1, 0.5, 0.9]) == 2.5 / 6
    assert stats.probability_of_improvement([0.1, 0.5, 0.9], [0.2, 0.5]) == 3.5 / 6
    # A baseline that always fails more is improved on for certain.
    assert stats.probability_of_improvement([0.8, 0.9], [0.1, 0.2]) == 1.0


def test_live_scipy_agrees():
    scipy_stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, y = rng.uniform(0, 1, 20), rng.uniform(0.1, 1.1, 20)
        want = scipy_stats.ranksums(x, y)
        got = stats.rank_sum(x, y)
        assert close(got.statistic, want.statistic, 1e-9) and close(got.pvalue, want.pvalue, 1e-9)
        want = scipy_stats.mannwhitneyu(x, y)
        got = stats.mann_whitney_u(x, y)
        assert close(got.statistic, want.statistic, 1e-9) and close(got.pvalue, want.pvalue, 1e-9)


def test_bootstrap_interval_brackets_its_estimate_and_is_seeded():
    x, y = np.linspace(0.0, 0.2, 20), np.linspace(0.1, 0.4, 20)
    a = stats.bootstrap("difference_of_means", x, y, seed=3)
    assert a == stats.bootstrap("difference_of_means", x, y, seed=3)
    assert a.low <= a.estimate <= a.high and a.high < 0
    assert stats.bootstrap("probability_of_improvement", x, y).estimate == stats.probability_of_improvement(x, y)


def curves(rng, n, start, end, evals=10):
    steps = np.cumsum(rng.uniform(900, 1100, (n, evals)), axis=1)
    rates = np.clip(np.linspace(start, end, evals) + rng.normal(0, 0.02, (n, evals)), 0, 1)
    return steps, rates


def test_thresholded_compares_groups_as_the_paper_does():
    rng = np.random.default_rng(0)
    groups = {"0": curves(rng, 8, 0.9, 0.3), "0.5": curves(rng, 8, 0.9, 0.05)}
    rows = stats.thresholded(groups, baseline="0", thresholds=[0.2, 0.01])
    assert [r["row"] for r in rows] == ["20", "1", "best"]
    reached, never, best = rows
    assert reached["reached"] and reached["fastest"] == "0.5"
    (cmp,) = reached["comparisons"]
    assert cmp["label"] == "0.5" and cmp["mean_difference"] < 0
    # The comparison is the rank-sum test of the thresholded values.
    assert cmp["pvalue"] == stats.rank_sum(cmp["values"], reached["baseline_values"]).pvalue
    assert cmp["pvalue"] < 0.01
    assert never == {"row": "1", "reached": False}
    assert best["reference_steps"] is None
    # Agents as (steps, rates) pairs give the same.
    as_pairs = {k: list(zip(*v)) for k, v in groups.items()}
    assert stats.thresholded(as_pairs, "0", [0.2, 0.01]) == rows


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: stats.rank_sum([], [1.0]), "empty"),
        (lambda: stats.rank_sum([np.nan], [1.0]), "non-finite"),
        (lambda: stats.holm([0.5, 1.5]), r"\[0, 1\]"),
        (lambda: stats.bootstrap("median", [1.0], [2.0]), "difference_of_means"),
        (lambda: stats.thresholded({"0": ([[1.0, 2.0]], [[0.5, 0.4]])}, baseline="0.9"), "baseline"),
        (lambda: stats.thresholded({"0": ([[2.0, 1.0]], [[0.5, 0.4]])}), "decrease"),
        (lambda: stats.thresholded({"0": ([[1.0, 2.0]], [[0.5, 0.4]])}, thresholds=[10]), "fractions"),
    ],
)
def test_bad_samples_raise_value_errors(call, match):
    with pytest.raises(ValueError, match=match):
        call()
