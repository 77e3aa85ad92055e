"""The reaching tasks as Gymnasium environments: ``feedfreq/Reaching-<condition>-v0``.

One episode is one (start, goal) pair of the chosen split (``"train"`` by default). The
observation is the Rust learner's state: the moving joints scaled to [-1, 1] by their limits,
then the goal scaled to [-1, 1] by the condition's task box. The task box is estimated from a
sample, so a few goals fall just outside it (kuka7: -1.0101; nao4: 1.00097): the observation
space's goal bounds are widened to every goal of the three splits of the dataset seed, so every
observation lies in ``observation_space``. An action is one value in [-1, 1] per moving joint,
a displacement of ``action * pi/10`` rad (angles are clipped to the limits).

Each step the teacher is consulted with probability L (``ask_likelihood``); if it calls the
action a mistake (the tool point moved away from the goal) the action is undone: the returned
observation is the one the agent acted from, the reward is 0, ``info["corrected"]`` is True.
CACLA does not learn from a corrected step; a Python agent that wants to compare with the paper
should not either (the transition did not happen). The reward is 1 when the goal zone is entered
(``terminated``), else 0; ``truncated`` comes when Steps_max is spent, counting a corrected
action as ``steps_max_counts`` says (``"executed"``: one step, the default). The environment
truncates itself, so ``gym.make`` adds no ``TimeLimit``; ``spec.max_episode_steps`` is Steps_max
(None under ``"kept"``, where a corrected action is free and no number bounds an episode).

Seeds: ``reset(seed=s)`` restarts the teacher's draws (and the shuffled goal order) from agent
seed ``s``, the streams a Rust agent with seed ``s`` uses, and starts again at the first pair
(``options={"first_pair": k}``: at pair k); ``reset()`` goes on to the next pair. Pairs come in
dataset order (pair 0, 1, ..., as the Rust trainer walks them each epoch) or, with
``goal_order="shuffled"``, in a fresh permutation per pass. One pass over the split is one
epoch of an ``ask_likelihood`` schedule.

Vector environment: ``gym.make_vec(id, num_envs=N)`` (``vectorization_mode="vector_entry_point"``,
the default for these ids) is ``ReachingVectorEnv``, N copies stepped in one Rust call, with
Gymnasium's next-step autoreset. ``reset(seed=s)`` seeds copy i with ``s + i`` and begins its goal
order at pair ``i * pairs // N`` (``first_pairs()``), so the copies walk different orders; copy i
is then bit for bit ``ReachingEnv`` reset with ``seed=s + i, options={"first_pair":
first_pairs()[i]}`` and given the same actions.

Rendering: ``render_mode="rgb_array"`` draws the arm and the goal zone, projected onto the x-z and
x-y planes of the base frame, as a uint8 (240, 480, 3) image. ``ReachingEnv`` pickles and
deep-copies with its whole state (the teacher's and the goal order's draws included). Bad input
raises ``ValueError`` naming the argument: seeds and budgets outside [0, 2**64), actions of a
wrong dtype, shape or value, unknown reset options, and a step after the episode ended
(``ResetNeeded``, also a ``RuntimeError``).
"""

from __future__ import annotations

from copy import copy as _shallow_copy
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core

#: Conditions registered as ``feedfreq/Reaching-<name>-v0``: the paper's five, the NAO 4 DoF
#: hand point (``nao4`` is the wrist point), the descendant code base's NAO model, and the
#: tasks of the repository's robot files (experiments/robots, embedded in the extension).
CONDITIONS = ("nao2", "nao4", "kuka2", "kuka4", "kuka7", "nao4-hand", "nao4-alt") + tuple(
    _core.robot_tasks()
)


