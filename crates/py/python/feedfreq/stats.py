"""The study's statistics on NumPy arrays, computed by ``feedfreq-stats`` (checked there against
SciPy, statsmodels and rliable). Lower scores are better (failure rates)."""

from __future__ import annotations

import json
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from . import _core


class TestResult(NamedTuple):
    statistic: float
    pvalue: float


class Interval(NamedTuple):
    estimate: float
    low: float
    high: float


def _sample(x: npt.ArrayLike, name: str) -> List[float]:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name}: a one-dimensional sample, got shape {a.shape}")
    return [float(v) for v in a]


def rank_sum(x: npt.ArrayLike, y: npt.ArrayLike) -> TestResult:
    """The Wilcoxon rank-sum test of the paper, as ``scipy.stats.ranksums(x, y)``."""
    return TestResult(*_core.rank_sum(_sample(x, "x"), _sample(y, "y")))


def mann_whitney_u(x: npt.ArrayLike, y: npt.ArrayLike) -> TestResult:
    """``scipy.stats.mannwhitneyu(x, y)`` with its defaults (two-sided, auto method)."""
    return TestResult(*_core.mann_whitney_u(_sample(x, "x"), _sample(y, "y")))


def iqm(x: npt.ArrayLike) -> float:
    """Interquartile mean (rliable's ``aggregate_iqm``)."""
    return _core.iqm(_sample(x, "x"))


def probability_of_improvement(x: npt.ArrayLike, y: npt.ArrayLike) -> float:
    """P(X > Y) + P(X = Y)/2 for one draw X of ``x`` and one Y of ``y`` (rliable's
    ``probability_of_improvement``, = U of x / (n m) of the Mann-Whitney test). Scores here are
    failure rates, lower is better, so this is how likely an agent of ``y`` beats one of ``x``:
    the study's tables report ``probability_of_improvement(baseline, treated)``."""
    return _core.probability_of_improvement(_sample(x, "x"), _sample(y, "y"))


