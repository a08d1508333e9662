"""Mechanism analysis: Lie closure, motion spaces, loop mobility, singularity escape.

Every mechanism is built from its geometry here (joint points and axes from link lengths,
circle intersections, DH transforms), and every expected answer comes from that geometry
(finite differences of explicitly solved motions, reach arguments, Cramer's rule), not
from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import screwjet as sj

Z = np.array([0.0, 0.0, 1.0])


def rev(w, p) -> np.ndarray:
    """Revolute screw (w, p x w) about the unit axis w through p."""
    w = np.asarray(w, float) / np.linalg.norm(w)
    return np.concatenate([w, np.cross(np.asarray(p, float), w)])


def helical(w, p, h) -> np.ndarray:
    w = np.asarray(w, float) / np.linalg.norm(w)
    return np.concatenate([w, np.cross(np.asarray(p, float), w) + h * w])


def prism(u) -> np.ndarray:
    u = np.asarray(u, float) / np.linalg.norm(u)
    return np.concatenate([np.zeros(3), u])


def same_line(x, y, tol=1e-6) -> bool:
    x, y = np.ravel(x), np.ravel(y)
    return abs(abs(x @ y) / (np.linalg.norm(x) * np.linalg.norm(y)) - 1.0) < tol


def same_span(E, F, tol=1e-6) -> bool:
    E, F = np.linalg.qr(np.atleast_2d(E))[0], np.linalg.qr(np.atleast_2d(F))[0]
    return E.shape[1] == F.shape[1] and np.allclose(E @ E.T, F @ F.T, atol=tol)


def adjoint(T) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    P = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    return np.block([[R, np.zeros((3, 3))], [P @ R, R]])


def rot(axis, angle) -> np.ndarray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


# ---------------------------------------------------------------------------
# planar loops from joint positions
# ---------------------------------------------------------------------------


def planar_loop(points) -> sj.Loop:
    """Loop ground - joint 0 - body 1 - joint 1 - ... - joint n-1 - ground, revolute about z."""
    return sj.Loop.from_spatial(np.column_stack([rev(Z, [x, y, 0.0]) for x, y in points]))


def relative_angles(points, ref) -> np.ndarray:
    """Joint angles of the planar loop at joint positions `points` relative to `ref`.

    Body r (1..n-1) carries joints r-1 and r; ground carries joints n-1 and 0. q_i is the
    rotation of body i+1 relative to body i (bodies 0 and n are ground), as in the product
    of exponentials exp(Y_0 q_0) ... exp(Y_{n-1} q_{n-1}).
    """
    points, ref = np.asarray(points, float), np.asarray(ref, float)
    n = len(points)

    def turn(i):  # rotation of body i from ref to points
        if i % n == 0:
            return 0.0
        v0, v = ref[i] - ref[i - 1], points[i] - points[i - 1]
        return math.atan2(v0[0] * v[1] - v0[1] * v[0], v0 @ v)

    return np.array([turn(i + 1) - turn(i) for i in range(n)])


def circle_intersections(c1, r1, c2, r2):
    c1, c2 = np.asarray(c1, float), np.asarray(c2, float)
    d = np.linalg.norm(c2 - c1)
    a = (r1**2 - r2**2 + d**2) / (2 * d)
    h = math.sqrt(max(r1**2 - a**2, 0.0))
    e = (c2 - c1) / d
    m = c1 + a * e
    perp = np.array([-e[1], e[0]])
    return m + h * perp, m - h * perp


def tangent(motion, ref, h=1e-6) -> np.ndarray:
    """Central finite difference of the joint angles along a one-parameter motion."""
    return (relative_angles(motion(h), ref) - relative_angles(motion(-h), ref)) / (2 * h)


# ---------------------------------------------------------------------------
# Lie closure
# ---------------------------------------------------------------------------


class TestLieClosure:
    def test_single_joints(self):
        r = sj.lie_closure(rev(Z, [1.0, 2.0, 5.0]))
        assert (r.kind, r.dim, r.pitch) == ("revolute", 1, 0.0)
        np.testing.assert_allclose(r.direction, Z, atol=1e-12)
        np.testing.assert_allclose(r.point, [1, 2, 0], atol=1e-12)  # foot of the perpendicular
        h = sj.lie_closure(helical([0, 1, 0], [3.0, 0, 0], 0.25))
        assert h.kind == "helical"
        assert h.pitch == pytest.approx(0.25)
        np.testing.assert_allclose(h.point, [3, 0, 0], atol=1e-12)
        p = sj.lie_closure(prism([0, 0, -2]))
        assert p.kind == "prismatic"
        np.testing.assert_allclose(p.direction, Z, atol=1e-12)
        zero = sj.lie_closure(np.zeros((6, 2)))
        assert (zero.kind, zero.dim, zero.basis.shape) == ("identity", 0, (6, 0))

    def test_planar_and_schoenflies(self):
        two = np.column_stack([rev(Z, [0, 0, 0]), rev(Z, [1.0, 0.5, 0])])
        r = sj.lie_closure(two)
        assert (r.kind, r.dim, r.rotation_rank, r.pitch) == ("planar", 3, 1, 0.0)
        np.testing.assert_allclose(r.normal, Z, atol=1e-12)
        # a revolute and a translation normal to it generate the planar group too
        assert sj.lie_closure(np.column_stack([rev(Z, [2, 0, 0]), prism([1, 1, 0])])).kind == (
            "planar"
        )
        scara = np.column_stack([rev(Z, [0, 0, 0]), rev(Z, [0.4, 0, 0]), prism(Z)])
        s = sj.lie_closure(scara)
        assert (s.kind, s.dim) == ("schoenflies", 4)
        np.testing.assert_allclose(s.direction, Z, atol=1e-12)

    def test_cylindrical_and_translations(self):
        c = sj.lie_closure(np.column_stack([rev([1, 0, 0], [0, 2.0, 1.0]), prism([-1, 0, 0])]))
        assert (c.kind, c.dim) == ("cylindrical", 2)
        np.testing.assert_allclose(c.direction, [1, 0, 0], atol=1e-12)
        np.testing.assert_allclose(c.point, [0, 2, 1], atol=1e-12)
        pt = sj.lie_closure(np.column_stack([prism([1, 0, 0]), prism([1, 1, 0])]))
        assert (pt.kind, pt.dim) == ("planar_translation", 2)
        np.testing.assert_allclose(pt.normal, Z, atol=1e-12)
        t3 = sj.lie_closure(np.column_stack([prism([1, 0, 0]), prism([1, 1, 0]), prism([1, 1, 1])]))
        assert (t3.kind, t3.dim) == ("translation", 3)

    def test_pseudo_planar(self):
        screws = np.column_stack([helical(Z, [0.3, 0, 0], 0.1), prism([1, 0, 0])])
        r = sj.lie_closure(screws)  # [H, t_x] = z x t_x = t_y: two translations in the plane
        assert (r.kind, r.dim) == ("pseudo_planar", 3)
        assert r.pitch == pytest.approx(0.1)
        np.testing.assert_allclose(r.normal, Z, atol=1e-12)

    def test_spherical(self):
        c = np.array([1.0, -2.0, 0.5])
        screws = np.column_stack([rev([1, 0, 0], c), rev([0, 1, 1], c)])  # two axes meet in c
        r = sj.lie_closure(screws)
        assert (r.kind, r.dim) == ("spherical", 3)
        np.testing.assert_allclose(r.centre, c, atol=1e-10)

    def test_skew_revolutes_generate_se3(self):
        screws = np.column_stack([rev(Z, [0, 0, 0]), rev([1, 0, 0.3], [0, 1.0, 0])])
        r = sj.lie_closure(screws)
        assert (r.kind, r.dim) == ("se3", 6)
        np.testing.assert_allclose(r.basis.T @ r.basis, np.eye(6), atol=1e-12)

    def test_invariant_under_rigid_motion(self):
        T = np.eye(4)
        T[:3, :3] = rot([1, 2, 3], 0.7)
        T[:3, 3] = [0.4, -1.0, 2.0]
        Ad = adjoint(T)
        c = np.array([0.2, 0.1, -0.3])
        for screws, key in (
            (np.column_stack([rev([0, 0, 1], c), rev([1, 0, 1], c), rev([0, 1, 0], c)]), "centre"),
            (np.column_stack([rev(Z, [1, 1, 0]), prism(Z)]), "point"),
        ):
            a, b = sj.lie_closure(screws), sj.lie_closure(Ad @ screws)
            assert a.kind == b.kind
            pa = getattr(a, key)
            moved = T[:3, :3] @ pa + T[:3, 3]
            if key == "centre":
                np.testing.assert_allclose(b.centre, moved, atol=1e-10)
            else:  # b.point is some point of the moved axis
                axis = T[:3, :3] @ a.direction
                assert np.linalg.norm(np.cross(b.point - moved, axis)) < 1e-10

    def test_noisy_input(self, rng):
        planar = np.column_stack([rev(Z, [0, 0, 0]), rev(Z, [1.0, 0.5, 0]), rev(Z, [0, 1, 0])])
        noisy = planar + 1e-13 * rng.standard_normal(planar.shape)
        assert sj.lie_closure(noisy).kind == "planar"
        noisy = planar + 1e-6 * rng.standard_normal(planar.shape)
        assert sj.lie_closure(noisy, tol=1e-4).kind == "planar"
        # with a tolerance below the noise the noise itself spans new directions
        assert sj.lie_closure(noisy, tol=1e-12).dim > 3

    @pytest.mark.parametrize(
        ("bad", "msg"),
        [
            (np.zeros((6, 0)), r"expected at least one screw, got an empty set of shape \(6, 0\)"),
            (np.zeros((5, 2)), r"screws: expected shape \(6, n\), got \(5, 2\)"),
            (np.zeros((6, 2, 1)), r"got \(6, 2, 1\)"),
            (np.full((6, 1), np.nan), "contains NaN or inf"),
            ("abc", "got str"),
        ],
    )
    def test_bad_input(self, bad, msg):
        with pytest.raises(ValueError, match=msg):
            sj.lie_closure(bad)

    @pytest.mark.parametrize("tol", [0.0, -1e-3, 1.5, np.nan, "x"])
    def test_bad_tol(self, tol):
        with pytest.raises(ValueError, match="tol: expected a real number in"):
            sj.lie_closure(rev(Z, [0, 0, 0]), tol=tol)


class TestMotionSpace:
    def test_two_skew_revolutes(self):
        Y = np.column_stack([rev(Z, [0, 0, 0]), rev([1, 0, 0.3], [0, 1.0, 0])])
        chain = sj.Chain.from_spatial(Y, np.eye(4))
        q = np.array([0.3, -0.7])
        dims = [sj.motion_space(chain, q, k).dim for k in range(5)]
        # S_0, S_1; + [S_0, S_1]; + [S_0, [S_0, S_1]]; ad(S_0)^3 = -ad(S_0): nothing new
        assert dims == [2, 3, 4, 4, 4]
        assert sj.lie_closure(sj.jacobian(chain, q)).dim == 6
        ms = sj.motion_space(chain, q, 3)
        np.testing.assert_allclose(ms.basis.T @ ms.basis, np.eye(4), atol=1e-12)
        # the span holds the screws at nearby configurations (its meaning)
        for dq in ([0.2, 0.1], [-0.4, 0.3]):
            S = sj.jacobian(chain, q + np.array(dq))
            assert np.linalg.norm(S - ms.basis @ (ms.basis.T @ S)) < 1e-12

    def test_planar_chain_stays_planar(self):
        Y = np.column_stack([rev(Z, [0, 0, 0]), rev(Z, [1, 0, 0]), rev(Z, [2, 0.5, 0])])
        chain = sj.Chain.from_spatial(Y, np.eye(4))
        assert sj.motion_space(chain, [0.1, 0.2, 0.3], 4).dim == 3

    def test_bad_input(self):
        chain = sj.Chain.from_spatial(rev(Z, [0, 0, 0]).reshape(6, 1), np.eye(4))
        with pytest.raises(
            ValueError, match=r"order: expected an int in 0..8 \(screwjet.MAX_ORDER\), got 9"
        ):
            sj.motion_space(chain, [0.0], sj.MAX_ORDER + 1)
        with pytest.raises(ValueError, match=r"q: expected shape \(1,\)"):
            sj.motion_space(chain, [0.0, 1.0], 1)
        with pytest.raises(ValueError, match=r"expected a screwjet\.Chain"):
            sj.motion_space("chain", [0.0], 1)


# ---------------------------------------------------------------------------
# closed loops
# ---------------------------------------------------------------------------


class TestPlanarLoops:
    def test_generic_four_bar(self):
        A, D = np.array([0.0, 0.0]), np.array([2.5, 0.0])
        crank, coupler, rocker = 1.0, 2.0, 1.6

        def pose(phi):
            B = A + crank * np.array([math.cos(phi), math.sin(phi)])
            C = circle_intersections(B, coupler, D, rocker)[0]
            return np.array([A, B, C, D])

        phi0 = 1.1
        ref = pose(phi0)
        m = sj.local_mobility(planar_loop(ref), np.zeros(4), order=4)
        assert (m.kind, m.first_order_dof, m.dof, len(m.branches)) == ("regular", 1, 1, 1)
        assert same_line(m.branches[0], tangent(lambda t: pose(phi0 + t), ref), 1e-8)
        assert all(c.satisfied for c in m.conditions)
        assert {c.order for c in m.conditions} == {2, 3, 4}

    def test_five_bar_has_two_dof(self):
        A, E = np.array([0.0, 0.0]), np.array([3.0, 0.0])

        def pose(p1, p2):
            B = A + 1.0 * np.array([math.cos(p1), math.sin(p1)])
            D = E + 1.2 * np.array([math.cos(p2), math.sin(p2)])
            C = circle_intersections(B, 1.8, D, 1.7)[0]
            return np.array([A, B, C, D, E])

        ref = pose(1.2, 1.9)
        m = sj.local_mobility(planar_loop(ref), np.zeros(5), order=3)
        assert (m.kind, m.first_order_dof, m.dof, len(m.branches)) == ("regular", 2, 2, 1)
        t1 = tangent(lambda t: pose(1.2 + t, 1.9), ref)
        t2 = tangent(lambda t: pose(1.2, 1.9 + t), ref)
        assert same_span(m.branches[0], np.column_stack([t1, t2]), 1e-7)

    def test_parallelogram_at_flat_configuration_bifurcates(self):
        # AB = CD = 1, BC = AD = 2, folded flat: A = 0, B = 1, C = 3, D = 2 on the x-axis
        A, D = np.array([0.0, 0.0]), np.array([2.0, 0.0])
        ref = np.array([A, [1.0, 0.0], [3.0, 0.0], D])

        def parallelogram(theta):
            B = np.array([math.cos(theta), math.sin(theta)])
            return np.array([A, B, B + np.array([2.0, 0.0]), D])

        def other(theta):  # the second circle intersection: the crossed (anti-) parallelogram
            B = np.array([math.cos(theta), math.sin(theta)])
            C1, C2 = circle_intersections(B, 2.0, D, 1.0)
            C = C1 if np.linalg.norm(C1 - B - [2.0, 0.0]) > np.linalg.norm(C2 - B - [2, 0]) else C2
            return np.array([A, B, C, D])

        for t in (0.3, -0.2):  # both motions are closed four-bars with the same link lengths
            for P in (parallelogram(t), other(t)):
                lengths = np.linalg.norm(P - np.roll(P, 1, axis=0), axis=1)
                np.testing.assert_allclose(lengths, [2, 1, 2, 1])
        t_par, t_anti = tangent(parallelogram, ref), tangent(other, ref)
        assert same_line(t_par, [1, -1, 1, -1], 1e-8)
        assert not same_line(t_par, t_anti, 1e-3)

        m = sj.local_mobility(planar_loop(ref), np.zeros(4), order=4)
        assert (m.kind, m.first_order_dof, m.dof, len(m.branches)) == ("bifurcation", 2, 1, 2)
        found = [b.ravel() for b in m.branches]
        assert any(same_line(b, t_par, 1e-6) for b in found)
        assert any(same_line(b, t_anti, 1e-5) for b in found)
        order2 = [c for c in m.conditions if c.order == 2]
        assert len(order2) == 1
        assert not order2[0].satisfied  # the forms do not vanish on ker J
        assert order2[0].forms.shape == (m.cokernel.shape[1], 2, 2)
        assert all(c.satisfied for c in m.conditions if c.order >= 3)

    def test_order2_forms_match_the_twist_recursion(self, rng):
        ref = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [2.0, 0.0]])
        loop = planar_loop(ref)
        m = sj.local_mobility(loop, np.zeros(4), order=2)
        forms = next(c for c in m.conditions if c.order == 2).forms
        for _ in range(3):
            a = rng.standard_normal(2)
            V1 = sj.twist_derivatives(
                loop.chain, np.vstack([np.zeros(4), m.kernel @ a, np.zeros(4)])
            )
            np.testing.assert_allclose(m.cokernel.T @ V1[1], forms @ a @ a, atol=1e-12)

    def test_flat_triangle_is_shaky(self):
        # sides 1, 1, 2: the triangle inequality is tight, so it is rigid; the middle joint
        # can move normal to the line at first order
        m = sj.local_mobility(planar_loop([(0, 0), (1, 0), (2, 0)]), np.zeros(3))
        assert (m.kind, m.first_order_dof, m.dof, m.branches) == ("shaky", 1, 0, ())

    def test_proper_triangle_is_a_rigid_structure(self):
        m = sj.local_mobility(planar_loop([(0, 0), (1, 0), (0.3, 0.8)]), np.zeros(3))
        assert (m.kind, m.first_order_dof, m.dof, m.branches) == ("regular", 0, 0, ())

    def test_stretched_pentagon_is_shaky(self):
        # ground 4 = 1 + 1 + 1 + 1: fully stretched, rigid; ker J has dimension 3
        m = sj.local_mobility(planar_loop([(x, 0) for x in range(5)]), np.zeros(5))
        assert (m.kind, m.first_order_dof, m.dof) == ("shaky", 3, 0)

    def test_folded_five_bar_cone(self):
        # collinear but not stretched: the order-2 cone in the 3-dim ker J is a quadric cone
        # signed edges w = (2, -1, 2, -1.5, -1.5) along x; with edge angles phi (phi_i =
        # q_0 + ... + q_i, the ground edge fixed) closure needs sum w_i phi_i = 0 at first
        # order and sum w_i phi_i^2 = 0 at second: diag(w) on w^T phi = 0 modulo rotations
        # has signature (1, 2), an irreducible quadric cone of dimension 2, not branches
        m = sj.local_mobility(planar_loop([(x, 0) for x in (0, 2, 1, 3, 1.5)]), np.zeros(5))
        assert (m.first_order_dof, m.dof, m.kind, m.branches) == (3, 2, "cone", ())
        assert any("curved cone of dimension 2" in note for note in m.notes)
        assert m.rulings.shape[0] == 5 and m.rulings.shape[1] >= 3
        w = np.array([2, -1, 2, -1.5])
        phi = np.cumsum(m.rulings, axis=0)[:4]
        np.testing.assert_allclose(w @ phi, 0, atol=1e-9)
        np.testing.assert_allclose(w @ phi**2, 0, atol=1e-7)

    def test_long_flat_polygon_is_solved_exactly(self):
        # a flat 14-gon: ker J of dimension 12, one in-plane form with the signature of the
        # signed edges (6, 6): a cone of dimension 11, found from the eigenvalues at once
        pts = [(x, 0) for x in range(7)] + [(6.5 - x, 0) for x in range(7)]
        m = sj.local_mobility(planar_loop(pts), np.zeros(14))
        assert (m.first_order_dof, m.dof, m.kind) == (12, 11, "cone")

    def test_large_searches_are_refused(self):
        # revolutes alternately about z and about y through points of the x axis: image J =
        # span{w_y, w_z, v_y, v_z}, ker J of dimension 13 - 4 = 9, and two independent
        # order-2 forms (v_x from pairs of parallel axes, w_x = z x y from the interleaved
        # z-y pairs): the sphere search is refused
        Y = np.column_stack(
            [rev(Z if k % 2 == 0 else [0, 1, 0], [0.7 * k, 0, 0]) for k in range(13)]
        )
        with pytest.raises(ValueError, match=r"expected dim ker J <= 8, got 9"):
            sj.local_mobility(sj.Loop.from_spatial(Y), np.zeros(13))

    def test_direct_loop_construction_is_validated(self):
        good = sj.Loop.from_spatial(np.column_stack([rev(Z, [x, 0, 0]) for x in (0, 1, 2)]))
        other = sj.Chain.from_spatial(
            np.column_stack([rev(Z, [x, 0, 0]) for x in (0, 1, 3)]), np.eye(4)
        )
        with pytest.raises(ValueError, match="chain: expected the chain of the loop's screws"):
            sj.Loop(other, good.screws)
        with pytest.raises(ValueError, match=r"chain: expected 3 joints \(one per screw\), got 2"):
            sj.Loop(sj.Chain.from_spatial(good.screws[:, :2], np.eye(4)), good.screws)
        with pytest.raises(ValueError, match="chain: expected a screwjet Chain"):
            sj.Loop("chain", good.screws)
        with pytest.raises(ValueError, match="NaN or inf"):
            sj.Loop(good.chain, np.full((6, 3), np.nan))
        assert sj.Loop(good.chain, good.screws).n == 3

    def test_overflow_and_memory_limit(self):
        # two prismatic joints along x and one along -x: closed at q = (a, a, 2a) for any a,
        # but the translation 2a overflows for a = 1.5e308 (inf - inf = NaN must fail)
        Y = np.column_stack([[0, 0, 0, 1, 0, 0], [0, 0, 0, 1, 0, 0], [0, 0, 0, -1, 0, 0]])
        loop = sj.Loop.from_spatial(Y)
        with pytest.raises(ValueError, match="does not close the loop"):
            sj.local_mobility(loop, [1.5e308, 1.5e308, 1.7e308])
        old = sj.get_memory_limit()
        try:
            sj.set_memory_limit(64)
            with pytest.raises(ValueError, match="memory limit"):
                sj.local_mobility(loop, np.zeros(3))
        finally:
            sj.set_memory_limit(old)


def test_quadric_cone_union_of_planes():
    A = np.zeros((1, 3, 3))
    A[0, 0, 1] = A[0, 1, 0] = 0.5  # a1 a2 = 0: the planes a1 = 0 and a2 = 0
    spaces, cone_dim, _ = sj._core._quadric_cone(A, 1e-8)
    assert cone_dim == 0
    assert len(spaces) == 2
    expected = [np.eye(3)[:, [1, 2]], np.eye(3)[:, [0, 2]]]
    assert all(any(same_span(E, F) for F in spaces) for E in expected)


def dh(theta, a, alpha) -> np.ndarray:
    """Standard DH: Rz(theta) Tx(a) Rx(alpha) (d = 0)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, 0],
            [0, 0, 0, 1],
        ]
    )


