"""Sweeps: any shard, chunking or thread count gives the rows of the full run, bit for bit;
memory stays bounded however many samples; the files carry their run's metadata."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
import tracemalloc
from collections.abc import Iterator

import numpy as np
import pytest
import screwjet as sj
from screwjet import report, report_sweep, sweep_stream, sweep_writers

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


def bits(table) -> dict:
    """Each column as raw 64-bit integers: equal means bit for bit (NaN and -0.0 included)."""
    return {c: table.column(c).to_numpy().view(np.int64) for c in table.column_names}


def assert_same_bits(a, b):
    assert a.column_names == b.column_names
    ba, bb = bits(a), bits(b)
    for c in a.column_names:
        np.testing.assert_array_equal(ba[c], bb[c], err_msg=c)


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    path = tmp_path_factory.mktemp("full") / "full.parquet"
    sj.sweep("panda", 3000, 2, seed=4, out=path)
    return pq.read_table(path)


def test_shards_concatenate_to_the_full_run(tmp_path, full):
    cuts = [0, 1000, 2100, 2101, 3000]  # shard edges inside and across the 1024-blocks
    parts = []
    for k, (a, b) in enumerate(zip(cuts, cuts[1:])):
        path = tmp_path / f"s{k}.parquet"
        sj.sweep("panda", b - a, 2, seed=4, start=a, out=path, chunk=7 + k)
        parts.append(pq.read_table(path))
        assert sweep_writers.read_metadata(path)["start"] == a
    assert_same_bits(pa.concat_tables(parts), full)


def test_threads_and_chunks_do_not_change_the_bits(full):
    threaded = sj.sweep("panda", 1500, 2, seed=4, start=1500, threads=2, chunk=333)
    assert_same_bits(threaded, full.slice(1500))


def test_cli_start_gives_the_same_rows(tmp_path, full):
    out = tmp_path / "cli.parquet"
    r = subprocess.run(
        [
            *(sys.executable, "-m", "screwjet", "sweep", "panda", "--order", "2", "--seed", "4"),
            *("--start", "2500", "--samples", "500", "--threads", "2", "--no-progress"),
            *("--out", str(out)),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    assert_same_bits(pq.read_table(out), full.slice(2500))


def test_rows_against_an_independent_computation(full):
    target = report.resolve("panda")
    lo, hi = np.array(target.limits).T
    for i in (0, 1023, 1024, 2999):
        rng = np.random.Generator(
            np.random.PCG64(np.random.SeedSequence(4, spawn_key=(i // 1024,)))
        )
        u = rng.random((i % 1024 + 1, 7))[-1]
        q = lo * (1 - u) + hi * u
        row = {c: full.column(c)[i].as_py() for c in full.column_names}
        assert row["sample"] == i
        np.testing.assert_array_equal([row[f"q{j}"] for j in range(7)], q)
        sv = np.linalg.svd(sj.jacobian(sj.models.panda(), q), compute_uv=False)
        assert row["sigma_max"] == pytest.approx(sv[0], rel=1e-12)
        assert row["condition"] == pytest.approx(sv[0] / sv[-1], rel=1e-10)
        d2 = sj.screw_derivatives(sj.models.panda(), q, 2, "hybrid").values
        assert row["norm_hybrid_2"] == pytest.approx(np.sqrt((d2**2).sum()), rel=1e-12)
        assert row["max_hybrid_2"] == np.abs(d2).max()


def test_a_10_to_the_8_run_is_planned_lazily():
    plan = sweep_stream.chunk_plan(0, 10**8, 1024)
    assert isinstance(plan, Iterator)  # not a list of 10^5 chunks
    tracemalloc.start()
    try:
        total = biggest = 0
        for first, count in plan:
            assert first == total
            total += count
            biggest = max(biggest, count)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert (total, biggest) == (10**8, 1024)
    assert peak < 100_000
    shards = sweep_stream.shard_plan(0, 10**8, sweep_stream.DEFAULT_SHARD)
    assert len(shards) == -(-(10**8) // sweep_stream.DEFAULT_SHARD)
    assert sum(c for _, _, c in shards) == 10**8


def test_a_10_to_the_8_sweep_holds_one_chunk(tmp_path, monkeypatch):
    # the real sweep of 10^8 samples, stopped after a few chunks: drawing the samples up front
    # would take 5.6 GB, a chunk of 1024 takes 60 kB (the Parquet row buffer stays below 3 MB)
    real, calls = report_sweep._sweep_rows, []

    def stop_after_five(*args):
        calls.append(1)
        if len(calls) > 5:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(report_sweep, "_sweep_rows", stop_after_five)
    tracemalloc.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sj.sweep("panda", 10**8, 1, out=tmp_path / "huge.parquet", chunk=1024)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(calls) == 6
    assert peak < 16 * 2**20, peak
    assert list(tmp_path.iterdir()) == []  # no partial file


def test_parquet_metadata(tmp_path):
    path = sj.sweep("ur5", 40, 2, seed=7, start=5, out=tmp_path / "m.parquet")
    meta = json.loads(pq.read_schema(path).metadata[b"screwjet.sweep"])
    assert meta["robot"] == "ur5"
    assert (meta["seed"], meta["orders"], meta["start"], meta["samples"]) == (7, [1, 2], 5, 40)
    assert meta["screwjet_version"] == sj.__version__
    np.testing.assert_array_equal(meta["joint_limits"], report.resolve("ur5").limits)
    assert pq.read_table(path).column("sample").to_pylist() == list(range(5, 45))


def test_csv_sidecar_and_npz_hold_the_same_run(tmp_path):
    csv_path = sj.sweep("ur5", 30, 1, seed=2, out=tmp_path / "a.csv")
    npz_path = sj.sweep("ur5", 30, 1, seed=2, out=tmp_path / "a.npz")
    table = sj.sweep("ur5", 30, 1, seed=2)
    side = json.loads((tmp_path / "a.csv.meta.json").read_text())
    assert side["columns"] == table.column_names
    assert side["seed"] == 2 and side["samples"] == 30
    with np.load(npz_path) as data:
        assert json.loads(str(data["metadata"]))["orders"] == [1]
        np.testing.assert_array_equal(data["sample"], np.arange(30))
        assert list(data["columns"]) == table.column_names[1:]
        for k, c in enumerate(table.column_names[1:]):
            np.testing.assert_array_equal(data["values"][:, k], table.column(c).to_numpy())
    rows = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(
        rows[:, 1:7], np.column_stack([table.column(f"q{j}") for j in range(6)])
    )


@pytest.mark.parametrize("name", ["x.txt", "x", "x.parquet.bak", "x.CSVV"])
def test_an_unknown_suffix_is_an_error(tmp_path, name):
    with pytest.raises(ValueError, match=r"--out: .* expected \.parquet, \.csv, \.npz"):
        sj.sweep("ur5", 3, 1, out=tmp_path / name)
    assert list(tmp_path.iterdir()) == []


def test_pandas_result_and_the_in_memory_cap():
    pd = pytest.importorskip("pandas")
    frame = sj.sweep("ur5", 10, 1, as_pandas=True)
    assert isinstance(frame, pd.DataFrame) and len(frame) == 10
    assert frame.attrs["screwjet.sweep"]["samples"] == 10


def test_a_large_in_memory_sweep_is_refused():
    with pytest.raises(ValueError, match=r"out: 100000000 samples need .* MiB in memory"):
        sj.sweep("ur5", 10**8, 3)


def test_a_target_unpickles_in_a_process_without_the_report_modules():
    # a Dask worker imports screwjet and the pickled class's module only
    data = pickle.dumps(report.resolve("ur5"))
    code = (
        "import pickle, sys; t = pickle.loads(sys.stdin.buffer.read()); "
        "assert 'screwjet.report' not in sys.modules; print(t.name, t.dof)"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], input=data, capture_output=True, timeout=60, check=False
    )
    assert r.returncode == 0, r.stderr.decode()
    assert r.stdout.decode().split() == ["ur5", "6"]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"samples": True}, r"--samples: expected an int >= 1, got bool"),
        ({"start": 1.0}, r"--start: expected an int >= 0, got float"),
        ({"shard": "9", "scheduler": "local:1"}, r"--shard: expected an int >= 1, got str"),
    ],
)
def test_a_wrong_type_is_a_type_error(tmp_path, kwargs, match):
    args = {"robot": "ur5", "samples": 5, "order": 1, "out": tmp_path / "ds", **kwargs}
    with pytest.raises(TypeError, match=match):
        sj.sweep(**args)
    assert list(tmp_path.iterdir()) == []