@dataclass(frozen=True)
class Schedule:
    """How L evolves over epochs (passes over the split): ``pieces`` of ``(first epoch, L)``,
    the first starting at epoch 1; or, with ``proficiency_range = (low, high)``, set each pass
    from the previous pass's episodes: low + (high - low) * (1 - share that missed the goal)."""

    pieces: Tuple[Tuple[int, float], ...] = ()
    proficiency_range: Optional[Tuple[float, float]] = None

    @staticmethod
    def constant(ask_likelihood: float) -> "Schedule":
        return Schedule(((1, float(ask_likelihood)),))

    @staticmethod
    def piecewise(pieces: Sequence[Tuple[int, float]]) -> "Schedule":
        return Schedule(tuple((int(e), float(l)) for e, l in pieces))

    @staticmethod
    def proficiency(low: float, high: float) -> "Schedule":
        """L from ``low`` (no episode of the previous pass reached its goal; also the first
        pass) to ``high`` (every one did), as ``fig-auto-l``'s schedule."""
        return Schedule((), (float(low), float(high)))

    @staticmethod
    def paper_adaptive() -> "Schedule":
        """The paper's adaptive run: 0.0, 0.5 from epoch 14, 0.99 from epoch 18."""
        return Schedule(((1, 0.0), (14, 0.5), (18, 0.99)))


AskLikelihood = Union[float, Schedule, Sequence[Tuple[int, float]]]


def _schedule_arguments(
    ask_likelihood: AskLikelihood,
) -> Tuple[Optional[float], Optional[List[Tuple[int, float]]], Optional[Tuple[float, float]]]:
    """(constant, pieces, proficiency) for ``_core.Task``; raises ValueError for anything else."""
    if isinstance(ask_likelihood, Schedule):
        if ask_likelihood.proficiency_range is not None:
            return None, None, ask_likelihood.proficiency_range
        return None, list(ask_likelihood.pieces), None
    if isinstance(ask_likelihood, (bool, np.bool_)):
        raise ValueError("ask_likelihood: a number in [0, 1), a Schedule or (epoch, L) pieces, not a bool")
    if isinstance(ask_likelihood, (int, float, np.integer, np.floating)):
        return float(ask_likelihood), None, None  # its range is checked by the Rust schedule
    try:
        pieces = [(int(e), float(l)) for e, l in ask_likelihood]
    except (TypeError, ValueError):
        pieces = None
    if pieces is None or not all(0 <= e < 2**32 for e, _ in pieces):
        raise ValueError(
            f"ask_likelihood = {ask_likelihood!r}: allowed are a number in [0, 1), "
            "a feedfreq.Schedule, or a list of (first epoch, L) pairs (epochs below 2**32)"
        )
    return None, pieces, None


class ResetNeeded(ValueError, RuntimeError):
    """A step of an episode that has ended (or not begun): call ``reset()`` first. A
    ``ValueError`` (about the argument ``action``) and, as before, a ``RuntimeError``."""


def _seed(seed: object, name: str = "seed") -> int:
    """``seed`` as an agent seed: an integer in [0, 2**64), else ValueError naming ``name``."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"{name} = {seed!r}: allowed are None or an integer in [0, 2**64)")
    return int(seed)


def _float32(value: object, shape: Tuple[int, ...], name: str, what: str) -> np.ndarray:
    """``value`` as a C-contiguous float32 array of ``shape``, else ValueError naming ``name``.
    Real numbers of any dtype are converted (float32 is passed through); the values are checked
    in Rust (finite, in [-1, 1])."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not an array of numbers ({e})") from None
    if a.dtype.kind not in "fiu":
        raise ValueError(f"{name}: dtype {a.dtype}, allowed are real numbers (float32; integers and float64 are converted)")
    if a.shape != shape:
        raise ValueError(f"{name}: shape {a.shape}, expected {shape} ({what})")
    return np.ascontiguousarray(a, dtype=np.float32)


def _options(options: object, allowed: Tuple[str, ...]) -> Dict[str, Any]:
    """``reset``'s ``options`` checked: None or a dict of the ``allowed`` keys."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"options = {options!r}: allowed are None or a dict with the keys {list(allowed)}")
    unknown = sorted(str(k) for k in options if k not in allowed)
    if unknown:
        raise ValueError(f"options: unknown keys {unknown}; allowed are {list(allowed)}")
    return options


def _pair(value: object, name: str, pairs: int) -> int:
    """``value`` as the index of one of the split's ``pairs`` pairs, else ValueError naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not 0 <= value < pairs:
        raise ValueError(f"{name} = {value!r}: allowed are pairs 0 ... {pairs - 1} of the split")
    return int(value)


