"""Self-checks of the pure-numpy oracle in ``reference.py`` (no screwjet needed)."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
import pytest
import reference as ref
import scipy.linalg

EPS = np.finfo(float).eps
SQRT_EPS = math.sqrt(EPS)
H = EPS ** (1.0 / 3.0)  # optimal central-difference step (~6e-6)
KINDS = ("revolute", "prismatic", "helical")


def fd_tol(expected):
    """Absolute tolerance for a central difference, sqrt(eps)-scaled by magnitude."""
    return 20.0 * SQRT_EPS * max(1.0, float(np.max(np.abs(expected), initial=0.0)))


def chain_and_q(seed, n, kinds=None):
    rng = np.random.default_rng(seed)
    Y, home, A, kinds = ref.random_chain(rng, n, kinds)
    q = rng.uniform(-np.pi, np.pi, size=n)
    return Y, home, A, q


def targets(n):
    """body=None plus a couple of bodies r (first, middle, last)."""
    return [None, *sorted({0, n // 2, n - 1})]


def target_pose(Y, home, A, q, body):
    if body is None:
        return ref.fk_spatial(Y, home, q)
    return ref.body_poses(Y, A, q)[body]


# ---------------------------------------------------------------------------
# Basic helpers
# ---------------------------------------------------------------------------


def test_skew_hat_vee_adjoint_inv():
    rng = np.random.default_rng(1)
    for _ in range(10):
        w, x = rng.standard_normal(3), rng.standard_normal(3)
        np.testing.assert_allclose(ref.skew(w) @ x, np.cross(w, x), rtol=0, atol=1e-14)
        X = rng.standard_normal(6)
        M = ref.hat(X)
        assert M.shape == (4, 4)
        np.testing.assert_array_equal(M[3], np.zeros(4))
        np.testing.assert_allclose(ref.vee(M), X, rtol=0, atol=0)
        T = ref.random_pose(rng)
        np.testing.assert_allclose(ref.inv(T) @ T, np.eye(4), rtol=0, atol=1e-14)
        np.testing.assert_allclose(
            ref.hat(ref.adjoint(T) @ X), T @ M @ ref.inv(T), rtol=0, atol=1e-13
        )
        np.testing.assert_allclose(
            ref.adjoint(ref.inv(T)), np.linalg.inv(ref.adjoint(T)), rtol=0, atol=1e-13
        )


def test_random_chain_properties():
    rng = np.random.default_rng(2)
    Y, home, A, kinds = ref.random_chain(rng, 30)
    assert Y.shape == (6, 30)
    assert home.shape == (4, 4)
    assert A.shape == (30, 4, 4)
    assert set(kinds) == set(KINDS)
    for j, kind in enumerate(kinds):
        w, v = Y[:3, j], Y[3:, j]
        if kind == "prismatic":
            np.testing.assert_array_equal(w, np.zeros(3))
            np.testing.assert_allclose(np.linalg.norm(v), 1.0, rtol=1e-14)
        else:
            np.testing.assert_allclose(np.linalg.norm(w), 1.0, rtol=1e-14)
            pitch = w @ v
            if kind == "revolute":
                assert abs(pitch) < 1e-14
            else:
                assert 0.05 - 1e-12 <= abs(pitch) <= 0.3 + 1e-12
    for T in [home, *A]:
        R = T[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), rtol=0, atol=1e-14)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, rtol=1e-14)
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
    given = ["helical", "prismatic", "revolute"]
    _, _, _, kinds2 = ref.random_chain(rng, 3, given)
    assert kinds2 == given
    with pytest.raises(ValueError):
        ref.random_chain(rng, 2, ["revolute"])


def test_finite_difference_helper():
    def f(q):
        return np.array([np.sin(q[0]) * q[1], q[1] ** 3])

    q = np.array([0.3, -0.7])
    np.testing.assert_allclose(
        ref.finite_difference(f, q, 0, H), [np.cos(0.3) * -0.7, 0.0], rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(
        ref.finite_difference(f, q, 1, H), [np.sin(0.3), 3 * 0.49], rtol=0, atol=1e-9
    )


# ---------------------------------------------------------------------------
# exp, forward kinematics
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_exp_screw_matches_expm(kind):
    rng = np.random.default_rng(3)
    for _ in range(10):
        Y, _, _, _ = ref.random_chain(rng, 1, [kind])
        X = Y[:, 0]
        for t in (0.0, 1e-9, 0.37, -1.3, 2.9, 7.5, -12.0):
            np.testing.assert_allclose(
                ref.exp_screw(X, t), scipy.linalg.expm(ref.hat(X) * t), rtol=0, atol=1e-12
            )


def test_exp_screw_non_unit_axis_and_helix_closed_form():
    rng = np.random.default_rng(4)
    for scale in (0.2, 3.0):
        X = rng.standard_normal(6)
        X[:3] *= scale / np.linalg.norm(X[:3])
        np.testing.assert_allclose(
            ref.exp_screw(X, 0.8), scipy.linalg.expm(ref.hat(X) * 0.8), rtol=0, atol=1e-12
        )
    # helix about the z axis through the origin with pitch h: Rz(t), translation h t z
    h, t = 0.25, 1.1
    T = ref.exp_screw([0, 0, 1, 0, 0, h], t)
    c, s = math.cos(t), math.sin(t)
    expected = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, h * t], [0, 0, 0, 1]])
    np.testing.assert_allclose(T, expected, rtol=0, atol=1e-15)
    # revolute about z through (1, 0, 0): the origin goes to (1 - cos t, -sin t, 0)
    T = ref.exp_screw([0, 0, 1, 0, -1, 0], t)
    np.testing.assert_allclose(T[:3, 3], [1 - c, -s, 0], rtol=0, atol=1e-15)


def test_fk_and_body_poses():
    for n in range(1, 6):
        Y, home, A, q = chain_and_q(10 + n, n)
        f = ref.fk_spatial(Y, home, q)
        E = [scipy.linalg.expm(ref.hat(Y[:, j]) * q[j]) for j in range(n)]
        np.testing.assert_allclose(
            f, np.linalg.multi_dot([*E, home]) if n > 1 else E[0] @ home, rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(ref.body_poses(Y, A, np.zeros(n)), A, rtol=0, atol=1e-15)
        A2 = A.copy()
        A2[-1] = home
        np.testing.assert_allclose(ref.body_poses(Y, A2, q)[-1], f, rtol=0, atol=1e-13)
        C = ref.body_poses(Y, A, q)
        for r in range(n):
            qr = q.copy()
            qr[r + 1 :] = 0.0  # body r does not depend on later joints
            np.testing.assert_allclose(ref.fk_spatial(Y, A[r], qr), C[r], rtol=0, atol=1e-13)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_fk_derivative_vs_fd(n):
    Y, home, _, q = chain_and_q(20 + n, n)
    np.testing.assert_allclose(
        ref.fk_derivative(Y, home, q, ()), ref.fk_spatial(Y, home, q), rtol=0, atol=1e-14
    )
    for order in (1, 2, 3):
        for ms in itertools.combinations_with_replacement(range(n), order):
            got = ref.fk_derivative(Y, home, q, ms)
            # differentiate the lower order along the last index, and along the first
            for pos in (0, order - 1):
                lower = ms[:pos] + ms[pos + 1 :]
                fd = ref.finite_difference(
                    lambda x, lower=lower: ref.fk_derivative(Y, home, x, lower), q, ms[pos], H
                )
                np.testing.assert_allclose(got, fd, rtol=0, atol=fd_tol(got))
            # permutation invariance of the multiset argument
            np.testing.assert_allclose(
                ref.fk_derivative(Y, home, q, ms[::-1]), got, rtol=0, atol=1e-13
            )


def test_fk_derivative_math_section5():
    """d^v f = hat(S_b1) ... hat(S_bv) f for sorted b (MATH.md section 5)."""
    Y, home, _, q = chain_and_q(25, 4)
    f = ref.fk_spatial(Y, home, q)
    S = ref.joint_screws(Y, home, q, "spatial")
    for order in (1, 2, 3):
        for ms in itertools.combinations_with_replacement(range(4), order):
            expected = f
            for b in reversed(ms):
                expected = ref.hat(S[:, b]) @ expected
            got = ref.fk_derivative(Y, home, q, ms)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------
# Joint screws (order 0)
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_joint_screws_vs_fd_of_pose(n):
    Y, home, A, q = chain_and_q(30 + n, n)
    for body in targets(n):
        F = target_pose(Y, home, A, q, body)
        Fi = ref.inv(F)
        S = ref.joint_screws(Y, home, q, "spatial", A=A, body=body)
        J = ref.joint_screws(Y, home, q, "body", A=A, body=body)
        Hy = ref.joint_screws(Y, home, q, "hybrid", A=A, body=body)
        for i in range(n):
            dF = ref.finite_difference(lambda x, b=body: target_pose(Y, home, A, x, b), q, i, H)
            m = n - 1 if body is None else body
            if i > m:
                np.testing.assert_array_equal(S[:, i], 0.0)
                np.testing.assert_array_equal(J[:, i], 0.0)
                np.testing.assert_array_equal(Hy[:, i], 0.0)
                np.testing.assert_allclose(dF, 0.0, rtol=0, atol=1e-9)
                continue
            np.testing.assert_allclose(S[:, i], ref.vee(dF @ Fi), rtol=0, atol=fd_tol(S))
            np.testing.assert_allclose(J[:, i], ref.vee(Fi @ dF), rtol=0, atol=fd_tol(J))
            np.testing.assert_allclose(Hy[:3, i], S[:3, i], rtol=0, atol=1e-14)
            np.testing.assert_allclose(Hy[3:, i], dF[:3, 3], rtol=0, atol=fd_tol(Hy))
        # frame relations of MATH.md section 3
        np.testing.assert_allclose(J, ref.adjoint(Fi) @ S, rtol=0, atol=1e-12)
        R = F[:3, :3]
        RR = np.zeros((6, 6))
        RR[:3, :3] = RR[3:, 3:] = R
        np.testing.assert_allclose(Hy, RR @ J, rtol=0, atol=1e-12)


def test_joint_screws_input_errors():
    Y, home, _, q = chain_and_q(39, 3)
    with pytest.raises(ValueError):
        ref.joint_screws(Y, home, q, "world")
    with pytest.raises(ValueError):
        ref.joint_screws(Y, home, q, "body", body=1)
    with pytest.raises(ValueError):
        ref.screw_derivative_dense(Y, home, q, 1, "local")
    with pytest.raises(ValueError):
        ref.joint_screws(Y, home, q[:2], "spatial")


# ---------------------------------------------------------------------------
# Dense derivative tensors
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("frame", ref.FRAMES)
def test_dense_order0_is_joint_screws(frame):
    for n in (1, 3, 5):
        Y, home, A, q = chain_and_q(40 + n, n)
        for body in targets(n):
            D0 = ref.screw_derivative_dense(Y, home, q, 0, frame, A=A, body=body)
            S = ref.joint_screws(Y, home, q, frame, A=A, body=body)
            np.testing.assert_allclose(D0, S, rtol=0, atol=1e-13)


@pytest.mark.parametrize("frame", ref.FRAMES)
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_dense_orders_1_2_vs_fd(frame, n):
    Y, home, A, q = chain_and_q(50 + n, n)
    for body in targets(n):
        for order in (1, 2):
            D = ref.screw_derivative_dense(Y, home, q, order, frame, A=A, body=body)
            assert D.shape == (6, n) + (n,) * order

            def lower(x, order=order, body=body):
                return ref.screw_derivative_dense(Y, home, x, order - 1, frame, A=A, body=body)

            for j in range(n):
                fd = ref.finite_difference(lower, q, j, H)
                # the last trailing axis is the new derivative index
                np.testing.assert_allclose(D[..., j], fd, rtol=0, atol=fd_tol(D))


@pytest.mark.parametrize("frame", ref.FRAMES)
def test_dense_order3_vs_fd(frame):
    Y, home, A, q = chain_and_q(60, 4, ["revolute", "helical", "prismatic", "revolute"])
    for body in (None, 2):
        D = ref.screw_derivative_dense(Y, home, q, 3, frame, A=A, body=body)
        for j in range(4):
            fd = ref.finite_difference(
                lambda x, b=body: ref.screw_derivative_dense(Y, home, x, 2, frame, A=A, body=b),
                q,
                j,
                H,
            )
            np.testing.assert_allclose(D[..., j], fd, rtol=0, atol=fd_tol(D))


@pytest.mark.parametrize("frame", ref.FRAMES)
def test_single_multiset_matches_dense(frame):
    Y, home, A, q = chain_and_q(65, 4)
    for body in (None, 1):
        D = ref.screw_derivative_dense(Y, home, q, 3, frame, A=A, body=body)
        for ms in [(0, 1, 3), (3, 1, 0), (2, 2, 2), (0, 0, 3)]:
            got = ref.screw_derivative(Y, home, q, ms, frame, A=A, body=body)
            np.testing.assert_allclose(got, D[(slice(None), slice(None), *ms)], atol=1e-13)


@pytest.mark.parametrize("frame", ref.FRAMES)
def test_dense_symmetry(frame):
    Y, home, A, q = chain_and_q(70, 4)
    for order in (2, 3, 4):
        D = ref.screw_derivative_dense(Y, home, q, order, frame, A=A)
        for perm in itertools.permutations(range(order)):
            axes = (0, 1, *tuple(2 + p for p in perm))
            np.testing.assert_array_equal(np.transpose(D, axes), D)


def test_zero_patterns():
    for n in (3, 5):
        Y, home, A, q = chain_and_q(80 + n, n)
        for body in targets(n):
            m = n - 1 if body is None else body
            for order in (1, 2, 3):
                Ds = ref.screw_derivative_dense(Y, home, q, order, "spatial", A=A, body=body)
                Db = ref.screw_derivative_dense(Y, home, q, order, "body", A=A, body=body)
                Dh = ref.screw_derivative_dense(Y, home, q, order, "hybrid", A=A, body=body)
                for i in range(n):
                    for a in itertools.product(range(n), repeat=order):
                        idx = (slice(None), i, *a)
                        if i > m:
                            for D in (Ds, Db, Dh):
                                np.testing.assert_array_equal(D[idx], 0.0)
                            continue
                        if max(a) >= i:
                            np.testing.assert_allclose(Ds[idx], 0.0, rtol=0, atol=1e-13)
                        if min(a) <= i or max(a) > m:
                            np.testing.assert_allclose(Db[idx], 0.0, rtol=0, atol=1e-13)
                # spatial and body are not identically zero where allowed
                if m >= 1:
                    assert np.abs(Ds).max() > 1e-3
                if m >= 1 and body is None:
                    assert np.abs(Db).max() > 1e-3
                # hybrid: dense, but nothing beyond the target's last joint
                if m < n - 1:
                    np.testing.assert_array_equal(Dh[..., m + 1 :], 0.0)


def test_first_and_second_order_vs_math_section4():
    """Consistency of the oracle with the bracket formulas stated in MATH.md section 4."""

    def bracket(X1, X2):
        return np.concatenate(
            [np.cross(X1[:3], X2[:3]), np.cross(X1[:3], X2[3:]) + np.cross(X1[3:], X2[:3])]
        )

    n = 4
    Y, home, _, q = chain_and_q(90, n)
    S = ref.joint_screws(Y, home, q, "spatial")
    J = ref.joint_screws(Y, home, q, "body")
    Hy = ref.joint_screws(Y, home, q, "hybrid")
    Ds1 = ref.screw_derivative_dense(Y, home, q, 1, "spatial")
    Db1 = ref.screw_derivative_dense(Y, home, q, 1, "body")
    Dh1 = ref.screw_derivative_dense(Y, home, q, 1, "hybrid")
    Ds2 = ref.screw_derivative_dense(Y, home, q, 2, "spatial")
    Db2 = ref.screw_derivative_dense(Y, home, q, 2, "body")
    for i in range(n):
        for j in range(n):
            es = bracket(S[:, j], S[:, i]) if j < i else np.zeros(6)
            eb = bracket(J[:, i], J[:, j]) if j > i else np.zeros(6)
            wi, ui, wj, uj = Hy[:3, i], Hy[3:, i], Hy[:3, j], Hy[3:, j]
            if j < i:
                eh = np.concatenate([np.cross(wj, wi), np.cross(wj, ui)])
            else:
                eh = np.concatenate([np.zeros(3), np.cross(wi, uj)])
            np.testing.assert_allclose(Ds1[:, i, j], es, rtol=0, atol=1e-12)
            np.testing.assert_allclose(Db1[:, i, j], eb, rtol=0, atol=1e-12)
            np.testing.assert_allclose(Dh1[:, i, j], eh, rtol=0, atol=1e-12)
            for k in range(j, n):  # sorted multiset (j, k)
                es2 = bracket(S[:, j], bracket(S[:, k], S[:, i])) if k < i else np.zeros(6)
                eb2 = bracket(bracket(J[:, i], J[:, j]), J[:, k]) if j > i else np.zeros(6)
                np.testing.assert_allclose(Ds2[:, i, j, k], es2, rtol=0, atol=1e-12)
                np.testing.assert_allclose(Db2[:, i, j, k], eb2, rtol=0, atol=1e-12)


def test_high_order_small_chain():
    Y, home, A, q = chain_and_q(100, 3, ["helical", "revolute", "prismatic"])
    for frame in ref.FRAMES:
        D6 = ref.screw_derivative_dense(Y, home, q, 6, frame, A=A)
        assert D6.shape == (6, 3) + (3,) * 6
        for perm in [(1, 0, 2, 3, 4, 5), (5, 4, 3, 2, 1, 0), (2, 3, 4, 5, 0, 1)]:
            np.testing.assert_array_equal(np.transpose(D6, (0, 1, *tuple(2 + p for p in perm))), D6)
        for j in range(3):
            fd = ref.finite_difference(
                lambda x, fr=frame: ref.screw_derivative_dense(Y, home, x, 5, fr, A=A), q, j, H
            )
            np.testing.assert_allclose(D6[..., j], fd, rtol=0, atol=fd_tol(D6))


@pytest.mark.parametrize("frame", ref.FRAMES)
def test_speed_n7_order4(frame):
    Y, home, _, q = chain_and_q(110, 7)
    t0 = time.perf_counter()
    D = ref.screw_derivative_dense(Y, home, q, 4, frame)
    elapsed = time.perf_counter() - t0
    assert D.shape == (6, 7, 7, 7, 7, 7)
    assert elapsed < 2.0, f"{frame}: {elapsed:.3f} s"


# ---------------------------------------------------------------------------
# Textbook example: planar 2R arm with unit links
# ---------------------------------------------------------------------------


def planar_2r():
    Y = np.array(
        [
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],  # joint 1 about z through the origin
            [0.0, 0.0, 1.0, 0.0, -1.0, 0.0],  # joint 2 about z through (1, 0, 0): p x w
        ]
    ).T
    home = np.eye(4)
    home[0, 3] = 2.0  # tip at (2, 0, 0)
    return Y, home


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.4, -1.1), (2.0, 0.7)])
def test_planar_2r_closed_forms(q):
    Y, home = planar_2r()
    q = np.array(q)
    q1, q2 = q
    c1, s1 = math.cos(q1), math.sin(q1)
    c2, s2 = math.cos(q2), math.sin(q2)
    c12, s12 = math.cos(q1 + q2), math.sin(q1 + q2)
    px, py = c1 + c12, s1 + s12  # tip position
    tol = {"rtol": 0, "atol": 1e-14}

    f = ref.fk_spatial(Y, home, q)
    f_exp = np.array([[c12, -s12, 0, px], [s12, c12, 0, py], [0, 0, 1, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(f, f_exp, **tol)
    # df/dq2: rotation derivative and velocity of the tip about joint 2
    df2 = np.array([[-s12, -c12, 0, -s12], [c12, -s12, 0, c12], [0, 0, 0, 0], [0, 0, 0, 0]])
    np.testing.assert_allclose(ref.fk_derivative(Y, home, q, [1]), df2, **tol)
    df1 = df2.copy()
    df1[:2, 3] = [-py, px]
    np.testing.assert_allclose(ref.fk_derivative(Y, home, q, [0]), df1, **tol)

    # spatial: S1 = (0,0,1, 0,0,0); S2 = (0,0,1, sin q1, -cos q1, 0)
    S = ref.joint_screws(Y, home, q, "spatial")
    np.testing.assert_allclose(S[:, 0], [0, 0, 1, 0, 0, 0], **tol)
    np.testing.assert_allclose(S[:, 1], [0, 0, 1, s1, -c1, 0], **tol)
    Ds1 = ref.screw_derivative_dense(Y, home, q, 1, "spatial")
    np.testing.assert_allclose(Ds1[:, 1, 0], [0, 0, 0, c1, s1, 0], **tol)
    np.testing.assert_allclose(Ds1[:, 1, 1], 0.0, **tol)
    np.testing.assert_allclose(Ds1[:, 0], 0.0, **tol)
    Ds2 = ref.screw_derivative_dense(Y, home, q, 2, "spatial")
    np.testing.assert_allclose(Ds2[:, 1, 0, 0], [0, 0, 0, -s1, c1, 0], **tol)
    Ds3 = ref.screw_derivative_dense(Y, home, q, 3, "spatial")
    np.testing.assert_allclose(Ds3[:, 1, 0, 0, 0], [0, 0, 0, -c1, -s1, 0], **tol)

    # body (tip frame): J1 = (0,0,1, sin q2, 1 + cos q2, 0), J2 = (0,0,1, 0, 1, 0)
    J = ref.joint_screws(Y, home, q, "body")
    np.testing.assert_allclose(J[:, 0], [0, 0, 1, s2, 1 + c2, 0], **tol)
    np.testing.assert_allclose(J[:, 1], [0, 0, 1, 0, 1, 0], **tol)
    Db1 = ref.screw_derivative_dense(Y, home, q, 1, "body")
    np.testing.assert_allclose(Db1[:, 0, 1], [0, 0, 0, c2, -s2, 0], **tol)
    np.testing.assert_allclose(Db1[:, 0, 0], 0.0, **tol)
    np.testing.assert_allclose(Db1[:, 1], 0.0, **tol)
    Db2 = ref.screw_derivative_dense(Y, home, q, 2, "body")
    np.testing.assert_allclose(Db2[:, 0, 1, 1], [0, 0, 0, -s2, -c2, 0], **tol)

    # hybrid: linear parts are the tip velocities z x (tip - joint point)
    Hy = ref.joint_screws(Y, home, q, "hybrid")
    np.testing.assert_allclose(Hy[:, 0], [0, 0, 1, -py, px, 0], **tol)
    np.testing.assert_allclose(Hy[:, 1], [0, 0, 1, -s12, c12, 0], **tol)
    Dh1 = ref.screw_derivative_dense(Y, home, q, 1, "hybrid")
    np.testing.assert_allclose(Dh1[:, 0, 0], [0, 0, 0, -px, -py, 0], **tol)
    np.testing.assert_allclose(Dh1[:, 0, 1], [0, 0, 0, -c12, -s12, 0], **tol)
    np.testing.assert_allclose(Dh1[:, 1, 0], [0, 0, 0, -c12, -s12, 0], **tol)
    np.testing.assert_allclose(Dh1[:, 1, 1], [0, 0, 0, -c12, -s12, 0], **tol)
    Dh2 = ref.screw_derivative_dense(Y, home, q, 2, "hybrid")
    np.testing.assert_allclose(Dh2[:, 1, 0, 1], [0, 0, 0, s12, -c12, 0], **tol)

    # body r = 0 (link 1 frame at the origin, A_0 = I): only joint 1 acts
    A = np.stack([np.eye(4), home])
    J0 = ref.joint_screws(Y, home, q, "body", A=A, body=0)
    np.testing.assert_allclose(J0, [[0, 0], [0, 0], [1, 0], [0, 0], [0, 0], [0, 0]], **tol)


def test_rp_arm_closed_form():
    """Revolute about z at the origin, then a prismatic joint along x (radial slide)."""
    Y = np.array([[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]], dtype=float).T
    home = np.eye(4)
    q = np.array([0.6, 1.7])
    c, s = math.cos(q[0]), math.sin(q[0])
    tol = {"rtol": 0, "atol": 1e-14}
    S = ref.joint_screws(Y, home, q, "spatial")
    np.testing.assert_allclose(S[:, 1], [0, 0, 0, c, s, 0], **tol)
    Ds1 = ref.screw_derivative_dense(Y, home, q, 1, "spatial")
    np.testing.assert_allclose(Ds1[:, 1, 0], [0, 0, 0, -s, c, 0], **tol)
    # tip at (q2 cos q1, q2 sin q1, 0): hybrid columns are dp/dq
    Hy = ref.joint_screws(Y, home, q, "hybrid")
    np.testing.assert_allclose(Hy[3:, 0], [-q[1] * s, q[1] * c, 0], **tol)
    np.testing.assert_allclose(Hy[3:, 1], [c, s, 0], **tol)
    Dh1 = ref.screw_derivative_dense(Y, home, q, 1, "hybrid")
    np.testing.assert_allclose(Dh1[3:, 0, 1], [-s, c, 0], **tol)
    np.testing.assert_allclose(Dh1[3:, 0, 0], [-q[1] * c, -q[1] * s, 0], **tol)
    np.testing.assert_allclose(Dh1[3:, 1, 1], 0.0, **tol)