def dh_loop_screws(thetas, links) -> tuple[np.ndarray, np.ndarray]:
    """Joint screws of a DH chain (joint i about z of frame i-1) and the last frame."""
    F = np.eye(4)
    cols = []
    for theta, (a, alpha) in zip(thetas, links):
        cols.append(rev(F[:3, 2], F[:3, 3]))
        F = F @ dh(theta, a, alpha)
    return np.column_stack(cols), F


class TestSpatialLoops:
    ALPHA, BETA, A = 0.5, 1.1, 1.0

    def bennett_angles(self, theta1):
        """Closed form: tan(t1/2) tan(t2/2) = sin((b+a)/2) / sin((b-a)/2), t3 = -t1, t4 = -t2."""
        k = math.sin((self.BETA + self.ALPHA) / 2) / math.sin((self.BETA - self.ALPHA) / 2)
        theta2 = 2 * math.atan(k / math.tan(theta1 / 2))
        return np.array([theta1, theta2, -theta1, -theta2])

    def links(self):
        b = self.A * math.sin(self.BETA) / math.sin(self.ALPHA)  # a / sin(alpha) = b / sin(beta)
        return [(self.A, self.ALPHA), (b, self.BETA), (self.A, self.ALPHA), (b, self.BETA)]

    def test_bennett_linkage(self):
        theta = self.bennett_angles(0.9)
        Y, F = dh_loop_screws(theta, self.links())
        np.testing.assert_allclose(F, np.eye(4), atol=1e-12)  # the DH chain closes
        # Chebychev-Grubler-Kutzbach: 6 (4 - 1) - 5 * 4 = -2, overconstrained; yet DOF 1
        loop = sj.Loop.from_spatial(Y, home=F)
        m = sj.local_mobility(loop, np.zeros(4), order=5)
        assert (m.kind, m.first_order_dof, m.dof) == ("regular", 1, 1)
        h = 1e-6
        expected = (self.bennett_angles(0.9 + h) - self.bennett_angles(0.9 - h)) / (2 * h)
        assert same_line(m.branches[0], expected, 1e-8)
        assert all(c.satisfied for c in m.conditions)
        # the nearby closed configurations close the PoE loop too (the loop's meaning)
        dq = self.bennett_angles(0.95) - theta
        np.testing.assert_allclose(sj.fk(loop.chain, dq), np.eye(4), atol=1e-12)

    def test_generic_spatial_four_bar_is_rigid(self, rng):
        Y = np.column_stack([rev(rng.standard_normal(3), rng.standard_normal(3)) for _ in range(4)])
        m = sj.local_mobility(sj.Loop.from_spatial(Y), np.zeros(4))
        assert (m.kind, m.first_order_dof, m.dof) == ("regular", 0, 0)

    def test_spherical_four_bar(self, rng):
        c = np.array([0.3, -0.2, 0.5])
        w = [rot([1, 0, 0], 0.0) @ Z]
        for angle, axis in ((0.7, [1, 0, 0]), (0.9, [0, 1, 0]), (0.6, [1, 1, 0])):
            w.append(rot(axis, angle) @ w[-1])
        W = np.column_stack(w)
        Y = np.column_stack([rev(wi, c) for wi in w])
        m = sj.local_mobility(sj.Loop.from_spatial(Y), np.zeros(4), order=4)
        assert (m.kind, m.first_order_dof, m.dof) == ("regular", 1, 1)
        # sum q'_i w_i = 0 (angular velocity closes; the linear parts follow since all axes
        # pass through c): the dependency of four vectors in R^3 by Cramer's rule
        det = np.linalg.det
        expected = [
            det(W[:, [1, 2, 3]]),
            -det(W[:, [0, 2, 3]]),
            det(W[:, [0, 1, 3]]),
            -det(W[:, [0, 1, 2]]),
        ]
        assert same_line(m.branches[0], expected, 1e-10)
        assert sj.lie_closure(Y).kind == "spherical"


