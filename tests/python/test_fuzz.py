"""Property-based fuzzing of the whole Python API (hypothesis).

Random chains of every joint kind (1 to 6 joints, scales from 1e-6 to 1e6), random
configurations and motions, every frame and target body, orders at and past the limits,
and junk of every sort (wrong shapes, dtypes, NaN/inf, non-contiguous and read-only
arrays). Every call must either return a correct result, checked against the numpy oracle
(reference.py, taylor_ad.py) or an identity (the dense tensor's symmetry, J = Ad(F^-1) S,
V = J q', ...), or raise ValueError / TypeError with a message; never crash, never hang.

Profiles (env HYPOTHESIS_PROFILE): "ci" (default: derandomized, 100-200 examples per test,
deadlines), "dev" (random, few examples), "thorough" (random, 2000 examples, no deadline).
A watchdog aborts the run with every thread's traceback if one test runs for 5 minutes.
"""

from __future__ import annotations

import faulthandler
import itertools
import math
import os

import numpy as np
import pytest
import reference as ref
import screwjet as sj
import taylor_ad
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

settings.register_profile(
    "ci",
    max_examples=150,
    derandomize=True,
    deadline=5000,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile("dev", max_examples=30, deadline=5000)
settings.register_profile(
    "thorough", max_examples=2000, deadline=None, suppress_health_check=list(HealthCheck)
)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "ci")
if PROFILE not in ("ci", "dev", "thorough"):
    PROFILE = "ci"
BASE = settings.get_profile(PROFILE)


def fuzz(examples: int | None = None):
    """The profile's settings, with the example count scaled for heavier tests."""
    if examples is None or PROFILE != "ci":
        return settings(BASE)
    return settings(BASE, max_examples=examples)


FRAMES = ("spatial", "body", "hybrid")
KINDS = ("revolute", "prismatic", "helical")
ERRORS = (ValueError, TypeError)


@pytest.fixture(autouse=True)
def _watchdog():
    """Never a hang: dump every thread's stack and exit if a test runs for 300 s."""
    faulthandler.dump_traceback_later(300, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


def _raises_with_message(fn):
    """fn() either returns (the value) or raises ValueError/TypeError with a message."""
    try:
        return fn()
    except ERRORS as e:
        assert str(e).strip(), f"{type(e).__name__} without a message"  # noqa: PT017
        return None


# ---------------------------------------------------------------------------
# Strategies
# ---------------------------------------------------------------------------

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def unit_vectors(draw):
    v = np.array(draw(st.tuples(finite, finite, finite)))
    assume(np.linalg.norm(v) > 0.2)
    return v / np.linalg.norm(v)


@st.composite
def rotations(draw):
    quat = np.array(draw(st.tuples(finite, finite, finite, finite)))
    assume(np.linalg.norm(quat) > 0.2)
    w, x, y, z = quat / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@st.composite
def poses(draw, scale=1.0):
    T = np.eye(4)
    T[:3, :3] = draw(rotations())
    T[:3, 3] = scale * np.array(draw(st.tuples(finite, finite, finite)))
    return T


@st.composite
def chains(draw, min_n=1, max_n=5, scales=(1.0,), kinds=KINDS):
    """(chain, Y, home, A): a random chain and the oracle's description of it."""
    n = draw(st.integers(min_n, max_n))
    scale = draw(st.sampled_from(scales))
    Y = np.zeros((6, n))
    for j in range(n):
        kind = draw(st.sampled_from(kinds))
        w = draw(unit_vectors())
        if kind == "prismatic":
            Y[3:, j] = w
            continue
        p = scale * np.array(draw(st.tuples(finite, finite, finite)))
        Y[:3, j] = w
        Y[3:, j] = np.cross(p, w)
        if kind == "helical":
            Y[3:, j] += scale * draw(st.sampled_from([-0.3, -0.05, 0.1, 0.25])) * w
    home = draw(poses(scale))
    A = np.stack([draw(poses(scale)) for _ in range(n)])
    chain = sj.Chain.from_spatial(Y, home, body_poses=A)
    return chain, Y, home, A


def configurations(n, lo=-math.pi, hi=math.pi):
    return hnp.arrays(np.float64, n, elements=st.floats(lo, hi))


def _scale(*arrays):
    return max(1.0, *(float(np.abs(a).max()) for a in arrays if np.size(a)))


def _close(actual, expected, rtol=1e-9):
    """Equal up to rtol relative to the larger magnitude (arrays of mixed scales)."""
    expected = np.asarray(expected, dtype=float)
    atol = rtol * _scale(expected, actual)
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=atol)


def _adjoint_inv(F):
    return ref.adjoint(ref.inv(F))


def _target_pose(chain, q, body):
    return sj.fk(chain, q) if body is None else sj.body_poses(chain, q)[body]


bodies = st.one_of(st.none(), st.integers(0, 10))


def _body_for(n, b):
    return None if b is None else b % n


# ---------------------------------------------------------------------------
# Correct results: against the oracle or an identity
# ---------------------------------------------------------------------------


