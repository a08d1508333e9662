"""The sweep's sample stream and how a run is cut into shards and chunks.

The configurations form a stream that does not depend on how it is cut: sample i is row
``i % SAMPLE_BLOCK`` of block ``i // SAMPLE_BLOCK``, and block b is drawn by its own
counter-based generator, PCG64 seeded with ``SeedSequence(seed, spawn_key=(b,))``. Any
chunking of the computation and any sharding over threads, processes or machines gives the
same rows, and a chunk is all that is ever held in memory.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from . import _core
from .report_target import Target

#: The fixed block size of the sample stream (part of what a seed means: do not change).
SAMPLE_BLOCK = 1024
#: A chunk of the sweep keeps its derivative arrays below about this size.
CHUNK_BYTES = 16 * 2**20
#: Samples per part file of a sharded (Dask) sweep, unless told otherwise.
DEFAULT_SHARD = 2**17


def check_count(value, name: str, minimum: int) -> int:
    """``value`` as an int >= ``minimum`` (bool refused): an ArgumentTypeError (a TypeError
    and a ValueError) for a wrong type, a ValueError for a wrong value, naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise _core.ArgumentTypeError(
            f"{name}: expected an int >= {minimum}, got {type(value).__name__}"
        )
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


def sample_bounds(target: Target) -> tuple[np.ndarray, np.ndarray]:
    """The per-joint sampling interval: the finite joint limits, else [-pi, pi] (revolute)
    or [-1, 1] m (prismatic)."""
    n = target.dof
    lo = np.full(n, -np.pi)
    hi = np.full(n, np.pi)
    for i, kind in enumerate(target.kinds):
        if kind == "prismatic":
            lo[i], hi[i] = -1.0, 1.0
    if target.limits is not None:
        finite = np.isfinite(target.limits).all(axis=1)
        lo = np.where(finite, target.limits[:, 0], lo)
        hi = np.where(finite, target.limits[:, 1], hi)
    return lo, hi


def _block_generator(seed: int, block: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(block,))))


def sample_configurations(
    target: Target, samples: int, seed: int = 0, start: int = 0
) -> np.ndarray:
    """Configurations ``start .. start + samples - 1`` of the sweep's stream, (samples, n).

    Uniform within :func:`sample_bounds`. Row i depends only on (seed, start + i).
    """
    samples = check_count(samples, "samples", 0)
    seed = check_count(seed, "--seed", 0)
    start = check_count(start, "start", 0)
    lo, hi = sample_bounds(target)
    out = np.empty((samples, target.dof))
    index, stop = start, start + samples
    while index < stop:
        block, offset = divmod(index, SAMPLE_BLOCK)
        take = min(SAMPLE_BLOCK - offset, stop - index)
        # the block's first offset + take rows, of which the first offset belong to others
        u = _block_generator(seed, block).random((offset + take, target.dof))[offset:]
        out[index - start : index - start + take] = lo * (1 - u) + hi * u  # hi - lo may overflow
        index += take
    return out


def default_chunk(n: int, order: int) -> int:
    """Configurations per batch call: as many as keep the largest array near CHUNK_BYTES."""
    # the largest array of a chunk: one order's entries (hybrid has the most) and |entries|
    per_sample = (
        2 * 8 * 6 * max(int(_core.entry_count(n, v, "hybrid")) for v in range(1, order + 1))
    )
    return max(1, min(SAMPLE_BLOCK, CHUNK_BYTES // max(per_sample, 1)))


def chunk_plan(start: int, samples: int, chunk: int) -> Iterator[tuple[int, int]]:
    """``(first sample, count)`` of each chunk of ``start .. start + samples - 1``, lazily
    (a run of 10^9 samples is a generator, not a list)."""
    stop = start + samples
    for first in range(start, stop, chunk):
        yield first, min(chunk, stop - first)


def shard_plan(start: int, samples: int, shard: int) -> list[tuple[int, int, int]]:
    """``(part index, first sample, count)`` of each part of a sharded run: part k holds
    samples ``start + k * shard ..``, so a part's rows depend only on its index."""
    return [(k, first, count) for k, (first, count) in enumerate(chunk_plan(start, samples, shard))]


__all__ = [
    "CHUNK_BYTES",
    "DEFAULT_SHARD",
    "SAMPLE_BLOCK",
    "check_count",
    "chunk_plan",
    "default_chunk",
    "sample_bounds",
    "sample_configurations",
    "shard_plan",
]
