"""Gymnasium's conventions: observation bounds, rendering, the spec's episode bound, reset
options, pickling and copying, and ValueError for bad input."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import feedfreq
from feedfreq.envs import ReachingEnv, ResetNeeded

SPLITS = ("train", "validation", "test")


@pytest.mark.parametrize("condition", feedfreq.CONDITIONS)
def test_every_observation_of_every_split_lies_in_the_observation_space(condition):
    """Every episode's first observation (each pair's start and goal) of each split, and the
    observations of random walks to the joint limits, are inside ``observation_space``; the
    space is the same for the three splits."""
    spaces = []
    for split in SPLITS:
        env = ReachingEnv(condition, split=split)
        space = env.observation_space
        spaces.append(space)
        n = env.task.pairs
        first = np.stack([env.reset(seed=0)[0]] + [env.reset()[0] for _ in range(n - 1)])
        assert first.dtype == np.float32
        assert np.all(first >= space.low) and np.all(first <= space.high), (split, first.min(0), first.max(0), space)
        rng = np.random.default_rng(0)
        for _ in range(3):
            env.reset()
            while True:
                obs, _, terminated, truncated, _ = env.step(np.sign(rng.uniform(-1, 1, env.action_space.shape)).astype(np.float32))
                assert space.contains(obs), (split, obs)
                if terminated or truncated:
                    break
    assert all(s == spaces[0] for s in spaces)
    dof = env.task.action_dim
    assert np.all(spaces[0].low[:dof] == -1) and np.all(spaces[0].high[:dof] == 1)


@pytest.mark.parametrize("condition, axis", [("kuka7", "low"), ("nao4", "high")])
def test_the_goal_bounds_reach_past_the_task_box_where_goals_do(condition, axis):
    """kuka7's goals reach -1.0101 and nao4's 1.00097 on one axis (the task box is estimated
    from a sample): the space follows them rather than clipping at 1."""
    space = ReachingEnv(condition).observation_space
    bound = getattr(space, axis)
    assert (np.min(bound) < -1.0) if axis == "low" else (np.max(bound) > 1.0)


def frame(env):
    image = env.render()
    assert isinstance(image, np.ndarray) and image.dtype == np.uint8
    assert image.shape == feedfreq._core.RENDER_SIZE + (3,) == (240, 480, 3)
    return image


def mask(image, name):
    return np.all(image == np.asarray(feedfreq._core.RENDER_COLOURS[name], dtype=np.uint8), axis=-1)


def centre(m):
    rows, cols = np.nonzero(m)
    return cols.mean(), rows.mean()


@pytest.mark.parametrize("condition", ["kuka2", "nao4", "kuka7", "panda7"])
def test_rgb_array_draws_the_arm_and_the_goal(condition):
    env = gym.make(f"feedfreq/Reaching-{condition}-v0", render_mode="rgb_array")
    assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] > 0
    env.reset(seed=1)
    a = frame(env)
    assert np.array_equal(a, frame(env)), "the same state draws the same picture"
    for name in ("goal", "link", "joint", "tool"):
        assert mask(a, name).any(), name
    env.step(np.full(env.action_space.shape, 1.0, dtype=np.float32))
    b = frame(env)
    assert not np.array_equal(a, b), "the arm moved"
    # Another goal: the goal zone moves in both panels the way the goal moved along x (the
    # horizontal axis of both), and nowhere else.
    env.reset(seed=1)
    goals, masks = [], []
    for _ in range(12):
        goal = env.unwrapped.task.goal
        m = mask(frame(env), "goal")
        goals.append(goal)
        masks.append(m)
        env.reset()
    x = [g[0] for g in goals]  # every task space here has x as its first axis
    i, j = int(np.argmin(x)), int(np.argmax(x))
    for panel in (slice(0, 240), slice(240, 480)):
        assert centre(masks[i][:, panel])[0] < centre(masks[j][:, panel])[0]


def test_rgb_array_list_and_no_render_mode():
    env = gym.make("feedfreq/Reaching-nao2-v0", render_mode="rgb_array_list")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frames = env.render()
    assert len(frames) == 2 and frames[0].shape == (240, 480, 3)
    plain = gym.make("feedfreq/Reaching-nao2-v0")
    plain.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert plain.render() is None
    with pytest.raises(ValueError, match="render_mode"):
        ReachingEnv("nao2", render_mode="human")


def wrappers(env):
    names = []
    while isinstance(env, gym.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return names


def test_the_spec_bounds_episodes_without_a_time_limit_wrapper():
    env = gym.make("feedfreq/Reaching-kuka7-v0", ask_likelihood=0.0)
    assert env.spec.max_episode_steps == env.unwrapped.task.steps_max == 60
    assert "TimeLimit" not in wrappers(env)
    # The environment truncates itself at Steps_max, and only there.
    env.reset(seed=0)
    zero = np.zeros(7, dtype=np.float32)
    flags = [env.step(zero)[2:4] for _ in range(60)]
    assert flags == [(False, False)] * 59 + [(False, True)]
    # Under "kept" a corrected action costs nothing of Steps_max: no number bounds an episode.
    kept = gym.make("feedfreq/Reaching-kuka2-v0", ask_likelihood=0.9, steps_max_counts="kept")
    assert kept.spec.max_episode_steps is None and "TimeLimit" not in wrappers(kept)
    kept.reset(seed=0)
    steps = 0
    while True:
        # Standing still is a mistake (the distance does not fall) and is never a reach.
        *_, terminated, truncated, _ = kept.step(np.zeros(2, dtype=np.float32))
        steps += 1
        if terminated or truncated:
            break
    assert steps > 60
    # An explicit max_episode_steps is Gymnasium's TimeLimit.
    short = gym.make("feedfreq/Reaching-kuka2-v0", max_episode_steps=5)
    assert short.spec.max_episode_steps == 5 and "TimeLimit" in wrappers(short)


def test_reset_options():
    env = ReachingEnv("nao2")
    assert env.reset(seed=3, options={"first_pair": 7})[1]["pair"] == 7
    assert env.reset()[1]["pair"] == 8
    assert env.reset(options={})[1]["pair"] == 9
    for options, names in [
        ({"start": 1}, ["options", "'start'", "first_pair"]),
        ({"first_pair": 1}, ["first_pair", "seed"]),
        ({"first_pair": -1}, ["first_pair", "allowed are pairs 0 ... 219"]),
        ({"first_pair": True}, ["first_pair", "allowed are pairs"]),
        ("first_pair", ["options", "dict"]),
    ]:
        with pytest.raises(ValueError) as err:
            env.reset(options=options)
        assert all(n in str(err.value) for n in names), str(err.value)
    with pytest.raises(ValueError, match="allowed are pairs 0 ... 219"):
        env.reset(seed=1, options={"first_pair": 220})


def trajectory(env, steps=150):
    rng = np.random.default_rng(7)
    out = []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append((obs.tobytes(), reward, terminated, truncated, info["corrected"], info["consulted"], info["pair"], info["epoch"]))
        if terminated or truncated:
            obs, info = env.reset()
            out.append((obs.tobytes(), info["pair"], info["epoch"]))
    return out


@pytest.mark.parametrize("clone", ["pickle", "deepcopy"])
def test_a_copy_goes_on_exactly_as_the_original(clone):
    env = gym.make(
        "feedfreq/Reaching-nao2-v0", ask_likelihood=feedfreq.Schedule.piecewise([(1, 0.5), (2, 0.9)]),
        error_rate=0.1, goal_order="shuffled", correction_budget=400,
    )
    env.reset(seed=4)
    trajectory(env, 333)  # mid-episode, mid-epoch, the teacher's and the order's draws used
    twin = pickle.loads(pickle.dumps(env)) if clone == "pickle" else copy.deepcopy(env)
    assert twin.unwrapped.task is not env.unwrapped.task
    assert twin.unwrapped.task.teacher_totals == env.unwrapped.task.teacher_totals
    assert trajectory(twin, 600) == trajectory(env, 600)


def test_a_pickled_task_refuses_a_state_of_another_task():
    a = feedfreq._core.Task("kuka2", 0.0)
    b = feedfreq._core.Task("nao4", 0.0)
    with pytest.raises(ValueError, match="state"):
        b.__setstate__(a.__getstate__())
    with pytest.raises(ValueError, match="state"):
        b.__setstate__(b"{}")


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"dataset_seed": 2**64}, "dataset_seed"),
        ({"correction_budget": 2**64}, "correction_budget"),
        ({"consultation_budget": -1}, "consultation_budget"),
        ({"ask_likelihood": [(1, 0.1), (2**40, 0.2)]}, "ask_likelihood"),
    ],
)
def test_integers_out_of_range_are_value_errors(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ReachingEnv("kuka2", **kwargs)


@pytest.mark.parametrize("seed", [2**64, -1, True, 1.5, "1"])
def test_bad_seeds_are_value_errors(seed):
    env = ReachingEnv("kuka2")
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=seed)
    with pytest.raises(ValueError, match="seed"):
        env.task.reset(seed)
    assert env.reset(seed=2**64 - 1)[0].shape == (4,)


@pytest.mark.parametrize(
    "action, names",
    [
        (np.zeros(2, dtype=np.complex128), ["action", "dtype"]),
        (np.array(["0.1", "0.2"]), ["action", "dtype"]),
        (np.array([True, False]), ["action", "dtype"]),
        ([[0.0], [0.0, 1.0]], ["action"]),
        (np.zeros((2, 1), dtype=np.float32), ["action", "shape"]),
        (np.array([np.nan, 0.0]), ["action[0]", "finite"]),
    ],
)
def test_bad_action_dtypes_and_shapes_are_value_errors(action, names):
    env = ReachingEnv("kuka2")
    env.reset(seed=0)
    with pytest.raises(ValueError) as err:
        env.step(action)
    assert all(n in str(err.value) for n in names), str(err.value)


def test_a_step_after_the_episode_ended_is_a_value_error_in_python_and_in_rust():
    env = ReachingEnv("nao2")
    env.reset(seed=0)
    zero = np.zeros(2, dtype=np.float32)
    for _ in range(env.task.steps_max):
        *_, truncated, _ = env.step(zero)
    assert truncated and not env.task.running
    with pytest.raises(ValueError, match="ended"):
        env.step(zero)
    with pytest.raises(ResetNeeded):
        env.step(zero)
    with pytest.raises(ValueError, match="action: the episode has ended"):
        env.task.step(zero)
    env.reset()
    env.step(zero)
