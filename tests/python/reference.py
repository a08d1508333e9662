"""Independent pure-numpy reference implementation (test oracle) for screwjet.

Conventions follow ``MATH.md`` sections 1-5: a screw is a 6-vector ``X = (w, v)``
with the angular part first, ``hat(X) = [[skew(w), v], [0, 0]]``, and a serial
chain is given in the product-of-exponentials form

    f(q) = exp(hat(Y_1) q_1) ... exp(hat(Y_n) q_n) home,
    C_r(q) = exp(hat(Y_1) q_1) ... exp(hat(Y_r) q_r) A_r.

Joint indices are 0-based throughout this module.

The partial derivatives of the joint screws are computed **without** the nested
Lie-bracket formulas of ``MATH.md`` section 4.  Instead every quantity is written
as a product of 4x4 matrix factors, each depending on at most one joint variable,

    hat(S_i) = E_1 ... E_{i-1} hat(Y_i) E_{i-1}^-1 ... E_1^-1,
    E_j = exp(hat(Y_j) q_j),  d^k E_j / dq_j^k = hat(Y_j)^k E_j,
    d^k E_j^-1 / dq_j^k = (-hat(Y_j))^k E_j^-1,

and the general Leibniz rule distributes the multiset of derivative indices over
the factors.  Sub-results are memoized per (factor position, remaining multiset).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

__all__ = [
    "FRAMES",
    "adjoint",
    "body_poses",
    "exp_screw",
    "finite_difference",
    "fk_derivative",
    "fk_spatial",
    "hat",
    "inv",
    "joint_screws",
    "random_chain",
    "random_pose",
    "random_rotation",
    "screw_derivative",
    "screw_derivative_dense",
    "skew",
    "vee",
]

#: The supported frames for joint screws and their derivatives.
FRAMES = ("spatial", "body", "hybrid")

_KINDS = ("revolute", "prismatic", "helical")


# ---------------------------------------------------------------------------
# Basic Lie-group helpers
# ---------------------------------------------------------------------------


def skew(w) -> np.ndarray:
    """Return the skew-symmetric cross-product matrix of a 3-vector.

    Parameters
    ----------
    w : array_like, shape (3,)
        The vector.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``K`` with ``K @ x == np.cross(w, x)`` for every 3-vector ``x``.
    """
    w = np.asarray(w, dtype=float)
    return np.array(
        [
            [0.0, -w[2], w[1]],
            [w[2], 0.0, -w[0]],
            [-w[1], w[0], 0.0],
        ]
    )


def hat(X) -> np.ndarray:
    """Return the 4x4 se(3) matrix of a screw ``X = (w, v)``.

    Parameters
    ----------
    X : array_like, shape (6,)
        Screw with angular part first.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``[[skew(w), v], [0, 0]]``.
    """
    X = np.asarray(X, dtype=float)
    M = np.zeros((4, 4))
    M[:3, :3] = skew(X[:3])
    M[:3, 3] = X[3:6]
    return M


def vee(M) -> np.ndarray:
    """Return the screw ``(w, v)`` of a 4x4 se(3) matrix (inverse of :func:`hat`).

    The angular part is read from the antisymmetric part of the upper-left block,
    so a nearly skew block (e.g. from finite differences) is handled gracefully.

    Parameters
    ----------
    M : array_like, shape (4, 4)
        A matrix ``[[skew(w), v], [0, 0]]``.

    Returns
    -------
    numpy.ndarray, shape (6,)
        The screw ``(w, v)``.
    """
    M = np.asarray(M, dtype=float)
    return np.array(
        [
            0.5 * (M[2, 1] - M[1, 2]),
            0.5 * (M[0, 2] - M[2, 0]),
            0.5 * (M[1, 0] - M[0, 1]),
            M[0, 3],
            M[1, 3],
            M[2, 3],
        ]
    )


def adjoint(T) -> np.ndarray:
    """Return the 6x6 adjoint matrix of a pose.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        Rigid transform ``(R, p)``.

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        ``Ad(T) = [[R, 0], [skew(p) R, R]]``, so that
        ``hat(Ad(T) X) = T hat(X) T^-1``.
    """
    T = np.asarray(T, dtype=float)
    R = T[:3, :3]
    p = T[:3, 3]
    Ad = np.zeros((6, 6))
    Ad[:3, :3] = R
    Ad[3:, 3:] = R
    Ad[3:, :3] = skew(p) @ R
    return Ad


def inv(T) -> np.ndarray:
    """Return the inverse of a rigid transform.

    Parameters
    ----------
    T : array_like, shape (4, 4)
        Rigid transform ``(R, p)``.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``(R^T, -R^T p)``.
    """
    T = np.asarray(T, dtype=float)
    R = T[:3, :3]
    p = T[:3, 3]
    Ti = np.eye(4)
    Ti[:3, :3] = R.T
    Ti[:3, 3] = -R.T @ p
    return Ti


def exp_screw(X, t) -> np.ndarray:
    """Return ``exp(hat(X) t)`` in closed form.

    For ``w != 0`` the screw is normalised to ``|w| = 1`` (angle ``|w| t``) and
    Rodrigues' formula is used together with the translational part
    ``(I th + (1 - cos th) K + (th - sin th) K^2) v``, valid for any ``v``
    (revolute and helical joints).  For ``w = 0`` the result is the pure
    translation ``v t``.

    Parameters
    ----------
    X : array_like, shape (6,)
        Screw ``(w, v)``.
    t : float
        Joint variable.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The rigid transform ``exp(hat(X) t)``.
    """
    X = np.asarray(X, dtype=float)
    w = X[:3]
    v = X[3:6]
    t = float(t)
    T = np.eye(4)
    nw = float(np.linalg.norm(w))
    if nw <= 1e-14 * max(1.0, float(np.linalg.norm(v))):
        T[:3, 3] = v * t
        return T
    u = w / nw
    vu = v / nw
    th = nw * t
    K = skew(u)
    K2 = K @ K
    s = math.sin(th)
    c = math.cos(th)
    T[:3, :3] = np.eye(3) + s * K + (1.0 - c) * K2
    T[:3, 3] = (th * np.eye(3) + (1.0 - c) * K + (th - s) * K2) @ vu
    return T


# ---------------------------------------------------------------------------
# Forward kinematics and joint screws (direct definitions)
# ---------------------------------------------------------------------------


def _as_chain(Y, q):
    Y = np.asarray(Y, dtype=float)
    if Y.ndim != 2 or Y.shape[0] != 6:
        raise ValueError(f"Y must have shape (6, n), got {Y.shape}")
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape[0] != Y.shape[1]:
        raise ValueError(f"q has {q.shape[0]} entries, Y has {Y.shape[1]} columns")
    return Y, q


def _check_frame(frame):
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")


def _target(Y, home, q, A, body):
    """Return (last joint index m, constant end factor, target pose F)."""
    n = Y.shape[1]
    if body is None:
        m = n - 1
        end = np.asarray(home, dtype=float)
    else:
        if A is None:
            raise ValueError("body=r needs the body poses A (shape (n, 4, 4))")
        A = np.asarray(A, dtype=float)
        if A.shape != (n, 4, 4):
            raise ValueError(f"A must have shape ({n}, 4, 4), got {A.shape}")
        r = int(body)
        if not 0 <= r < n:
            raise ValueError(f"body must be in [0, {n}), got {body}")
        m = r
        end = A[r]
    F = np.eye(4)
    for j in range(m + 1):
        F = F @ exp_screw(Y[:, j], q[j])
    return m, end, F @ end


def fk_spatial(Y, home, q) -> np.ndarray:
    """Return the product of exponentials ``exp(Y_1 q_1) ... exp(Y_n q_n) home``.

    Parameters
    ----------
    Y : array_like, shape (6, n)
        Joint screws in the spatial frame at ``q = 0`` (columns).
    home : array_like, shape (4, 4)
        Tip pose at ``q = 0``.
    q : array_like, shape (n,)
        Joint variables.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The tip pose ``f(q)``.
    """
    Y, q = _as_chain(Y, q)
    T = np.eye(4)
    for j in range(Y.shape[1]):
        T = T @ exp_screw(Y[:, j], q[j])
    return T @ np.asarray(home, dtype=float)


def body_poses(Y, A, q) -> np.ndarray:
    """Return the poses of all bodies, ``C_r = exp(Y_1 q_1) ... exp(Y_r q_r) A_r``.

    Parameters
    ----------
    Y : array_like, shape (6, n)
        Joint screws in the spatial frame at ``q = 0``.
    A : array_like, shape (n, 4, 4)
        Body poses at ``q = 0``; ``A[r]`` is the pose of body ``r`` (0-based),
        which is moved by joints ``0..r``.
    q : array_like, shape (n,)
        Joint variables.

    Returns
    -------
    numpy.ndarray, shape (n, 4, 4)
        ``C[r]`` is the pose of body ``r``.
    """
    Y, q = _as_chain(Y, q)
    A = np.asarray(A, dtype=float)
    n = Y.shape[1]
    C = np.empty((n, 4, 4))
    P = np.eye(4)
    for r in range(n):
        P = P @ exp_screw(Y[:, r], q[r])
        C[r] = P @ A[r]
    return C


def joint_screws(Y, home, q, frame, A=None, body=None) -> np.ndarray:
    """Return the instantaneous joint screws (Jacobian columns) of a target frame.

    Parameters
    ----------
    Y : array_like, shape (6, n)
        Joint screws in the spatial frame at ``q = 0``.
    home : array_like, shape (4, 4)
        Tip pose at ``q = 0`` (the target when ``body`` is None).
    q : array_like, shape (n,)
        Joint variables.
    frame : {"spatial", "body", "hybrid"}
        ``"spatial"``: ``S_i = Ad(P_{i-1}) Y_i`` with
        ``P_{i-1} = exp(Y_1 q_1) ... exp(Y_{i-1} q_{i-1})``;
        ``"body"``: ``Ad(F^-1) S_i``; ``"hybrid"``: ``(w_i, v_i + w_i x p)`` with
        ``p`` the origin of the target pose ``F``.
    A : array_like, shape (n, 4, 4), optional
        Body poses at ``q = 0``; required when ``body`` is given.
    body : int, optional
        0-based body index ``r``; the target is then ``C_r`` and the columns
        ``i > r`` are zero.

    Returns
    -------
    numpy.ndarray, shape (6, n)
        The joint screws as columns.
    """
    Y, q = _as_chain(Y, q)
    _check_frame(frame)
    n = Y.shape[1]
    m, _, F = _target(Y, home, q, A, body)
    S = np.zeros((6, n))
    P = np.eye(4)
    for i in range(m + 1):
        S[:, i] = adjoint(P) @ Y[:, i]
        P = P @ exp_screw(Y[:, i], q[i])
    if frame == "spatial":
        return S
    if frame == "body":
        return adjoint(inv(F)) @ S
    p = F[:3, 3]
    H = S.copy()
    H[3:, :] += np.cross(S[:3, :].T, p).T
    return H


# ---------------------------------------------------------------------------
# Leibniz-rule derivatives of products of one-variable factors
# ---------------------------------------------------------------------------


def _counts(multiset, n):
    c = [0] * n
    for a in multiset:
        a = int(a)
        if not 0 <= a < n:
            raise ValueError(f"derivative index {a} out of range [0, {n})")
        c[a] += 1
    return tuple(c)


class _ProductJet:
    """Partial derivatives of a product of 4x4 factors by the general Leibniz rule.

    Each factor is ``(var, derivs)``: ``var`` is the index of the single joint
    variable the factor depends on (``-1`` for a constant) and ``derivs[k]`` is its
    k-th derivative with respect to that variable.  ``jet(counts)`` returns the
    derivative of the whole product for the multiset with multiplicities
    ``counts`` (a tuple of length n), or ``None`` if it is structurally zero.
    """

    def __init__(self, factors):
        self.factors = factors
        nf = len(factors)
        suffix = [frozenset()] * (nf + 1)
        acc = set()
        for pos in range(nf - 1, -1, -1):
            if factors[pos][0] >= 0:
                acc.add(factors[pos][0])
            suffix[pos] = frozenset(acc)
        self._suffix = suffix
        self._memo = {}

    def __call__(self, counts):
        return self._rec(0, tuple(counts))

    def _rec(self, pos, counts):
        key = (pos, counts)
        memo = self._memo
        if key in memo:
            return memo[key]
        allowed = self._suffix[pos]
        if any(c and j not in allowed for j, c in enumerate(counts)):
            res = None
        elif pos == len(self.factors):
            res = np.eye(4)
        else:
            var, derivs = self.factors[pos]
            cj = counts[var] if var >= 0 else 0
            if cj == 0:
                sub = self._rec(pos + 1, counts)
                res = None if sub is None else derivs[0] @ sub
            else:
                res = None
                rest = list(counts)
                for k in range(cj + 1):
                    rest[var] = cj - k
                    sub = self._rec(pos + 1, tuple(rest))
                    if sub is None:
                        continue
                    term = derivs[k] @ sub
                    if 0 < k < cj:
                        term *= math.comb(cj, k)
                    res = term if res is None else res + term
        memo[key] = res
        return res


class _ChainJet:
    """All factor lists and memoized Leibniz jets for one chain configuration."""

    def __init__(self, Y, home, q, A, body, order):
        Y, q = _as_chain(Y, q)
        self.Y = Y
        self.q = q
        self.n = n = Y.shape[1]
        self.m, end, self.F = _target(Y, home, q, A, body)
        order = int(order)
        if order < 0:
            raise ValueError("order must be >= 0")
        self.E = []
        self.Einv = []
        for j in range(n):
            Yh = hat(Y[:, j])
            E = exp_screw(Y[:, j], q[j])
            Ei = exp_screw(Y[:, j], -q[j])
            dE = [E]
            dEi = [Ei]
            pw = np.eye(4)
            pwm = np.eye(4)
            for _ in range(order):
                pw = pw @ Yh
                pwm = pwm @ (-Yh)
                dE.append(pw @ E)
                dEi.append(pwm @ Ei)
            self.E.append((j, dE))
            self.Einv.append((j, dEi))
        self.end = (-1, [end])
        self.end_inv = (-1, [inv(end)])
        self._target_jet = _ProductJet([self.E[j] for j in range(self.m + 1)] + [self.end])
        self._jets = {}
        self._cache = {}

    def _jet(self, frame, i):
        key = (frame, i)
        jet = self._jets.get(key)
        if jet is None:
            Yi = (-1, [hat(self.Y[:, i])])
            if frame == "spatial":
                factors = (
                    [self.E[j] for j in range(i)]
                    + [Yi]
                    + [self.Einv[j] for j in range(i - 1, -1, -1)]
                )
            else:  # body: F^-1 hat(S_i) F = end^-1 E_m^-1..E_i^-1 hat(Y_i) E_i..E_m end
                factors = (
                    [self.end_inv]
                    + [self.Einv[j] for j in range(self.m, i - 1, -1)]
                    + [Yi]
                    + [self.E[j] for j in range(i, self.m + 1)]
                    + [self.end]
                )
            jet = _ProductJet(factors)
            self._jets[key] = jet
        return jet

    def target(self, counts):
        """Return the derivative of the target pose F (4x4, or None if zero)."""
        return self._target_jet(counts)

    def column(self, frame, i, counts):
        """Return the derivative of joint screw column i for the multiset ``counts``."""
        if i > self.m:
            return np.zeros(6)
        if frame in ("spatial", "body"):
            M = self._jet(frame, i)(counts)
            return np.zeros(6) if M is None else vee(M)
        # hybrid: H_i = S_i + (0, w_i x p), bilinear in (S_i, p): Leibniz over both.
        out = self.column("spatial", i, counts).copy()
        for k in itertools.product(*(range(c + 1) for c in counts)):
            rest = tuple(c - kk for c, kk in zip(counts, k, strict=True))
            w = self._spatial_w(i, rest)
            if w is None:
                continue
            p = self._point(k)
            if p is None:
                continue
            coef = 1
            for c, kk in zip(counts, k, strict=True):
                coef *= math.comb(c, kk)
            out[3] += coef * (w[1] * p[2] - w[2] * p[1])
            out[4] += coef * (w[2] * p[0] - w[0] * p[2])
            out[5] += coef * (w[0] * p[1] - w[1] * p[0])
        return out

    def _spatial_w(self, i, counts):
        """Return the angular part of a derivative of S_i (None if structurally zero)."""
        key = ("w", i, counts)
        if key not in self._cache:
            M = self._jet("spatial", i)(counts)
            self._cache[key] = None if M is None else vee(M)[:3]
        return self._cache[key]

    def _point(self, counts):
        """Return the derivative of the target origin p (None if structurally zero)."""
        key = ("p", counts)
        if key not in self._cache:
            M = self.target(counts)
            self._cache[key] = None if M is None else M[:3, 3].copy()
        return self._cache[key]

    def columns(self, frame, counts):
        return np.stack([self.column(frame, i, counts) for i in range(self.n)], axis=1)


def screw_derivative(Y, home, q, multiset, frame, A=None, body=None) -> np.ndarray:
    """Return one partial derivative of all joint screws for a single multiset.

    Parameters
    ----------
    Y, home, q, frame, A, body
        As in :func:`joint_screws`.
    multiset : sequence of int
        0-based derivative indices ``(a_1, ..., a_v)`` in any order (empty: the
        joint screws themselves).

    Returns
    -------
    numpy.ndarray, shape (6, n)
        ``d^v (joint_screws) / dq_a1 ... dq_av``.
    """
    _check_frame(frame)
    multiset = tuple(int(a) for a in multiset)
    jet = _ChainJet(Y, home, q, A, body, len(multiset))
    return jet.columns(frame, _counts(multiset, jet.n))


def screw_derivative_dense(Y, home, q, order, frame, A=None, body=None) -> np.ndarray:
    """Return the dense tensor of order-``order`` partial derivatives of the joint screws.

    Every column is written as a product of one-variable 4x4 factors (see the
    module docstring) and differentiated by the general Leibniz rule; no Lie
    brackets of screws are used.  One value is computed per sorted multiset and
    copied to all its permutations.

    Parameters
    ----------
    Y, home, q, frame, A, body
        As in :func:`joint_screws`.
    order : int
        Derivative order ``v >= 0``.

    Returns
    -------
    numpy.ndarray, shape (6, n) + (n,) * order
        ``D[:, i, a_1, ..., a_v] = d^v (column i) / dq_a1 ... dq_av``,
        symmetric in the trailing axes.
    """
    _check_frame(frame)
    order = int(order)
    jet = _ChainJet(Y, home, q, A, body, order)
    n = jet.n
    if order == 0:
        return jet.columns(frame, (0,) * n)
    out = np.zeros((6, n) + (n,) * order)
    for ms in itertools.combinations_with_replacement(range(n), order):
        val = jet.columns(frame, _counts(ms, n))
        for perm in set(itertools.permutations(ms)):
            out[(slice(None), slice(None), *perm)] = val
    return out


def fk_derivative(Y, home, q, multiset) -> np.ndarray:
    """Return a partial derivative of the forward kinematics ``f = fk_spatial``.

    Parameters
    ----------
    Y, home, q
        As in :func:`fk_spatial`.
    multiset : sequence of int
        0-based derivative indices in any order (empty: ``f`` itself).

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``d^v f / dq_a1 ... dq_av`` computed by the Leibniz rule on the product
        of exponentials.
    """
    multiset = tuple(int(a) for a in multiset)
    jet = _ChainJet(Y, home, q, None, None, len(multiset))
    M = jet.target(_counts(multiset, jet.n))
    return np.zeros((4, 4)) if M is None else M


# ---------------------------------------------------------------------------
# Test helpers
# ---------------------------------------------------------------------------


def finite_difference(fun, q, j, h=1e-6) -> np.ndarray:
    """Return the central difference of an array-valued function along ``q_j``.

    Parameters
    ----------
    fun : callable
        ``fun(q) -> array_like``.
    q : array_like, shape (n,)
        Point of evaluation.
    j : int
        Index of the variable to perturb.
    h : float, optional
        Step size.

    Returns
    -------
    numpy.ndarray
        ``(fun(q + h e_j) - fun(q - h e_j)) / (2 h)``.
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    qp = q.copy()
    qm = q.copy()
    qp[j] += h
    qm[j] -= h
    return (np.asarray(fun(qp), dtype=float) - np.asarray(fun(qm), dtype=float)) / (2.0 * h)


