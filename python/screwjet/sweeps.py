"""``screwjet.sweep``: the sweep of ``screwjet sweep`` from Python, into a file or a table."""

from __future__ import annotations

import json

import numpy as np

from .safe_io import DEFAULT_MAX_BYTES

#: The largest in-memory result (``out=None``): larger runs go to a file.
TABLE_MAX_BYTES = 2**30


def sweep(
    robot,
    samples: int,
    order: int = 3,
    seed: int = 0,
    *,
    out=None,
    start: int = 0,
    threads: int = 1,
    scheduler: str | None = None,
    shard: int | None = None,
    resume: bool = False,
    progress: bool = False,
    chunk: int | None = None,
    base: str | None = None,
    tip: str | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    as_pandas: bool = False,
):
    """Derivative statistics over random configurations (``screwjet sweep`` from Python).

    Rows ``start .. start + samples - 1`` of the sample stream of ``seed`` (the same rows
    for any ``threads``, ``chunk``, ``shard`` or ``scheduler``): the columns of
    :func:`screwjet.report.sweep_columns`.

    Parameters
    ----------
    robot : str or Target
        A model name (:data:`screwjet.models.NAMES`), a URDF file or XML text (with
        ``base``, ``tip``, ``max_bytes``), or a :class:`screwjet.report.Target`.
    out : path-like, optional
        A ``.parquet``, ``.csv`` or ``.npz`` file (or, with ``scheduler``, a Parquet
        dataset directory): the sweep is streamed there and the path returned. Without it
        the rows are returned in memory (at most 1 GiB).
    scheduler : str, optional
        ``"local"``, ``"local:N"`` or ``"tcp://host:port"``: the shards run on a Dask
        cluster (``pip install 'screwjet[distributed]'``).
    as_pandas : bool
        In memory: a pandas DataFrame (with ``.attrs["screwjet.sweep"]``) instead of a
        pyarrow Table (whose schema metadata holds the run's metadata as JSON).

    Returns
    -------
    pathlib.Path, pyarrow.Table or pandas.DataFrame
    """
    # the report modules load on the first call, not with `import screwjet`
    from . import report_sweep
    from .report_target import Target, resolve
    from .sweep_stream import sample_bounds
    from .sweep_writers import PARQUET_KEY, require, sweep_metadata

    target = robot if isinstance(robot, Target) else resolve(robot, base, tip, max_bytes=max_bytes)
    if out is not None:
        return report_sweep.sweep(
            target, samples, order, seed, out, progress, chunk,
            start=start, threads=threads, scheduler=scheduler, shard=shard, resume=resume,
        )  # fmt: skip
    samples, order, seed, chunk, start, threads = report_sweep.check_sweep(
        target, samples, order, seed, chunk, start, threads
    )
    columns = report_sweep.sweep_columns(target, order)
    size = samples * len(columns) * 8
    if size > TABLE_MAX_BYTES:
        raise ValueError(
            f"out: {samples} samples need {size / 2**20:.0f} MiB in memory (more than "
            f"{TABLE_MAX_BYTES // 2**20} MiB): pass out= a file or a directory"
        )
    pa = require("pyarrow", "a sweep table")
    if scheduler is not None:
        from .sweep_dask import run_sharded

        table = run_sharded(
            target, samples, order, seed, None, progress, chunk,
            start=start, threads=threads, scheduler=scheduler, shard=shard, resume=resume,
            table=True,
        )  # fmt: skip
    else:
        if resume or shard is not None:
            raise ValueError("resume and shard apply to sharded runs (scheduler=...)")
        blocks = list(report_sweep.stream_rows(target, start, samples, order, seed, chunk, threads))
        arrays = [pa.array(np.concatenate([b[c] for b in blocks])) for c in columns]
        metadata = sweep_metadata(target, order, seed, start, samples, sample_bounds(target))
        table = pa.Table.from_arrays(arrays, names=columns).replace_schema_metadata(
            {PARQUET_KEY: json.dumps(metadata)}
        )
    if not as_pandas:
        return table
    require("pandas", "as_pandas=True")
    frame = table.to_pandas()
    frame.attrs[PARQUET_KEY] = json.loads(table.schema.metadata[PARQUET_KEY.encode()])
    return frame


__all__ = ["TABLE_MAX_BYTES", "sweep"]
