"""Sharded sweeps on a local Dask cluster: the rows of the threaded run, resumable, and a
stopped run leaves complete parts only."""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest
import screwjet as sj
from screwjet import cli, report_sweep, sweep_dask

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")
pytest.importorskip("dask.distributed")

pytestmark = pytest.mark.threads


def same_bits(a, b) -> bool:
    return a.column_names == b.column_names and all(
        np.array_equal(a.column(c).to_numpy().view(np.int64), b.column(c).to_numpy().view(np.int64))
        for c in a.column_names
    )


def parts(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("part-"))


@pytest.mark.slow
def test_two_worker_cluster_equals_the_threaded_sweep(tmp_path):
    threaded = sj.sweep("panda", 2500, 2, seed=3, threads=2)
    out = sj.sweep(
        "panda", 2500, 2, seed=3, out=tmp_path / "ds", scheduler="local:2", shard=600, threads=1
    )
    assert parts(out) == [f"part-{k:06d}.parquet" for k in range(5)]
    assert same_bits(pq.read_table(out), threaded)
    manifest = json.loads((out / sweep_dask.MANIFEST).read_text())
    assert (manifest["parts"], manifest["shard"], manifest["samples"]) == (5, 600, 2500)
    # each part is a shard of the run, with its own range in its metadata
    meta = json.loads(pq.read_schema(out / "part-000003.parquet").metadata[b"screwjet.sweep"])
    assert (meta["start"], meta["samples"], meta["part"]) == (1800, 600, 3)


def test_single_file_from_parts_equals_one_process(tmp_path):
    one = sj.sweep("ur5", 900, 2, seed=1, out=tmp_path / "one.parquet")
    sharded = sj.sweep(
        "ur5", 900, 2, seed=1, out=tmp_path / "sharded.parquet", scheduler="local:1", shard=250
    )
    assert same_bits(pq.read_table(sharded), pq.read_table(one))
    assert pq.read_schema(sharded).metadata == pq.read_schema(one).metadata
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.parquet", "sharded.parquet"]
    csv = sj.sweep("ur5", 900, 2, seed=1, out=tmp_path / "s.csv", scheduler="local:1", shard=250)
    direct = sj.sweep("ur5", 900, 2, seed=1, out=tmp_path / "d.csv")
    assert csv.read_bytes() == direct.read_bytes()


def test_resume_computes_only_the_missing_parts(tmp_path):
    kw = {"out": tmp_path / "ds", "scheduler": "local:1", "shard": 100}
    out = sj.sweep("ur5", 450, 1, seed=2, **kw)
    whole = pq.read_table(out)
    kept = {name: os.stat(out / name).st_ino for name in parts(out)}
    (out / "part-000002.parquet").unlink()
    with pytest.raises(ValueError, match=r"holds a sweep already: pass --resume"):
        sj.sweep("ur5", 450, 1, seed=2, **kw)
    with pytest.raises(
        ValueError, match=r"--resume: .* holds a different sweep \(seed: 2 there, 3"
    ):
        sj.sweep("ur5", 450, 1, seed=3, resume=True, **kw)
    sj.sweep("ur5", 450, 1, seed=2, resume=True, **kw)
    assert (out / "part-000002.parquet").is_file()
    for name, inode in kept.items():
        if name != "part-000002.parquet":
            assert os.stat(out / name).st_ino == inode  # untouched
    assert same_bits(pq.read_table(out), whole)


def test_a_stopped_run_leaves_complete_parts_only(tmp_path, monkeypatch):
    real, calls = report_sweep._sweep_rows, []

    def failing(*args):  # the in-process worker runs this: the 4th chunk fails
        calls.append(1)
        if len(calls) == 4:
            raise RuntimeError("worker lost")
        return real(*args)

    monkeypatch.setattr(report_sweep, "_sweep_rows", failing)
    out = tmp_path / "ds"
    with pytest.raises(RuntimeError, match="worker lost"):
        sj.sweep("ur5", 1000, 1, out=out, scheduler="local:1", shard=200, chunk=100)
    names = [p.name for p in out.iterdir()]
    assert not [n for n in names if n.endswith(".tmp")]
    assert parts(out)  # the first shard was complete
    for name in parts(out):
        table = pq.read_table(out / name)  # readable, whole
        first = int(name[5:11]) * 200
        assert table.column("sample").to_pylist() == list(range(first, first + 200))
    monkeypatch.setattr(report_sweep, "_sweep_rows", real)
    sj.sweep("ur5", 1000, 1, out=out, scheduler="local:1", shard=200, chunk=100, resume=True)
    assert same_bits(pq.read_table(out), sj.sweep("ur5", 1000, 1))


def test_cli_on_a_local_cluster(tmp_path, capsys):
    out = tmp_path / "cli"
    argv = ["sweep", "ur5", "--samples", "300", "--order", "1", "--scheduler", "local:1"]
    argv += ["--shard", "128", "--out", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out} (300 configurations, orders 1..1)"
    assert same_bits(pq.read_table(out), sj.sweep("ur5", 300, 1))
    assert cli.main(argv) == 2
    assert "pass --resume" in capsys.readouterr().err
    assert cli.main([*argv, "--resume"]) == 0


@pytest.mark.parametrize(
    ("scheduler", "match"),
    [
        ("local:0", r"--scheduler: expected local:N with N >= 1, got 'local:0'"),
        ("local:x", r"--scheduler: expected local:N with N >= 1"),
        ("host:8786", r"--scheduler: expected 'local', 'local:N' or an address"),
        (3, r"--scheduler: expected 'local', 'local:N' or 'tcp://host:port', got int"),
    ],
)
def test_bad_scheduler(tmp_path, scheduler, match):
    with pytest.raises(ValueError, match=match):
        sj.sweep("ur5", 10, 1, out=tmp_path / "ds", scheduler=scheduler)
    assert list(tmp_path.iterdir()) == []


def test_resume_without_a_scheduler_is_an_error(tmp_path):
    with pytest.raises(ValueError, match=r"--resume applies to sharded runs"):
        sj.sweep("ur5", 10, 1, out=tmp_path / "a.parquet", resume=True)


def test_missing_extra_is_named(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(
        ImportError, match=r"--scheduler needs dask: pip install 'screwjet\[distributed\]'"
    ):
        sj.sweep("ur5", 10, 1, out=tmp_path / "ds", scheduler="local:1")
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    argv = ["sweep", "ur5", "--samples", "5", "--out", str(tmp_path / "x.parquet"), "--no-progress"]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert (
        err
        == "screwjet: error: Parquet output needs pyarrow: pip install 'screwjet[distributed]'\n"
    )
    assert not (tmp_path / "x.parquet").exists()
