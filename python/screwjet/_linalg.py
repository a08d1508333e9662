"""Private numerical helpers of the mechanism analysis (motion_spaces, loops, singularity).

Input validation with messages that say what was expected and what came, orthonormal
bases with explicit tolerances, and all Lie brackets of a set of screws at once.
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


def range_basis(M: np.ndarray, tol: float, scale: float | None = None) -> np.ndarray:
    """Orthonormal basis (rows, r) of the column span of M.

    A singular value s counts when s > tol * scale; scale defaults to the largest singular
    value (a relative tolerance).
    """
    rows = M.shape[0]
    if M.shape[1] == 0:
        return np.zeros((rows, 0))
    U, s, _ = np.linalg.svd(M, full_matrices=False)
    ref = s[0] if scale is None else scale
    if ref <= 0.0 or s[0] == 0.0:
        return np.zeros((rows, 0))
    r = int(np.sum(s > tol * ref))
    return U[:, :r].copy()


def svd_split(M: np.ndarray, tol: float):
    """rank r (relative tol), range basis (rows, r), complement of the range (rows, rows - r),
    kernel basis (cols, cols - r); all orthonormal."""
    U, s, Vt = np.linalg.svd(M, full_matrices=True)
    r = int(np.sum(s > tol * s[0])) if s.size and s[0] > 0 else 0
    return r, U[:, :r], U[:, r:], Vt[r:].T.copy()


def all_brackets(S: np.ndarray) -> np.ndarray:
    """(6, n, n) array B[:, j, i] = [S_j, S_i] = (w_j x w_i, w_j x v_i + v_j x w_i)."""
    w, v = S[:3], S[3:]
    wj, wi = w[:, :, None], w[:, None, :]
    vj, vi = v[:, :, None], v[:, None, :]
    wj, wi = np.broadcast_arrays(wj, wi)
    vj, vi = np.broadcast_arrays(vj, vi)
    ang = np.cross(wj, wi, axis=0)
    lin = np.cross(wj, vi, axis=0) + np.cross(vj, wi, axis=0)
    return np.concatenate([ang, lin], axis=0)


def second_order_forms(S: np.ndarray, U: np.ndarray) -> np.ndarray:
    """(c, n, n) symmetric matrices A_l with x^T A_l x = u_l^T F_2(x) (MATH.md §6, §7.2).

    F_2(x) = sum_{j<i} [S_j, S_i] x_j x_i is the first time derivative V' of the spatial twist
    along q(t) = q + t x (q'' = 0), i.e. the second derivative of the displacement; U (6, c)
    holds the directions u_l as columns.
    """
    n = S.shape[1]
    B = all_brackets(S)  # (6, n, n)
    upper = np.triu(np.ones((n, n)), k=1)  # j < i
    coeff = np.einsum("kl,kji->lji", U, B) * upper[None]  # u_l^T [S_j, S_i], j < i
    return 0.5 * (coeff + np.transpose(coeff, (0, 2, 1)))


def canonical_sign(x: np.ndarray) -> np.ndarray:
    """x with its largest-magnitude component made positive (a deterministic sign)."""
    x = np.asarray(x, dtype=float)
    k = int(np.argmax(np.abs(x)))
    return -x if x[k] < 0 else x.copy()


def canonical_basis(E: np.ndarray) -> np.ndarray:
    """A deterministic orthonormal basis of span(E): lines get a canonical sign, planes and
    larger subspaces the reduced row echelon-like basis from a QR of the projector."""
    n, m = E.shape
    if m == 0:
        return np.zeros((n, 0))
    Q, _ = np.linalg.qr(E)
    if m == 1:
        return canonical_sign(Q[:, 0]).reshape(n, 1)
    P = Q @ Q.T
    # columns of P sorted by norm give a basis independent of the input basis
    order = np.argsort(-np.linalg.norm(P, axis=0), kind="stable")
    B = np.zeros((n, 0))
    for j in order:
        c = P[:, j] - B @ (B.T @ P[:, j])
        nc = np.linalg.norm(c)
        if nc > 1e-8:
            B = np.column_stack([B, canonical_sign(c / nc)])
        if B.shape[1] == m:
            break
    return B
