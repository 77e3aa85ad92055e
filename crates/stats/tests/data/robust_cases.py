"""Reference values for feedfreq-stats' robust statistics, written to robust_cases.json.

Run: python robust_cases.py  (needs numpy, scipy, statsmodels, rliable; rliable's arch needs
pandas < 3). Versions are recorded in the output. Cases mix continuous samples, heavy ties
(failure rates are multiples of 1/N_test), identical samples, tiny and unbalanced sizes.
"""
import json
from importlib.metadata import version
import numpy as np
import scipy
import scipy.stats
import statsmodels
from statsmodels.stats.multitest import multipletests
from rliable import library as rly
from rliable import metrics

rng = np.random.default_rng(20261216)


def sample(n, kind):
    if kind == "normal":
        return rng.normal(0.3, 0.1, n)
    if kind == "rates":  # failure rates of a 220-goal test set: many ties
        return rng.binomial(220, rng.uniform(0.01, 0.4), n) / 220.0
    if kind == "coarse":  # very heavy ties
        return rng.integers(0, 4, n) / 4.0
    return rng.exponential(0.05, n)


kinds = ["normal", "rates", "coarse", "exp"]
sizes = [1, 2, 3, 4, 5, 7, 8, 10, 13, 20, 21, 40]

iqm_cases = []
for n in sizes:
    for k in kinds:
        x = sample(n, k)
        iqm_cases.append({
            "x": x.tolist(),
            "trim_mean": float(scipy.stats.trim_mean(x, 0.25)),
            "rliable_iqm": float(metrics.aggregate_iqm(x[:, None])),
        })

poi_cases = []
for n, m in [(1, 1), (1, 5), (3, 3), (5, 8), (10, 10), (20, 20), (20, 7), (40, 20)]:
    for k in kinds:
        x, y = sample(n, k), sample(m, k)
        poi_cases.append({"x": x.tolist(), "y": y.tolist(),
                          "poi": float(metrics.probability_of_improvement(x[:, None], y[:, None]))})
same = sample(10, "rates")
poi_cases.append({"x": same.tolist(), "y": same.tolist(),
                  "poi": float(metrics.probability_of_improvement(same[:, None], same[:, None]))})

adjust_cases = []
for m in [1, 2, 3, 5, 10, 11, 25, 40]:
    for style in ["uniform", "small", "ties", "mixed"]:
        if style == "uniform":
            p = rng.uniform(0, 1, m)
        elif style == "small":
            p = rng.uniform(0, 0.05, m)
        elif style == "ties":
            p = rng.choice([0.001, 0.01, 0.04, 0.5, 1.0], m)
        else:
            p = np.concatenate([rng.uniform(0, 0.01, (m + 1) // 2), rng.uniform(0.2, 1, m // 2)])
            rng.shuffle(p)
        adjust_cases.append({
            "p": p.tolist(),
            "holm": multipletests(p, method="holm")[1].tolist(),
            "fdr_bh": multipletests(p, method="fdr_bh")[1].tolist(),
        })

percentile_cases = []
for n in [1, 2, 3, 10, 2000]:
    v = np.sort(rng.normal(0, 1, n))
    qs = [0.0, 2.5, 25.0, 50.0, 97.5, 100.0, float(rng.uniform(0, 100))]
    percentile_cases.append({"sorted": v.tolist(), "q": qs,
                             "numpy": [float(np.percentile(v, q)) for q in qs]})

# rliable's own bootstrap intervals (its RNG is not ours: compared within Monte-Carlo error).
bootstrap_cases = []
for k in ["rates", "normal"]:
    x, y = sample(20, k), sample(20, k) + 0.03
    points, intervals = rly.get_interval_estimates(
        {"poi": (x[:, None], y[:, None])}, metrics.probability_of_improvement,
        reps=2000, random_state=np.random.RandomState(0))
    mean_points, mean_intervals = rly.get_interval_estimates(
        {"x": x[:, None]}, lambda s: float(np.mean(s)), reps=2000,
        random_state=np.random.RandomState(0))
    iqm_points, iqm_intervals = rly.get_interval_estimates(
        {"x": x[:, None]}, metrics.aggregate_iqm, reps=2000,
        random_state=np.random.RandomState(0))
    bootstrap_cases.append({
        "x": x.tolist(), "y": y.tolist(),
        "poi": float(points["poi"]), "poi_interval": np.ravel(intervals["poi"]).tolist(),
        "mean": float(mean_points["x"]), "mean_interval": np.ravel(mean_intervals["x"]).tolist(),
        "iqm": float(iqm_points["x"]), "iqm_interval": np.ravel(iqm_intervals["x"]).tolist(),
    })

# Power: statsmodels' t-test sample size for normal data; the rank-sum test needs about π/3
# times as many agents there (its asymptotic relative efficiency 3/π).
from statsmodels.stats.power import TTestIndPower
power_cases = [{"effect_size": d, "alpha": 0.05, "power": 0.8,
                "ttest_agents": float(TTestIndPower().solve_power(effect_size=d, alpha=0.05, power=0.8))}
               for d in [0.5, 0.8, 1.2]]

doc = {
    "generated_by": "crates/stats/tests/data/robust_cases.py",
    "versions": {"numpy": np.__version__, "scipy": scipy.__version__,
                 "statsmodels": statsmodels.__version__,
                 "rliable": version("rliable"), "arch": version("arch")},
    "iqm": iqm_cases, "probability_of_improvement": poi_cases,
    "multipletests": adjust_cases, "percentile": percentile_cases,
    "bootstrap": bootstrap_cases, "power": power_cases,
}
with open(__file__.replace(".py", ".json"), "w") as f:
    json.dump(doc, f, indent=1)
