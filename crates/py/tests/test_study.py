"""feedfreq.Study: the CLI's study from Python, with the built-in learner and with a NumPy agent
(examples/python/numpy_cacla.py) under the paper's protocol."""

import importlib.util
import json
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import feedfreq

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]
SPEC = HERE / "data" / "study-nao2.toml"
#: What `cargo xtask reproduce crates/py/tests/data/study-nao2.toml` writes (held to the CLI
#: by the Rust end-to-end test `python_studys_golden_is_the_clis`).
GOLDEN = REPO / "tests" / "golden" / "study-nao2"
GOLDEN_FILES = ("study-nao2.csv", "study-nao2.md", "study-nao2-divergence.md", "runs.csv")


def _example():
    path = REPO / "examples" / "python" / "numpy_cacla.py"
    spec = importlib.util.spec_from_file_location("numpy_cacla", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["numpy_cacla"] = module  # worker processes unpickle the learner by this name
    spec.loader.exec_module(module)
    return module


def test_the_built_in_learner_writes_the_clis_files(tmp_path):
    study = feedfreq.Study(SPEC, scale="paper", results=tmp_path)
    assert study.learner is None
    before = study.status()
    assert (before["runs"], before["to_train"]) == (4, 4)
    outcome = study.run(jobs=2)
    assert outcome["completed"] == 4 and outcome["missing"] == 0
    folder = tmp_path / "study-nao2" / "paper"
    for name in GOLDEN_FILES:
        assert (folder / name).read_bytes() == (GOLDEN / name).read_bytes(), name
    assert str(folder / "study-nao2.csv") in outcome["outputs"]
    again = study.run()
    assert again["completed"] == 0 and again["skipped"] == 4
    assert study.status()["to_train"] == 0


@pytest.fixture(scope="module")
def numpy_folder(tmp_path_factory):
    """The test grid trained by the NumPy agent in two shards of two processes each."""
    results = tmp_path_factory.mktemp("numpy-study")
    make_agent = _example().make_agent
    study = feedfreq.Study(SPEC, results=results)
    first = study.run(learner=make_agent, shard=(0, 2), jobs=2)
    assert (first["completed"], first["missing"], first["outputs"]) == (2, 2, None)
    second = study.run(learner=make_agent, shard=(1, 2), jobs=2)
    assert (second["completed"], second["missing"]) == (2, 0) and second["outputs"]
    return results


def _copy(folder, to):
    shutil.copytree(folder, to)
    return to


def test_a_numpy_agent_runs_the_study_and_gets_its_table(numpy_folder, tmp_path):
    results = _copy(numpy_folder, tmp_path / "results")
    folder = results / "study-nao2" / "paper"
    table = (folder / "study-nao2.csv").read_text().splitlines()
    golden = (GOLDEN / "study-nao2.csv").read_text().splitlines()
    assert table[0] == golden[0] and len(table) == len(golden)
    assert table != golden  # another learner's numbers
    record = json.loads((folder / "nao2" / "L0.5" / "seed1.json").read_text())
    assert record["learner"] == {"name": "numpy-cacla", "version": "0.1"}
    assert [e["epoch"] for e in record["epochs"]] == [1, 2]
    e = record["epochs"][0]
    assert e["ask_likelihood"] == 0.5 and 0 < e["mistakes"] <= e["consultations"] <= e["cumulative_steps"]
    assert record["epochs"][1]["cumulative_steps"] > e["cumulative_steps"]
    # The folder belongs to the learner: reopened, the study knows it, and has nothing to train.
    reopened = feedfreq.Study(SPEC, results=results)
    assert reopened.learner == ("numpy-cacla", "0.1")
    assert reopened.status()["to_train"] == 0
    assert reopened.run(learner=_example().make_agent)["completed"] == 0
    # The same seed gives the same run: a fresh folder trains one run again, bit for bit.
    again = tmp_path / "again"
    assert feedfreq.Study(SPEC, results=again).run(learner=_example().make_agent, shard=(1, 4))["completed"] == 1
    (first,) = (again / "study-nao2" / "paper").rglob("seed*.json")
    assert first.read_bytes() == (folder / first.relative_to(again / "study-nao2" / "paper")).read_bytes()


def test_records_of_different_learners_never_mix(numpy_folder, tmp_path):
    results = _copy(numpy_folder, tmp_path / "results")
    study = feedfreq.Study(SPEC, results=results)
    assert study.run()["completed"] == 0  # a complete folder of another learner: analysed
    # That analysis offered the runs to shared-runs/, under run hashes that name the learner.
    (results / "study-nao2" / "paper" / "nao2" / "L0.5" / "seed2.json").unlink()
    assert study.status()["groups"][1]["shared"] == 1
    shutil.rmtree(results / "shared-runs")
    with pytest.raises(ValueError, match="numpy-cacla 0.1"):
        study.run()  # the built-in trainer does not train another learner's runs
    make_agent = _example().make_agent
    renamed = feedfreq.learner("numpy-cacla", "0.2")(lambda task: make_agent(task))
    with pytest.raises(ValueError, match="fresh"):
        study.run(learner=renamed, shard=(1, 4))
    assert study.run(learner=renamed, fresh=True, shard=(1, 4))["completed"] == 1
    kept = [p.name for p in (results / "study-nao2").iterdir()]
    assert any(name.startswith("paper.replaced-") for name in kept), kept


def test_the_cli_module_runs_and_reports_a_study(tmp_path):
    run = lambda *args: subprocess.run([sys.executable, "-m", "feedfreq", *args], capture_output=True, text=True, cwd=REPO)
    learner = "examples/python/numpy_cacla.py:make_agent"
    out = run("reproduce", str(SPEC), "--results", str(tmp_path), "--learner", learner, "--shard", "1/4", "--jobs", "1")
    assert out.returncode == 0, out.stderr
    status = run("status", str(SPEC), "--results", str(tmp_path))
    assert status.returncode == 0, status.stderr
    assert "learner numpy-cacla 0.1" in status.stdout and "to train: 3 of 4" in status.stdout
    bad = run("reproduce", str(SPEC), "--results", str(tmp_path), "--shard", "9/4")
    assert bad.returncode == 2 and "K/N" in bad.stderr


def test_bad_input_raises_value_errors_naming_it(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        feedfreq.Study(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="scale"):
        feedfreq.Study(SPEC, scale="huge")
    study = feedfreq.Study(SPEC, results=tmp_path)
    with pytest.raises(ValueError, match="learner"):
        study.run(learner=lambda task: None)  # no name, no version
    with pytest.raises(ValueError, match="learner name"):
        study.run(learner=feedfreq.learner("two words", "1")(lambda task: None))
    with pytest.raises(ValueError, match="jobs"):
        study.run(jobs=-1)
    with pytest.raises(ValueError, match="shard"):
        study.status(shard=(3, 2))
    with pytest.raises(ValueError, match="condition"):
        study.status(conditions=["kuka9"])


def test_a_learner_returning_nan_stops_with_the_runs_name(tmp_path):
    class Broken:
        def __init__(self, task):
            self.dim = task.action_space.shape[0]

        def act(self, observation):
            return np.full(self.dim, np.nan, dtype=np.float32)

        def learn(self, *transition):
            pass

        def policy(self, observations):
            return np.zeros((len(observations), self.dim), dtype=np.float32)

    with pytest.raises(ValueError, match="action"):
        feedfreq.Study(SPEC, results=tmp_path).run(learner=feedfreq.learner("broken", "0")(Broken), shard=(1, 4))
    assert not list((tmp_path / "study-nao2" / "paper").rglob("seed*.json"))


def test_a_task_is_what_the_built_in_trainer_trains(tmp_path):
    study = feedfreq.Study(SPEC, results=tmp_path)
    with study._of(("probe", "1")).trainer() as trainer:
        keys = trainer.to_train()
        assert keys == study.runs() and keys[0] == ("nao2", "0", 1)
        task = feedfreq.study._task(trainer.task(("nao2", "0.5", 2)))
    hyper = (REPO / "experiments" / "hyperparams" / "nao2.toml").read_text()
    assert (task.condition, task.seed, task.epochs, task.ask_likelihood, task.learn) == ("nao2", 2, 2, 0.5, True)
    assert f"actor_learning_rate = {task.hyperparameters['actor_learning_rate']!r}" in hyper
    assert task.steps_max == 20 and task.observation_space.shape == (4,)


def test_evaluate_takes_a_policy_that_returns_actions_and_a_state():
    """Stable-Baselines3's `model.predict` returns (actions, state): evaluate takes it as is."""
    zeros = lambda s: np.zeros((len(s), 2), dtype=np.float32)
    plain = feedfreq.evaluate("nao2", zeros, batched=True)
    assert feedfreq.evaluate("nao2", lambda s: (zeros(s), None), batched=True) == plain
    assert feedfreq.evaluate("nao2", lambda s: (np.zeros(2, dtype=np.float32), None)) == plain


def test_the_loop_runs_a_schedule_epoch_by_epoch(tmp_path):
    """Each epoch is one pass over the training split, at the L the schedule gives it."""
    import dataclasses

    study = feedfreq.Study(SPEC, results=tmp_path)
    with study._of(("probe", "1")).trainer() as trainer:
        task = feedfreq.study._task(trainer.task(("nao2", "0.5", 1)))
    task = dataclasses.replace(task, ask_likelihood=feedfreq.Schedule.piecewise([(1, 0.0), (2, 0.9)]))

    class Still:
        def act(self, observation):
            return np.zeros(2, dtype=np.float32)

        def learn(self, *transition):
            pass

        def policy(self, observations):
            return np.zeros((len(observations), 2), dtype=np.float32)

    record = feedfreq.train_run(task, Still())
    first, second = record["epochs"]
    assert (first["ask_likelihood"], second["ask_likelihood"]) == (0.0, 0.9)
    assert first["consultations"] == 0 < second["consultations"]
    # A still arm reaches no goal: every episode runs Steps_max steps (20 for nao2).
    assert first["train_mean_episode_length"] == 20.0 and first["train_failure_rate"] == 1.0
    assert second["cumulative_steps"] == 2 * first["cumulative_steps"] == 2 * 20 * 220
