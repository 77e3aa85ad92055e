"""load_runs: the long format of runs.csv from an archive batch and from a results folder."""

import gzip
import json
import struct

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


def batch_records(path):
    """The run records of a layout-2 batch, decoded here from its documented layout
    (bench_harness::archive::columns), independently of the Rust reader."""
    data = gzip.open(path, "rb").read()
    lines = data.split(b"\n")
    header = json.loads(lines[0])
    metas = [json.loads(line) for line in lines[1 : header["runs"] + 1]]
    offset = sum(len(line) + 1 for line in lines[: header["runs"] + 1])
    section = data[offset:]
    rows = sum(m["epochs"] for m in metas)
    epochs = [{} for _ in range(rows)]
    for c, column in enumerate(header["columns"]):
        base = c * rows * 9
        kinds, values = section[base : base + rows], section[base + rows : base + rows * 9]
        for r in range(rows):
            if column["layout"] == "plain":
                raw = values[r * 8 : r * 8 + 8]
            else:
                raw = bytes(values[b * rows + r] for b in range(8))
            kind = kinds[r]
            if kind == 0:
                continue
            value = {1: lambda: None, 2: lambda: struct.unpack("<Q", raw)[0],
                     3: lambda: struct.unpack("<q", raw)[0], 4: lambda: struct.unpack("<d", raw)[0]}[kind]()
            *parents, leaf = column["path"].split(".")
            target = epochs[r]
            for p in parents:
                target = target.setdefault(p, {})
            target[leaf] = value
    assert len(section) == len(header["columns"]) * rows * 9
    records, start = [], 0
    for m in metas:
        records.append(dict(m["record"], epochs=epochs[start : start + m["epochs"]]))
        start += m["epochs"]
    return records


def test_a_folder_of_run_records_loads_the_same_values(tmp_path):
    records = batch_records(BATCH)[:3]
    for k, record in enumerate(records):
        (tmp_path / "runs" / f"{k}").mkdir(parents=True)
        (tmp_path / "runs" / f"{k}" / f"seed{k}.json").write_text(json.dumps(record))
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
