"""Taylor-mode automatic differentiation of the product of exponentials (test oracle).

Independent of screwjet and of the Lie-bracket formulas: every quantity is a truncated power
series in time t, an array of shape (K + 1, ...) whose coefficient k is f^(k)(0) / k!. The
joint motion is a polynomial q(t) = sum_l q^(l) t^l / l!, so the series are exact up to
order K. sin and cos of a series use the classical recurrences; the pose is a Cauchy product
of the closed-form joint exponentials; twists come from f' f^-1 and f^-1 f'.
"""

from __future__ import annotations

from math import factorial

import numpy as np


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cauchy product of two matrix series (K + 1, r, s) x (K + 1, s, t)."""
    K = a.shape[0] - 1
    out = np.zeros((K + 1, a.shape[1], b.shape[2]))
    for k in range(K + 1):
        for j in range(k + 1):
            out[k] += a[j] @ b[k - j]
    return out


def sin_cos(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Series of sin(u(t)) and cos(u(t)) for a scalar series u (K + 1,)."""
    K = u.shape[0] - 1
    s = np.zeros(K + 1)
    c = np.zeros(K + 1)
    s[0], c[0] = np.sin(u[0]), np.cos(u[0])
    for k in range(1, K + 1):
        s[k] = sum(j * u[j] * c[k - j] for j in range(1, k + 1)) / k
        c[k] = -sum(j * u[j] * s[k - j] for j in range(1, k + 1)) / k
    return s, c


def skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def joint_exp(X: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Series of exp(hat(X) theta(t)), (K + 1, 4, 4), for |w| = 1 or w = 0."""
    K = theta.shape[0] - 1
    w, v = X[:3], X[3:]
    out = np.zeros((K + 1, 4, 4))
    if np.linalg.norm(w) < 0.5:
        out[0] = np.eye(4)
        out[:, :3, 3] += theta[:, None] * v
        return out
    W = skew(w)
    W2 = W @ W
    s, c = sin_cos(theta)
    one_minus_c = -c
    one_minus_c[0] += 1.0
    for k in range(K + 1):
        R = s[k] * W + one_minus_c[k] * W2
        p = theta[k] * v + one_minus_c[k] * (W @ v) + (theta[k] - s[k]) * (W2 @ v)
        if k == 0:
            R = R + np.eye(3)
            out[k, 3, 3] = 1.0
        out[k, :3, :3] = R
        out[k, :3, 3] = p
    return out


def rigid_inverse(f: np.ndarray) -> np.ndarray:
    """Series of f^-1 for a rigid-motion series: [[R^T, -R^T p], [0, 1]]."""
    Rt = np.transpose(f[:, :3, :3], (0, 2, 1))
    p = f[:, :3, 3:4]
    out = np.zeros_like(f)
    out[:, :3, :3] = Rt
    out[:, :3, 3:4] = -mul(Rt, p)
    out[0, 3, 3] = 1.0
    return out


def derivative(a: np.ndarray) -> np.ndarray:
    """Series of a'(t), one order shorter."""
    k = np.arange(1, a.shape[0]).reshape((-1,) + (1,) * (a.ndim - 1))
    return a[1:] * k


def to_derivatives(a: np.ndarray) -> np.ndarray:
    """Coefficients -> derivatives at t = 0: row m times m!."""
    m = np.array([factorial(j) for j in range(a.shape[0])], dtype=float)
    return a * m.reshape((-1,) + (1,) * (a.ndim - 1))


def vee_series(M: np.ndarray) -> np.ndarray:
    return np.stack(
        [M[:, 2, 1], M[:, 0, 2], M[:, 1, 0], M[:, 0, 3], M[:, 1, 3], M[:, 2, 3]], axis=1
    )


def hat(X: np.ndarray) -> np.ndarray:
    M = np.zeros((4, 4))
    M[:3, :3] = skew(X[:3])
    M[:3, 3] = X[3:]
    return M


def motion_series(qs: np.ndarray, K: int) -> np.ndarray:
    """Coefficients (K + 1, n) of q(t) = sum_l qs[l] t^l / l! (rows past qs are 0)."""
    out = np.zeros((K + 1, qs.shape[1]))
    for l in range(min(K + 1, qs.shape[0])):
        out[l] = qs[l] / factorial(l)
    return out


def pose_series(Y: np.ndarray, end: np.ndarray, q: np.ndarray, joints: int) -> list[np.ndarray]:
    """Series of P_i = E_0 ... E_{i-1} for i = 0..joints, and of P_joints @ end (last)."""
    K = q.shape[0] - 1
    P = np.zeros((K + 1, 4, 4))
    P[0] = np.eye(4)
    prefixes = [P]
    for i in range(joints):
        P = mul(P, joint_exp(Y[:, i], q[:, i]))
        prefixes.append(P)
    endseries = np.zeros((K + 1, 4, 4))
    endseries[0] = end
    prefixes.append(mul(P, endseries))
    return prefixes


def _target(Y, home, A, body):
    n = Y.shape[1]
    if body is None:
        return home, n
    return A[body], body + 1


def twist_derivatives(Y, home, qs, frame, A=None, body=None) -> np.ndarray:
    """(k + 1, 6): d^m V / dt^m of the target for qs rows q, ..., q^(k+1)."""
    k = qs.shape[0] - 2
    end, joints = _target(Y, home, A, body)
    q = motion_series(qs, k + 1)
    f = pose_series(Y, end, q, joints)[-1]
    fd = derivative(f)
    finv = rigid_inverse(f)[: k + 1]
    if frame == "spatial":
        V = vee_series(mul(fd, finv))
    elif frame == "body":
        V = vee_series(mul(finv, fd))
    else:
        w = vee_series(mul(fd, finv))[:, :3]
        V = np.concatenate([w, fd[:, :3, 3]], axis=1)
    return to_derivatives(V)


def point_derivatives(Y, home, qs, point, A=None, body=None) -> np.ndarray:
    """(k + 2, 3): derivatives of the spatial position of a point fixed on the target."""
    k = qs.shape[0] - 2
    end, joints = _target(Y, home, A, body)
    q = motion_series(qs, k + 1)
    f = pose_series(Y, end, q, joints)[-1]
    x = mul(f, _constant(np.concatenate([point, [1.0]]).reshape(4, 1), k + 1))
    return to_derivatives(x[:, :3, 0])


def _constant(M: np.ndarray, K: int) -> np.ndarray:
    out = np.zeros((K + 1, *M.shape))
    out[0] = M
    return out


def jacobian_series(Y, home, q, frame, A=None, body=None) -> np.ndarray:
    """Series (K + 1, 6, n) of the target Jacobian along the joint series q (K + 1, n)."""
    K = q.shape[0] - 1
    n = Y.shape[1]
    end, joints = _target(Y, home, A, body)
    prefixes = pose_series(Y, end, q, joints)
    f = prefixes[-1]
    finv = rigid_inverse(f)
    out = np.zeros((K + 1, 6, n))
    for i in range(joints):
        P = prefixes[i]
        hatS = mul(mul(P, _constant(hat(Y[:, i]), K)), rigid_inverse(P))
        if frame == "spatial":
            out[:, :, i] = vee_series(hatS)
        elif frame == "body":
            out[:, :, i] = vee_series(mul(mul(finv, hatS), f))
        else:
            S = vee_series(hatS)
            p = f[:, :3, 3]
            lin = S[:, 3:].copy()
            for a in range(K + 1):
                for b in range(K + 1 - a):
                    lin[a + b] += np.cross(S[a, :3], p[b])
            out[:, :3, i] = S[:, :3]
            out[:, 3:, i] = lin
    return out


def jacobian_time_derivatives(Y, home, qs, frame, A=None, body=None) -> np.ndarray:
    """(k + 1, 6, n): d^m J / dt^m for qs rows q, ..., q^(k)."""
    k = qs.shape[0] - 1
    return to_derivatives(jacobian_series(Y, home, motion_series(qs, k), frame, A, body))


def directional_screw_derivatives(Y, home, q, d, order, frame, A=None, body=None) -> np.ndarray:
    """(order + 1, 6, n): d^v/dt^v X(q + t d) at t = 0, v = 0..order; equals the full
    contraction sum_a D_v[:, :, a_1..a_v] d_a1 ... d_av of the partial-derivative tensor."""
    qs = np.zeros((order + 1, Y.shape[1]))
    qs[0], qs[1] = q, d
    return to_derivatives(jacobian_series(Y, home, motion_series(qs, order), frame, A, body))
