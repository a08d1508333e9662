"""Extended-precision (mpmath, 50 digits) oracle for screwjet's accuracy tests.

Two independent evaluations, neither using the nested Lie brackets screwjet computes:

- partial derivatives of the joint screws by the general Leibniz rule over the
  product-of-exponentials factors (the scheme of ``reference.py``, re-done in mpmath):
  ``hat(S_i) = E_0 ... E_{i-1} hat(Y_i) E_{i-1}^-1 ... E_0^-1``, ``E_j = exp(hat(Y_j) q_j)``,
  ``d^k E_j / dq_j^k = hat(Y_j)^k E_j``; the body frame conjugates by the target pose, the
  hybrid frame adds ``(0, w_i x p)`` by Leibniz over ``S_i`` and ``p``;
- time derivatives of twists and Jacobians by Taylor-mode arithmetic on truncated power
  series in t of 4x4 matrices: ``q(t) = sum_l q^(l) t^l / l!``, ``F(t)`` the product of
  ``E_j(q_j(t))``, ``hat(V^s) = F' F^-1``, ``hat(V^b) = F^-1 F'``, ``V^h = (w^s, p')``.

Every input double is converted exactly to an mpf, so the oracle answers the question
"what is the exact derivative of this floating-point chain"; results are numpy object
arrays of mpf (``to_float`` converts). Joint indices are 0-based.
"""

from __future__ import annotations

import itertools
import math

import mpmath
import numpy as np

__all__ = [
    "DPS",
    "fk",
    "jacobian_time_derivatives",
    "mp_array",
    "rel_error",
    "screw_derivative_entries",
    "to_float",
    "twist_derivatives",
]

#: Working precision in decimal digits.
DPS = 50

_ZERO = mpmath.mpf(0)
_ONE = mpmath.mpf(1)


def mp_array(x) -> np.ndarray:
    """An object array of mpf holding exactly the doubles of x."""
    a = np.asarray(x, dtype=float)
    out = np.empty(a.shape, dtype=object)
    for idx in np.ndindex(a.shape):
        out[idx] = mpmath.mpf(float(a[idx]))
    return out


def to_float(x) -> np.ndarray:
    """The nearest doubles of an object array of mpf."""
    a = np.asarray(x, dtype=object)
    return np.vectorize(float, otypes=[float])(a) if a.size else np.zeros(a.shape)


def rel_error(computed, exact) -> float:
    """Normwise relative error max|computed - exact| / max|exact|, in extended precision."""
    c = np.asarray(computed, dtype=float)
    e = np.asarray(exact, dtype=object)
    num = _ZERO
    den = _ZERO
    for idx in np.ndindex(e.shape):
        d = abs(mpmath.mpf(float(c[idx])) - e[idx])
        num = max(num, d)
        den = max(den, abs(e[idx]))
    if den == 0:
        return float(num)
    return float(num / den)


def _eye(k=4) -> np.ndarray:
    out = np.full((k, k), _ZERO, dtype=object)
    for i in range(k):
        out[i, i] = _ONE
    return out


def _zeros(shape) -> np.ndarray:
    return np.full(shape, _ZERO, dtype=object)


def _skew(w) -> np.ndarray:
    return np.array(
        [[_ZERO, -w[2], w[1]], [w[2], _ZERO, -w[0]], [-w[1], w[0], _ZERO]], dtype=object
    )


def _hat(X) -> np.ndarray:
    M = _zeros((4, 4))
    M[:3, :3] = _skew(X[:3])
    M[:3, 3] = X[3:6]
    return M


def _vee(M) -> np.ndarray:
    return np.array([M[2, 1], M[0, 2], M[1, 0], M[0, 3], M[1, 3], M[2, 3]], dtype=object)


def _inv(T) -> np.ndarray:
    out = _eye()
    Rt = T[:3, :3].T
    out[:3, :3] = Rt
    out[:3, 3] = -(Rt @ T[:3, 3])
    return out