def _unit(rng):
    while True:
        x = rng.standard_normal(3)
        nx = np.linalg.norm(x)
        if nx > 1e-3:
            return x / nx


def random_rotation(rng) -> np.ndarray:
    """Return a random rotation matrix (QR of a Gaussian matrix, det +1).

    Parameters
    ----------
    rng : numpy.random.Generator
        Random generator.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q * np.where(np.diag(R) < 0, -1.0, 1.0)
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def random_pose(rng, scale=0.5) -> np.ndarray:
    """Return a random rigid transform with translation of magnitude about ``scale``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Random generator.
    scale : float, optional
        Typical translation magnitude.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
    """
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng)
    T[:3, 3] = _unit(rng) * scale * rng.uniform(0.5, 1.5)
    return T


def random_chain(rng, n, kinds=None):
    """Return a random serial chain in product-of-exponentials form.

    Parameters
    ----------
    rng : numpy.random.Generator
        Random generator.
    n : int
        Number of joints.
    kinds : sequence of str, optional
        Joint kinds among ``"revolute"``, ``"prismatic"``, ``"helical"``; drawn at
        random when omitted.

    Returns
    -------
    Y : numpy.ndarray, shape (6, n)
        Spatial joint screws at ``q = 0``: revolute ``(w, p x w)`` with unit ``w``
        and ``|p|`` about 0.5; prismatic ``(0, u)`` with unit ``u``; helical
        ``(w, p x w + h w)`` with pitch ``0.05 <= |h| <= 0.3``.
    home : numpy.ndarray, shape (4, 4)
        Random tip pose at ``q = 0``.
    A : numpy.ndarray, shape (n, 4, 4)
        Random body poses at ``q = 0``.
    kinds : list of str
        The joint kinds used.
    """
    n = int(n)
    if kinds is None:
        kinds = [str(_KINDS[k]) for k in rng.integers(0, 3, size=n)]
    else:
        kinds = [str(k) for k in kinds]
        if len(kinds) != n:
            raise ValueError(f"kinds has {len(kinds)} entries, expected {n}")
        for k in kinds:
            if k not in _KINDS:
                raise ValueError(f"unknown joint kind {k!r}")
    Y = np.zeros((6, n))
    for j, kind in enumerate(kinds):
        if kind == "prismatic":
            Y[3:, j] = _unit(rng)
            continue
        w = _unit(rng)
        p = _unit(rng) * 0.5 * rng.uniform(0.5, 1.5)
        Y[:3, j] = w
        Y[3:, j] = np.cross(p, w)
        if kind == "helical":
            h = rng.uniform(0.05, 0.3) * (1.0 if rng.random() < 0.5 else -1.0)
            Y[3:, j] += h * w
    home = random_pose(rng)
    A = np.stack([random_pose(rng) for _ in range(n)]) if n else np.zeros((0, 4, 4))
    return Y, home, A, kinds
