"""The sweep's output files: Parquet, CSV and NPZ, each written atomically and in chunks.

A sink takes blocks of columns (a dict of equal-length arrays, in column order) and keeps
only what it has not yet written in memory. The run's metadata (robot, seed, orders,
sample range, joint limits, screwjet version: :func:`sweep_metadata`) travels with the
file: Parquet key-value metadata under ``screwjet.sweep`` (JSON), a ``metadata`` entry of
the NPZ archive (JSON), and for CSV a sidecar ``<file>.meta.json`` (the CSV itself stays a
plain table whose first line is the header). The file is complete or absent: the content
goes to a temporary file in the same directory that is renamed when it is complete.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import zipfile
from pathlib import Path

import numpy as np

from . import _core
from .safe_io import AtomicWriter, write_atomically

#: The file formats by suffix.
FORMATS = (".parquet", ".csv", ".npz")
#: The Parquet key-value metadata key holding the run's metadata (JSON).
PARQUET_KEY = "screwjet.sweep"
#: The suffix appended to a CSV file's name for its metadata sidecar.
CSV_SIDECAR = ".meta.json"
#: Rows buffered into one Parquet row group (about 25 MB for the Panda at order 3).
ROW_GROUP = 2**16
#: The extra that provides pyarrow and dask.
EXTRA = "screwjet[distributed]"


def require(module: str, what: str):
    """Import ``module`` (pyarrow, dask.distributed ...), or an ImportError naming the extra."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as err:
        top = module.split(".")[0]
        raise ImportError(f"{what} needs {top}: pip install '{EXTRA}'") from err


def output_format(path: Path, what: str = "--out") -> str:
    """The format of ``path`` from its suffix; a ValueError for any other suffix (a sweep is
    never written as CSV under another name)."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        shown = f"suffix '{path.suffix}'" if path.suffix else "no suffix"
        raise ValueError(
            f"{what}: '{path.name}' has {shown}; expected {', '.join(FORMATS)} "
            "(or an existing directory)"
        )
    return suffix


def _json_value(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def sweep_metadata(target, order: int, seed: int, start: int, samples: int, bounds) -> dict:
    """What a sweep file records about its run (JSON-ready; an infinite limit is null)."""
    lo, hi = bounds
    limits = None
    if target.limits is not None:
        limits = [[_json_value(float(a)), _json_value(float(b))] for a, b in target.limits]
    return {
        "robot": target.name,
        "title": target.title,
        "joint_names": list(target.joint_names),
        "joint_limits": limits,
        "sample_bounds": [[float(a), float(b)] for a, b in zip(lo, hi)],
        "seed": seed,
        "orders": list(range(1, order + 1)),
        "start": start,
        "samples": samples,
        "sample_stream": "PCG64(SeedSequence(seed, spawn_key=(i // 1024,))), row i % 1024",
        "screwjet_version": _core.__version__,
    }


class _Sink:
    """The common part of the sinks: an AtomicWriter around the file."""

    binary = True

    def __init__(self, path: Path, columns: list[str], metadata: dict, what: str = "--out"):
        self.path = Path(path)
        self.columns = columns
        self.metadata = metadata
        self.what = what
        self._writer = AtomicWriter(self.path, what, binary=self.binary)
        self._fh = None

    def __enter__(self):
        self._fh = self._writer.__enter__()
        try:
            self.open()
        except BaseException as err:
            self._writer.__exit__(type(err), err, err.__traceback__)
            raise
        return self

    def open(self):
        """Start the file (called once the temporary file exists)."""

    def finish(self):
        """Write what is buffered and the file's trailer."""

    def abort(self):
        """Let go of the file's writer objects (the temporary file is removed after)."""

    def write(self, block: dict):
        raise NotImplementedError  # every sink overrides it

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            try:
                self.finish()
            except BaseException as err:
                self._abort_quietly()
                self._writer.__exit__(type(err), err, err.__traceback__)
                raise
        else:
            self._abort_quietly()
        return self._writer.__exit__(exc_type, exc, tb)

    def _abort_quietly(self):
        # the file is being thrown away: the error that got us here is the one to report
        with contextlib.suppress(Exception):
            self.abort()


class CsvSink(_Sink):
    """The CSV table (the format of earlier versions: q with 17 digits, the statistics with
    10) and its metadata sidecar ``<file>.meta.json``, renamed into place just before it."""

    binary = False

    def open(self):
        self._csv = csv.writer(self._fh, lineterminator="\n")
        self._csv.writerow(self.columns)

    def write(self, block: dict):
        q = [c for c in self.columns if c[0] == "q" and c[1:].isdigit()]
        stats = [c for c in self.columns if c != "sample" and c not in q]
        cols = (block["sample"], *(block[c] for c in q), *(block[c] for c in stats))
        rows = []
        nq = len(q)
        for r in range(len(block["sample"])):
            rows.append(
                [
                    int(cols[0][r]),
                    *(f"{c[r]:.17g}" for c in cols[1 : 1 + nq]),
                    *(f"{c[r]:.10g}" for c in cols[1 + nq :]),
                ]
            )
        self._csv.writerows(rows)

    def finish(self):
        sidecar = self.path.with_name(self.path.name + CSV_SIDECAR)
        text = json.dumps({**self.metadata, "columns": self.columns}, indent=2, allow_nan=False)
        write_atomically(sidecar, text + "\n", self.what)