def _render_mode(render_mode: Optional[str]) -> Optional[str]:
    if render_mode is not None and render_mode != "rgb_array":
        raise ValueError(f"render_mode = {render_mode!r}: allowed are None and 'rgb_array'")
    return render_mode


_FLOAT32 = np.dtype(np.float32)

#: Frames per second a video of the environment plays at (``RecordVideo``); one frame a step.
RENDER_FPS = 10


def _episode_bound(task: Any) -> Optional[int]:
    """The most actions an episode can take: Steps_max, unless a corrected action costs
    nothing of it (``steps_max_counts="kept"``), when no number bounds an episode."""
    return None if task.steps_max_counts == "kept" else int(task.steps_max)


class ReachingEnv(gymnasium.Env):
    """One reaching condition with the mistake-correcting teacher (see the module docs)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        condition: str = "kuka2",
        ask_likelihood: AskLikelihood = 0.0,
        dataset_seed: int = 0,
        split: str = "train",
        error_rate: float = 0.0,
        correction_budget: Optional[int] = None,
        consultation_budget: Optional[int] = None,
        steps_max_counts: str = "executed",
        goal_order: str = "dataset",
        render_mode: Optional[str] = None,
    ):
        self._spec: Optional[EnvSpec] = None
        self._task = _core.Task(condition, **_task_arguments(locals()))
        self.render_mode = _render_mode(render_mode)
        self.condition = self._task.condition
        low, high = (np.asarray(b, dtype=np.float32) for b in self._task.observation_bounds)
        self.observation_space = spaces.Box(low, high, (self._task.state_dim,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (self._task.action_dim,), np.float32)
        self._action_shape = (self._task.action_dim,)
        self._seeded = False

    @property
    def spec(self) -> Optional[EnvSpec]:
        """The registration's spec; its ``max_episode_steps`` is the most actions an episode of
        this environment takes (Steps_max; None under ``steps_max_counts="kept"``), which the
        environment enforces itself, so ``gym.make`` adds no ``TimeLimit``."""
        return self._spec

    @spec.setter
    def spec(self, value: Optional[EnvSpec]) -> None:
        bound = _episode_bound(self._task)
        if value is not None and value.max_episode_steps is None and bound is not None:
            value = _shallow_copy(value)
            value.max_episode_steps = bound
        self._spec = value

    @property
    def task(self) -> Any:
        """The Rust task (``feedfreq._core.Task``): Steps_max, goal radius, joints, totals."""
        return self._task

    def _info(self) -> Dict[str, Any]:
        t = self._task
        return {
            "pair": t.pair,
            "epoch": t.epoch,
            "ask_likelihood": t.ask_likelihood,
            "distance": t.distance,
        }

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts the next episode (see the module docs). ``options={"first_pair": k}`` makes
        the goal order begin at pair k (default 0); it takes effect where the order starts
        again: at a seeded reset, or the first one."""
        opts = _options(options, ("first_pair",))
        seed = None if seed is None else _seed(seed)
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        first = opts.get("first_pair")
        if first is not None:
            first = _pair(first, "options['first_pair']", self._task.pairs)
            if seed is None:
                raise ValueError("options['first_pair']: takes effect where the goal order starts again; pass seed too")
        if seed is not None:
            self._seeded = True
        obs = self._task.reset(seed, first)
        return obs, self._info()

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        if not self._task.running:
            raise ResetNeeded("action: the episode has ended (or not begun): call reset() first")
        a = action
        if type(a) is not np.ndarray or a.dtype is not _FLOAT32 or a.shape != self._action_shape:
            a = _float32(action, self._action_shape, "action", f"one value per moving joint of {self.condition}")
        obs, reward, terminated, truncated, corrected, consulted = self._task.step(a)
        info = self._info()
        info["corrected"] = corrected
        info["consulted"] = consulted
        return obs, float(reward), terminated, truncated, info

    def render(self) -> Optional[np.ndarray]:
        """With ``render_mode="rgb_array"``: the arm and the goal zone, uint8 (240, 480, 3)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: create the environment with render_mode='rgb_array'")
            return None
        image: np.ndarray = self._task.render()
        return image


def _task_arguments(arguments: Dict[str, Any]) -> Dict[str, Any]:
    """The keyword arguments of ``_core.Task`` / ``_core.VecTask`` from an environment's own,
    checked where the Rust side's message would not name them."""
    if not isinstance(arguments["condition"], str):
        raise ValueError(f"condition = {arguments['condition']!r}: a condition name such as 'kuka2'")
    constant, pieces, proficiency = _schedule_arguments(arguments["ask_likelihood"])
    for name in ("correction_budget", "consultation_budget", "dataset_seed"):
        value = arguments[name]
        if value is not None and (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not 0 <= value < 2**64):
            allowed = "an integer >= 0" if name == "dataset_seed" else "None or an integer >= 0"
            raise ValueError(f"{name} = {value!r}: allowed is {allowed} (below 2**64)")
    return {
        "ask_likelihood": constant,
        "pieces": pieces,
        "dataset_seed": int(arguments["dataset_seed"]),
        "split": arguments["split"],
        "error_rate": float(arguments["error_rate"]),
        "correction_budget": arguments["correction_budget"],
        "consultation_budget": arguments["consultation_budget"],
        "steps_max_counts": arguments["steps_max_counts"],
        "goal_order": arguments["goal_order"],
        "proficiency": proficiency,
    }


