"""The native vector environment: Gymnasium's VectorEnv API, next-step autoreset, and each copy
bit for bit the single environment with the copy's seed, first pair and actions."""

import gymnasium as gym
import numpy as np
import pytest

import feedfreq
from feedfreq.envs import ReachingVectorEnv


def make_vec(condition, n, **kwargs):
    return gym.make_vec(f"feedfreq/Reaching-{condition}-v0", num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def test_make_vec_returns_a_native_vector_env_with_the_batched_spaces():
    envs = make_vec("kuka2", 4, ask_likelihood=0.5)
    assert isinstance(envs, gym.vector.VectorEnv) and isinstance(envs.unwrapped, ReachingVectorEnv)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert envs.num_envs == 4
    assert envs.observation_space.shape == (4, 4) and envs.action_space.shape == (4, 2)
    assert envs.single_observation_space == gym.make("feedfreq/Reaching-kuka2-v0").observation_space
    obs, info = envs.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (4, 4) and info == {}
    obs, rewards, terminated, truncated, info = envs.step(envs.action_space.sample())
    assert obs.dtype == np.float32 and obs.shape == (4, 4)
    assert rewards.shape == (4,) and terminated.shape == truncated.shape == (4,)
    assert terminated.dtype == truncated.dtype == np.bool_
    for key in ("corrected", "consulted", "_corrected", "_consulted"):
        assert info[key].dtype == np.bool_ and info[key].shape == (4,)
    assert info["_corrected"].all()
    # The default vectorisation of these ids is the native one.
    assert isinstance(gym.make_vec("feedfreq/Reaching-nao2-v0", num_envs=2).unwrapped, ReachingVectorEnv)


CASES = [
    ("kuka2", {"ask_likelihood": 0.5}),
    ("nao2", {"ask_likelihood": 0.3, "goal_order": "shuffled"}),
    ("kuka4", {"ask_likelihood": 0.9, "error_rate": 0.2, "steps_max_counts": "undo-as-step", "split": "validation"}),
    ("nao2", {"ask_likelihood": feedfreq.Schedule.proficiency(0.2, 0.8), "steps_max_counts": "kept"}),
    ("kuka2", {"ask_likelihood": 0.7, "max_episode_steps": 7}),
]


@pytest.mark.parametrize("condition, kwargs", CASES)
def test_each_copy_is_the_single_environment_with_its_seed_and_first_pair(condition, kwargs):
    """Copy i after ``reset(seed=s)`` is ``gym.make`` reset with seed s + i and
    ``options={"first_pair": first_pairs()[i]}``, across next-step autoresets: every
    observation byte, reward and flag."""
    n, seed = 5, 11
    envs = make_vec(condition, n, **kwargs)
    singles = [gym.make(f"feedfreq/Reaching-{condition}-v0", **kwargs) for _ in range(n)]
    obs, _ = envs.reset(seed=seed)
    first = envs.unwrapped.first_pairs()
    assert len(set(first)) == n, first
    for i, env in enumerate(singles):
        o, info = env.reset(seed=seed + i, options={"first_pair": first[i]})
        assert o.tobytes() == obs[i].tobytes()
        assert info["pair"] == envs.unwrapped.task.pair[i]
        if kwargs.get("goal_order", "dataset") == "dataset":
            assert info["pair"] == first[i]
    rng = np.random.default_rng(5)
    ended = [False] * n
    counts = {"autoresets": 0, "terminated": 0, "truncated": 0, "corrected": 0}
    for t in range(400):
        actions = rng.uniform(-1, 1, envs.action_space.shape).astype(np.float32)
        if t % 7 == 0:
            actions[:, 0] = 1.0  # drive some joints to their limits: truncations, corrections
        obs, rewards, terminated, truncated, info = envs.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:
                o, _ = env.reset()
                want = (0.0, False, False, False, False, False)
                counts["autoresets"] += 1
            else:
                o, r, te, tr, inf = env.step(actions[i])
                want = (r, te, tr, inf["corrected"], inf["consulted"], True)
                counts["terminated"] += te
                counts["truncated"] += tr
                counts["corrected"] += inf["corrected"]
            got = (rewards[i], terminated[i], truncated[i], info["corrected"][i], info["consulted"][i], info["_corrected"][i])
            assert o.tobytes() == obs[i].tobytes(), (t, i)
            assert got == want, (t, i)
            ended[i] = bool(want[1] or want[2])
        assert envs.unwrapped.task.pair == [env.unwrapped.task.pair for env in singles]
    assert envs.unwrapped.task.teacher_totals == [env.unwrapped.task.teacher_totals for env in singles]
    assert counts["autoresets"] > n and counts["truncated"] > 0, counts
    if kwargs.get("ask_likelihood") not in (0.0,):
        assert counts["corrected"] > 0, counts


def test_max_episode_steps_is_gymnasiums_time_limit():
    envs = make_vec("kuka2", 2, max_episode_steps=3)
    assert envs.spec.max_episode_steps == 3
    envs.reset(seed=0)
    zeros = np.zeros((2, 2), dtype=np.float32)
    flags = [envs.step(zeros)[3].tolist() for _ in range(4)]
    assert flags == [[False, False], [False, False], [True, True], [False, False]]
    assert make_vec("kuka2", 2).spec.max_episode_steps == 60
    assert make_vec("kuka2", 2, steps_max_counts="kept").spec.max_episode_steps is None


def test_copies_walk_distinct_goal_orders_and_seeds_reproduce():
    n = 4
    envs = make_vec("nao2", n, ask_likelihood=0.5)
    pairs = envs.unwrapped.task.pairs
    envs.reset(seed=1)
    assert envs.unwrapped.first_pairs() == [0, pairs // 4, pairs // 2, 3 * pairs // 4]
    seen = [envs.unwrapped.task.pair]
    for _ in range(3):
        envs.reset()
        seen.append(envs.unwrapped.task.pair)
    orders = list(zip(*seen))
    assert len(set(orders)) == n, orders
    assert all(o[k + 1] == (o[k] + 1) % pairs for o in orders for k in range(3))

    def run(seed, goal_order="dataset"):
        e = make_vec("nao2", n, ask_likelihood=0.5, goal_order=goal_order)
        out = [e.reset(seed=seed)[0]]
        rng = np.random.default_rng(0)
        for _ in range(100):
            o, r, te, tr, info = e.step(rng.uniform(-1, 1, (n, 2)).astype(np.float32))
            out += [o, r, te, tr, info["corrected"]]
        return np.concatenate([np.asarray(x, dtype=np.float64).ravel() for x in out])

    assert run(3).tobytes() == run(3).tobytes()
    assert run(3).tobytes() != run(4).tobytes()
    assert run(3, "shuffled").tobytes() != run(3).tobytes()


def test_a_list_of_seeds_and_first_pairs():
    envs = make_vec("kuka2", 3)
    obs, _ = envs.reset(seed=[5, 9, 5], options={"first_pair": [2, 2, 4]})
    assert envs.unwrapped.task.pair == [2, 2, 4]
    single = gym.make("feedfreq/Reaching-kuka2-v0")
    assert single.reset(seed=9, options={"first_pair": 2})[0].tobytes() == obs[1].tobytes()
    # Without a seed every copy goes on to its next pair.
    envs.reset()
    assert envs.unwrapped.task.pair == [3, 3, 5]


@pytest.mark.parametrize(
    "call, names",
    [
        (lambda e: e.step(np.zeros((3, 3), dtype=np.float32)), ["actions", "shape", "(3, 2)"]),
        (lambda e: e.step(np.zeros((2, 2), dtype=np.float32)), ["actions", "shape"]),
        (lambda e: e.step(np.full((3, 2), "a")), ["actions", "dtype"]),
        (lambda e: e.step(np.zeros((3, 2), dtype=np.complex64)), ["actions", "dtype"]),
        (lambda e: e.step([[0.0, 0.0], [0.0, float("nan")], [0.0, 0.0]]), ["actions[1, 1]", "finite", "[-1, 1]"]),
        (lambda e: e.step(np.full((3, 2), 1.5, dtype=np.float32)), ["actions[0, 0]", "[-1, 1]"]),
        (lambda e: e.reset(seed=2**64), ["seed", "2**64"]),
        (lambda e: e.reset(seed=2**64 - 2), ["seed", "copy 2"]),
        (lambda e: e.reset(seed=-1), ["seed", "2**64"]),
        (lambda e: e.reset(seed=[1, 2]), ["seed", "list of 3"]),
        (lambda e: e.reset(seed=[1, 2, 2**70]), ["seed[2]"]),
        (lambda e: e.reset(options={"first_pairs": [0, 0, 0]}), ["options", "first_pairs", "first_pair"]),
        (lambda e: e.reset(seed=1, options={"first_pair": [0, 0, 10**6]}), ["first_pair", "allowed are pairs"]),
        (lambda e: e.reset(options={"first_pair": [0, 0, 0]}), ["first_pair", "seed"]),
    ],
)
def test_bad_input_is_a_value_error_and_harms_nothing(call, names):
    envs = make_vec("kuka2", 3, ask_likelihood=0.5)
    twin = make_vec("kuka2", 3, ask_likelihood=0.5)
    for e in (envs, twin):
        e.reset(seed=2)
    with pytest.raises(ValueError) as err:
        call(envs)
    for name in names:
        assert name in str(err.value), str(err.value)
    a = np.full((3, 2), 0.3, dtype=np.float32)
    for _ in range(3):
        assert envs.step(a)[0].tobytes() == twin.step(a)[0].tobytes()


def test_bad_construction_and_step_before_reset():
    for kwargs, name in [({"num_envs": 0}, "num_envs"), ({"max_episode_steps": 0}, "max_episode_steps"), ({"dataset_seed": 2**64}, "dataset_seed")]:
        with pytest.raises(ValueError, match=name):
            ReachingVectorEnv(**kwargs)
    with pytest.raises(ValueError, match="reset"):
        ReachingVectorEnv(2).step(np.zeros((2, 2), dtype=np.float32))


def test_every_step_returns_new_arrays():
    envs = make_vec("kuka2", 2)
    obs, _ = envs.reset(seed=0)
    kept = obs.copy()
    first = envs.step(np.full((2, 2), 0.5, dtype=np.float32))
    second = envs.step(np.full((2, 2), 0.5, dtype=np.float32))
    assert np.array_equal(obs, kept)
    for a, b in zip(first[:4], second[:4]):
        assert not np.shares_memory(a, b)
    assert not np.shares_memory(first[4]["corrected"], second[4]["corrected"])


def test_the_vector_env_renders_one_picture_per_copy():
    envs = make_vec("kuka2", 2, render_mode="rgb_array")
    envs.reset(seed=0)
    frames = envs.render()
    assert len(frames) == 2 and all(f.shape == feedfreq._core.RENDER_SIZE + (3,) and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[1])
