"""Results as a pandas DataFrame, in the long format of ``runs.csv`` (one row per spec,
condition, schedule, seed and epoch; epoch 0 is the untrained agent's test evaluation)."""

from __future__ import annotations

import io
import os
from typing import Any, Union

from . import _core


def load_runs(path: Union[str, "os.PathLike[str]"]) -> Any:
    """The runs of a results folder (e.g. ``results/fig-nao2/paper``) or of a run-archive batch
    (``archive/<spec>/<scale>-<n>.columns.gz``) as a DataFrame.

    A folder that an analysis has written ``runs.csv`` into is read from it; otherwise its run
    record files are read through the Rust store format (run hashes are then empty)."""
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is an optional dependency
        raise ImportError("feedfreq.load_runs needs pandas: pip install 'feedfreq[pandas]'") from None
    path = os.fspath(path)
    # Floats are written in their shortest round-trip form; pandas before 3 parses them exactly
    # only when asked to (pandas 3 always does and deprecates the option).
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    types = {"schedule": str, "run_hash": str}
    csv = os.path.join(path, "runs.csv")
    if os.path.isdir(path) and os.path.isfile(csv):
        return pd.read_csv(csv, dtype=types, **exact)
    if not os.path.exists(path):
        raise ValueError(f"{path}: no such results folder or archive batch")
    text = _core.runs_csv_of(path)
    return pd.read_csv(io.StringIO(text), dtype=types, **exact)
