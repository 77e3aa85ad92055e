"""Reference values for feedfreq-stats' Spearman correlation, written to spearman_cases.json.

Run: python spearman_cases.py  (needs numpy and scipy; versions are recorded in the output).
Cases mix continuous samples, heavy ties (failure rates are multiples of 1/N_test, positioning
errors of a search), anticorrelated and unrelated pairs, and sizes from 3 to 100.
"""
import json
from importlib.metadata import version
import numpy as np
import scipy.stats

rng = np.random.default_rng(20261217)
cases = []
for n in [3, 4, 5, 7, 10, 20, 37, 100]:
    for kind in ["related", "anti", "unrelated", "ties"]:
        x = rng.normal(0.8, 0.2, n)
        if kind == "related":
            y = x + rng.normal(0, 0.2, n)
        elif kind == "anti":
            y = -x + rng.normal(0, 0.3, n)
        elif kind == "unrelated":
            y = rng.exponential(0.05, n)
        else:
            x = rng.integers(0, 5, n) / 220.0
            y = rng.binomial(220, 0.1, n) / 220.0
            if len(set(x)) < 2 or len(set(y)) < 2:
                continue
        r = scipy.stats.spearmanr(x, y)
        cases.append({"x": x.tolist(), "y": y.tolist(),
                      "rho": float(r.statistic), "p": float(r.pvalue)})
doc = {"scipy": version("scipy"), "numpy": version("numpy"), "cases": cases}
with open("spearman_cases.json", "w") as f:
    json.dump(doc, f, indent=1)
print(len(cases), "cases")
