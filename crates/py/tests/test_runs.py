"""load_runs: the long format of runs.csv from an archive batch and from a results folder."""

import gzip
import json

import pytest

import feedfreq
from conftest import REPO

pd = pytest.importorskip("pandas")
BATCH = REPO / "archive" / "fig-adaptive" / "paper-1.columns.gz"


def test_an_archive_batch_loads_as_the_long_format():
    runs = feedfreq.load_runs(BATCH)
    header = json.loads(gzip.open(BATCH, "rt").readline())
    assert set(runs["spec"]) == {header["spec"]}
    assert runs["seed"].nunique() == header["runs"]
    epochs = runs.groupby("seed")["epoch"].agg(["min", "max", "count"])
    assert (epochs["min"] == 0).all() and (epochs["count"] == epochs["max"] + 1).all()
    assert runs["run_hash"].str.len().eq(16).all()
    assert {"condition", "schedule", "cumulative_steps", "failure_rate", "mistakes"} <= set(runs.columns)


def test_a_folder_of_run_records_loads_the_same_values(tmp_path):
    lines = gzip.open(BATCH, "rt").read().splitlines()[1:4]
    for k, line in enumerate(lines):
        (tmp_path / "runs" / f"{k}").mkdir(parents=True)
        (tmp_path / "runs" / f"{k}" / f"seed{k}.json").write_text(json.dumps(json.loads(line)["record"]))
    (tmp_path / "manifest.json").write_text("{}")
    folder = feedfreq.load_runs(tmp_path)
    from_batch = feedfreq.load_runs(BATCH)
    seeds = sorted(folder["seed"].unique())
    assert len(seeds) == 3
    want = from_batch[from_batch["seed"].isin(seeds)].sort_values(["seed", "epoch"]).reset_index(drop=True)
    got = folder.sort_values(["seed", "epoch"]).reset_index(drop=True)
    pd.testing.assert_series_equal(got["failure_rate"], want["failure_rate"])
    pd.testing.assert_series_equal(got["cumulative_steps"], want["cumulative_steps"])
    # An analysed folder is read from its runs.csv.
    from_batch.to_csv(tmp_path / "runs.csv", index=False)
    assert len(feedfreq.load_runs(tmp_path)) == len(from_batch)


def test_bad_paths_raise_value_errors(tmp_path):
    with pytest.raises(ValueError, match="no such"):
        feedfreq.load_runs(tmp_path / "missing")
    with pytest.raises(ValueError, match="no run records"):
        feedfreq.load_runs(tmp_path)
    (tmp_path / "broken.json").write_text("{not json")
    with pytest.raises(ValueError, match="broken.json"):
        feedfreq.load_runs(tmp_path)
    for name in ["bad.columns.gz", "bad.jsonl.gz"]:
        bad = tmp_path / name
        bad.write_bytes(gzip.compress(b"{}\n"))
        with pytest.raises(ValueError, match=name):
            feedfreq.load_runs(bad)
