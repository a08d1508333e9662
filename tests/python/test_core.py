"""se(3)/SE(3) primitives against reference.py, scipy's expm and the Lie-algebra identities."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref
import scipy.linalg
import screwjet as sj

KINDS = ("revolute", "prismatic", "helical")
TIMES = (0.0, 1e-9, 0.37, -1.3, 2.9, 7.5, -12.0)


def bracket_by_matrices(X1, X2):
    """[X1, X2] as the vee of the matrix commutator (no cross-product formula)."""
    H1, H2 = ref.hat(X1), ref.hat(X2)
    return ref.vee(H1 @ H2 - H2 @ H1)


def random_screws(rng, count):
    return [rng.standard_normal(6) for _ in range(count)]


def joint_screw(rng, kind):
    Y, _, _, _ = ref.random_chain(rng, 1, [kind])
    return Y[:, 0].copy()


class TestMatrices:
    def test_skew(self, rng):
        for _ in range(20):
            w, x = rng.standard_normal(3), rng.standard_normal(3)
            K = sj.skew(w)
            assert K.shape == (3, 3)
            np.testing.assert_array_equal(K, ref.skew(w))
            np.testing.assert_allclose(K @ x, np.cross(w, x), rtol=0, atol=1e-14)
            np.testing.assert_array_equal(K, -K.T)

    def test_hat_and_vee(self, rng):
        for X in random_screws(rng, 20):
            M = sj.hat(X)
            assert M.shape == (4, 4)
            np.testing.assert_array_equal(M, ref.hat(X))
            np.testing.assert_array_equal(M[3], np.zeros(4))
            v = sj.vee(M)
            assert v.shape == (6,)
            np.testing.assert_array_equal(v, X)
            np.testing.assert_array_equal(v, ref.vee(M))

    def test_hat_accepts_lists_and_ints(self):
        np.testing.assert_array_equal(sj.hat([1, 2, 3, 4, 5, 6]), ref.hat([1, 2, 3, 4, 5, 6]))
        np.testing.assert_array_equal(sj.skew((0, 0, 1)), ref.skew([0, 0, 1]))

    def test_ad_matrix(self, rng):
        for X, Z in zip(random_screws(rng, 10), random_screws(rng, 10)):
            ad = sj.ad_matrix(X)
            assert ad.shape == (6, 6)
            expected = np.zeros((6, 6))
            expected[:3, :3] = expected[3:, 3:] = ref.skew(X[:3])
            expected[3:, :3] = ref.skew(X[3:])
            np.testing.assert_array_equal(ad, expected)
            np.testing.assert_allclose(ad @ Z, bracket_by_matrices(X, Z), rtol=0, atol=1e-14)

    def test_adjoint_matrix(self, rng):
        for _ in range(20):
            T = ref.random_pose(rng)
            X = rng.standard_normal(6)
            Ad = sj.adjoint_matrix(T)
            assert Ad.shape == (6, 6)
            np.testing.assert_allclose(Ad, ref.adjoint(T), rtol=0, atol=1e-15)
            # hat(Ad(C) X) = C hat(X) C^-1
            np.testing.assert_allclose(
                ref.hat(Ad @ X), T @ ref.hat(X) @ ref.inv(T), rtol=0, atol=1e-13
            )

    def test_adjoint_is_a_homomorphism(self, rng):
        for _ in range(10):
            T1, T2 = ref.random_pose(rng), ref.random_pose(rng)
            np.testing.assert_allclose(
                sj.adjoint_matrix(T1 @ T2),
                sj.adjoint_matrix(T1) @ sj.adjoint_matrix(T2),
                rtol=0,
                atol=1e-13,
            )
            np.testing.assert_allclose(
                sj.adjoint_matrix(sj.se3_inverse(T1)),
                np.linalg.inv(sj.adjoint_matrix(T1)),
                rtol=0,
                atol=1e-13,
            )
        np.testing.assert_array_equal(sj.adjoint_matrix(np.eye(4)), np.eye(6))

    def test_se3_inverse(self, rng):
        for _ in range(20):
            T = ref.random_pose(rng)
            Ti = sj.se3_inverse(T)
            np.testing.assert_allclose(Ti, ref.inv(T), rtol=0, atol=1e-15)
            np.testing.assert_allclose(Ti @ T, np.eye(4), rtol=0, atol=1e-14)
            np.testing.assert_allclose(T @ Ti, np.eye(4), rtol=0, atol=1e-14)
            np.testing.assert_array_equal(Ti[3], [0, 0, 0, 1])


class TestBracket:
    def test_formula_and_commutator(self, rng):
        for X1, X2 in zip(random_screws(rng, 20), random_screws(rng, 20)):
            B = sj.lie_bracket(X1, X2)
            assert B.shape == (6,)
            w1, v1, w2, v2 = X1[:3], X1[3:], X2[:3], X2[3:]
            formula = np.concatenate([np.cross(w1, w2), np.cross(w1, v2) + np.cross(v1, w2)])
            np.testing.assert_allclose(B, formula, rtol=0, atol=1e-14)
            np.testing.assert_allclose(B, bracket_by_matrices(X1, X2), rtol=0, atol=1e-14)
            np.testing.assert_allclose(B, sj.ad_matrix(X1) @ X2, rtol=0, atol=1e-14)

    def test_antisymmetry_and_bilinearity(self, rng):
        X, Y, Z = random_screws(rng, 3)
        a, b = 0.7, -1.9
        np.testing.assert_allclose(sj.lie_bracket(X, Y), -sj.lie_bracket(Y, X), atol=1e-15)
        np.testing.assert_array_equal(sj.lie_bracket(X, X), np.zeros(6))
        np.testing.assert_allclose(
            sj.lie_bracket(a * X + b * Y, Z),
            a * sj.lie_bracket(X, Z) + b * sj.lie_bracket(Y, Z),
            rtol=0,
            atol=1e-13,
        )

    def test_jacobi_identity(self, rng):
        br = sj.lie_bracket
        for _ in range(10):
            X, Y, Z = random_screws(rng, 3)
            total = br(X, br(Y, Z)) + br(Y, br(Z, X)) + br(Z, br(X, Y))
            np.testing.assert_allclose(total, np.zeros(6), rtol=0, atol=1e-13)

    def test_adjoint_preserves_brackets(self, rng):
        for _ in range(10):
            T = ref.random_pose(rng)
            X, Y = random_screws(rng, 2)
            Ad = sj.adjoint_matrix(T)
            np.testing.assert_allclose(
                Ad @ sj.lie_bracket(X, Y), sj.lie_bracket(Ad @ X, Ad @ Y), rtol=0, atol=1e-13
            )

    def test_ad_of_bracket_is_commutator_of_ads(self, rng):
        X, Y = random_screws(rng, 2)
        adX, adY = sj.ad_matrix(X), sj.ad_matrix(Y)
        np.testing.assert_allclose(
            sj.ad_matrix(sj.lie_bracket(X, Y)), adX @ adY - adY @ adX, rtol=0, atol=1e-13
        )

    def test_commuting_screws(self):
        # coaxial revolute, prismatic and helical screws commute; perpendicular ones do not
        u = np.array([0.0, 0.6, 0.8])
        p = np.array([0.3, -0.2, 0.5])
        R = np.concatenate([u, np.cross(p, u)])
        P = np.concatenate([np.zeros(3), u])
        H = np.concatenate([u, np.cross(p, u) + 0.2 * u])
        for X, Y in [(R, P), (R, H), (P, H), (P, np.array([0, 0, 0, 1.0, 0, 0]))]:
            np.testing.assert_allclose(sj.lie_bracket(X, Y), np.zeros(6), atol=1e-16)
        Rx = np.array([1.0, 0, 0, 0, 0, 0])
        assert np.abs(sj.lie_bracket(R, Rx)).max() > 0.1


class TestExp:
    @pytest.mark.parametrize("kind", KINDS)
    def test_vs_reference_and_expm(self, rng, kind):
        for _ in range(5):
            X = joint_screw(rng, kind)
            for t in TIMES:
                E = sj.exp_screw(X, t)
                assert E.shape == (4, 4)
                np.testing.assert_allclose(E, ref.exp_screw(X, t), rtol=0, atol=1e-13)
                np.testing.assert_allclose(E, scipy.linalg.expm(ref.hat(X) * t), rtol=0, atol=1e-12)

    @pytest.mark.parametrize("kind", KINDS)
    def test_group_properties(self, rng, kind):
        X = joint_screw(rng, kind)
        np.testing.assert_allclose(sj.exp_screw(X, 0.0), np.eye(4), rtol=0, atol=0)
        t1, t2 = 0.8, -2.3
        np.testing.assert_allclose(
            sj.exp_screw(X, t1) @ sj.exp_screw(X, t2), sj.exp_screw(X, t1 + t2), atol=1e-13
        )
        np.testing.assert_allclose(
            sj.se3_inverse(sj.exp_screw(X, t1)), sj.exp_screw(X, -t1), rtol=0, atol=1e-14
        )
        # d/dt exp(hat(X) t) = hat(X) exp(hat(X) t)
        h = 1e-6
        fd = (sj.exp_screw(X, t1 + h) - sj.exp_screw(X, t1 - h)) / (2 * h)
        np.testing.assert_allclose(fd, ref.hat(X) @ sj.exp_screw(X, t1), rtol=0, atol=1e-8)
        # a rigid transformation
        R = sj.exp_screw(X, t2)[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), rtol=0, atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)

    def test_closed_forms(self):
        t = 1.1
        c, s = math.cos(t), math.sin(t)
        # helix about z through the origin with pitch h
        h = 0.25
        expected = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, h * t], [0, 0, 0, 1]])
        np.testing.assert_allclose(sj.exp_screw([0, 0, 1, 0, 0, h], t), expected, atol=1e-15)
        # revolute about z through (1, 0, 0): the origin goes to (1 - cos t, -sin t, 0)
        E = sj.exp_screw([0, 0, 1, 0, -1, 0], t)
        np.testing.assert_allclose(E[:3, 3], [1 - c, -s, 0], rtol=0, atol=1e-15)
        # prismatic: a pure translation
        u = np.array([0.0, 0.6, -0.8])
        E = sj.exp_screw(np.concatenate([np.zeros(3), u]), t)
        np.testing.assert_array_equal(E[:3, :3], np.eye(3))
        np.testing.assert_allclose(E[:3, 3], u * t, rtol=0, atol=1e-15)

    def test_nearly_unit_axis_is_normalised(self, rng):
        X = joint_screw(rng, "helical")
        scaled = X * (1 + 1e-8)
        np.testing.assert_allclose(
            sj.exp_screw(scaled, 0.9), ref.exp_screw(X, 0.9), rtol=0, atol=1e-13
        )


class TestFrames:
    def test_enum(self):
        assert [f.name for f in sj.Frame] == ["SPATIAL", "BODY", "HYBRID"]
        assert sj.MAX_ORDER == 8

    @pytest.mark.parametrize(
        ("name", "aliases"),
        [
            ("spatial", ["WORLD", "world", "Spatial", sj.Frame.SPATIAL]),
            ("body", ["LOCAL", "local", "BODY", sj.Frame.BODY]),
            ("hybrid", ["LOCAL_WORLD_ALIGNED", "local_world_aligned", sj.Frame.HYBRID]),
        ],
    )
    def test_aliases(self, mixed_case, name, aliases):
        c = mixed_case
        J = sj.jacobian(c.chain, c.q, name)
        D = sj.screw_derivatives(c.chain, c.q, 2, name)
        for alias in aliases:
            np.testing.assert_array_equal(sj.jacobian(c.chain, c.q, alias), J)
            Da = sj.screw_derivatives(c.chain, c.q, 2, alias)
            assert Da.frame == name
            np.testing.assert_array_equal(Da.values, D.values)
            assert sj.entry_count(c.n, 2, alias) == sj.entry_count(c.n, 2, name)