class TestLoopErrors:
    def test_from_spatial(self):
        with pytest.raises(ValueError, match=r"empty set of shape \(6, 0\)"):
            sj.Loop.from_spatial(np.zeros((6, 0)))
        with pytest.raises(ValueError, match=r"got \(3, 4\)"):
            sj.Loop.from_spatial(np.zeros((3, 4)))
        Y = np.column_stack([rev(Z, [0, 0, 0]), rev(Z, [1, 0, 0])])
        bad = np.eye(4)
        bad[0, 3] = 0.5
        with pytest.raises(ValueError, match="the screws do not close the loop"):
            sj.Loop.from_spatial(Y, home=bad)
        with pytest.raises(ValueError, match=r"home: expected shape \(4, 4\), got \(3, 3\)"):
            sj.Loop.from_spatial(Y, home=np.eye(3))
        Y[0, 0] = np.nan
        with pytest.raises(ValueError, match="contains NaN or inf"):
            sj.Loop.from_spatial(Y)

    def test_local_mobility(self):
        loop = planar_loop([(0, 0), (1, 0), (3, 0), (2, 0)])
        with pytest.raises(ValueError, match=r"q does not close the loop: expected fk\(q\) = I"):
            sj.local_mobility(loop, [0.1, 0, 0, 0])
        with pytest.raises(ValueError, match=r"q: expected shape \(4,\)"):
            sj.local_mobility(loop, np.zeros(3))
        with pytest.raises(ValueError, match="q: contains NaN or inf"):
            sj.local_mobility(loop, [np.nan, 0, 0, 0])
        with pytest.raises(ValueError, match=r"order: expected an int in 1..9, got 0"):
            sj.local_mobility(loop, np.zeros(4), order=0)
        with pytest.raises(ValueError, match="loop: expected a screwjet Loop"):
            sj.local_mobility(loop.chain, np.zeros(4))
        # a closed configuration other than q = 0 is accepted: the parallelogram at 2 pi
        m = sj.local_mobility(loop, [2 * np.pi, 0, 0, 0], order=2)
        assert m.kind == "bifurcation"