def holm(p: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Holm-adjusted p-values (statsmodels ``multipletests(method="holm")``)."""
    return np.asarray(_core.holm(_sample(p, "p")), dtype=np.float64)


def benjamini_hochberg(p: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Benjamini-Hochberg-adjusted p-values (statsmodels ``method="fdr_bh"``)."""
    return np.asarray(_core.benjamini_hochberg(_sample(p, "p")), dtype=np.float64)


def bootstrap(statistic: str, x: npt.ArrayLike, y: npt.ArrayLike, resamples: int = 2000, seed: int = 0, level: float = 0.95) -> Interval:
    """Percentile bootstrap interval (stratified by sample, as rliable's) of ``statistic``:
    "difference_of_means", "difference_of_iqms" or "probability_of_improvement"."""
    return Interval(*_core.bootstrap(statistic, _sample(x, "x"), _sample(y, "y"), int(resamples), int(seed), float(level)))


Curves = Sequence[Tuple[Sequence[float], Sequence[float]]]


def _curves(label: str, curves: Any) -> List[Tuple[List[float], List[float]]]:
    if isinstance(curves, tuple) and len(curves) == 2 and np.ndim(curves[0]) == 2:
        steps, rates = (np.asarray(c, dtype=np.float64) for c in curves)
        if steps.shape != rates.shape:
            raise ValueError(f"group {label!r}: steps {steps.shape} and failure rates {rates.shape} differ in shape")
        return [(s.tolist(), r.tolist()) for s, r in zip(steps, rates)]
    out = []
    for k, agent in enumerate(curves):
        try:
            s, r = agent
        except (TypeError, ValueError):
            raise ValueError(f"group {label!r}, agent {k}: a (steps, failure_rate) pair of sequences") from None
        out.append((_sample(s, f"{label}[{k}].steps"), _sample(r, f"{label}[{k}].failure_rate")))
    return out


def _schedule_order(label: str) -> Tuple[int, float, str]:
    try:
        return (0, float(label), label)
    except ValueError:
        return (1, 0.0, label)


def curves_of(runs: Any, condition: Optional[str] = None) -> Dict[str, List[Tuple[List[float], List[float]]]]:
    """The learning curves of a ``load_runs`` DataFrame, built as the command line's analysis
    builds them (``feedfreq_stats::learning_curve``): per schedule (fixed L in increasing order,
    then named schedules) each seed's ``(cumulative steps, failure rates)`` from epoch 1 on.
    Epoch 0, the untrained agent's evaluation, is not a point of a curve: the paper's curves lie
    on a logarithmic step axis, where 0 steps has no place, and its thresholds are reached
    during training. A run that stopped early (its learner failed) is padded, as the analysis
    pads it, with failure rate 1 at its last step count up to the condition's epoch count.
    Steps are executed actions (the specs' default ``step_axis``). ``condition`` picks one
    condition of a DataFrame holding several."""
    conditions = list(dict.fromkeys(runs["condition"]))
    if condition is None:
        if len(conditions) != 1:
            raise ValueError(f"condition: the runs hold {conditions}; name one")
        condition = conditions[0]
    elif condition not in conditions:
        raise ValueError(f"condition {condition!r}: allowed are {conditions}")
    of = runs[(runs["condition"] == condition) & (runs["epoch"] >= 1)]
    epochs = int(of["epoch"].max())
    out = {}
    for label in sorted(dict.fromkeys(of["schedule"]), key=_schedule_order):
        agents = []
        group = of[of["schedule"] == label]
        for _, run in sorted(group.groupby("seed"), key=lambda kv: kv[0]):
            run = run.sort_values("epoch")
            steps = [float(x) for x in run["cumulative_steps"]]
            rates = [float(x) for x in run["failure_rate"]]
            reached = steps[-1] if steps else 0.0
            steps += [reached] * (epochs - len(steps))
            rates += [1.0] * (epochs - len(rates))
            agents.append((steps, rates))
        out[str(label)] = agents
    return out


def thresholded(
    curves: Any, baseline: str = "0", thresholds: Sequence[float] = (0.1,), condition: Optional[str] = None
) -> List[Dict[str, Any]]:
    """The paper's time-thresholded comparison of learning curves (Methods, "Performance
    Metrics"; Table 3). ``curves`` maps a group label (an L, say "0.5") to its agents' curves,
    each ``(cumulative steps, failure rates)``, or to a pair of ``(agents, evaluations)``
    arrays; or is a ``load_runs`` DataFrame, read by ``curves_of`` (of ``condition``), which
    gives the command line's Table 3 cell for cell. ``thresholds`` are failure-rate fractions
    (0.1 for the paper's row "10").

    Returns one dict per row (each threshold, then "best"): ``row``, ``reached`` and, when
    reached, ``reference_steps``, ``fastest``, ``baseline`` (summary) and ``comparisons`` (per
    other group: ``label``, ``mean_difference``, ``statistic``, ``pvalue``, ``summary``,
    ``values``)."""
    if hasattr(curves, "groupby"):
        curves = curves_of(curves, condition)
    groups = [(str(label), _curves(str(label), c)) for label, c in curves.items()]
    rows = []
    for label, text in _core.thresholded(groups, str(baseline), [float(t) for t in thresholds]):
        outcome = json.loads(text)
        if outcome == "NotReached":
            rows.append({"row": label, "reached": False})
            continue
        r = outcome["Reached"]
        rows.append(
            {
                "row": label,
                "reached": True,
                "reference_steps": r["reference_steps"],
                "fastest": r["fastest"],
                "baseline": r["baseline"],
                "baseline_values": r["baseline_values"],
                "comparisons": [
                    {
                        "label": c["label"],
                        "mean_difference": c["mean_difference"],
                        "statistic": c["test"]["statistic"],
                        "pvalue": c["test"]["p_value"],
                        "summary": c["summary"],
                        "values": c["values"],
                    }
                    for c in r["comparisons"]
                ],
            }
        )
    return rows
