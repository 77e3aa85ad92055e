"""A learner of your own in the paper's study: a small CACLA actor-critic in plain NumPy, trained
by ``feedfreq.Study`` under the paper's protocol (epochs over the training split, the teacher at
each L, Steps_max, the test evaluation after every epoch), then analysed into Table 3.

    python examples/python/numpy_cacla.py                      # table3 at quick scale
    python examples/python/numpy_cacla.py --spec crates/py/tests/data/study-nao2.toml --jobs 2

The agent follows the protocol of ``feedfreq.Agent``: ``act`` explores (Gaussian noise around
the actor's output), ``learn`` gets every transition with the ``corrected`` flag, and ``policy``
is the greedy batch the study evaluates. Like the paper's CACLA it does not learn from a step
the teacher undid (the transition did not happen). It is one hidden layer of tanh units per
network and plain SGD: a demonstration of the interface, not a tuned learner. Its runs are
stored as learner ``numpy-cacla 0.1``, apart from the built-in CACLA+Var's.
"""

from __future__ import annotations

import argparse
from typing import Any, Tuple

import numpy as np

import feedfreq

_F = np.float64


class Mlp:
    """inputs -> tanh hidden -> linear outputs, trained by SGD on one example at a time."""

    def __init__(self, rng: np.random.Generator, inputs: int, hidden: int, outputs: int):
        self.w1 = rng.normal(0.0, 1.0 / np.sqrt(inputs), (hidden, inputs))
        self.b1 = np.zeros(hidden)
        self.w2 = rng.normal(0.0, 1.0 / np.sqrt(hidden), (outputs, hidden))
        self.b2 = np.zeros(outputs)

    def forward(self, x: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        h = np.tanh(self.w1 @ x + self.b1)
        return self.w2 @ h + self.b2, h

    def batch(self, x: np.ndarray) -> np.ndarray:
        out: np.ndarray = np.tanh(x @ self.w1.T + self.b1) @ self.w2.T + self.b2
        return out

    def step(self, x: np.ndarray, h: np.ndarray, error: np.ndarray, rate: float) -> None:
        """Moves the output towards output + error (the gradient of ½|error|²)."""
        back = (self.w2.T @ error) * (1.0 - h * h)
        self.w2 += rate * np.outer(error, h)
        self.b2 += rate * error
        self.w1 += rate * np.outer(back, x)
        self.b1 += rate * back


class NumpyCacla:
    def __init__(self, task: feedfreq.Task, hidden: int = 32, actor_rate: float = 0.01, critic_rate: float = 0.01, sigma: float = 0.3):
        rng = np.random.default_rng(task.seed)
        obs = int(task.observation_space.shape[0])
        act = int(task.action_space.shape[0])
        self.rng = rng
        self.actor = Mlp(rng, obs, hidden, act)
        self.critic = Mlp(rng, obs, hidden, 1)
        self.discount = float(task.hyperparameters.get("discount", 0.9))
        self.actor_rate, self.critic_rate, self.sigma = actor_rate, critic_rate, sigma

    def act(self, observation: np.ndarray) -> np.ndarray:
        mu, _ = self.actor.forward(observation.astype(_F))
        noisy: np.ndarray = np.clip(mu + self.rng.normal(0.0, self.sigma, mu.shape), -1.0, 1.0).astype(np.float32)
        return noisy

    def learn(self, observation: np.ndarray, action: np.ndarray, reward: float, next_observation: np.ndarray, terminated: bool, corrected: bool) -> None:
        if corrected:
            return  # the teacher undid the action: no transition happened
        s = observation.astype(_F)
        value, h = self.critic.forward(s)
        target = reward if terminated else reward + self.discount * float(self.critic.forward(next_observation.astype(_F))[0][0])
        delta = target - float(value[0])
        self.critic.step(s, h, np.array([delta]), self.critic_rate)
        if delta > 0.0:  # CACLA: move the actor towards an action that did better than expected
            mu, ha = self.actor.forward(s)
            self.actor.step(s, ha, action.astype(_F) - mu, self.actor_rate)

    def policy(self, observations: np.ndarray) -> np.ndarray:
        greedy: np.ndarray = np.clip(self.actor.batch(observations.astype(_F)), -1.0, 1.0).astype(np.float32)
        return greedy


@feedfreq.learner("numpy-cacla", "0.1")
def make_agent(task: feedfreq.Task) -> Any:
    return NumpyCacla(task)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--spec", default="experiments/table3.toml")
    parser.add_argument("--scale", default="quick", choices=["paper", "quick"])
    parser.add_argument("--results", default="results")
    parser.add_argument("--jobs", type=int, default=1, help="processes (0: all cores)")
    args = parser.parse_args()
    study = feedfreq.Study(args.spec, scale=args.scale, results=args.results)
    outcome = study.run(learner=make_agent, jobs=args.jobs, progress=True)
    print(f"trained {outcome['completed']} runs; {outcome['missing']} missing")
    for path in outcome["outputs"] or []:
        if path.endswith(".md") and path.rsplit("/", 1)[-1] == f"{study.name}.md":
            print(open(path).read())


if __name__ == "__main__":
    main()