# ---------------------------------------------------------------------------
# singularity escape
# ---------------------------------------------------------------------------


def planar_3r() -> sj.Chain:
    """Links of length 1 along x at q = 0 (stretched), tip at (3, 0, 0)."""
    Y = np.column_stack([rev(Z, [x, 0, 0]) for x in (0.0, 1.0, 2.0)])
    home = np.eye(4)
    home[0, 3] = 3.0
    return sj.Chain.from_spatial(Y, home)


def arm_6r() -> sj.Chain:
    """Shoulder z, two pitch joints y, and a wrist x-y-x centred at c: at q = 0 axes 4 and 6
    coincide (wrist singularity)."""
    h, l1, l2 = 0.4, 0.5, 0.45
    c = np.array([l2, 0.0, h + l1])
    Y = np.column_stack(
        [
            rev(Z, [0, 0, 0]),
            rev([0, 1, 0], [0, 0, h]),
            rev([0, 1, 0], [0, 0, h + l1]),
            rev([1, 0, 0], c),
            rev([0, 1, 0], c),
            rev([1, 0, 0], c),
        ]
    )
    home = np.eye(4)
    home[:3, 3] = c + np.array([0.1, 0, 0])
    return sj.Chain.from_spatial(Y, home)


def planar_2r():
    """Links 2 and 1 along x, revolute about z; tip at (3, 0, 0) at q = 0."""
    home = np.eye(4)
    home[0, 3] = 3.0
    return sj.Chain.from_spatial(np.column_stack([rev(Z, [0, 0, 0]), rev(Z, [2, 0, 0])]), home)


