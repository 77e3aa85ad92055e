"""A NumPy agent on feedfreq's KUKA 2 DoF reaching task at two ask likelihoods, compared as the
paper compares them (time-thresholded failure rates, Wilcoxon rank-sum test).

The agent is a small CACLA: a linear actor and a linear critic on random Fourier features of the
observation. Like the paper's learner it does not learn from a step the teacher corrected.

    pip install ./crates/py
    python examples/python/teach_kuka2.py            # 3 agents per L, 5 epochs (under a minute)
    python examples/python/teach_kuka2.py --agents 10 --epochs 20
"""

import argparse
from typing import Dict, List, Tuple, cast

import gymnasium as gym
import numpy as np
import numpy.typing as npt

import feedfreq


Array = npt.NDArray[np.float64]
Curve = Tuple[List[float], List[float]]


class LinearCacla:
    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        rng: np.random.Generator,
        features: int = 128,
        sigma: float = 0.3,
        alpha: float = 0.05,
        beta: float = 0.02,
        gamma: float = 0.9,
    ) -> None:
        self.proj = rng.normal(0, 2.0, (obs_dim, features))
        self.phase = rng.uniform(0, 2 * np.pi, features)
        self.actor = np.zeros((features, act_dim))
        self.critic = np.zeros(features)
        self.rng, self.sigma, self.alpha, self.beta, self.gamma = rng, sigma, alpha, beta, gamma
        self.scale = 1.0 / np.sqrt(features)

    def features(self, obs: npt.NDArray[np.floating]) -> Array:
        out: Array = np.cos(obs @ self.proj + self.phase) * self.scale
        return out

    def greedy(self, obs: npt.NDArray[np.floating]) -> Array:
        """Deterministic actions; takes one observation or a batch."""
        return np.clip(np.tanh(self.features(obs) @ self.actor), -1.0, 1.0)

    def explore(self, obs: npt.NDArray[np.floating]) -> Array:
        return np.clip(self.greedy(obs) + self.rng.normal(0, self.sigma, self.actor.shape[1]), -1, 1)

    def learn(
        self,
        obs: npt.NDArray[np.floating],
        action: npt.NDArray[np.floating],
        reward: float,
        next_obs: npt.NDArray[np.floating],
        terminated: bool,
    ) -> None:
        f, f2 = self.features(obs), self.features(next_obs)
        target = reward + (0.0 if terminated else self.gamma * f2 @ self.critic)
        delta = target - f @ self.critic
        self.critic += self.alpha * delta * f
        if delta > 0:  # CACLA: move the actor towards actions that did better than expected
            mu = np.tanh(f @ self.actor)
            self.actor += self.beta * np.outer(f, (np.arctanh(np.clip(action, -0.999, 0.999)) - np.arctanh(np.clip(mu, -0.999, 0.999))))


def train(ask_likelihood: float, seed: int, epochs: int) -> Curve:
    env = gym.make("feedfreq/Reaching-kuka2-v0", ask_likelihood=ask_likelihood)
    task = cast(feedfreq.ReachingEnv, env.unwrapped).task
    obs_dim, act_dim = task.state_dim, task.action_dim
    agent = LinearCacla(obs_dim, act_dim, np.random.default_rng(seed))
    pairs = task.pairs
    # One point per epoch: the untrained evaluation (epoch 0) is not part of a curve, as in the
    # study's analysis (feedfreq.stats.curves_of).
    steps: List[float] = []
    rates: List[float] = []
    for epoch in range(epochs):
        for episode in range(pairs):
            # One episode per training pair, in dataset order, as the paper's epochs.
            obs, _ = env.reset(seed=seed) if epoch == episode == 0 else env.reset()
            while True:
                action = agent.explore(obs).astype(np.float32)
                nxt, reward, terminated, truncated, info = env.step(action)
                if not info["corrected"]:
                    agent.learn(obs, action, float(reward), nxt, terminated)
                obs = nxt
                if terminated or truncated:
                    break
        steps.append(float(task.cumulative_steps))
        rates.append(feedfreq.evaluate("kuka2", agent.greedy, batched=True).failure_rate)
    return steps, rates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=3)
    parser.add_argument("--epochs", type=int, default=5)
    parser.add_argument("--ask-likelihoods", type=float, nargs=2, default=(0.0, 0.5))
    args = parser.parse_args()
    groups: Dict[str, List[Curve]] = {}
    for l in args.ask_likelihoods:
        groups[str(l)] = [train(l, seed, args.epochs) for seed in range(1, args.agents + 1)]
        finals = [r[-1] for _, r in groups[str(l)]]
        print(f"L = {l}: final test failure rates {np.round(finals, 3).tolist()}")
    baseline = str(args.ask_likelihoods[0])
    print(f"\nthresholded comparison against L = {baseline} (failure-rate points; p of the rank-sum test)")
    for row in feedfreq.stats.thresholded(groups, baseline=baseline, thresholds=[0.7, 0.6, 0.5]):
        if not row["reached"]:
            print(f"  row {row['row']:>4}: no L reaches it")
            continue
        for c in row["comparisons"]:
            at = "whole run" if row["reference_steps"] is None else f"{row['reference_steps']:.0f} steps"
            print(
                f"  row {row['row']:>4} ({at}): L = {c['label']} "
                f"{100 * c['mean_difference']:+.1f} points, p = {c['pvalue']:.3f}"
            )


if __name__ == "__main__":
    main()
