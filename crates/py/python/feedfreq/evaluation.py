"""The paper's greedy test protocol for any policy (Methods, "Performance Metrics").

Every (start, goal) pair of the split is one episode of at most Steps_max actions: no teacher,
no undo, no noise. The episodes run in lockstep in Rust (``feedfreq-cacla``'s ``Evaluator``, the
same code the Rust trainer evaluates with), so a batched policy is called at most Steps_max
times. Actions are clipped to [-1, 1], as the paper's greedy policy clip(mu(s)) is.
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple

import numpy as np

from . import _core


class Evaluation(NamedTuple):
    #: Fraction of goals not reached.
    failure_rate: float
    #: Mean final distance to the goal over the goal zone radius.
    positioning_error: float
    mean_episode_length: float


def evaluate(
    condition: str,
    policy: Callable[[np.ndarray], Any],
    split: str = "test",
    dataset_seed: int = 0,
    batched: bool = False,
) -> Evaluation:
    """Evaluates ``policy`` on ``split`` ("train", "validation", "test") of the condition's
    datasets for ``dataset_seed`` (0: the paper grids' datasets).

    ``policy(observation) -> action`` on one float32 observation, or with ``batched=True``
    ``policy(observations) -> actions`` on a ``(rows, state_dim)`` batch (e.g. a NumPy or
    PyTorch network); ``feedfreq.ActorPolicy`` (a Rust actor checkpoint) is batched. A policy
    may return an ``(actions, state)`` pair, as Stable-Baselines3's ``model.predict`` does
    (``evaluate(c, lambda s: model.predict(s, deterministic=True), batched=True)``).
    """
    if not callable(policy):
        raise ValueError(f"policy = {policy!r}: allowed is a callable from observations to actions")
    if isinstance(policy, _core.ActorPolicy):
        batched = True

    def actions(out: Any) -> Any:
        # Stable-Baselines3's `model.predict` returns (actions, recurrent state).
        if isinstance(out, tuple) and len(out) == 2 and (out[1] is None or isinstance(out[1], tuple)):
            return out[0]
        return out

    def batch(states: np.ndarray) -> np.ndarray:
        if batched:
            out = actions(policy(states))
        else:
            out = [np.asarray(actions(policy(s)), dtype=np.float32).reshape(-1) for s in states]
        try:
            return np.ascontiguousarray(np.asarray(out, dtype=np.float32).reshape(len(states), -1))
        except (TypeError, ValueError) as e:
            raise ValueError(f"policy: returned something that is not an action array ({e})") from None

    return Evaluation(*_core.evaluate(condition, batch, split, int(dataset_seed)))
