"""Chain factories: spatial/body round trips, kinds inference, DH tables, the Panda, pickling."""

from __future__ import annotations

import copy
import math
import pickle
from typing import ClassVar

import numpy as np
import pytest
import reference as ref
import screwjet as sj

FRAMES = ("spatial", "body", "hybrid")
TIGHT = {"rtol": 0, "atol": 1e-13}


# ---------------------------------------------------------------------------
# Explicit homogeneous matrices (written here, independent of screwjet)
# ---------------------------------------------------------------------------


def rotx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rotz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def dh_matrix(theta, d, a, alpha, convention):
    if convention == "standard":
        return rotz(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rotx(alpha)
    return rotx(alpha) @ trans(a, 0, 0) @ rotz(theta) @ trans(0, 0, d)


def dh_poses(table, q, convention, prismatic):
    """Poses of DH frames 1..n: cumulative products of the row matrices."""
    out = []
    T = np.eye(4)
    for (theta, d, a, alpha), qr, slide in zip(table, q, prismatic):
        if slide:
            T = T @ dh_matrix(theta, d + qr, a, alpha, convention)
        else:
            T = T @ dh_matrix(theta + qr, d, a, alpha, convention)
        out.append(T)
    return np.stack(out)


def fd_spatial_jacobian(fk, q, h=1e-6):
    """Columns vee(dF/dq_i F^-1) by central differences of an fk function."""
    F = fk(q)
    Fi = ref.inv(F)
    return np.stack([ref.vee(ref.finite_difference(fk, q, i, h) @ Fi) for i in range(len(q))], 1)


def assert_same_kinematics(c1, c2, n, rng, atol=1e-13):
    """fk, body poses and the Jacobians of every frame and target agree at random q."""
    for _ in range(3):
        q = rng.uniform(-math.pi, math.pi, size=n)
        np.testing.assert_allclose(sj.fk(c1, q), sj.fk(c2, q), rtol=0, atol=atol)
        np.testing.assert_allclose(sj.body_poses(c1, q), sj.body_poses(c2, q), rtol=0, atol=atol)
        for frame in FRAMES:
            for body in (None, *sorted({0, n // 2, n - 1})):
                np.testing.assert_allclose(
                    sj.jacobian(c1, q, frame, body),
                    sj.jacobian(c2, q, frame, body),
                    rtol=0,
                    atol=atol,
                )


def random_body_description(rng, n):
    """Random body-fixed screws X_r (R, P, H), offsets B_r and a tip."""
    Y, _, _, kinds = ref.random_chain(rng, n)
    X = Y.copy()  # random screws; their frame is irrelevant
    B = np.stack([ref.random_pose(rng) for _ in range(n)])
    tip = ref.random_pose(rng)
    return X, B, tip, kinds


# ---------------------------------------------------------------------------
# from_spatial / from_body
# ---------------------------------------------------------------------------


class TestFromSpatial:
    def test_properties(self, case):
        c, n = case.chain, case.n
        assert c.dof == n
        assert c.kinds == list(case.kinds)
        # given inputs come back to rounding (the Panda is built from DH, not from Y, A)
        atol = 1e-13 if case.name == "panda" else 1e-15
        np.testing.assert_allclose(c.spatial_screws_at_zero, case.Y, rtol=0, atol=atol)
        np.testing.assert_allclose(c.home, case.home, rtol=0, atol=atol)
        np.testing.assert_allclose(c.reference_placements, case.A, rtol=0, atol=atol)
        B = [case.A[0]] + [ref.inv(case.A[r - 1]) @ case.A[r] for r in range(1, n)]
        np.testing.assert_allclose(c.relative_placements, np.stack(B), **TIGHT)
        X = np.stack([ref.adjoint(ref.inv(case.A[r])) @ case.Y[:, r] for r in range(n)], 1)
        np.testing.assert_allclose(c.body_screws, X, **TIGHT)
        np.testing.assert_allclose(c.tip, ref.inv(case.A[-1]) @ case.home, **TIGHT)
        pitches = np.einsum("ij,ij->j", case.Y[:3], case.Y[3:])
        np.testing.assert_allclose(c.pitches, pitches, rtol=0, atol=1e-15)
        assert c.pitches.shape == (n,)
        assert repr(c) == f"Chain(dof={n}, kinds='{''.join(k[0].upper() for k in case.kinds)}')"

    def test_shapes_of_properties(self, case):
        c, n = case.chain, case.n
        assert c.spatial_screws_at_zero.shape == (6, n)
        assert c.body_screws.shape == (6, n)
        assert c.relative_placements.shape == (n, 4, 4)
        assert c.reference_placements.shape == (n, 4, 4)
        assert c.tip.shape == (4, 4)
        assert c.home.shape == (4, 4)

    def test_properties_are_copies(self, mixed_case):
        c = mixed_case.chain
        before = sj.fk(c, mixed_case.q)
        for name in ("spatial_screws_at_zero", "body_screws", "relative_placements", "home"):
            arr = getattr(c, name)
            if arr.flags.writeable:
                arr[...] = 0.0
        np.testing.assert_array_equal(sj.fk(c, mixed_case.q), before)
        np.testing.assert_allclose(c.spatial_screws_at_zero, mixed_case.Y, atol=1e-15)

    def test_default_body_poses_are_home(self, rng):
        Y, home, _, _ = ref.random_chain(rng, 4)
        c = sj.Chain.from_spatial(Y, home)
        A = np.stack([home] * 4)
        np.testing.assert_allclose(c.reference_placements, A, rtol=0, atol=1e-15)
        q = rng.uniform(-3, 3, 4)
        np.testing.assert_allclose(sj.fk(c, q), ref.fk_spatial(Y, home, q), **TIGHT)
        np.testing.assert_allclose(sj.body_poses(c, q), ref.body_poses(Y, A, q), **TIGHT)
        for frame in FRAMES:
            for body in (None, 0, 2):
                np.testing.assert_allclose(
                    sj.jacobian(c, q, frame, body),
                    ref.joint_screws(Y, home, q, frame, A=A, body=body),
                    **TIGHT,
                )

    def test_accepts_lists_and_readonly_arrays(self, planar_case):
        c = sj.Chain.from_spatial(
            planar_case.Y.tolist(), planar_case.home.tolist(), planar_case.A.tolist()
        )
        assert not planar_case.Y.flags.writeable
        np.testing.assert_array_equal(
            sj.fk(c, planar_case.q), sj.fk(planar_case.chain, planar_case.q)
        )


class TestFromBody:
    def test_properties_and_reference(self, rng):
        n = 5
        X, B, tip, kinds = random_body_description(rng, n)
        c = sj.Chain.from_body(X, B, tip)
        assert c.dof == n
        assert c.kinds == kinds
        A = [B[0]]
        for r in range(1, n):
            A.append(A[-1] @ B[r])
        A = np.stack(A)
        Y = np.stack([ref.adjoint(A[r]) @ X[:, r] for r in range(n)], 1)
        home = A[-1] @ tip
        np.testing.assert_allclose(c.body_screws, X, rtol=0, atol=1e-15)
        np.testing.assert_allclose(c.relative_placements, B, rtol=0, atol=1e-15)
        np.testing.assert_allclose(c.tip, tip, rtol=0, atol=1e-15)
        np.testing.assert_allclose(c.reference_placements, A, **TIGHT)
        np.testing.assert_allclose(c.spatial_screws_at_zero, Y, **TIGHT)
        np.testing.assert_allclose(c.home, home, **TIGHT)
        for _ in range(3):
            q = rng.uniform(-3, 3, n)
            # the body-fixed recursion C_r = C_{r-1} B_r exp(X_r q_r), written out here
            C, poses = np.eye(4), []
            for r in range(n):
                C = C @ B[r] @ ref.exp_screw(X[:, r], q[r])
                poses.append(C)
            np.testing.assert_allclose(sj.body_poses(c, q), np.stack(poses), **TIGHT)
            np.testing.assert_allclose(sj.fk(c, q), poses[-1] @ tip, **TIGHT)
            np.testing.assert_allclose(sj.fk(c, q), ref.fk_spatial(Y, home, q), **TIGHT)
            for frame in FRAMES:
                np.testing.assert_allclose(
                    sj.jacobian(c, q, frame), ref.joint_screws(Y, home, q, frame), **TIGHT
                )

    def test_default_tip_is_identity(self, rng):
        X, B, _, _ = random_body_description(rng, 3)
        c = sj.Chain.from_body(X, B)
        np.testing.assert_array_equal(c.tip, np.eye(4))
        q = rng.uniform(-3, 3, 3)
        np.testing.assert_allclose(sj.fk(c, q), sj.body_poses(c, q)[-1], rtol=0, atol=0)


class TestRoundTrip:
    def test_spatial_to_body(self, case, rng):
        c = case.chain
        rebuilt = sj.Chain.from_body(c.body_screws, c.relative_placements, c.tip, kinds=c.kinds)
        assert rebuilt.kinds == c.kinds
        np.testing.assert_allclose(
            rebuilt.spatial_screws_at_zero, c.spatial_screws_at_zero, **TIGHT
        )
        np.testing.assert_allclose(rebuilt.reference_placements, c.reference_placements, **TIGHT)
        np.testing.assert_allclose(rebuilt.home, c.home, **TIGHT)
        assert_same_kinematics(c, rebuilt, case.n, rng)

    def test_body_to_spatial(self, rng):
        for n in (1, 2, 6):
            X, B, tip, kinds = random_body_description(rng, n)
            c = sj.Chain.from_body(X, B, tip, kinds=kinds)
            rebuilt = sj.Chain.from_spatial(
                c.spatial_screws_at_zero, c.home, body_poses=c.reference_placements, kinds=kinds
            )
            np.testing.assert_allclose(rebuilt.body_screws, X, **TIGHT)
            np.testing.assert_allclose(rebuilt.relative_placements, B, **TIGHT)
            np.testing.assert_allclose(rebuilt.tip, tip, **TIGHT)
            assert_same_kinematics(c, rebuilt, n, rng)


# ---------------------------------------------------------------------------
# Joint kinds
# ---------------------------------------------------------------------------


class TestKinds:
    def test_inferred_from_screws(self, rng):
        kinds = ["revolute", "prismatic", "helical", "helical", "revolute", "prismatic"]
        Y, home, A, _ = ref.random_chain(rng, 6, kinds)
        c = sj.Chain.from_spatial(Y, home, A)
        assert c.kinds == kinds
        for j, kind in enumerate(kinds):
            pitch = float(Y[:3, j] @ Y[3:, j])
            if kind == "helical":
                assert c.pitches[j] == pytest.approx(pitch, abs=1e-15)
                assert abs(c.pitches[j]) >= 0.05
            else:
                assert c.pitches[j] == 0.0

    def test_declared_kinds_and_short_names(self, rng):
        kinds = ["helical", "revolute", "prismatic"]
        Y, home, A, _ = ref.random_chain(rng, 3, kinds)
        assert sj.Chain.from_spatial(Y, home, A, kinds=kinds).kinds == kinds
        assert sj.Chain.from_spatial(Y, home, A, kinds=("H", "R", "P")).kinds == kinds
        assert sj.Chain.from_body(Y, A, kinds=["H", "R", "P"]).kinds == kinds

    def test_zero_pitch_helical_on_request(self):
        Y = np.array([[0, 0, 1.0, 0, -1.0, 0]]).T
        assert sj.Chain.from_spatial(Y, np.eye(4)).kinds == ["revolute"]
        c = sj.Chain.from_spatial(Y, np.eye(4), kinds=["helical"])
        assert c.kinds == ["helical"]
        assert c.pitches[0] == 0.0

    def test_small_pitch_is_helical(self):
        Y = np.array([[0, 0, 1.0, 0, 0, 1e-3]]).T
        c = sj.Chain.from_spatial(Y, np.eye(4))
        assert c.kinds == ["helical"]
        assert c.pitches[0] == pytest.approx(1e-3, rel=1e-12)

    def test_nearly_unit_axes_are_rescaled(self, rng):
        kinds = ["revolute", "prismatic", "helical"]
        Y, home, A, _ = ref.random_chain(rng, 3, kinds)
        scaled = Y * np.array([1 + 5e-7, 1 - 5e-7, 1 + 1e-9])
        c = sj.Chain.from_spatial(scaled, home, A)
        assert c.kinds == kinds
        np.testing.assert_allclose(c.spatial_screws_at_zero, Y, rtol=0, atol=1e-15)

    def test_tiny_angular_part_is_prismatic(self):
        u = np.array([0.0, 0.6, 0.8])
        Y = np.concatenate([[1e-9, 0, 0], u])[:, None]
        c = sj.Chain.from_spatial(Y, np.eye(4))
        assert c.kinds == ["prismatic"]
        np.testing.assert_array_equal(c.spatial_screws_at_zero[:3, 0], np.zeros(3))
        np.testing.assert_allclose(c.spatial_screws_at_zero[3:, 0], u, rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------
# Denavit-Hartenberg
# ---------------------------------------------------------------------------

DH_TABLE = np.array(
    [
        [0.1, 0.3, 0.05, -math.pi / 2],
        [-0.4, 0.2, 0.4, 0.3],
        [0.7, -0.1, 0.25, math.pi / 2],  # prismatic in the mixed tests
        [0.0, 0.15, -0.2, -0.8],
        [1.2, 0.0, 0.0, 0.0],
    ]
)


class TestDH:
    @pytest.mark.parametrize("convention", ["standard", "modified"])
    @pytest.mark.parametrize(
        "types",
        [
            None,
            ["revolute", "revolute", "prismatic", "revolute", "revolute"],
            ["prismatic", "revolute", "prismatic", "revolute", "prismatic"],
        ],
    )
    def test_vs_explicit_product(self, rng, convention, types):
        n = len(DH_TABLE)
        prismatic = [t == "prismatic" for t in types] if types else [False] * n
        tip = ref.random_pose(rng)
        c = sj.Chain.from_dh(DH_TABLE, convention=convention, joint_types=types, tip=tip)
        assert c.kinds == (types or ["revolute"] * n)
        np.testing.assert_allclose(c.tip, tip, rtol=0, atol=1e-15)
        zero = dh_poses(DH_TABLE, np.zeros(n), convention, prismatic)
        np.testing.assert_allclose(c.reference_placements, zero, **TIGHT)
        np.testing.assert_allclose(c.home, zero[-1] @ tip, **TIGHT)
        for q in [np.zeros(n), *rng.uniform(-2, 2, (3, n))]:
            poses = dh_poses(DH_TABLE, q, convention, prismatic)
            np.testing.assert_allclose(sj.body_poses(c, q), poses, **TIGHT)
            np.testing.assert_allclose(sj.fk(c, q), poses[-1] @ tip, **TIGHT)

            def fk(x):
                return dh_poses(DH_TABLE, x, convention, prismatic)[-1] @ tip

            np.testing.assert_allclose(
                sj.jacobian(c, q, "spatial"), fd_spatial_jacobian(fk, q), rtol=0, atol=1e-8
            )

    @pytest.mark.parametrize("convention", ["standard", "modified"])
    def test_joint_axes(self, convention):
        """Joint r moves along/about the z axis of DH frame r (standard: frame r-1)."""
        n = len(DH_TABLE)
        types = ["revolute", "revolute", "prismatic", "revolute", "revolute"]
        c = sj.Chain.from_dh(DH_TABLE, convention=convention, joint_types=types)
        zero = dh_poses(DH_TABLE, np.zeros(n), convention, [t == "prismatic" for t in types])
        frames = zero if convention == "modified" else np.concatenate([[np.eye(4)], zero[:-1]])
        Y = c.spatial_screws_at_zero
        for r in range(n):
            z, o = frames[r][:3, 2], frames[r][:3, 3]
            if types[r] == "prismatic":
                np.testing.assert_allclose(Y[:, r], np.concatenate([np.zeros(3), z]), **TIGHT)
            else:
                np.testing.assert_allclose(Y[:, r], np.concatenate([z, np.cross(o, z)]), **TIGHT)

    def test_default_convention_is_standard(self, rng):
        q = rng.uniform(-2, 2, len(DH_TABLE))
        np.testing.assert_array_equal(
            sj.fk(sj.Chain.from_dh(DH_TABLE), q),
            sj.fk(sj.Chain.from_dh(DH_TABLE, convention="standard"), q),
        )


class TestPanda:
    # Franka's published modified-DH parameters: (a_{r-1}, d_r, alpha_{r-1}), flange d = 0.107
    ROWS = (
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -math.pi / 2),
        (0.0, 0.316, math.pi / 2),
        (0.0825, 0.0, math.pi / 2),
        (-0.0825, 0.384, -math.pi / 2),
        (0.0, 0.0, math.pi / 2),
        (0.088, 0.0, math.pi / 2),
    )

    def explicit_fk(self, q):
        T = np.eye(4)
        for (a, d, alpha), qr in zip(self.ROWS, q):
            T = T @ rotx(alpha) @ trans(a, 0, 0) @ rotz(qr) @ trans(0, 0, d)
        return T @ trans(0, 0, 0.107)

    def test_constants(self):
        table = np.array([[0.0, d, a, alpha] for a, d, alpha in self.ROWS])
        np.testing.assert_array_equal(sj.models.PANDA_DH, table)
        np.testing.assert_array_equal(sj.models.PANDA_FLANGE, trans(0, 0, 0.107))
        ready = np.array([0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4])
        np.testing.assert_array_equal(sj.models.PANDA_READY, ready)
        limits = sj.models.PANDA_LIMITS
        assert limits.shape == (7, 2)
        assert np.all(limits[:, 0] < limits[:, 1])
        assert np.all((limits[:, 0] <= ready) & (ready <= limits[:, 1]))

    def test_fk_at_ready(self):
        c = sj.models.panda()
        assert c.dof == 7
        assert c.kinds == ["revolute"] * 7
        F = sj.fk(c, sj.models.PANDA_READY)
        expected = self.explicit_fk(sj.models.PANDA_READY)
        np.testing.assert_allclose(F, expected, **TIGHT)
        # the well-known ready pose: flange about 0.307 m ahead, 0.590 m up, pointing down
        np.testing.assert_allclose(F[:3, 3], [0.30689, 0.0, 0.59028], rtol=0, atol=1e-5)
        np.testing.assert_allclose(F[:3, 2], [0, 0, -1], rtol=0, atol=1e-12)

    def test_fk_and_jacobian_in_limits(self, rng):
        c = sj.models.panda()
        lo, hi = sj.models.PANDA_LIMITS.T
        for q in rng.uniform(lo, hi, (5, 7)):
            np.testing.assert_allclose(sj.fk(c, q), self.explicit_fk(q), **TIGHT)
            np.testing.assert_allclose(
                sj.jacobian(c, q), fd_spatial_jacobian(self.explicit_fk, q), rtol=0, atol=1e-8
            )

    def test_reference_inputs_of_conftest(self, panda_case):
        """The oracle inputs built in conftest describe models.panda() exactly."""
        c = panda_case.chain
        np.testing.assert_allclose(c.spatial_screws_at_zero, panda_case.Y, **TIGHT)
        np.testing.assert_allclose(c.home, panda_case.home, **TIGHT)
        np.testing.assert_allclose(c.reference_placements, panda_case.A, **TIGHT)

    def test_fresh_chain_per_call(self):
        assert sj.models.panda() is not sj.models.panda()


# ---------------------------------------------------------------------------
# Pickling
# ---------------------------------------------------------------------------


PROPERTIES = (
    "spatial_screws_at_zero",
    "body_screws",
    "relative_placements",
    "reference_placements",
    "tip",
    "home",
    "pitches",
)


class TestPickle:
    # The pickled state is the body-fixed description; a chain built from the spatial one is
    # rebuilt from its converted X_r, B_r (renormalised again), so agreement is to rounding.
    ROUNDING: ClassVar[dict] = {"rtol": 0, "atol": 1e-14}

    @pytest.mark.parametrize("protocol", [2, pickle.HIGHEST_PROTOCOL])
    def test_round_trip(self, case, protocol):
        c = case.chain
        c2 = pickle.loads(pickle.dumps(c, protocol=protocol))
        assert isinstance(c2, sj.Chain)
        assert c2 is not c
        assert c2.dof == c.dof
        assert c2.kinds == c.kinds
        for name in PROPERTIES:
            np.testing.assert_allclose(
                getattr(c2, name), getattr(c, name), err_msg=name, **self.ROUNDING
            )
        q = case.q
        np.testing.assert_allclose(sj.fk(c2, q), sj.fk(c, q), **self.ROUNDING)
        for frame in FRAMES:
            np.testing.assert_allclose(
                sj.jacobian(c2, q, frame), sj.jacobian(c, q, frame), **self.ROUNDING
            )
            d1 = sj.screw_derivatives(c, q, 2, frame).values
            d2 = sj.screw_derivatives(c2, q, 2, frame).values
            np.testing.assert_allclose(d2, d1, rtol=0, atol=1e-13)

    def test_body_description_round_trips_exactly(self):
        c = sj.models.panda()
        c2 = pickle.loads(pickle.dumps(c))
        for name in PROPERTIES:
            np.testing.assert_array_equal(getattr(c2, name), getattr(c, name), err_msg=name)
        q = sj.models.PANDA_READY
        np.testing.assert_array_equal(sj.fk(c2, q), sj.fk(c, q))
        np.testing.assert_array_equal(
            sj.screw_derivatives(c2, q, 3, "hybrid").values,
            sj.screw_derivatives(c, q, 3, "hybrid").values,
        )

    def test_helical_zero_pitch_kind_survives(self):
        Y = np.array([[0, 0, 1.0, 0, -1.0, 0]]).T
        c = sj.Chain.from_spatial(Y, np.eye(4), kinds=["helical"])
        assert pickle.loads(pickle.dumps(c)).kinds == ["helical"]

    def test_copy(self, mixed_case):
        c = mixed_case.chain
        for c2 in (copy.copy(c), copy.deepcopy(c)):
            np.testing.assert_allclose(
                sj.fk(c2, mixed_case.q), sj.fk(c, mixed_case.q), **self.ROUNDING
            )