def _exp(X, t) -> np.ndarray:
    """exp(hat(X) t) in mpf, for a unit rotation axis or w = 0 (Rodrigues)."""
    w = X[:3]
    v = X[3:6]
    T = _eye()
    nw = mpmath.sqrt(sum(c * c for c in w))
    if nw == 0:
        T[:3, 3] = v * t
        return T
    u = w / nw
    vu = v / nw
    th = nw * t
    K = _skew(u)
    K2 = K @ K
    s, c = mpmath.sin(th), mpmath.cos(th)
    T[:3, :3] = _eye(3) + s * K + (1 - c) * K2
    T[:3, 3] = (th * _eye(3) + (1 - c) * K + (th - s) * K2) @ vu
    return T


class _ProductJet:
    """Leibniz-rule partial derivatives of a product of one-variable 4x4 factors.

    Each factor is (var, derivs): var the joint it depends on (-1: constant), derivs[k] its
    k-th derivative. jet(counts) is the derivative for the multiset with multiplicities
    counts, or None when structurally zero.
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
        if key in self._memo:
            return self._memo[key]
        allowed = self._suffix[pos]
        if any(c and j not in allowed for j, c in enumerate(counts)):
            res = None
        elif pos == len(self.factors):
            res = _eye()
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
                        term = term * math.comb(cj, k)
                    res = term if res is None else res + term
        self._memo[key] = res
        return res


class _Chain:
    """The chain in mpf: E_j and their derivatives, the target pose and its factors."""

    def __init__(self, Y, home, q, order, A=None, body=None):
        self.Y = mp_array(Y)
        self.q = mp_array(q)
        self.n = n = self.Y.shape[1]
        if body is None:
            self.m = n - 1
            end = mp_array(home)
        else:
            self.m = int(body)
            end = mp_array(np.asarray(A)[self.m])
        self.E, self.Einv = [], []
        for j in range(n):
            Yh = _hat(self.Y[:, j])
            E = _exp(self.Y[:, j], self.q[j])
            Ei = _exp(self.Y[:, j], -self.q[j])
            dE, dEi = [E], [Ei]
            pw, pwm = _eye(), _eye()
            for _ in range(order):
                pw = pw @ Yh
                pwm = pwm @ (-Yh)
                dE.append(pw @ E)
                dEi.append(pwm @ Ei)
            self.E.append((j, dE))
            self.Einv.append((j, dEi))
        self.end = (-1, [end])
        self.end_inv = (-1, [_inv(end)])
        self.target = _ProductJet([self.E[j] for j in range(self.m + 1)] + [self.end])
        self._jets = {}

    def jet(self, frame, i):
        key = (frame, i)
        if key not in self._jets:
            Yi = (-1, [_hat(self.Y[:, i])])
            if frame == "spatial":
                factors = (
                    [self.E[j] for j in range(i)]
                    + [Yi]
                    + [self.Einv[j] for j in range(i - 1, -1, -1)]
                )
            else:
                factors = (
                    [self.end_inv]
                    + [self.Einv[j] for j in range(self.m, i - 1, -1)]
                    + [Yi]
                    + [self.E[j] for j in range(i, self.m + 1)]
                    + [self.end]
                )
            self._jets[key] = _ProductJet(factors)
        return self._jets[key]

    def column(self, frame, i, counts):
        """d_counts of joint screw i in a frame (6-vector of mpf)."""
        if i > self.m:
            return _zeros(6)
        if frame in ("spatial", "body"):
            M = self.jet(frame, i)(counts)
            return _zeros(6) if M is None else _vee(M)
        out = self.column("spatial", i, counts).copy()
        for k in itertools.product(*(range(c + 1) for c in counts)):
            rest = tuple(c - kk for c, kk in zip(counts, k))
            Ms = self.jet("spatial", i)(rest)
            if Ms is None:
                continue
            Mp = self.target(tuple(k))
            if Mp is None:
                continue
            w = _vee(Ms)[:3]
            p = Mp[:3, 3]
            coef = 1
            for c, kk in zip(counts, k):
                coef *= math.comb(c, kk)
            out[3] += coef * (w[1] * p[2] - w[2] * p[1])
            out[4] += coef * (w[2] * p[0] - w[0] * p[2])
            out[5] += coef * (w[0] * p[1] - w[1] * p[0])
        return out


def screw_derivative_entries(Y, home, q, index, frame, A=None, body=None) -> np.ndarray:
    """Extended-precision values of the compact entries listed in ``index``.

    Parameters
    ----------
    Y, home, q, A, body
        The chain in product-of-exponentials form (as in ``reference.py``).
    index : (m, v + 1) int array
        Rows (i, b_1, ..., b_v), as ``screwjet.ScrewDerivatives.index``.
    frame : {'spatial', 'body', 'hybrid'}

    Returns
    -------
    (6, m) object array of mpf.
    """
    index = np.asarray(index)
    order = index.shape[1] - 1
    with mpmath.workdps(DPS):
        ch = _Chain(Y, home, q, order, A=A, body=body)
        out = _zeros((6, index.shape[0]))
        for c, row in enumerate(index):
            counts = [0] * ch.n
            for b in row[1:]:
                counts[int(b)] += 1
            out[:, c] = ch.column(frame, int(row[0]), tuple(counts))
    return out


def fk(Y, home, q) -> np.ndarray:
    """The tip pose in mpf."""
    with mpmath.workdps(DPS):
        ch = _Chain(Y, home, q, 0)
        return ch.target(tuple([0] * ch.n))


# ---------------------------------------------------------------------------
# Taylor-mode arithmetic: a series is a list of K + 1 coefficient matrices (t^k / k! scaled
# out: coefficient k of the power series, so the k-th derivative is k! c_k).
# ---------------------------------------------------------------------------


def _series_mul(a, b, K):
    return [
        sum((a[j] @ b[k - j] for j in range(k + 1)), _zeros(a[0].shape[:1] + b[0].shape[1:]))
        for k in range(K + 1)
    ]


def _joint_series(X, theta, K):
    """exp(hat(X) theta(t)) as a power series: E(theta_0) sum_m (hat(X) d(t))^m / m!."""
    E0 = _exp(X, theta[0])
    Xh = _hat(X)
    delta = [_ZERO, *theta[1:]]  # d(t) = theta(t) - theta_0, coefficients
    # powers of d(t) as scalar series
    acc = [_eye()] + [_zeros((4, 4)) for _ in range(K)]  # sum_m Xh^m d^m / m!
    dpow = [_ONE] + [_ZERO] * K  # d^0
    Xpow = _eye()
    for m in range(1, K + 1):
        dpow = [sum((dpow[j] * delta[k - j] for j in range(k + 1)), _ZERO) for k in range(K + 1)]
        Xpow = Xpow @ Xh
        scale = _ONE / math.factorial(m)
        for k in range(m, K + 1):
            if dpow[k] != 0:
                acc[k] = acc[k] + Xpow * (dpow[k] * scale)
    return [E0 @ c for c in acc]


def _motion(qs, K):
    """Coefficients of q(t): theta_j[k] = q^(k)_j / k!, k = 0..K (zero past the given rows)."""
    rows, n = qs.shape
    out = []
    for j in range(n):
        out.append([qs[k, j] / math.factorial(k) if k < rows else _ZERO for k in range(K + 1)])
    return out


def _pose_series(ch, qs, K):
    theta = _motion(qs, K)
    F = [_eye()] + [_zeros((4, 4)) for _ in range(K)]
    for j in range(ch.m + 1):
        F = _series_mul(F, _joint_series(ch.Y[:, j], theta[j], K), K)
    end = ch.end[1][0]
    return [c @ end for c in F]


def _inverse_series(F, K):
    """F^-1 for a series of rigid transforms: [R^T, -R^T p]."""
    Rt = [c[:3, :3].T for c in F]
    p = [c[:3, 3] for c in F]
    out = []
    for k in range(K + 1):
        M = _zeros((4, 4))
        M[:3, :3] = Rt[k]
        M[:3, 3] = -sum((Rt[j] @ p[k - j] for j in range(k + 1)), _zeros(3))
        if k == 0:
            M[3, 3] = _ONE
        out.append(M)
    return out


def _derivative(series):
    return [c * (k + 1) for k, c in enumerate(series[1:])]


def twist_derivatives(Y, home, qs, frame, A=None, body=None) -> np.ndarray:
    """(k + 1, 6) object array: row m is d^m V / dt^m of the target, qs rows q..q^(k+1)."""
    with mpmath.workdps(DPS):
        qs_mp = mp_array(qs)
        k = qs_mp.shape[0] - 2
        K = k + 1
        ch = _Chain(Y, home, qs[0], 0, A=A, body=body)
        F = _pose_series(ch, qs_mp, K)
        dF = _derivative(F)  # K terms (orders 0..K-1)
        Fi = _inverse_series(F, K)
        out = _zeros((k + 1, 6))
        if frame == "hybrid":
            Vs = _series_mul(dF, Fi[:K], K - 1)
            for m in range(k + 1):
                out[m, :3] = _vee(Vs[m])[:3] * math.factorial(m)
                out[m, 3:] = dF[m][:3, 3] * math.factorial(m)
            return out
        if frame == "spatial":
            V = _series_mul(dF, Fi[:K], K - 1)
        else:
            V = _series_mul(Fi[:K], dF, K - 1)
        for m in range(k + 1):
            out[m] = _vee(V[m]) * math.factorial(m)
        return out


def jacobian_time_derivatives(Y, home, qs, frame, A=None, body=None) -> np.ndarray:
    """(k + 1, 6, n) object array: [m] = d^m J / dt^m, qs rows q..q^(k).

    Spatial S_i = vee(P_i hat(Y_i) P_i^-1) with P_i the product of the first i factors;
    body Ad(F^-1) S_i; hybrid (w_i, v_i + w_i x p), every product a power series.
    """
    with mpmath.workdps(DPS):
        qs_mp = mp_array(qs)
        k = qs_mp.shape[0] - 1
        K = k
        ch = _Chain(Y, home, qs[0], 0, A=A, body=body)
        theta = _motion(qs_mp, K)
        n = ch.n
        out = _zeros((k + 1, 6, n))
        P = [_eye()] + [_zeros((4, 4)) for _ in range(K)]
        F = _pose_series(ch, qs_mp, K)
        Fi = _inverse_series(F, K)
        for i in range(ch.m + 1):
            Pi = _inverse_series(P, K)
            Yh = [_hat(ch.Y[:, i])] + [_zeros((4, 4)) for _ in range(K)]
            S = _series_mul(_series_mul(P, Yh, K), Pi, K)
            if frame == "body":
                S = _series_mul(_series_mul(Fi, S, K), F, K)
            for m in range(K + 1):
                col = _vee(S[m])
                if frame == "hybrid":
                    # w x p, Leibniz over the series of w (from S) and p (from F)
                    lin = _zeros(3)
                    for j in range(m + 1):
                        w = _vee(S[m - j])[:3]
                        p = F[j][:3, 3]
                        lin = lin + np.array(
                            [
                                w[1] * p[2] - w[2] * p[1],
                                w[2] * p[0] - w[0] * p[2],
                                w[0] * p[1] - w[1] * p[0],
                            ],
                            dtype=object,
                        )
                    col = col.copy()
                    col[3:] = col[3:] + lin
                out[m, :, i] = col * math.factorial(m)
            P = _series_mul(P, _joint_series(ch.Y[:, i], theta[i], K), K)
        return out
