"""Private input validation of the mechanism analysis (motion_spaces, loops, singularity).

The analyses themselves run in C++ (cpp/include/screwjet/algorithm/{motion_spaces,
singularity_escape,local_mobility}.hpp); these helpers turn Python input into checked numpy
arrays, with messages that say what was expected and what came, and mark results read-only.
"""

from __future__ import annotations

import numbers

import numpy as np

from ._core import Chain


def as_screws(screws, name: str = "screws") -> np.ndarray:
    """A (6, n) float array with n >= 1 and finite entries (a new array), else ValueError."""
    if isinstance(screws, (str, bytes)) or screws is None:
        raise ValueError(
            f"{name}: expected a (6, n) array of screws (w, v), got {type(screws).__name__}"
        )
    try:
        arr = np.array(screws, dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"{name}: expected a (6, n) array of screws (w, v), got {type(screws).__name__}"
        ) from err
    if arr.ndim == 1 and arr.shape == (6,):
        arr = arr.reshape(6, 1)
    if arr.ndim != 2 or arr.shape[0] != 6:
        raise ValueError(
            f"{name}: expected a (6, n) array of screws (w, v), one per column, "
            f"got shape {arr.shape}"
        )
    if arr.shape[1] == 0:
        raise ValueError(f"{name}: expected at least one screw, got an empty set of shape (6, 0)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


def as_tol(tol, name: str = "tol") -> float:
    """A finite tolerance in (0, 1), else ValueError."""
    if isinstance(tol, bool) or not isinstance(tol, numbers.Real):
        raise ValueError(f"{name}: expected a real number in (0, 1), got {type(tol).__name__}")
    tol = float(tol)
    if not (0.0 < tol < 1.0):
        raise ValueError(f"{name}: expected a real number in (0, 1), got {tol!r}")
    return tol


def as_order(order, lo: int, hi: int, name: str = "order") -> int:
    """An int in [lo, hi], else ValueError."""
    if isinstance(order, bool) or not isinstance(order, numbers.Integral):
        raise ValueError(f"{name}: expected an int in {lo}..{hi}, got {type(order).__name__}")
    order = int(order)
    if not lo <= order <= hi:
        raise ValueError(f"{name}: expected an int in {lo}..{hi}, got {order}")
    return order


def as_chain(chain, name: str = "chain") -> Chain:
    if not isinstance(chain, Chain):
        raise ValueError(f"{name}: expected a screwjet.Chain, got {type(chain).__name__}")
    return chain


def as_configuration(q, n: int, name: str = "q") -> np.ndarray:
    """A single configuration (n,) of finite floats, else ValueError."""
    if isinstance(q, (str, bytes)) or q is None:
        raise ValueError(f"{name}: expected shape ({n},), got {type(q).__name__}")
    try:
        arr = np.array(q, dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: expected shape ({n},), got {type(q).__name__}") from err
    if arr.shape != (n,):
        raise ValueError(
            f"{name}: expected shape ({n},) for a chain with {n} joints, got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


def readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a
