#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Sweep throughput: configurations per second on one process, two threads and a local
two-worker Dask cluster, and the overhead of Dask over the threaded run.

    python python/benchmarks/bench_sweep.py [--samples N] [--order K] [--robot NAME]

The Panda at order 2 and 10^6 samples by default, written as Parquet into a temporary
directory (the write is part of the time, as for a user). Each configuration is run once,
wall time from the call to the finished file: ``1 process`` is ``screwjet.sweep(...,
threads=1)``, ``2 threads`` is ``threads=2`` (the batch calls' num_threads), ``Dask local:2``
is ``scheduler="local:2"`` (two worker processes of one thread, shards of 131072 samples,
the parts concatenated into one file), cluster start-up included. The rows of the three
files are checked equal before the table is printed. Needs ``screwjet[distributed]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one BLAS thread per process

import numpy as np
import screwjet as sj


def timed(label, **kwargs):
    start = time.perf_counter()
    path = sj.sweep(**kwargs)
    return label, time.perf_counter() - start, path


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10**6)
    parser.add_argument("--order", type=int, default=2)
    parser.add_argument("--robot", default="panda")
    args = parser.parse_args(argv)
    import pyarrow.parquet as pq

    load = os.getloadavg()
    common = {"robot": args.robot, "samples": args.samples, "order": args.order, "seed": 1}
    with tempfile.TemporaryDirectory() as tmp:
        runs = [
            timed("1 process", out=Path(tmp, "one.parquet"), threads=1, **common),
            timed("2 threads", out=Path(tmp, "two.parquet"), threads=2, **common),
            timed("Dask local:2", out=Path(tmp, "dask.parquet"), scheduler="local:2", **common),
        ]
        tables = [pq.read_table(path) for _, _, path in runs]
        for table in tables[1:]:
            for c in table.column_names:
                a, b = tables[0].column(c).to_numpy(), table.column(c).to_numpy()
                if not np.array_equal(a.view(np.int64), b.view(np.int64)):
                    sys.exit(f"the rows differ in column {c}")
    print(f"screwjet {sj.__version__}, numpy {np.__version__}, Python {platform.python_version()}")
    print(
        f"{cpu_name()}, {os.cpu_count()} logical cores, load average {load[0]:.2f} before, "
        f"{os.getloadavg()[0]:.2f} after"
    )
    print(
        f"{args.robot}, order {args.order}, {args.samples} samples, Parquet output; "
        f"command: python python/benchmarks/bench_sweep.py --samples {args.samples} "
        f"--order {args.order} --robot {args.robot}"
    )
    print(f"{'run':<14} {'seconds':>9} {'configurations/s':>17}")
    for label, seconds, _ in runs:
        print(f"{label:<14} {seconds:9.2f} {args.samples / seconds:17.0f}")
    threads, dask = runs[1][1], runs[2][1]
    print(f"Dask overhead over 2 threads: {100 * (dask - threads) / threads:+.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
