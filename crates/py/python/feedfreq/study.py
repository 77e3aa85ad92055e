"""The study from Python: a spec's grid of runs, trained by the built-in CACLA+Var or by any
Python learner under the paper's protocol, and analysed into the files ``cargo xtask
reproduce`` writes.

``Study(spec, scale, results)`` is the CLI's own orchestration (the Rust crate
``feedfreq-study``): ``status()`` says what is finished, archived or to train; ``run()`` with no
learner trains what is missing exactly as ``cargo xtask reproduce`` does (the same records, run
hashes and tables, the committed archive included); ``analyse()`` writes Table 3, the
comparison with the paper, the robust and divergence tables and the figures.

``run(learner=make_agent)`` trains the grid with a Python agent instead. The study owns the
paper's loop; the learner owns only its decisions:

* for each run (a condition, an L or schedule, an agent seed) it calls ``make_agent(task)``
  with a :class:`Task` (the condition, its hyperparameter set, the seed, the spaces);
* the untrained agent is evaluated on the test set, then each epoch is one pass over the
  training split in dataset order, one episode per (start, goal) pair, in a
  :class:`~feedfreq.ReachingEnv` whose teacher is consulted with the run's L and which ends an
  episode after Steps_max;
* each step the agent chooses ``act(observation)``; the study steps the environment and calls
  ``learn(observation, action, reward, next_observation, terminated, corrected)``
  (``corrected``: the teacher undid the action, so ``next_observation`` is ``observation``
  and the reward 0 — the paper's CACLA does not learn from such a step; an agent may drop it
  or learn from it, and should say which);
* after each epoch the greedy ``policy(observations)`` (a batch of rows, the protocol of
  :func:`feedfreq.evaluate`) is evaluated on the test set by the Rust ``Evaluator``;
* each finished run is saved at once as a record of the CLI's format that names the learner
  (``make_agent.name``, ``make_agent.version``, e.g. set by :func:`learner`), so a killed study
  resumes where it stopped and records of different learners never mix: the learner is part of
  the spec hash, and a folder holds one learner's runs.

``jobs > 1`` trains runs in that many processes (the learner must then pickle: a module-level
function or class instance); ``shard=(k, n)`` trains slice k (0-based) of n disjoint, interleaved
slices of the grid, as ``--shard K/N`` does, so a cluster job array can split a slow learner's
grid (docs/slurm/python-array.sh). An agent must
draw its randomness from ``task.seed`` for a run to repeat.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Protocol, Sequence, Tuple, Union, cast

import numpy as np
from gymnasium import spaces

from . import _core
from .envs import AskLikelihood, ReachingEnv, Schedule
from .evaluation import evaluate

#: A run of the grid: (plan entry, L label, agent seed), e.g. ("kuka2", "0.5", 3).
RunKey = Tuple[str, str, int]


@dataclass(frozen=True)
class Task:
    """What one run of the study trains on, as the built-in trainer would train it."""

    #: The reaching task, e.g. "kuka2".
    condition: str
    #: The spec's plan entry (the condition, or a set label such as "nao2@trial28").
    plan: str
    #: The L label of the run ("0.5", or a named schedule's label).
    schedule: str
    #: The agent seed (from 1): seed the agent's own randomness from it.
    seed: int
    epochs: int
    dataset_seed: int
    #: What ``ReachingEnv(ask_likelihood=...)`` takes: a float, (first epoch, L) pieces or a
    #: ``Schedule``.
    ask_likelihood: AskLikelihood
    #: The condition's CACLA+Var hyperparameter set of the spec (learning rates, exploration,
    #: networks), for learners that want the paper's values.
    hyperparameters: Dict[str, Any]
    steps_max_counts: str
    #: False for a complexity spec: the agent acts, but ``learn`` is not called.
    learn: bool
    error_rate: float
    correction_budget: Optional[int]
    consultation_budget: Optional[int]
    observation_space: spaces.Box
    action_space: spaces.Box
    #: The most actions an episode takes (None under ``steps_max_counts="kept"``).
    steps_max: Optional[int]

    def env(self) -> ReachingEnv:
        """A fresh training environment of this run (training split, the run's teacher)."""
        return ReachingEnv(
            self.condition,
            ask_likelihood=self.ask_likelihood,
            dataset_seed=self.dataset_seed,
            error_rate=self.error_rate,
            correction_budget=self.correction_budget,
            consultation_budget=self.consultation_budget,
            steps_max_counts=self.steps_max_counts,
        )


class Agent(Protocol):
    """What the study asks of a learner's agent (see the module docs)."""

    def act(self, observation: np.ndarray) -> Any:
        """The exploring action for one float32 observation, during training."""
        ...

    def learn(
        self,
        observation: np.ndarray,
        action: np.ndarray,
        reward: float,
        next_observation: np.ndarray,
        terminated: bool,
        corrected: bool,
    ) -> None:
        """One step's transition; ``corrected``: the teacher undid the action."""
        ...

    def policy(self, observations: np.ndarray) -> Any:
        """Greedy actions of a float32 batch (rows, state_dim): (rows, action_dim)."""
        ...


class Learner(Protocol):
    """A factory of agents with a name and a version: ``learner(task) -> Agent``."""

    name: str
    version: str

    def __call__(self, task: Task) -> Agent: ...


def learner(name: str, version: str) -> Callable[[Callable[[Task], Any]], Learner]:
    """Names an agent factory for :meth:`Study.run` (sets its ``name`` and ``version``)::

        @feedfreq.learner("numpy-ac", "0.1")
        def make_agent(task): return MyAgent(task)

    The name and version enter every run's identity (1 to 64 ASCII letters, digits, ``._+-``);
    change the version whenever a change of the agent changes its results. The factory stays
    the module-level object it was, so it pickles for ``jobs > 1``."""

    def named(make: Callable[[Task], Any]) -> Learner:
        if not callable(make):
            raise ValueError(f"learner: {make!r} is not callable")
        setattr(make, "name", name)
        setattr(make, "version", version)
        return cast(Learner, make)

    return named


def _ask_likelihood(given: Any) -> AskLikelihood:
    if isinstance(given, dict):
        low, high = given["proficiency"]
        return Schedule.proficiency(low, high)
    if isinstance(given, list):
        return Schedule.piecewise([(int(e), float(l)) for e, l in given])
    return float(given)


def _task(d: Dict[str, Any]) -> Task:
    env = ReachingEnv(d["condition"], dataset_seed=d["dataset_seed"], steps_max_counts=d["steps_max_counts"])
    steps_max = None if d["steps_max_counts"] == "kept" else int(env.task.steps_max)
    return Task(
        condition=d["condition"],
        plan=d["plan"],
        schedule=d["schedule"],
        seed=int(d["seed"]),
        epochs=int(d["epochs"]),
        dataset_seed=int(d["dataset_seed"]),
        ask_likelihood=_ask_likelihood(d["ask_likelihood"]),
        hyperparameters=json.loads(d["hyperparameters"]),
        steps_max_counts=d["steps_max_counts"],
        learn=bool(d["learn"]),
        error_rate=float(d["error_rate"]),
        correction_budget=d["correction_budget"],
        consultation_budget=d["consultation_budget"],
        observation_space=cast(spaces.Box, env.observation_space),
        action_space=cast(spaces.Box, env.action_space),
        steps_max=steps_max,
    )


def train_run(task: Task, agent: Agent) -> Dict[str, Any]:
    """Trains ``agent`` on ``task`` under the paper's protocol (see the module docs) and returns
    the run's record body: ``{"initial": ..., "epochs": [...]}`` with the Rust record's fields."""

    def test() -> Dict[str, float]:
        e = evaluate(task.condition, agent.policy, "test", task.dataset_seed, batched=True)
        return {"failure_rate": e.failure_rate, "positioning_error": e.positioning_error, "mean_episode_length": e.mean_episode_length}

    env = task.env()
    pairs = int(env.task.pairs)
    initial = test()
    epochs: List[Dict[str, Any]] = []
    cumulative = 0
    for epoch in range(1, task.epochs + 1):
        steps = consultations = mistakes = reached = 0
        ask_likelihood = None
        for pair in range(pairs):
            obs, info = env.reset(seed=task.seed) if epoch == 1 and pair == 0 else env.reset()
            if ask_likelihood is None:
                ask_likelihood = float(info["ask_likelihood"])
            while True:
                action = np.asarray(agent.act(obs), dtype=np.float32).reshape(env.action_space.shape)
                next_obs, reward, terminated, truncated, info = env.step(action)
                steps += 1
                consultations += bool(info["consulted"])
                mistakes += bool(info["corrected"])
                if task.learn:
                    agent.learn(obs, action, reward, next_obs, terminated, bool(info["corrected"]))
                obs = next_obs
                if terminated or truncated:
                    reached += bool(terminated)
                    break
        cumulative += steps
        t = test()
        epochs.append(
            {
                "epoch": epoch,
                "cumulative_steps": cumulative,
                "failure_rate": t["failure_rate"],
                "positioning_error": t["positioning_error"],
                "test_mean_episode_length": t["mean_episode_length"],
                "ask_likelihood": ask_likelihood,
                "train_failure_rate": (pairs - reached) / pairs,
                "train_mean_episode_length": steps / pairs,
                "consultations": consultations,
                "mistakes": mistakes,
                "undone_fraction": mistakes / max(steps, 1),
                "validation_failure_rate": None,
                "validation_positioning_error": None,
            }
        )
    return {"initial": initial, "epochs": epochs}


def _train_one(make_agent: Learner, task: Task) -> Dict[str, Any]:
    return train_run(task, make_agent(task))


def _learner_id(make_agent: Any) -> Tuple[str, str]:
    name, version = getattr(make_agent, "name", None), getattr(make_agent, "version", None)
    if not callable(make_agent) or not isinstance(name, str) or not isinstance(version, str):
        raise ValueError(
            f"learner = {make_agent!r}: allowed are None (the built-in CACLA+Var) or a callable "
            "task -> agent with str attributes `name` and `version` (see feedfreq.learner)"
        )
    return name, version


Shard = Optional[Tuple[int, int]]


class Study:
    """One spec at one scale, its results folder and the committed run archive (see the
    module docs). ``spec`` is a spec file (``experiments/table3.toml``); ``root`` the working
    tree it belongs to (default: the nearest folder above it holding ``experiments/``)."""

    def __init__(self, spec: Union[str, os.PathLike[str]], scale: str = "paper", results: Union[str, os.PathLike[str]] = "results", root: Optional[Union[str, os.PathLike[str]]] = None):
        self.spec = os.fspath(spec)
        self.results = os.fspath(results)
        self.root = None if root is None else os.fspath(root)
        self._core = _core.Study(self.spec, scale, self.results, self.root)

    def _of(self, learner: Optional[Tuple[str, str]]) -> Any:
        return _core.Study(self.spec, self.scale, self.results, self.root, learner)

    @property
    def name(self) -> str:
        return str(self._core.name)

    @property
    def scale(self) -> str:
        return str(self._core.scale)

    @property
    def learner(self) -> Optional[Tuple[str, str]]:
        """(name, version) of the learner whose runs the folder holds; None: CACLA+Var."""
        found: Optional[Tuple[str, str]] = self._core.learner
        return found

    def runs(self) -> List[RunKey]:
        """Every run of the grid, in grid order."""
        return list(self._core.runs())

    def status(self, shard: Shard = None, conditions: Optional[Sequence[str]] = None) -> Dict[str, Any]:
        """Where the selected runs stand (finished, archived, to train), read without writing."""
        status: Dict[str, Any] = self._core.status(shard, None if conditions is None else list(conditions))
        return status

    def run(
        self,
        learner: Optional[Learner] = None,
        jobs: int = 1,
        shard: Shard = None,
        conditions: Optional[Sequence[str]] = None,
        fresh: bool = False,
        no_train: bool = False,
        progress: bool = False,
    ) -> Dict[str, Any]:
        """Trains what is missing (``learner=None``: the built-in CACLA+Var, on ``jobs``
        threads, 0: all cores; else the Python learner, in ``jobs`` processes), then analyses
        if the whole grid is there. Returns what ran: ``completed`` (runs trained now),
        ``outputs`` (the files written, or None) and ``missing`` (runs of the grid still to
        train), and for the built-in learner the CLI's counts (``skipped``, ``archived``, ...)."""
        selected = None if conditions is None else list(conditions)
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 0:
            raise ValueError(f"jobs = {jobs!r}: allowed are integers >= 0 (0: all cores)")
        if learner is None:
            outcome: Dict[str, Any] = self._core.run(jobs, shard, selected, fresh, False, no_train, progress)
            if outcome["failed"]:
                raise RuntimeError(f"{len(outcome['failed'])} runs failed: {outcome['failed']}")
            return outcome
        name, version = _learner_id(learner)
        core = self._of((name, version))
        completed = 0
        outputs: Optional[List[str]] = None
        with core.trainer(shard, selected, fresh) as trainer:
            keys: List[RunKey] = trainer.to_train()
            if keys and no_train:
                raise ValueError(f"no_train: {len(keys)} runs of learner {name} {version} are not in {self.results}")
            tasks = [(key, _task(trainer.task(key))) for key in keys]
            workers = (os.cpu_count() or 1) if jobs == 0 else jobs

            def saved(n: int, key: RunKey, record: Dict[str, Any]) -> None:
                trainer.save(key, json.dumps(record))
                if progress:
                    print(f"{self.name}: {n}/{len(tasks)} runs of {name} {version}", flush=True)

            if workers <= 1 or len(tasks) <= 1:
                for n, (key, task) in enumerate(tasks, 1):
                    saved(n, key, _train_one(learner, task))
                    completed += 1
            else:
                with ProcessPoolExecutor(max_workers=min(workers, len(tasks))) as pool:
                    futures = [(key, pool.submit(_train_one, learner, task)) for key, task in tasks]
                    for n, (key, future) in enumerate(futures, 1):
                        saved(n, key, future.result())
                        completed += 1
            missing = int(trainer.missing())
            if missing == 0:
                # Under the shard's lock, as the CLI analyses after a shard.
                outputs = list(trainer.analyse())
        self._core = core
        return {"learner": (name, version), "completed": completed, "outputs": outputs, "missing": missing}

    def analyse(self) -> List[str]:
        """Analyses the folder (every run must be there) into the files the CLI writes."""
        return list(self._core.analyse())

    def verify(self, n: Optional[int] = None, seed: int = 0, jobs: int = 0) -> List[Tuple[str, str, Optional[str]]]:
        """Retrains ``n`` archived runs (None: all) and compares each bit for bit: (run, run
        hash, None or where it differs)."""
        return list(self._core.verify(n, seed, jobs))
