"""Stable-Baselines3's TD3 in the paper's study: KUKA 2 DoF at L = 0, 0.5 and 0.9 through
``feedfreq.Study`` (the grid: examples/python/sb3-td3-kuka2.toml), analysed into Table 3.

    pip install stable-baselines3 ./crates/py
    python examples/python/sb3_td3_kuka2.py --scale quick          # a smoke run
    python examples/python/sb3_td3_kuka2.py --jobs 4 --corrected keep

SB3's ``model.learn`` collects its own episodes, but the study owns the loop (epochs over the
training split, the teacher, Steps_max, the evaluation after every epoch), so the agent drives
the model step by step: ``act`` is the actor's action plus Gaussian noise (uniform random actions
for the first ``learning_starts`` steps, as ``model.learn`` would), ``learn`` adds the
transition to the replay buffer and trains one batch per step after ``learning_starts``.

A step the teacher undid (``corrected``) is the recipe's choice, ``--corrected``:

* ``drop`` (default): nothing enters the buffer, as the paper's CACLA learns nothing from it;
* ``keep``: the (s, a, 0, s) transition the environment returned enters the buffer, so the
  critic learns that the undone action gained nothing.

The learner's version names the choice (``sb3-td3`` ``<sb3 version>-drop``), so the two never
share a results folder. Not run by CI (torch is large).
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np

import feedfreq

CORRECTED = os.environ.get("FEEDFREQ_TD3_CORRECTED", "drop")


class Td3Agent:
    def __init__(self, task: feedfreq.Task, corrected: str, learning_starts: int = 1000, batch_size: int = 256, noise: float = 0.1):
        import torch
        from stable_baselines3 import TD3
        from stable_baselines3.common.logger import configure

        torch.set_num_threads(1)  # one run per process (--jobs)
        self.model = TD3("MlpPolicy", task.env(), seed=task.seed, learning_starts=learning_starts, batch_size=batch_size, device="cpu")
        self.model.set_logger(configure(None, []))  # model.train logs; no output wanted
        self.rng = np.random.default_rng(task.seed)
        self.dim = int(task.action_space.shape[0])
        self.corrected, self.learning_starts, self.batch_size, self.noise = corrected, learning_starts, batch_size, noise
        self.steps = 0
        self.started = time.perf_counter()

    def act(self, observation: np.ndarray) -> np.ndarray:
        if self.steps < self.learning_starts:
            return self.rng.uniform(-1.0, 1.0, self.dim).astype(np.float32)
        action, _ = self.model.predict(observation, deterministic=True)
        noisy: np.ndarray = np.clip(action + self.rng.normal(0.0, self.noise, self.dim), -1.0, 1.0).astype(np.float32)
        return noisy

    def learn(self, observation: np.ndarray, action: np.ndarray, reward: float, next_observation: np.ndarray, terminated: bool, corrected: bool) -> None:
        self.steps += 1
        if corrected and self.corrected == "drop":
            return
        # `done` is `terminated` alone: a Steps_max truncation is no terminal state.
        self.model.replay_buffer.add(observation[None], next_observation[None], action[None], np.array([reward]), np.array([terminated]), [{}])
        if self.steps >= self.learning_starts:
            self.model.train(gradient_steps=1, batch_size=self.batch_size)
        if self.steps % 10_000 == 0:
            rate = self.steps / (time.perf_counter() - self.started)
            print(f"td3: {self.steps} steps, {rate:.0f} env steps/s", flush=True)

    def policy(self, observations: np.ndarray) -> Any:
        return self.model.predict(observations, deterministic=True)  # (actions, state): evaluate takes it


def _version() -> str:
    import stable_baselines3

    return f"{stable_baselines3.__version__}-{CORRECTED}"


def make_agent(task: feedfreq.Task) -> Td3Agent:
    return Td3Agent(task, CORRECTED)


def main() -> None:
    global CORRECTED
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--spec", default=os.path.join(os.path.dirname(__file__), "sb3-td3-kuka2.toml"))
    parser.add_argument("--scale", default="paper", choices=["paper", "quick"])
    parser.add_argument("--results", default="results")
    parser.add_argument("--jobs", type=int, default=1, help="processes (0: all cores)")
    parser.add_argument("--corrected", default="drop", choices=["drop", "keep"], help="what enters the replay buffer for a corrected step")
    args = parser.parse_args()
    # Worker processes read the choice from the environment (the factory stays module-level).
    CORRECTED = os.environ["FEEDFREQ_TD3_CORRECTED"] = args.corrected
    learner = feedfreq.learner("sb3-td3", _version())(make_agent)
    study = feedfreq.Study(args.spec, scale=args.scale, results=args.results)
    outcome = study.run(learner=learner, jobs=args.jobs, progress=True)
    print(f"trained {outcome['completed']} runs; {outcome['missing']} missing")
    table = os.path.join(args.results, study.name, args.scale, f"{study.name}.md")
    if outcome["outputs"]:
        print(open(table).read())


if __name__ == "__main__":
    main()