@fuzz(200)
@given(data=st.data(), c=chains(max_n=6, scales=(1e-6, 1e-3, 1.0, 1e3, 1e6)))
def test_fk_and_jacobians_match_reference_at_every_scale(data, c):
    chain, Y, home, A = c
    n = chain.dof
    q = data.draw(configurations(n))
    frame = data.draw(st.sampled_from(FRAMES))
    body = _body_for(n, data.draw(bodies))
    _close(sj.fk(chain, q), ref.fk_spatial(Y, home, q))
    _close(sj.body_poses(chain, q), ref.body_poses(Y, A, q))
    J = sj.jacobian(chain, q, frame, body=body)
    _close(J, ref.joint_screws(Y, home, q, frame, A=A, body=body))
    # spatial / body / hybrid relations: J = Ad(F^-1) S, H = S + (0, w x p)
    S = sj.jacobian(chain, q, "spatial", body=body)
    F = _target_pose(chain, q, body)
    if frame == "body":
        _close(J, _adjoint_inv(F) @ S)
    elif frame == "hybrid":
        _close(J[3:], S[3:] + np.cross(S[:3].T, F[:3, 3]).T)


@fuzz(200)
@given(data=st.data(), c=chains(max_n=6, scales=(1e-3, 1.0, 1e3)))
def test_twist_is_jacobian_times_rates(data, c):
    chain, Y, home, A = c
    n = chain.dof
    q = data.draw(configurations(n))
    k = data.draw(st.integers(0, 3))
    qs = np.vstack([q, data.draw(hnp.arrays(np.float64, (k + 1, n), elements=finite))])
    frame = data.draw(st.sampled_from(FRAMES))
    body = _body_for(n, data.draw(bodies))
    V = sj.twist_derivatives(chain, qs, frame, body=body)
    assert V.shape == (k + 1, 6)
    J = sj.jacobian(chain, q, frame, body=body)
    _close(V[0], J @ qs[1])
    _close(V, taylor_ad.twist_derivatives(Y, home, qs, frame, A=A, body=body), rtol=1e-8)
    if k >= 1:  # V' = J q'' + J' q'
        Jd = sj.jacobian_time_derivatives(chain, qs[:2], frame, body=body)
        _close(Jd[0], J)
        _close(V[1], J @ qs[2] + Jd[1] @ qs[1])
    if frame == "body":  # V^b = Ad(F^-1) V^s
        Vs = sj.twist_derivatives(chain, qs, "spatial", body=body)
        _close(V[0], _adjoint_inv(_target_pose(chain, q, body)) @ Vs[0])


@fuzz(150)
@given(data=st.data(), c=chains(max_n=5))
def test_point_and_jacobian_time_derivatives_match_taylor_ad(data, c):
    chain, Y, home, A = c
    n = chain.dof
    k = data.draw(st.integers(0, 4))
    qs = np.vstack(
        [
            data.draw(configurations(n)),
            data.draw(hnp.arrays(np.float64, (k + 1, n), elements=finite)),
        ]
    )
    body = _body_for(n, data.draw(bodies))
    point = np.array(data.draw(st.tuples(finite, finite, finite)))
    x = sj.point_derivatives(chain, qs, point=point, body=body)
    assert x.shape == (k + 2, 3)
    _close(x, taylor_ad.point_derivatives(Y, home, qs, point, A=A, body=body), rtol=1e-8)
    frame = data.draw(st.sampled_from(FRAMES))
    Jt = sj.jacobian_time_derivatives(chain, qs[: k + 1], frame, body=body)
    assert Jt.shape == (k + 1, 6, n)
    _close(
        Jt,
        taylor_ad.jacobian_time_derivatives(Y, home, qs[: k + 1], frame, A=A, body=body),
        rtol=1e-8,
    )
    if k <= 3:
        closed = sj.twist_derivatives_closed_form(chain, qs, frame, body=body)
        _close(closed, sj.twist_derivatives(chain, qs, frame, body=body), rtol=1e-8)