class TestSingularityEscape:
    def test_stretched_planar_arm_moves_inward_only(self, rng):
        chain = planar_3r()
        r = sj.singularity_escape(chain, np.zeros(3), task="position")
        # every joint velocity moves the tip along y: rank 1, complement span{x, z}
        assert r.rank == 1
        assert r.directions.shape == (3, 2)
        assert r.sides == ("one-sided", "undetermined")
        np.testing.assert_allclose(r.directions[:, 0], [-1, 0, 0], atol=1e-12)  # inward
        np.testing.assert_allclose(abs(r.directions[2, 1]), 1.0)
        # p_x = cos q1 + cos(q1 + q2) + cos(q1 + q2 + q3): -d^2 p_x = x1^2 + (x1+x2)^2 + ...
        L = np.tril(np.ones((3, 3)))
        np.testing.assert_allclose(r.forms[0], L.T @ L, atol=1e-12)
        # geometry: the reach is 3, so the tip never gets further out
        for dq in 0.05 * rng.standard_normal((20, 3)):
            assert sj.fk(chain, dq)[0, 3] <= 3.0
        assert any("third order" in note for note in r.notes)

    def test_position_form_matches_point_derivatives(self, rng):
        chain = arm_6r()
        q = np.array([0.2, 0.3, -0.9, 0.4, 0.0, -0.1])
        point = np.array([0.05, -0.02, 0.1])
        r = sj.singularity_escape(chain, q, task="position", point=point)
        assert r.rank == 3
        assert r.directions.shape == (3, 0)
        chain3 = planar_3r()
        r3 = sj.singularity_escape(chain3, np.zeros(3), "position", point=[0.5, 0, 0])
        for _ in range(3):
            x = rng.standard_normal(3)
            acc = sj.point_derivatives(
                chain3, np.vstack([np.zeros(3), x, np.zeros(3)]), point=[0.5, 0, 0]
            )[2]
            np.testing.assert_allclose(r3.directions.T @ acc, r3.forms @ x @ x, atol=1e-12)

    def test_pose_task_on_the_stretched_arm(self, rng):
        chain = planar_3r()
        r = sj.singularity_escape(chain, np.zeros(3))
        # planar screws (z, (0, -x_i, 0)): image span{w_z, v_y}, rank 2
        assert r.rank == 2
        assert r.directions.shape == (6, 4)
        # in-plane missing direction v_x: on ker J = (1, -2, 1) the form is nonzero, so it is
        # one-sided (the boundary test, MATH.md §7.4); over all x its diagonal is zero
        # ([S_i, S_i] = 0), so the full form is indefinite; the out-of-plane directions
        # need third order (planar chain)
        assert r.sides == ("one-sided", "undetermined", "undetermined", "undetermined")
        assert r.full_sides[0] == "two-sided"
        assert same_line(r.directions[:, 0], [0, 0, 0, 1, 0, 0])
        assert same_line(r.kernel, [1, -2, 1])
        # the direction points to the reachable side: V' = F_2(k) along k in ker J
        k = np.array([1.0, -2.0, 1.0])
        V1 = sj.twist_derivatives(chain, np.vstack([np.zeros(3), k, np.zeros(3)]))[1]
        assert r.directions[:, 0] @ V1 > 0.5
        for _ in range(3):
            x = rng.standard_normal(3)
            V1 = sj.twist_derivatives(chain, np.vstack([np.zeros(3), x, np.zeros(3)]))[1]
            np.testing.assert_allclose(r.directions.T @ V1, r.forms @ x @ x, atol=1e-12)

    def test_regular_configuration(self):
        r = sj.singularity_escape(arm_6r(), [0.2, 0.3, -0.9, 0.4, 0.7, -0.1])
        assert (r.rank, r.directions.shape, r.sides) == (6, (6, 0), ())

    def test_wrist_singularity(self):
        chain = arm_6r()
        q = np.array([0.2, 0.3, -0.9, 0.4, 0.0, -0.1])
        r = sj.singularity_escape(chain, q)
        # joints 4 and 6 are the same line at q5 = 0: S_4 = S_6, rank 5, ker J = e4 - e6
        assert r.rank == 5
        assert r.directions.shape == (6, 1)
        assert same_line(r.kernel, [0, 0, 0, 1, 0, -1])
        np.testing.assert_allclose(r.directions.T @ sj.jacobian(chain, q), 0, atol=1e-12)
        # on ker J (4 and 6 turned against each other, S_4 = S_6) the form vanishes: third
        # order decides (a wrist singularity is no workspace boundary); over all x, turning
        # joint 5 with 4 or with 6 rotates about w_4 x w_5 one way or the other
        assert r.sides == ("undetermined",)
        assert r.full_sides == ("two-sided",)

    def test_folded_two_link_arm_is_on_the_inner_boundary(self, rng):
        # links 2 and 1 folded at q = (0, pi): the tip (1, 0, 0) is on the inner workspace
        # circle of radius 2 - 1 = 1; no nearby configuration gets inside it
        chain = planar_2r()
        q = np.array([0.0, np.pi])
        r = sj.singularity_escape(chain, q, task="position")
        assert r.rank == 1
        assert r.sides == ("one-sided", "undetermined")
        np.testing.assert_allclose(r.directions[:, 0], [1, 0, 0], atol=1e-9)  # outward
        radii = [
            np.linalg.norm(sj.fk(chain, q + dq)[:3, 3])
            for dq in 0.05 * rng.standard_normal((200, 2))
        ]
        assert min(radii) >= 1.0 - 1e-12
        assert max(radii) > 1.0 + 1e-4  # the outer side is reached

    def test_injective_jacobian_leaves_the_complement_unreachable(self):
        r = sj.singularity_escape(planar_2r(), [0.3, 0.7])
        assert (r.rank, r.kernel.shape) == (2, (2, 0))
        assert r.sides == ("unreachable",) * 4
        assert any("unreachable" in note for note in r.notes)

    def test_overflowing_intermediates_raise(self):
        chain = sj.Chain.from_spatial(
            np.column_stack([[0, 0, 0, 1, 0, 0], [0, 0, 0, 1, 0, 0], rev(Z, [0, 0, 0])]), np.eye(4)
        )
        q = [1.5e308, 1.5e308, 0.0]
        for _ in range(2):
            with pytest.raises(ValueError, match="overflowed"):
                sj.motion_space(chain, q, order=1)
            with pytest.raises(ValueError, match="overflowed"):
                sj.singularity_escape(chain, q)
            with pytest.raises(ValueError, match="overflowed"):
                sj.singularity_escape(chain, q, task="position")
        far = [1.7e308, -1.7e308, 1.7e308]
        with pytest.raises(ValueError, match="overflowed"):
            sj.singularity_escape(planar_3r(), [0.1, 0.2, 0.3], "position", point=far)

    def test_memory_limit_is_honoured(self):
        old = sj.get_memory_limit()
        try:
            sj.set_memory_limit(64)
            with pytest.raises(ValueError, match="memory limit"):
                sj.singularity_escape(planar_3r(), np.zeros(3))
            with pytest.raises(ValueError, match="limit"):
                sj.motion_space(planar_3r(), np.zeros(3), order=3)
        finally:
            sj.set_memory_limit(old)

    def test_bad_input(self):
        chain = planar_3r()
        with pytest.raises(ValueError, match=r"task: expected 'pose' or 'position', got 'speed'"):
            sj.singularity_escape(chain, np.zeros(3), task="speed")
        with pytest.raises(ValueError, match="point: applies to task='position' only"):
            sj.singularity_escape(chain, np.zeros(3), point=[0, 0, 0])
        with pytest.raises(ValueError, match=r"point: expected shape \(3,\), got \(2,\)"):
            sj.singularity_escape(chain, np.zeros(3), "position", point=[0, 0])
        with pytest.raises(ValueError, match=r"q: expected shape \(3,\)"):
            sj.singularity_escape(chain, np.zeros(2))
        with pytest.raises(ValueError, match="q: contains NaN or inf"):
            sj.singularity_escape(chain, [0, np.inf, 0])
