"""Independent numpy oracle of the motion equations (test helper).

Two routes that share nothing with screwjet's recursions:

- **Lagrange**: M(q) = sum_r J_r^T M_r J_r from reference.py's body Jacobians, the
  Christoffel symbols from high-order central differences of M, the gravity torques from
  central differences of the potential U(q) = -sum_r m_r gravity . c_r(q), and
  tau = M q'' + C q' + g.
- **Taylor mode**: tau(t) along a polynomial joint motion from the principle of virtual
  power, tau = sum_r J_r^T F_r with the body-frame Newton-Euler wrench
  F_r = M_r (V_r' + a_r) - ad(V_r)^T M_r V_r (a_r the base acceleration (0, -gravity) in body
  r's axes), every factor a truncated power series from taylor_ad.py. Its coefficients give
  tau, tau', ..., tau^(k) exactly up to rounding.

Spatial vectors are (w, v), angular first, as everywhere in screwjet.
"""

from __future__ import annotations

import numpy as np
import reference as ref
import taylor_ad

# Central first-derivative stencil of order 8: f' ~ sum_k c_k (f(x + k h) - f(x - k h)) / h.
_STENCIL = ((1, 4.0 / 5.0), (2, -1.0 / 5.0), (3, 4.0 / 105.0), (4, -1.0 / 280.0))


def derivative(fun, x, j, h=1e-2):
    """Order-8 central difference of an array-valued function along coordinate j."""
    x = np.asarray(x, dtype=float)
    out = 0.0
    for k, c in _STENCIL:
        xp, xm = x.copy(), x.copy()
        xp[j] += k * h
        xm[j] -= k * h
        out = out + c * (np.asarray(fun(xp)) - np.asarray(fun(xm)))
    return out / h


def jacobian_fd(fun, x, h=1e-2):
    """(..., len(x)): derivative() along every coordinate, stacked last."""
    return np.stack([derivative(fun, x, j, h) for j in range(len(x))], axis=-1)


def inertia_matrix(mass, com, inertia):
    """6x6 M_r at the body origin, (w, v): [[I - m [c]^2, m [c]], [-m [c], m I]]."""
    C = ref.skew(com)
    M = np.zeros((6, 6))
    M[:3, :3] = inertia - mass * C @ C
    M[:3, 3:] = mass * C
    M[3:, :3] = -mass * C
    M[3:, 3:] = mass * np.eye(3)
    return M


def ad(X):
    """ad(X) = [[skew(w), 0], [skew(v), skew(w)]]."""
    out = np.zeros((6, 6))
    out[:3, :3] = ref.skew(X[:3])
    out[3:, 3:] = ref.skew(X[:3])
    out[3:, :3] = ref.skew(X[3:])
    return out


class LagrangeModel:
    """A chain given by reference.py's (Y, home, A) and per-body (mass, com, inertia)."""

    def __init__(self, Y, home, A, bodies, gravity=(0.0, 0.0, -9.81)):
        self.Y = np.asarray(Y, float)
        self.home = np.asarray(home, float)
        self.A = np.asarray(A, float)
        self.bodies = [(float(m), np.asarray(c, float), np.asarray(I, float)) for m, c, I in bodies]
        self.M = [inertia_matrix(*b) for b in self.bodies]
        self.gravity = np.asarray(gravity, float)
        self.n = self.Y.shape[1]

    # -- Lagrange ---------------------------------------------------------------------------

    def body_jacobian(self, q, r):
        return ref.joint_screws(self.Y, self.home, q, "body", A=self.A, body=r)

    def mass_matrix(self, q):
        out = np.zeros((self.n, self.n))
        for r in range(self.n):
            J = self.body_jacobian(q, r)
            out += J.T @ self.M[r] @ J
        return out

    def potential(self, q):
        C = ref.body_poses(self.Y, self.A, q)
        U = 0.0
        for r, (m, c, _) in enumerate(self.bodies):
            U -= m * self.gravity @ (C[r, :3, :3] @ c + C[r, :3, 3])
        return U

    def mass_derivatives(self, q):
        """dM[:, :, k] = dM/dq_k, by order-8 central differences."""
        return jacobian_fd(self.mass_matrix, q)

    def christoffel(self, q, qd):
        """C_ij = sum_k (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) q'_k / 2."""
        D = self.mass_derivatives(q)  # D[i, j, k] = dM_ij / dq_k
        G = 0.5 * (D + np.transpose(D, (0, 2, 1)) - np.transpose(D, (2, 1, 0)))
        return np.einsum("ijk,k->ij", G, qd)

    def gravity_torques(self, q):
        return jacobian_fd(lambda x: np.array(self.potential(x)), q)

    def inverse_dynamics(self, q, qd, qdd):
        return self.mass_matrix(q) @ qdd + self.christoffel(q, qd) @ qd + self.gravity_torques(q)

    # -- Taylor mode ------------------------------------------------------------------------

    def torque_derivatives(self, qs):
        """(k + 1, n): tau^(l), l = 0..k, for qs rows q, q', ..., q^(k+2)."""
        qs = np.asarray(qs, float)
        k = qs.shape[0] - 3
        K = k + 2
        q = taylor_ad.motion_series(qs, K)  # orders 0..k+2
        qdot = taylor_ad.derivative(q)  # orders 0..k+1
        tau = np.zeros((k + 1, self.n))
        for r in range(self.n):
            J = taylor_ad.jacobian_series(self.Y, self.home, q[:K], "body", A=self.A, body=r)
            V = taylor_ad.mul(J, qdot[:, :, None])[:, :, 0]  # orders 0..k+1
            Vd = taylor_ad.derivative(V)  # orders 0..k
            V = V[: k + 1]
            f = taylor_ad.pose_series(self.Y, self.A[r], q[: k + 1], r + 1)[-1]
            Rt = np.transpose(f[:, :3, :3], (0, 2, 1))
            a = np.zeros((k + 1, 6))
            a[:, 3:] = -Rt @ self.gravity
            adV = np.stack([ad(x) for x in V])
            MV = (self.M[r] @ V.T).T
            gyro = taylor_ad.mul(np.transpose(adV, (0, 2, 1)), MV[:, :, None])[:, :, 0]
            F = (self.M[r] @ (Vd + a).T).T - gyro
            JT = np.transpose(J[: k + 1], (0, 2, 1))
            tau += taylor_ad.mul(JT, F[:, :, None])[:, :, 0]
        return taylor_ad.to_derivatives(tau)


def random_inertias(rng, n, mass=(0.5, 3.0), size=(0.05, 0.4), com=0.15):
    """n physically valid (mass, com, inertia about the com): a solid box of random sides,
    randomly rotated, its centre of mass at a random offset."""
    out = []
    for _ in range(n):
        m = rng.uniform(*mass)
        a, b, c = rng.uniform(*size, size=3)
        principal = m / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        R = ref.random_rotation(rng)
        out.append((m, rng.uniform(-com, com, size=3), R @ np.diag(principal) @ R.T))
    return out