class ParquetSink(_Sink):
    """A Parquet file (pyarrow): int64 ``sample``, float64 elsewhere, row groups of
    :data:`ROW_GROUP` rows, the metadata under :data:`PARQUET_KEY`."""

    def open(self):
        pa = require("pyarrow", "Parquet output")
        pq = require("pyarrow.parquet", "Parquet output")
        self._pa = pa
        fields = [pa.field(c, pa.int64() if c == "sample" else pa.float64()) for c in self.columns]
        meta = {PARQUET_KEY: json.dumps(self.metadata, allow_nan=False)}
        self.schema = pa.schema(fields, metadata=meta)
        self._parquet = pq.ParquetWriter(self._fh, self.schema, compression="zstd")
        self._pending: list[dict] = []
        self._rows = 0

    def write(self, block: dict):
        self._pending.append(block)
        self._rows += len(block["sample"])
        if self._rows >= ROW_GROUP:
            self._flush()

    def _flush(self):
        if not self._pending:
            return
        arrays = [
            self._pa.array(np.concatenate([b[c] for b in self._pending])) for c in self.columns
        ]
        self._parquet.write_table(self._pa.Table.from_arrays(arrays, schema=self.schema))
        self._pending, self._rows = [], 0

    def finish(self):
        self._flush()
        self._parquet.close()

    def abort(self):
        self._pending = []
        self._parquet.close()  # else its finalizer writes into the closed file


class NpzSink(_Sink):
    """An NPZ archive streamed entry by entry: ``sample`` (N,) int64, ``values`` (N, m)
    float64 with the other columns in the order of ``columns`` (m,) and ``metadata`` (JSON
    text). ``np.load(path)`` reads it."""

    def __init__(self, path, columns, metadata, what="--out", *, rows: int = 0, start: int = 0):
        super().__init__(path, columns, metadata, what)
        self.rows, self.start = rows, start

    def _entry(self, name: str, array: np.ndarray):
        with self._zip.open(f"{name}.npy", "w", force_zip64=True) as fh:
            np.lib.format.write_array(fh, array, allow_pickle=False)

    def open(self):
        self._zip = zipfile.ZipFile(self._fh, "w", zipfile.ZIP_STORED, allowZip64=True)
        self._entry("columns", np.array(self.columns[1:]))
        self._entry("metadata", np.array(json.dumps(self.metadata, allow_nan=False)))
        with self._zip.open("sample.npy", "w", force_zip64=True) as fh:
            header = {"descr": "<i8", "fortran_order": False, "shape": (self.rows,)}
            np.lib.format.write_array_header_2_0(fh, header)
            for first in range(self.start, self.start + self.rows, 2**20):
                last = min(first + 2**20, self.start + self.rows)
                fh.write(np.arange(first, last, dtype="<i8").tobytes())
        self._values = self._zip.open("values.npy", "w", force_zip64=True)
        header = {
            "descr": "<f8",
            "fortran_order": False,
            "shape": (self.rows, len(self.columns) - 1),
        }
        np.lib.format.write_array_header_2_0(self._values, header)
        self._written = 0

    def write(self, block: dict):
        values = np.column_stack([block[c] for c in self.columns[1:]]).astype("<f8")
        self._written += values.shape[0]
        self._values.write(values.tobytes())

    def abort(self):
        self._values.close()
        self._zip.close()

    def finish(self):
        self._values.close()
        self._zip.close()
        if self._written != self.rows:  # a bug, not a user error: never leave a wrong file
            raise RuntimeError(f"npz: wrote {self._written} rows, announced {self.rows}")


def open_sink(path: Path, columns, metadata, what: str = "--out"):
    """The sink for ``path``'s format (:func:`output_format`)."""
    fmt = output_format(path, what)
    if fmt == ".parquet":
        return ParquetSink(path, columns, metadata, what)
    if fmt == ".npz":
        start, rows = metadata["start"], metadata["samples"]
        return NpzSink(path, columns, metadata, what, rows=rows, start=start)
    return CsvSink(path, columns, metadata, what)


def read_metadata(path) -> dict:
    """The run metadata of a sweep file written by screwjet (any of the three formats)."""
    path = Path(path)
    fmt = output_format(path, "path")
    if fmt == ".parquet":
        pq = require("pyarrow.parquet", "reading Parquet")
        return json.loads(pq.read_schema(path).metadata[PARQUET_KEY.encode()])
    if fmt == ".npz":
        with np.load(path) as data:
            return json.loads(str(data["metadata"]))
    return json.loads(path.with_name(path.name + CSV_SIDECAR).read_text())


__all__ = [
    "CSV_SIDECAR",
    "EXTRA",
    "FORMATS",
    "PARQUET_KEY",
    "ROW_GROUP",
    "CsvSink",
    "NpzSink",
    "ParquetSink",
    "open_sink",
    "output_format",
    "read_metadata",
    "require",
    "sweep_metadata",
]
