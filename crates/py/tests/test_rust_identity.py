"""Bit-identity with the Rust side: the trajectory and the evaluation the Rust tests wrote
(`crates/cacla/tests/python_goldens.rs`)."""

import numpy as np
import pytest
import gymnasium as gym

import feedfreq
from conftest import DATA, load


def f32(values):
    return np.asarray(values, dtype=np.float32)


def test_the_same_seed_and_actions_give_the_rust_trajectory_bit_for_bit():
    golden = load("trajectory-nao2.json")
    env = gym.make(
        f"feedfreq/Reaching-{golden['condition']}-v0",
        ask_likelihood=golden["ask_likelihood"],
        dataset_seed=golden["dataset_seed"],
    )
    obs, _ = env.reset(seed=golden["seed"])
    resets = iter(golden["resets"])
    np.testing.assert_array_equal(obs, f32(next(resets)))
    counts = {"corrected": 0, "terminated": 0, "truncated": 0}
    for k, step in enumerate(golden["steps"]):
        obs, reward, terminated, truncated, info = env.step(f32(step["action"]))
        assert obs.dtype == np.float32
        assert obs.tobytes() == f32(step["observation"]).tobytes(), f"step {k}"
        assert (reward, terminated, truncated, info["corrected"], info["consulted"]) == (
            step["reward"],
            step["terminated"],
            step["truncated"],
            step["corrected"],
            step["consulted"],
        ), f"step {k}"
        for key in counts:
            counts[key] += step[key]
        if terminated or truncated:
            obs, _ = env.reset()
            assert obs.tobytes() == f32(next(resets)).tobytes(), f"reset after step {k}"
    # The golden exercises every outcome.
    assert all(v > 0 for v in counts.values()), counts


def test_evaluating_a_rust_trained_actor_gives_the_rust_evaluation_exactly():
    golden = load("evaluation-nao2.json")
    policy = feedfreq.ActorPolicy(str(DATA / golden["checkpoint"]))
    got = feedfreq.evaluate(golden["condition"], policy, split=golden["split"], dataset_seed=golden["dataset_seed"])
    assert got == (golden["failure_rate"], golden["positioning_error"], golden["mean_episode_length"])
    assert 0.0 < got.failure_rate < 1.0


def test_an_unbatched_policy_evaluates_to_the_same():
    golden = load("evaluation-nao2.json")
    actor = feedfreq.ActorPolicy(str(DATA / golden["checkpoint"]))
    calls = []

    def one(obs):
        calls.append(obs.shape)
        return actor(obs[None, :])[0].astype(np.float64)

    got = feedfreq.evaluate("nao2", one)
    assert got.failure_rate == golden["failure_rate"]
    assert got.positioning_error == golden["positioning_error"]
    assert set(calls) == {(4,)}


def test_a_numpy_reimplementation_of_the_actor_agrees_closely():
    """The checkpoint's weights are what the Rust actor computes with: a float64 NumPy forward
    pass gives nearly the same actions (not the same bits: another summation order)."""
    cp = load("actor-nao2.json")
    shape, params = cp["shape"], np.asarray(cp["params"], dtype=np.float64)
    widths = [shape["inputs"], *shape["hidden"], shape["outputs"]]
    assert params.size == sum(i * o + o for i, o in zip(widths, widths[1:]))
    actor = feedfreq.ActorPolicy(str(DATA / "actor-nao2.json"))
    states = np.random.default_rng(0).uniform(-1, 1, (64, 4)).astype(np.float32)
    got = actor(states)
    assert got.shape == (64, 2)
    assert np.all(np.abs(got) <= 1.0)
    # Layers may be stored either way round; one of the two readings must reproduce the actor.
    def forward(transpose):
        x, at = states.astype(np.float64), 0
        for li, (i, o) in enumerate(zip(widths, widths[1:])):
            w = params[at : at + i * o].reshape((i, o) if transpose else (o, i))
            w = w if transpose else w.T
            b = params[at + i * o : at + i * o + o]
            at += i * o + o
            x = x @ w + b
            if li < len(widths) - 2:
                x = np.maximum(x, 0.0)
        return np.clip(x, -1, 1)

    assert min(np.max(np.abs(forward(t) - got)) for t in (False, True)) < 1e-5


def test_policy_errors_are_value_errors():
    with pytest.raises(ValueError, match="shape"):
        feedfreq.evaluate("nao2", lambda s: np.zeros((len(s), 3), dtype=np.float32), batched=True)
    with pytest.raises(ValueError, match="finite"):
        feedfreq.evaluate("nao2", lambda s: np.full(2, np.nan))
    with pytest.raises(ValueError, match="split"):
        feedfreq.evaluate("nao2", lambda s: np.zeros(2), split="holdout")
    with pytest.raises(ValueError, match="condition"):
        feedfreq.evaluate("ur5", lambda s: np.zeros(2))
    with pytest.raises(ValueError, match="callable"):
        feedfreq.evaluate("nao2", 3)
    with pytest.raises(ValueError, match="actor-missing.json"):
        feedfreq.ActorPolicy(str(DATA / "actor-missing.json"))