@fuzz(150)
@given(data=st.data(), c=chains(max_n=4))
def test_screw_derivatives_match_reference_and_are_symmetric(data, c):
    chain, Y, home, A = c
    n = chain.dof
    q = data.draw(configurations(n))
    order = data.draw(st.integers(1, 3 if n > 2 else 5))
    frame = data.draw(st.sampled_from(FRAMES))
    body = _body_for(n, data.draw(bodies))
    d = sj.screw_derivatives(chain, q, order, frame, body=body)
    active = n if body is None else body + 1
    assert d.values.shape == (6, sj.entry_count(active, order, frame)) == (6, len(d))
    assert d.index.shape == (len(d), order + 1)
    assert not d.values.flags.writeable and not d.index.flags.writeable
    idx = d.index
    assert (np.diff(idx[:, 1:], axis=1) >= 0).all()  # b sorted
    if frame == "spatial":
        assert (idx[:, -1] < idx[:, 0]).all()
    elif frame == "body":
        assert (idx[:, 1] > idx[:, 0]).all()
    np.testing.assert_array_equal(idx, sj.derivative_index(active, order, frame))
    D = d.dense()
    assert D.shape == (6,) + (n,) * (order + 1)
    for perm in itertools.permutations(range(order)):
        np.testing.assert_array_equal(D, D.transpose((0, 1, *(2 + p for p in perm))))
    np.testing.assert_array_equal(D, sj.jacobian_derivative(chain, q, order, frame, body=body))
    _close(D, ref.screw_derivative_dense(Y, home, q, order, frame, A=A, body=body))
    # compact and dense agree entry by entry
    for c_ in range(0, len(d), max(1, len(d) // 7)):
        i, *b = idx[c_]
        np.testing.assert_array_equal(d.values[:, c_], D[(slice(None), i, *b)])


@fuzz(100)
@given(data=st.data(), c=chains(max_n=4))
def test_fk_derivatives_and_taylor(data, c):
    chain, Y, home, _ = c
    n = chain.dof
    q = data.draw(configurations(n))
    order = data.draw(st.integers(1, 3))
    f = sj.fk_derivatives(chain, q, order)
    assert f.values.shape == (4, 4, len(f))
    D = f.dense()
    assert D.shape == (4, 4) + (n,) * order
    for perm in itertools.permutations(range(order)):
        np.testing.assert_array_equal(D, D.transpose((0, 1, *(2 + p for p in perm))))
    for b in f.index[:: max(1, len(f) // 5)]:
        _close(D[(slice(None), slice(None), *b)], ref.fk_derivative(Y, home, q, b))
    np.testing.assert_array_equal(f.values[3], 0)
    dq = data.draw(hnp.arrays(np.float64, n, elements=st.floats(-0.1, 0.1)))
    k = data.draw(st.integers(0, 4))
    terms = sj.fk_taylor(chain, q, dq, k, terms=True)
    assert terms.shape == (k + 1, 4, 4)
    _close(terms.sum(axis=0), sj.fk_taylor(chain, q, dq, k))
    _close(terms[0], sj.fk(chain, q))
    if k >= 1:
        D1 = sj.fk_derivatives(chain, q, 1).dense()
        _close(terms[1], D1 @ dq)
    frame = data.draw(st.sampled_from(FRAMES))
    St = sj.screw_taylor(chain, q, dq, k, frame)
    J = sj.jacobian(chain, q, frame)
    if k == 0:
        _close(St, J)
    else:  # first-order part from the Hessian; the rest is O(|dq|^2)
        H = sj.jacobian_derivative(chain, q, 1, frame)
        err = np.abs(St - (J + H @ dq)).max()
        assert err <= 10 * _scale(H) * (float(np.abs(dq).max()) ** 2 * n * n + 1e-12)


@fuzz(100)
@given(data=st.data(), c=chains(min_n=1, max_n=7))
def test_inverse_kinematics_derivatives(data, c):
    chain, *_ = c
    n = chain.dof
    q = data.draw(configurations(n))
    K = data.draw(st.integers(1, 4))
    frame = data.draw(st.sampled_from(FRAMES))
    qs = np.vstack([q, data.draw(hnp.arrays(np.float64, (K, n), elements=finite)), np.zeros(n)])
    twists = sj.twist_derivatives(chain, qs, frame)[:K]
    mode = data.draw(st.sampled_from(["exact", "least_squares"]))
    qd = _raises_with_message(
        lambda: sj.inverse_kinematics_derivatives(chain, q, twists, frame, mode=mode)
    )
    if qd is None:
        assert mode == "exact"  # only exact mode refuses (a singular or short chain)
        return
    assert qd.shape == (K, n) and np.isfinite(qd).all()
    got = sj.twist_derivatives(chain, np.vstack([q, qd, np.zeros(n)]), frame)[:K]
    if mode == "exact" or np.linalg.matrix_rank(sj.jacobian(chain, q, frame), 1e-8) == 6:
        _close(got, twists, rtol=1e-6)
    else:  # least squares: the realised twists are the projection of the wanted ones
        J = sj.jacobian(chain, q, frame)
        assert np.linalg.norm(got[0] - twists[0]) <= np.linalg.norm(twists[0]) + 1e-9
        _close(got[0], J @ qd[0])


screw_sets = st.integers(1, 6).flatmap(
    lambda m: hnp.arrays(
        np.float64, (6, m), elements=st.sampled_from([0.0, 1.0, -1.0, 0.5, 2.0]) | finite
    )
)


@fuzz(200)
@given(X=screw_sets)
def test_lie_closure_is_a_closed_subalgebra(X):
    L = _raises_with_message(lambda: sj.lie_closure(X))
    if L is None:
        return
    B = L.basis
    assert B.shape == (6, L.dim) and 0 <= L.dim <= 6
    np.testing.assert_allclose(B.T @ B, np.eye(L.dim), atol=1e-8)
    P = B @ B.T
    scale = _scale(X)
    np.testing.assert_allclose(P @ X, X, atol=1e-6 * scale)  # contains the screws
    for a in range(L.dim):
        for b in range(a + 1, L.dim):
            Z = sj.lie_bracket(B[:, a], B[:, b])
            np.testing.assert_allclose(P @ Z, Z, atol=1e-6)  # closed under brackets
    assert isinstance(L.kind, str) and L.kind


@fuzz(100)
@given(data=st.data(), c=chains(max_n=5))
def test_motion_space_and_singularity_escape(data, c):
    chain, *_ = c
    n = chain.dof
    q = data.draw(configurations(n))
    order = data.draw(st.integers(0, 3))
    M = sj.motion_space(chain, q, order)
    J = sj.jacobian(chain, q)
    assert M.basis.shape == (6, M.dim) and M.dim <= 6
    np.testing.assert_allclose(M.basis @ (M.basis.T @ J), J, atol=1e-6 * _scale(J))
    closure = sj.lie_closure(J)
    assert M.dim <= closure.dim
    task = data.draw(st.sampled_from(["pose", "position"]))
    esc = _raises_with_message(lambda: sj.singularity_escape(chain, q, task=task))
    if esc is None:
        return
    rows = 6 if task == "pose" else 3
    assert 0 <= esc.rank <= min(rows, n)
    U = esc.directions
    assert U.shape == (rows, rows - esc.rank)
    np.testing.assert_allclose(U.T @ U, np.eye(U.shape[1]), atol=1e-8)
    assert len(esc.sides) == U.shape[1]
    assert set(esc.sides) <= {"two-sided", "one-sided", "undetermined", "unreachable"}
    assert set(esc.full_sides) <= {"two-sided", "one-sided", "undetermined"}
    # 'unreachable' exactly when ker J = {0} leaves the restricted form vacuous
    assert all((side == "unreachable") == (esc.kernel.shape[1] == 0) for side in esc.sides)


@fuzz(60)
@given(data=st.data())
def test_local_mobility_of_random_loops(data):
    n = data.draw(st.integers(3, 5))
    planar = data.draw(st.booleans())
    cols = []
    for _ in range(n):
        if planar:
            p = np.array([*data.draw(st.tuples(finite, finite)), 0.0])
            w = np.array([0.0, 0.0, 1.0])
        else:
            p = np.array(data.draw(st.tuples(finite, finite, finite)))
            w = data.draw(unit_vectors())
        cols.append(np.concatenate([w, np.cross(p, w)]))
    loop = _raises_with_message(lambda: sj.Loop.from_spatial(np.column_stack(cols)))
    if loop is None:
        return
    order = data.draw(st.integers(1, 3))
    mob = _raises_with_message(lambda: sj.local_mobility(loop, np.zeros(n), order=order))
    if mob is None:
        return
    assert mob.kind in ("regular", "bifurcation", "shaky")
    assert 0 <= mob.dof <= mob.first_order_dof <= n
    for b in mob.branches:
        assert b.shape[0] == n and np.isfinite(b).all()


@fuzz(200)
@given(
    X1=hnp.arrays(np.float64, 6, elements=finite),
    X2=hnp.arrays(np.float64, 6, elements=finite),
    T=poses(),
    t=st.floats(-10, 10),
)
def test_se3_helpers(X1, X2, T, t):
    np.testing.assert_array_equal(sj.vee(sj.hat(X1)), X1)
    np.testing.assert_allclose(sj.ad_matrix(X1) @ X2, sj.lie_bracket(X1, X2), atol=1e-14)
    np.testing.assert_allclose(sj.lie_bracket(X1, X2), -sj.lie_bracket(X2, X1), atol=1e-14)
    np.testing.assert_allclose(sj.skew(X1[:3]) @ X2[:3], np.cross(X1[:3], X2[:3]), atol=1e-14)
    Ti = sj.se3_inverse(T)
    np.testing.assert_allclose(Ti @ T, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(sj.adjoint_matrix(T) @ X1, sj.vee(T @ sj.hat(X1) @ Ti), atol=1e-12)
    w = X1[:3]
    if np.linalg.norm(w) > 0.2:
        Xu = np.concatenate([w, X1[3:]]) / np.linalg.norm(w)
        np.testing.assert_allclose(
            sj.exp_screw(Xu, t), ref.exp_screw(Xu, t), atol=1e-10 * max(1, abs(t))
        )


@fuzz(100)
@given(n=st.integers(0, 40), order=st.integers(0, 8), frame=st.sampled_from(FRAMES))
def test_entry_count_and_index(n, order, frame):
    m = sj.entry_count(n, order, frame)
    expected = (
        n
        if order == 0
        else (
            n * math.comb(n + order - 1, order)
            if frame == "hybrid"
            else math.comb(n + order - 1, order + 1)
        )
    )
    assert m == expected
    if 1 <= order and 1 <= n and m < 20000:
        idx = sj.derivative_index(n, order, frame)
        assert idx.shape == (m, order + 1)
        assert len({tuple(r) for r in idx}) == m


@fuzz(150)
@given(data=st.data(), c=chains(max_n=5))
def test_chain_descriptions_agree(data, c):
    chain = c[0]
    n = chain.dof
    q = data.draw(configurations(n))
    same = sj.Chain.from_body(
        chain.body_screws, chain.relative_placements, tip=chain.tip, kinds=chain.kinds
    )
    assert same.kinds == chain.kinds and same.dof == n
    _close(sj.fk(same, q), sj.fk(chain, q))
    _close(sj.jacobian(same, q, "body"), sj.jacobian(chain, q, "body"))
    # DH tables: from_dh agrees with the product of the DH matrices
    table = data.draw(hnp.arrays(np.float64, (n, 4), elements=st.floats(-3, 3)))
    types = data.draw(st.lists(st.sampled_from(["revolute", "prismatic"]), min_size=n, max_size=n))
    convention = data.draw(st.sampled_from(["standard", "modified"]))
    dh = sj.Chain.from_dh(table, convention=convention, joint_types=types)
    T = np.eye(4)
    for (theta, d, a, alpha), kind, qj in zip(table, types, q):
        th, dd = (theta + qj, d) if kind == "revolute" else (theta, d + qj)
        rz = np.array(
            [
                [math.cos(th), -math.sin(th), 0, 0],
                [math.sin(th), math.cos(th), 0, 0],
                [0, 0, 1, 0],
                [0, 0, 0, 1],
            ]
        )
        rx = np.array(
            [
                [1, 0, 0, 0],
                [0, math.cos(alpha), -math.sin(alpha), 0],
                [0, math.sin(alpha), math.cos(alpha), 0],
                [0, 0, 0, 1],
            ]
        )
        tz = np.eye(4)
        tz[2, 3] = dd
        tx = np.eye(4)
        tx[0, 3] = a
        T = T @ (rz @ tz @ tx @ rx if convention == "standard" else rx @ tx @ rz @ tz)
    _close(sj.fk(dh, q), T)


# ---------------------------------------------------------------------------
# Layouts and dtypes: non-contiguous, read-only, float32 / int / bool inputs
# ---------------------------------------------------------------------------

layouts = st.sampled_from(
    ["c", "fortran", "strided", "readonly", "float32", "int", "list", "reversed"]
)


def _as_layout(a, layout):
    """The values of a (float64) in another memory layout or dtype (values may round)."""
    a = np.asarray(a, dtype=float)
    if layout == "fortran":
        return np.asfortranarray(a)
    if layout == "strided":
        big = np.zeros((*a.shape, 3))
        big[..., 1] = a
        return big[..., 1]
    if layout == "readonly":
        b = a.copy()
        b.flags.writeable = False
        return b
    if layout == "float32":
        return a.astype(np.float32)
    if layout == "int":
        return np.round(a).astype(np.int64)
    if layout == "list":
        return a.tolist()
    if layout == "reversed":
        return a[..., ::-1].copy()[..., ::-1]
    return np.ascontiguousarray(a)


def _as_float(x):
    return np.asarray(x, dtype=np.float64)


FUNCTIONS_OF_Q = {
    "fk": lambda c, q: sj.fk(c, q),
    "body_poses": lambda c, q: sj.body_poses(c, q),
    "jacobian": lambda c, q: sj.jacobian(c, q, "hybrid"),
    "screw_derivatives": lambda c, q: sj.screw_derivatives(c, q, 2, "body").values,
    "jacobian_derivative": lambda c, q: sj.jacobian_derivative(c, q, 1, "hybrid"),
    "fk_derivatives": lambda c, q: sj.fk_derivatives(c, q, 2).values,
    "fk_taylor": lambda c, q: sj.fk_taylor(c, q, np.full(c.dof, 0.01), 2),
    "screw_taylor": lambda c, q: sj.screw_taylor(c, q, np.full(c.dof, 0.01), 2),
    "motion_space": lambda c, q: sj.motion_space(c, q, 1).basis,
}


@fuzz(200)
@given(
    data=st.data(), c=chains(max_n=4), layout=layouts, name=st.sampled_from(sorted(FUNCTIONS_OF_Q))
)
def test_any_layout_and_dtype_gives_the_float64_answer(data, c, layout, name):
    chain = c[0]
    q = data.draw(configurations(chain.dof, -3, 3))
    given_q = _as_layout(q, layout)
    q64 = _as_float(given_q)  # what the call should see (after float32 / int rounding)
    before = np.array(given_q, copy=True) if isinstance(given_q, np.ndarray) else None
    fn = FUNCTIONS_OF_Q[name]
    got = fn(chain, given_q)
    expected = fn(chain, np.ascontiguousarray(q64))
    if name == "motion_space":
        assert got.shape == expected.shape
    else:
        np.testing.assert_array_equal(got, expected)
    if before is not None:
        np.testing.assert_array_equal(given_q, before)  # inputs are never written


@fuzz(150)
@given(data=st.data(), c=chains(max_n=4), layout=layouts)
def test_motion_inputs_in_any_layout(data, c, layout):
    chain = c[0]
    n = chain.dof
    k = data.draw(st.integers(0, 3))
    qs = np.vstack(
        [
            data.draw(configurations(n)),
            data.draw(hnp.arrays(np.float64, (k + 1, n), elements=finite)),
        ]
    )
    given_qs = _as_layout(qs, layout)
    qs64 = np.ascontiguousarray(_as_float(given_qs))
    for fn in (
        lambda x: sj.twist_derivatives(chain, x, "body"),
        lambda x: sj.point_derivatives(chain, x),
        lambda x: sj.jacobian_time_derivatives(chain, x[: k + 1], "hybrid"),
        lambda x: sj.twist_derivatives(chain, np.stack([x, x]), all_bodies=True),
    ):
        np.testing.assert_array_equal(fn(given_qs), fn(qs64))


# ---------------------------------------------------------------------------
# Junk: every public function with random, mostly wrong, arguments
# ---------------------------------------------------------------------------

special = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0])
junk_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.binary(max_size=8),
    st.sampled_from(
        [
            "spatial",
            "body",
            "hybrid",
            "WORLD",
            "LOCAL",
            "local_world_aligned",
            "exact",
            "least_squares",
            "pose",
            "position",
            "revolute",
            "standard",
            "modified",
        ]
    ),
    st.sampled_from([sj.Frame.SPATIAL, sj.Frame.BODY, sj.Frame.HYBRID]),
    st.integers(-2, 10),
)


@st.composite
def junk_arrays(draw, n=None):
    """Arrays of many shapes and dtypes, with NaN/inf/huge/tiny entries, in odd layouts."""
    shape_choices = [(), (0,), (1,), (3,), (4, 4), (6,), (6, 0), (2, 6), (0, 6)]
    if n is not None:
        shape_choices += [
            (n,),
            (n,),
            (2, n),
            (0, n),
            (3, n),
            (2, 3, n),
            (6, n),
            (n, 4, 4),
            (1, n),
            (n + 1,),
            (n, 6),
        ]
    shape = draw(st.sampled_from(shape_choices))
    kind = draw(
        st.sampled_from(["f8", "f8", "f8", "f4", "i8", "u1", "?", "c16", "O", "U3", "M8[s]", "f2"])
    )
    if kind in ("f8", "f4", "f2"):
        elements = st.one_of(
            st.floats(-4, 4, width=16 if kind == "f2" else (32 if kind == "f4" else 64)),
            special if kind == "f8" else st.just(1.0),
        )
        a = draw(hnp.arrays(np.dtype(kind), shape, elements=elements))
    elif kind == "i8":
        a = draw(hnp.arrays(np.int64, shape, elements=st.integers(-3, 3)))
    elif kind == "u1":
        a = draw(hnp.arrays(np.uint8, shape))
    elif kind == "?":
        a = draw(hnp.arrays(np.bool_, shape))
    elif kind == "c16":
        a = np.zeros(shape, dtype=np.complex128)
    elif kind == "O":
        a = np.empty(shape, dtype=object)
        a[...] = draw(st.sampled_from([None, "x", 1.0]))
    elif kind == "U3":
        a = np.full(shape, "1.0", dtype="U3")
    else:
        a = np.zeros(shape, dtype=kind)
    layout = draw(st.sampled_from(["c", "c", "fortran", "strided", "readonly"]))
    if layout == "fortran":
        a = np.asfortranarray(a)
    elif layout == "strided" and a.ndim >= 1 and a.dtype != object:
        big = np.zeros((*a.shape, 2), dtype=a.dtype)
        big[..., 0] = a
        a = big[..., 0]
    elif layout == "readonly":
        a = a.copy()
        a.flags.writeable = False
    return a


def _args(draw, n):
    """A random argument: junk scalar, junk array, or a plausible value."""
    return draw(st.one_of(junk_scalars, junk_arrays(n)))


CHAIN_FUNCTIONS = [
    ("fk", 1),
    ("body_poses", 1),
    ("jacobian", 3),
    ("screw_derivatives", 4),
    ("jacobian_derivative", 4),
    ("fk_derivatives", 3),
    ("fk_taylor", 4),
    ("screw_taylor", 5),
    ("twist_derivatives", 3),
    ("point_derivatives", 3),
    ("jacobian_time_derivatives", 3),
    ("inverse_kinematics_derivatives", 3),
    ("twist_derivatives_closed_form", 2),
    ("motion_space", 2),
    ("singularity_escape", 2),
]


PUBLIC_CALLABLES = sorted(name for name in sj.__all__ if callable(getattr(sj, name)))
_URDF = (
    '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
    '<parent link="a"/><child link="b"/><origin xyz="0 0 {x}" rpy="0 {y} 0"/><axis xyz="0 0 1"/>'
    '<limit lower="-1" upper="1"/></joint></robot>'
)
urdf_texts = st.one_of(
    st.builds(
        _URDF.format,
        x=st.sampled_from(["0.1", "nan", "inf", "x", "1e308", ""]),
        y=st.sampled_from(["0", "1e-300", "3 4"]),
    ),
    st.sampled_from(
        ["<robot/>", "<robot>", "<notrobot/>", "<", "<robot name='r'><joint/></robot>"]
    ),
    st.text(max_size=20).map(lambda t: "<" + t),
)


# Python-level functions that do not check the type of their chain argument yet.
NO_CHAIN_CHECK: set[str] = set()


@pytest.mark.parametrize("bad", [None, "x", np.zeros(7)])
def test_closed_forms_reject_a_non_chain(bad):
    with pytest.raises(ValueError, match=r"chain: expected a screwjet\.Chain"):
        sj.twist_derivatives_closed_form(bad, np.zeros((3, 7)))


def test_every_public_callable_is_fuzzed():
    """The junk test below runs every callable of screwjet.__all__ (listed at import)."""
    assert {
        "twist_derivatives",
        "point_derivatives",
        "jacobian_time_derivatives",
        "fk_derivatives",
        "fk_taylor",
        "screw_taylor",
        "inverse_kinematics_derivatives",
        "lie_closure",
        "motion_space",
        "local_mobility",
        "singularity_escape",
    } <= set(PUBLIC_CALLABLES)
    assert len(PUBLIC_CALLABLES) >= 30


@pytest.mark.parametrize("name", PUBLIC_CALLABLES)
@fuzz(30)
@given(data=st.data(), c=chains(max_n=3))
def test_public_callable_with_junk(name, data, c):
    """Any arguments: a result, or ValueError / TypeError with a message."""
    chain = c[0]
    n = chain.dof
    fn = getattr(sj, name)
    first = data.draw(st.sampled_from(["chain", "loop", "junk", "urdf"]))
    if name in NO_CHAIN_CHECK:
        first = "chain"  # known: AttributeError for a non-Chain (test_known_non_chain_argument)
    args = []
    if first == "chain":
        args.append(chain)
    elif first == "loop":
        args.append(
            _raises_with_message(lambda: sj.Loop.from_spatial(chain.spatial_screws_at_zero))
        )
    elif first == "urdf":
        args += [data.draw(urdf_texts), "a", "b"]
    args += [_args(data.draw, n) for _ in range(data.draw(st.integers(0, 4)))]
    if name == "set_memory_limit":
        old = sj.get_memory_limit()
        try:
            _raises_with_message(lambda: fn(*args))
        finally:
            sj.set_memory_limit(old)
        return
    if name in ("entry_count", "derivative_index") and len(args) >= 2:
        a0, a1 = args[0], args[1]
        if isinstance(a0, int) and isinstance(a1, int) and a0 > 40 and a1 > 3:
            return  # a legitimately huge count: its refusal is tested in test_resources
    _raises_with_message(lambda: fn(*args))


@fuzz(200)
@given(data=st.data(), c=chains(max_n=3), which=st.sampled_from(CHAIN_FUNCTIONS))
def test_chain_functions_with_junk_arguments(data, c, which):
    chain = c[0]
    n = chain.dof
    name, nargs = which
    fn = getattr(sj, name)
    count = data.draw(st.integers(0, nargs + 1))
    args = [_args(data.draw, n) for _ in range(count)]
    kwargs = {}
    if data.draw(st.booleans()):
        key = data.draw(
            st.sampled_from(
                [
                    "frame",
                    "body",
                    "order",
                    "num_threads",
                    "max_bytes",
                    "point",
                    "terms",
                    "mode",
                    "all_bodies",
                    "null_space",
                    "task",
                    "tol",
                    "rcond",
                    "bogus",
                ]
            )
        )
        kwargs[key] = _args(data.draw, n)
    result = _raises_with_message(lambda: fn(chain, *args, **kwargs))
    if isinstance(result, np.ndarray):
        assert result.dtype.kind in "fiub"  # never an object array


@fuzz(200)
@given(data=st.data())
def test_chain_constructors_with_junk(data):
    n = data.draw(st.integers(0, 4))
    ctor = data.draw(st.sampled_from(["from_spatial", "from_body", "from_dh"]))

    def arg():
        return data.draw(
            st.one_of(
                junk_arrays(n),
                junk_scalars,
                hnp.arrays(
                    np.float64,
                    st.sampled_from([(6, n), (4, 4), (n, 4, 4), (n, 4)]),
                    elements=st.one_of(finite, special),
                ),
            )
        )

    args = [arg() for _ in range(data.draw(st.integers(0, 4)))]
    kwargs = {}
    if data.draw(st.booleans()):
        key = {"from_spatial": "body_poses", "from_body": "tip", "from_dh": "convention"}[ctor]
        kwargs[key] = arg()
    if data.draw(st.booleans()):
        kwargs["kinds" if ctor != "from_dh" else "joint_types"] = data.draw(
            st.one_of(
                junk_scalars,
                st.lists(
                    st.sampled_from(["revolute", "prismatic", "helical", "R", "P", "H", "x"]),
                    max_size=5,
                ),
            )
        )
    chain = _raises_with_message(lambda: getattr(sj.Chain, ctor)(*args, **kwargs))
    if chain is not None:
        q = np.zeros(chain.dof)
        assert np.isfinite(sj.fk(chain, q)).all()
        assert np.isfinite(sj.jacobian(chain, q)).all()


@fuzz(150)
@given(data=st.data(), c=chains(max_n=4))
def test_nearly_valid_screws_and_poses(data, c):
    """Perturbations at the validation tolerances: accepted and rescaled, or refused."""
    _, Y, home, A = c
    Y = Y.copy()
    j = data.draw(st.integers(0, Y.shape[1] - 1))
    eps = data.draw(st.sampled_from([1e-12, 1e-8, 5e-7, 2e-6, 1e-3, 0.5, -0.5]))
    Y[:, j] *= 1 + eps
    home = home.copy()
    if data.draw(st.booleans()):
        home[:3, :3] *= 1 + data.draw(st.sampled_from([1e-9, 1e-7, 1e-5, -1e-3]))
    chain = _raises_with_message(lambda: sj.Chain.from_spatial(Y, home, body_poses=A))
    if chain is None:
        return
    # accepted: axes were within 1e-6 of unit length and got rescaled exactly
    Ys = chain.spatial_screws_at_zero
    for col, kind in zip(Ys.T, chain.kinds):
        nrm = np.linalg.norm(col[:3]) if kind != "prismatic" else np.linalg.norm(col[3:])
        assert abs(nrm - 1) < 1e-14
    assert np.isfinite(sj.screw_derivatives(chain, np.zeros(chain.dof), 2, "hybrid").values).all()


@fuzz(200)
@given(
    data=st.data(),
    c=chains(max_n=3),
    order=st.one_of(
        st.integers(-3, sj.MAX_ORDER + 3),
        st.sampled_from([2**31, -(2**31) - 1, 2**63, 2**80]),
        st.floats(0, 9),
        st.booleans(),
        st.none(),
        st.text(max_size=2),
    ),
)
def test_orders_at_and_past_the_limits(data, c, order):
    chain = c[0]
    n = chain.dof
    q = np.zeros(n)
    valid = isinstance(order, int) and not isinstance(order, bool) and 1 <= order <= sj.MAX_ORDER
    for fn in (
        lambda: sj.screw_derivatives(chain, q, order, data.draw(st.sampled_from(FRAMES))).values,
        lambda: sj.jacobian_derivative(chain, q, order),
        lambda: sj.fk_derivatives(chain, q, order).values,
    ):
        result = _raises_with_message(fn)
        if valid:
            assert result is not None and np.isfinite(result).all()
        elif not isinstance(order, bool):
            assert result is None
    zero_ok = isinstance(order, int) and not isinstance(order, bool) and 0 <= order <= sj.MAX_ORDER
    for fn in (
        lambda: sj.fk_taylor(chain, q, q, order),
        lambda: sj.screw_taylor(chain, q, q, order),
        lambda: sj.motion_space(chain, q, order).basis,
    ):
        result = _raises_with_message(fn)
        if zero_ok:
            assert result is not None
        elif not isinstance(order, bool):
            assert result is None
    # time orders: qs rows 1..MAX_ORDER + 3
    rows = data.draw(st.integers(0, sj.MAX_ORDER + 3))
    qs = np.zeros((rows, n))
    V = _raises_with_message(lambda: sj.twist_derivatives(chain, qs))
    assert (V is not None) == (2 <= rows <= sj.MAX_ORDER + 2)
    Jt = _raises_with_message(lambda: sj.jacobian_time_derivatives(chain, qs))
    assert (Jt is not None) == (1 <= rows <= sj.MAX_ORDER + 1)


@fuzz(150)
@given(data=st.data(), c=chains(max_n=3), bad=special)
def test_nan_and_inf_are_refused_everywhere(data, c, bad):
    chain = c[0]
    n = chain.dof
    q = np.zeros(n)
    q_bad = q.copy()
    q_bad[data.draw(st.integers(0, n - 1))] = bad
    qs_bad = np.zeros((3, n))
    qs_bad[data.draw(st.integers(0, 2)), data.draw(st.integers(0, n - 1))] = bad
    finite_input = math.isfinite(bad)
    calls = [
        lambda: sj.fk(chain, q_bad),
        lambda: sj.jacobian(chain, np.stack([q, q_bad]), "body", num_threads=2),
        lambda: sj.screw_derivatives(chain, q_bad, 2, "hybrid").values,
        lambda: sj.fk_derivatives(chain, q_bad, 2).values,
        lambda: sj.fk_taylor(chain, q, q_bad, 2),
        lambda: sj.screw_taylor(chain, q_bad, q, 2),
        lambda: sj.twist_derivatives(chain, qs_bad),
        lambda: sj.point_derivatives(chain, qs_bad, point=[0, 0, bad]),
        lambda: sj.jacobian_time_derivatives(chain, qs_bad),
        lambda: sj.inverse_kinematics_derivatives(
            chain, q, np.full((1, 6), bad), mode="least_squares"
        ),
    ]
    for fn in calls:
        result = _raises_with_message(fn)
        if not finite_input:
            assert result is None
        elif result is not None and abs(bad) < 1e300:
            assert np.isfinite(result).all()
