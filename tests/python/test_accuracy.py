"""Accuracy against a 50-digit mpmath oracle (mp_reference.py): near machine precision.

Errors are normwise, max|computed - exact| / max|exact| over a block, where "exact" is the
derivative of the floating-point chain itself (its doubles converted exactly), evaluated
without the Lie-bracket recursion. python/benchmarks/accuracy.py prints the full table.
"""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref
import screwjet as sj

mpr = pytest.importorskip("mp_reference")

EPS = float(np.finfo(float).eps)
FRAMES = ("spatial", "body", "hybrid")
# Measured worst cases are ~150 eps (python/benchmarks/accuracy.py); the bound leaves room
# for other chains and platforms while still failing on any real loss of accuracy.
TOL = 2000 * EPS


def _case(seed, n, kinds=None):
    rng = np.random.default_rng(seed)
    Y, home, A, kinds = ref.random_chain(rng, n, kinds)
    chain = sj.Chain.from_spatial(Y, home, body_poses=A)
    q = rng.uniform(-np.pi, np.pi, n)
    return chain, Y, home, A, q, rng


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize(("n", "order"), [(2, 8), (3, 8), (3, 5), (4, 4)])
def test_screw_derivatives_high_order(n, order, frame):
    chain, Y, home, _, q, _ = _case(100 + 10 * n + order, n)
    d = sj.screw_derivatives(chain, q, order, frame)
    exact = mpr.screw_derivative_entries(Y, home, q, d.index, frame)
    assert mpr.rel_error(d.values, exact) < TOL


@pytest.mark.parametrize("frame", ["body", "hybrid"])
def test_screw_derivatives_of_a_body(frame):
    chain, Y, home, A, q, _ = _case(7, 4, ["helical", "revolute", "prismatic", "revolute"])
    d = sj.screw_derivatives(chain, q, 4, frame, body=2)
    exact = mpr.screw_derivative_entries(Y, home, q, d.index, frame, A=A, body=2)
    assert mpr.rel_error(d.values, exact) < TOL


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("k", [1, 3, 8])
def test_twist_and_jacobian_time_derivatives(k, frame):
    chain, Y, home, _, q, rng = _case(200 + k, 6)
    qs = np.vstack([q, rng.uniform(-1, 1, (k + 1, 6))])
    V = sj.twist_derivatives(chain, qs, frame)
    assert mpr.rel_error(V, mpr.twist_derivatives(Y, home, qs, frame)) < TOL
    J = sj.jacobian_time_derivatives(chain, qs[: k + 1], frame)
    exact = mpr.jacobian_time_derivatives(Y, home, qs[: k + 1], frame)
    for m in range(k + 1):
        assert mpr.rel_error(J[m], exact[m]) < TOL


def test_point_derivatives_match_hybrid_twists():
    chain, Y, home, _, q, rng = _case(300, 5)
    qs = np.vstack([q, rng.uniform(-1, 1, (7, 5))])
    x = sj.point_derivatives(chain, qs)
    exact = mpr.twist_derivatives(Y, home, qs, "hybrid")
    assert mpr.rel_error(x[1:], exact[:, 3:]) < TOL
    assert mpr.rel_error(x[0], mpr.fk(Y, home, q)[:3, 3]) < TOL


@pytest.mark.slow
@pytest.mark.parametrize("frame", FRAMES)
def test_200_joints_order_2(frame):
    n = 200
    chain, Y, home, _, q, rng = _case(
        3000, n, ["revolute", "prismatic", "helical"] * 66 + ["revolute"] * 2
    )
    d = sj.screw_derivatives(chain, q, 2, frame)
    assert d.values.shape == (6, sj.entry_count(n, 2, frame))
    assert np.isfinite(d.values).all()
    picks = np.concatenate([[0, len(d.index) - 1], rng.choice(len(d.index), 2, replace=False)])
    exact = mpr.screw_derivative_entries(Y, home, q, d.index[picks], frame)
    assert mpr.rel_error(d.values[:, picks], exact) < TOL


def _stretched_3r():
    z = np.array([0.0, 0.0, 1.0])
    Y = np.stack([np.concatenate([z, np.cross([x, 0, 0], z)]) for x in (0.0, 1.0, 2.0)], axis=1)
    home = np.eye(4)
    home[0, 3] = 3.0
    return sj.Chain.from_spatial(Y, home), Y, home


@pytest.mark.parametrize("offset", [0.0, 1e-12, 1e-7])
def test_near_singular_configurations_are_finite_and_accurate(offset):
    chain, Y, home = _stretched_3r()
    q = np.full(3, offset)
    rng = np.random.default_rng(5)
    for frame in FRAMES:
        d = sj.screw_derivatives(chain, q, 6, frame)
        assert np.isfinite(d.values).all()
        assert (
            mpr.rel_error(d.values, mpr.screw_derivative_entries(Y, home, q, d.index, frame)) < TOL
        )
        qs = np.vstack([q, rng.uniform(-1, 1, (6, 3))])
        V = sj.twist_derivatives(chain, qs, frame)
        assert np.isfinite(V).all()
        assert mpr.rel_error(V, mpr.twist_derivatives(Y, home, qs, frame)) < TOL
    # Everything built on them stays finite at the singularity.
    twists = sj.twist_derivatives(chain, np.vstack([q, np.ones(3), np.zeros(3)]))
    qd = sj.inverse_kinematics_derivatives(chain, q, twists[:2], mode="least_squares")
    assert np.isfinite(qd).all()
    esc = sj.singularity_escape(chain, q, task="position")
    assert np.isfinite(esc.directions).all()
    assert np.isfinite(sj.fk_derivatives(chain, q, 4).values).all()


def test_panda_singular_home():
    chain = sj.models.panda()
    q = np.zeros(7)
    assert np.linalg.matrix_rank(sj.jacobian(chain, q)) < 6
    for frame in FRAMES:
        for order in (1, 2, 3):
            assert np.isfinite(sj.screw_derivatives(chain, q, order, frame).values).all()
        qs = np.vstack([q, np.random.default_rng(2).uniform(-1, 1, (9, 7))])
        assert np.isfinite(sj.twist_derivatives(chain, qs, frame)).all()
        assert np.isfinite(sj.jacobian_time_derivatives(chain, qs[:9], frame)).all()
