"""Environment steps per second of feedfreq's native vector environment against Gymnasium's
``SyncVectorEnv`` of the single environment, side by side in one run, on one core.

Both step N copies of one condition with the same pre-drawn random actions (next-step
autoreset, the teacher consulted at L); a measurement runs for ``--seconds`` and the two
alternate ``--repeats`` times. Each reports its best run (on a shared host other work only ever
slows a run down, so the best is the closest to the code's own speed) and its median. An env
step is one copy's step, so a vector step of N copies counts N.

    pip install ./crates/py                              # the release build
    python examples/python/bench_vector_env.py           # 16 kuka2 copies, L = 0.5
    python examples/python/bench_vector_env.py --condition kuka7 --num-envs 64
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from typing import Any, Dict, List

import gymnasium as gym
import numpy as np

import feedfreq


def steps_per_second(envs: Any, actions: np.ndarray, seconds: float) -> float:
    """Env steps per second of ``envs`` stepping through ``actions`` (calls, copies, joints)."""
    envs.reset(seed=0)
    n = envs.num_envs
    calls = 0
    start = time.perf_counter()
    deadline = start + seconds
    while True:
        for a in actions:
            envs.step(a)
        calls += len(actions)
        now = time.perf_counter()
        if now >= deadline:
            return float(calls * n / (now - start))


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--condition", default="kuka2")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--ask-likelihood", type=float, default=0.5)
    parser.add_argument("--seconds", type=float, default=3.0, help="per measurement")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--smoke", action="store_true", help="a tiny run (CI): 0.1 s, one repeat")
    args = parser.parse_args()
    if args.smoke:
        args.seconds, args.repeats = 0.1, 1
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    env_id = f"feedfreq/Reaching-{args.condition}-v0"
    kwargs: Dict[str, Any] = {"num_envs": args.num_envs, "ask_likelihood": args.ask_likelihood}
    native = gym.make_vec(env_id, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec(env_id, vectorization_mode="sync", **kwargs)
    assert isinstance(native.unwrapped, feedfreq.envs.ReachingVectorEnv)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (256,) + tuple(native.action_space.shape or ())).astype(np.float32)
    results: Dict[str, List[float]] = {"native": [], "sync": []}
    for _ in range(args.repeats):
        results["native"].append(steps_per_second(native, actions, args.seconds))
        results["sync"].append(steps_per_second(sync, actions, args.seconds))
    print(
        f"{args.num_envs} copies of {args.condition} at L = {args.ask_likelihood}, one core, "
        f"{args.repeats} runs of {args.seconds:g} s each (feedfreq {feedfreq.__version__})"
    )
    print(f"  {'env steps/s':40} {'best':>12} {'median':>12}")
    for label, key in (("native vector env (vector_entry_point)", "native"), ("gymnasium SyncVectorEnv", "sync")):
        runs = results[key]
        print(f"  {label:40} {max(runs):12,.0f} {statistics.median(runs):12,.0f}")
    best = max(results["native"]) / max(results["sync"])
    median = statistics.median(results["native"]) / statistics.median(results["sync"])
    print(f"  {'ratio':40} {best:11.1f}x {median:11.1f}x")

if __name__ == "__main__":
    main()
