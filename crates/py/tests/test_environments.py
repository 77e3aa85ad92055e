"""The Gymnasium environments: API conformance, the teacher's semantics, and bad input."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import feedfreq


@pytest.mark.parametrize("condition", feedfreq.CONDITIONS)
def test_check_env_passes_for_every_registered_environment(condition):
    env = gym.make(f"feedfreq/Reaching-{condition}-v0", ask_likelihood=0.5)
    check_env(env.unwrapped, skip_render_check=True)
    dof, task_dim, steps_max, radius, n_train = feedfreq._core.condition_facts(condition)
    assert env.observation_space.shape == (dof + task_dim,)
    assert env.action_space.shape == (dof,)
    assert env.unwrapped.task.steps_max == steps_max


def test_a_corrected_step_leaves_the_observation_and_earns_nothing():
    env = gym.make("feedfreq/Reaching-kuka2-v0", ask_likelihood=0.99)
    obs, _ = env.reset(seed=3)
    corrected = 0
    for k in range(200):
        action = np.array([0.5, -0.4] if k % 2 else [-0.5, 0.4], dtype=np.float32)
        nxt, reward, terminated, truncated, info = env.step(action)
        if info["corrected"]:
            corrected += 1
            assert info["consulted"]
            np.testing.assert_array_equal(nxt, obs)
            assert reward == 0.0 and not terminated
        if terminated or truncated:
            nxt, _ = env.reset()
        obs = nxt
    assert corrected > 20


def test_at_l_zero_the_teacher_is_never_consulted():
    env = gym.make("feedfreq/Reaching-nao2-v0", ask_likelihood=0.0)
    env.reset(seed=1)
    for _ in range(100):
        *_, terminated, truncated, info = env.step(env.action_space.sample())
        assert not info["consulted"] and not info["corrected"]
        if terminated or truncated:
            env.reset()
    assert env.unwrapped.task.teacher_totals == (0, 0)


def test_episodes_walk_the_pairs_in_dataset_order_and_a_seed_restarts():
    env = gym.make("feedfreq/Reaching-nao2-v0").unwrapped
    pairs = [env.reset(seed=5)[1]["pair"]] + [env.reset()[1]["pair"] for _ in range(4)]
    assert pairs == [0, 1, 2, 3, 4]
    assert env.reset(seed=6)[1]["pair"] == 0


def test_a_shuffled_order_visits_every_pair_once_per_epoch_and_depends_on_the_seed():
    env = feedfreq.ReachingEnv("nao2", goal_order="shuffled")
    n = env.task.pairs
    first = [env.reset(seed=1)[1]["pair"]] + [env.reset()[1]["pair"] for _ in range(n - 1)]
    assert sorted(first) == list(range(n)) and first != list(range(n))
    second = [env.reset()[1]["pair"] for _ in range(n)]
    assert sorted(second) == list(range(n)) and second != first
    again = [env.reset(seed=1)[1]["pair"]] + [env.reset()[1]["pair"] for _ in range(n - 1)]
    assert again == first
    other = [env.reset(seed=2)[1]["pair"]] + [env.reset()[1]["pair"] for _ in range(n - 1)]
    assert other != first


def test_a_schedule_switches_l_per_pass_over_the_split():
    schedule = feedfreq.Schedule.piecewise([(1, 0.0), (2, 0.9)])
    env = feedfreq.ReachingEnv("nao2", ask_likelihood=schedule)
    n = env.task.pairs
    _, info = env.reset(seed=0)
    assert (info["epoch"], info["ask_likelihood"]) == (1, 0.0)
    for _ in range(n - 1):
        _, info = env.reset()
    assert (info["epoch"], info["ask_likelihood"]) == (1, 0.0)
    _, info = env.reset()
    assert (info["epoch"], info["ask_likelihood"]) == (2, 0.9)
    # (epoch, L) pairs are accepted as they are.
    env = feedfreq.ReachingEnv("nao2", ask_likelihood=[(1, 0.2), (3, 0.5)])
    assert env.reset(seed=0)[1]["ask_likelihood"] == 0.2


def test_a_correction_budget_silences_the_teacher():
    env = feedfreq.ReachingEnv("kuka2", ask_likelihood=0.9, correction_budget=5)
    env.reset(seed=2)
    for k in range(300):
        *_, terminated, truncated, _ = env.step(np.array([1.0, -1.0] if k % 2 else [-1.0, 1.0], dtype=np.float32))
        if terminated or truncated:
            env.reset()
    assert env.task.teacher_totals[1] == 5


def test_a_proficiency_schedule_follows_the_previous_pass():
    schedule = feedfreq.Schedule.proficiency(0.5, 0.9)
    env = feedfreq.ReachingEnv("nao2", ask_likelihood=schedule)
    n = env.task.pairs
    rng = np.random.default_rng(3)
    reached = 0
    _, info = env.reset(seed=0)
    assert (info["epoch"], info["ask_likelihood"]) == (1, 0.5)
    for episode in range(n):
        if episode > 0:
            _, info = env.reset()
            assert info["epoch"] == 1
        while True:
            action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                reached += int(terminated)
                break
    assert 0 < reached < n
    _, info = env.reset()
    assert info["epoch"] == 2
    assert info["ask_likelihood"] == pytest.approx(0.5 + 0.4 * reached / n, abs=1e-12)
    with pytest.raises(ValueError, match="ask_likelihood"):
        feedfreq.ReachingEnv("nao2", ask_likelihood=feedfreq.Schedule.proficiency(0.5, 1.0))


def test_truncation_comes_at_steps_max():
    env = feedfreq.ReachingEnv("kuka7", ask_likelihood=0.0)
    env.reset(seed=0)
    zero = np.zeros(7, dtype=np.float32)
    for k in range(1, env.task.steps_max + 1):
        _, _, terminated, truncated, _ = env.step(zero)
        assert not terminated
        assert truncated == (k == env.task.steps_max)


@pytest.mark.parametrize(
    "kwargs, names",
    [
        ({"condition": "ur5"}, ["condition", "nao2", "kuka7"]),
        ({"ask_likelihood": 1.0}, ["ask_likelihood", "0 <= L < 1"]),
        ({"ask_likelihood": -0.1}, ["ask_likelihood", "0 <= L < 1"]),
        ({"ask_likelihood": math.nan}, ["ask_likelihood", "0 <= L < 1"]),
        ({"ask_likelihood": "high"}, ["ask_likelihood", "Schedule"]),
        ({"ask_likelihood": [(2, 0.5)]}, ["ask_likelihood", "start at 1"]),
        ({"split": "holdout"}, ["split", "validation"]),
        ({"goal_order": "random"}, ["goal_order", "shuffled"]),
        ({"steps_max_counts": "all"}, ["steps_max_counts", "undo-as-step"]),
        ({"error_rate": 1.0}, ["error_rate", "[0, 1)"]),
        ({"error_rate": math.nan}, ["error_rate", "[0, 1)"]),
        ({"correction_budget": -1}, ["correction_budget", ">= 0"]),
        ({"dataset_seed": -3}, ["dataset_seed", ">= 0"]),
    ],
)
def test_bad_arguments_raise_a_value_error_naming_them(kwargs, names):
    args = {"condition": "kuka2", **kwargs}
    with pytest.raises(ValueError) as e:
        feedfreq.ReachingEnv(**args)
    for name in names:
        assert name in str(e.value), str(e.value)


@pytest.mark.parametrize(
    "action, names",
    [
        ([0.1, 0.2, 0.3], ["action", "shape", "(2,)"]),
        ([[0.1, 0.2]], ["action", "shape"]),
        ([math.nan, 0.0], ["action[0]", "finite", "[-1, 1]"]),
        ([0.0, math.inf], ["action[1]", "finite"]),
        ([0.0, 1.5], ["action[1]", "[-1, 1]"]),
        (["a", "b"], ["action", "dtype"]),
    ],
)
def test_bad_actions_raise_a_value_error(action, names):
    env = feedfreq.ReachingEnv("kuka2")
    env.reset(seed=0)
    with pytest.raises(ValueError) as e:
        env.step(action)
    for name in names:
        assert name in str(e.value), str(e.value)
    # The environment is unharmed.
    env.step(np.zeros(2, dtype=np.float32))


def test_stepping_a_finished_episode_is_refused():
    env = feedfreq.ReachingEnv("kuka2")
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2, dtype=np.float32))
    env.reset(seed=0)
    for _ in range(env.task.steps_max):
        *_, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
    assert truncated
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2, dtype=np.float32))


def test_a_bad_seed_is_a_value_error():
    env = feedfreq.ReachingEnv("kuka2")
    with pytest.raises((ValueError, TypeError)):
        env.reset(seed=-1)