class ReachingVectorEnv(VectorEnv):
    """``num_envs`` copies of one reaching condition stepped together in Rust (see the module
    docs, "Vector environment"): ``gym.make_vec("feedfreq/Reaching-<condition>-v0", num_envs=N,
    vectorization_mode="vector_entry_point")``."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        num_envs: int = 1,
        condition: str = "kuka2",
        ask_likelihood: AskLikelihood = 0.0,
        dataset_seed: int = 0,
        split: str = "train",
        error_rate: float = 0.0,
        correction_budget: Optional[int] = None,
        consultation_budget: Optional[int] = None,
        steps_max_counts: str = "executed",
        goal_order: str = "dataset",
        max_episode_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
    ):
        self._spec: Optional[EnvSpec] = None
        if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= 2**20:
            raise ValueError(f"num_envs = {num_envs!r}: allowed are integers from 1 to 2**20")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, (bool, np.bool_))
            or not isinstance(max_episode_steps, (int, np.integer))
            or not (max_episode_steps == -1 or 1 <= max_episode_steps < 2**32)
        ):
            raise ValueError(f"max_episode_steps = {max_episode_steps!r}: allowed are None, -1 (no limit) or an integer >= 1")
        limit = None if max_episode_steps in (None, -1) else int(max_episode_steps)
        self._core = _core.VecTask(condition, int(num_envs), **_task_arguments(locals()), max_episode_steps=limit)
        self.render_mode = _render_mode(render_mode)
        self.num_envs = int(num_envs)
        self.condition = self._core.condition
        self._step = self._core.step
        low, high = (np.asarray(b, dtype=np.float32) for b in self._core.observation_bounds)
        self.single_observation_space = spaces.Box(low, high, (self._core.state_dim,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (self._core.action_dim,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._action_shape = (self.num_envs, self._core.action_dim)
        self._seeded = False

    @property
    def spec(self) -> Optional[EnvSpec]:
        """The registration's spec; ``max_episode_steps`` as for ``ReachingEnv`` (or the
        ``max_episode_steps`` given, which this environment then enforces as ``TimeLimit``)."""
        return self._spec

    @spec.setter
    def spec(self, value: Optional[EnvSpec]) -> None:
        limit = self._core.max_episode_steps
        bound = _episode_bound(self._core) if limit is None else limit
        if value is not None and value.max_episode_steps is None and bound is not None:
            value = _shallow_copy(value)
            value.max_episode_steps = bound
        self._spec = value

    @property
    def task(self) -> Any:
        """The Rust copies (``feedfreq._core.VecTask``): per copy ``pair``, ``epoch``,
        ``ask_likelihood``, ``distance``, ``cumulative_steps``, ``teacher_totals``."""
        return self._core

    def first_pairs(self) -> List[int]:
        """Where copy i's goal order begins after a seeded reset: pair ``i * pairs // num_envs``."""
        n = self._core.pairs
        return [i * n // self.num_envs for i in range(self.num_envs)]

    def reset(
        self, *, seed: Union[None, int, Sequence[Optional[int]]] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts the next episode of every copy. ``seed=s`` seeds copy i with agent seed
        ``s + i`` (a list gives one seed, or None, per copy) and begins its goal order at pair
        ``first_pairs()[i]``; ``options={"first_pair": [k_0, ...]}`` gives those pairs instead."""
        opts = _options(options, ("first_pair",))
        n = self.num_envs
        seeds: List[Optional[int]]
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
            base = _seed(seed)
            if base + n - 1 >= 2**64:
                raise ValueError(f"seed = {seed}: copy {n - 1} gets seed + {n - 1}, which must stay below 2**64")
            super().reset(seed=base)
            seeds = [base + i for i in range(n)]
        elif isinstance(seed, (list, tuple, np.ndarray)) and len(seed) == n:
            seeds = [None if s is None else _seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        else:
            raise ValueError(f"seed = {seed!r}: allowed are None, an integer in [0, 2**64), or a list of {n} such seeds (or None)")
        if not self._seeded:
            base = int(self.np_random.integers(0, 2**63))
            seeds = [base + i if s is None else s for i, s in enumerate(seeds)]
            self._seeded = True
        first: List[Optional[int]]
        if "first_pair" in opts:
            given = opts["first_pair"]
            if not isinstance(given, (list, tuple, np.ndarray)) or len(given) != n:
                raise ValueError(f"options['first_pair'] = {given!r}: allowed is a list of {n} pair indices, one per copy")
            first = [None if s is None else _pair(k, f"options['first_pair'][{i}]", self._core.pairs) for i, (s, k) in enumerate(zip(seeds, given))]
            if any(s is None for s in seeds):
                raise ValueError("options['first_pair']: takes effect where a copy's goal order starts again; pass seed too")
        else:
            first = [None if s is None else k for s, k in zip(seeds, self.first_pairs())]
        return self._core.reset(seeds, first), {}

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """Steps every copy (next-step autoreset: a copy whose episode ended at the last step
        is reset instead, its action unused). ``info``: ``corrected`` and ``consulted`` (bool,
        one per copy) and their masks ``_corrected``, ``_consulted`` (False where a copy was
        reset instead of stepped). The arrays are new ones every step."""
        a = actions
        if type(a) is not np.ndarray or a.dtype is not _FLOAT32:
            a = _float32(actions, self._action_shape, "actions", f"one row per copy, one value per moving joint of {self.condition}")
        return self._step(a)

    def render(self) -> Optional[Tuple[np.ndarray, ...]]:
        """With ``render_mode="rgb_array"``: one picture per copy (see ``ReachingEnv.render``)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: create the environment with render_mode='rgb_array'")
            return None
        return tuple(self._core.render(i) for i in range(self.num_envs))


def environment_id(condition: str) -> str:
    return f"feedfreq/Reaching-{condition}-v0"


def register_robots(path: str) -> Tuple[str, ...]:
    """Registers the tasks of a robot file (or of every ``*.toml`` robot file in a folder; format:
    docs/KINEMATICS.md) as conditions and as ``feedfreq/Reaching-<task>-v0`` environments, and
    returns their names. A bad file raises ``ValueError`` naming the file and the element."""
    names = tuple(_core.register_robots(str(path)))
    _register(names)
    return names


def register_environments() -> None:
    """Registers ``feedfreq/Reaching-<condition>-v0`` for every name of ``CONDITIONS`` (once)."""
    _register(CONDITIONS)


def _register(conditions: Sequence[str]) -> None:
    for condition in conditions:
        env_id = environment_id(condition)
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="feedfreq.envs:ReachingEnv",
                vector_entry_point="feedfreq.envs:ReachingVectorEnv",
                kwargs={"condition": condition},
            )
