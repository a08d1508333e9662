"""Twist, point and Jacobian time derivatives against Taylor-mode AD of the POE.

The oracle (taylor_ad.py) propagates truncated power series through the product of
exponentials along a polynomial joint motion: exact up to rounding, and independent of the
recursion and of the Lie-bracket formulas.
"""

from __future__ import annotations

import numpy as np
import pytest
import screwjet as sj
import taylor_ad
from conftest import CASE_NAMES, FRAMES, SMALL_CASE_NAMES, get_case


def motion(case, rows, seed=0):
    """rows x n: q, q', q'', ... at one instant (q from the case)."""
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-1.0, 1.0, size=(rows, case.n))
    qs[0] = case.q
    return qs


def assert_rel(actual, expected, rtol=1e-10):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale)


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("k", [0, 1, 2, 3, 4])
def test_twist_derivatives_match_taylor_ad(name, frame, k):
    case = get_case(name)
    qs = motion(case, k + 2, seed=k)
    expected = taylor_ad.twist_derivatives(case.Y, case.home, qs, frame)
    assert_rel(sj.twist_derivatives(case.chain, qs, frame), expected)


@pytest.mark.parametrize("name", SMALL_CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("k", [5, 6, 8])
def test_high_order_twist_derivatives(name, frame, k):
    case = get_case(name)
    qs = motion(case, k + 2, seed=k) * 0.5
    expected = taylor_ad.twist_derivatives(case.Y, case.home, qs, frame)
    assert_rel(sj.twist_derivatives(case.chain, qs, frame), expected, rtol=1e-9)


@pytest.mark.parametrize("frame", FRAMES)
def test_body_targets_and_all_bodies(mixed_case, frame):
    case = mixed_case
    qs = motion(case, 5)
    every = sj.twist_derivatives(case.chain, qs, frame, all_bodies=True)
    assert every.shape == (case.n, 4, 6)
    for r in range(case.n):
        expected = taylor_ad.twist_derivatives(case.Y, case.home, qs, frame, A=case.A, body=r)
        assert_rel(sj.twist_derivatives(case.chain, qs, frame, body=r), expected)
        assert_rel(every[r], expected)


def test_first_rows_are_twist_and_acceleration_closed_form(panda_case):
    """Row 0 is J q'; row 1 is the paper's V' = sum S_i q''_i + sum_{j<i} [S_j, S_i] q'_j q'_i."""
    case = panda_case
    qs = motion(case, 3)
    V = sj.twist_derivatives(case.chain, qs, "spatial")
    S = case.ref_jacobian("spatial")
    np.testing.assert_allclose(V[0], S @ qs[1], atol=1e-13)
    acc = S @ qs[2]
    for i in range(case.n):
        for j in range(i):
            acc += sj.lie_bracket(S[:, j], S[:, i]) * qs[1, j] * qs[1, i]
    np.testing.assert_allclose(V[1], acc, atol=1e-12)


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_closed_forms_agree_with_recursion(name, frame, k):
    case = get_case(name)
    qs = motion(case, k + 2, seed=10 + k)
    closed = sj.twist_derivatives_closed_form(case.chain, qs, frame)
    assert_rel(closed, sj.twist_derivatives(case.chain, qs, frame))


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("k", [0, 1, 3])
def test_point_derivatives_are_classical(name, k):
    case = get_case(name)
    qs = motion(case, k + 2, seed=20 + k)
    point = np.array([0.1, -0.2, 0.3])
    expected = taylor_ad.point_derivatives(case.Y, case.home, qs, point)
    got = sj.point_derivatives(case.chain, qs, point)
    assert got.shape == (k + 2, 3)
    assert_rel(got, expected)
    # The origin's classical velocity and acceleration are the hybrid twist's linear parts.
    hybrid = sj.twist_derivatives(case.chain, qs, "hybrid")
    origin = sj.point_derivatives(case.chain, qs)
    np.testing.assert_allclose(origin[1:], hybrid[:, 3:], atol=1e-12)
    np.testing.assert_allclose(origin[0], sj.fk(case.chain, qs[0])[:3, 3], atol=1e-14)


def test_spatial_linear_part_is_not_the_classical_acceleration(panda_case):
    qs = motion(panda_case, 3)
    spatial = sj.twist_derivatives(panda_case.chain, qs, "spatial")
    classical = sj.point_derivatives(panda_case.chain, qs)[2]
    assert np.abs(spatial[1, 3:] - classical).max() > 1e-3


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("k", [0, 1, 2, 4])
def test_jacobian_time_derivatives_match_taylor_ad(name, frame, k):
    case = get_case(name)
    qs = motion(case, k + 1, seed=30 + k)
    expected = taylor_ad.jacobian_time_derivatives(case.Y, case.home, qs, frame)
    got = sj.jacobian_time_derivatives(case.chain, qs, frame)
    assert got.shape == (k + 1, 6, case.n)
    assert_rel(got, expected)
    np.testing.assert_allclose(got[0], sj.jacobian(case.chain, qs[0], frame), atol=1e-14)


@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_time_derivatives_of_a_body(mixed_case, frame):
    case = mixed_case
    qs = motion(case, 3)
    for r in case.bodies():
        expected = taylor_ad.jacobian_time_derivatives(case.Y, case.home, qs, frame, case.A, r)
        assert_rel(sj.jacobian_time_derivatives(case.chain, qs, frame, body=r), expected)


@pytest.mark.parametrize("frame", FRAMES)
def test_twist_derivative_is_jacobian_rate_identity(panda_case, frame):
    """V' = J q'' + J' q' in every frame (differentiate V = J q')."""
    qs = motion(panda_case, 3)
    V = sj.twist_derivatives(panda_case.chain, qs, frame)
    J = sj.jacobian_time_derivatives(panda_case.chain, qs[:2], frame)
    np.testing.assert_allclose(V[1], J[0] @ qs[2] + J[1] @ qs[1], atol=1e-12)


@pytest.mark.parametrize("frame", FRAMES)
def test_batches_equal_loops(mixed_case, frame):
    rng = np.random.default_rng(5)
    batch = rng.uniform(-1, 1, size=(6, 4, mixed_case.n))
    for threads in (1, 2):
        V = sj.twist_derivatives(mixed_case.chain, batch, frame, num_threads=threads)
        J = sj.jacobian_time_derivatives(mixed_case.chain, batch, frame, num_threads=threads)
        P = sj.point_derivatives(mixed_case.chain, batch, num_threads=threads)
        A = sj.twist_derivatives(
            mixed_case.chain, batch, frame, all_bodies=True, num_threads=threads
        )
        for b in range(batch.shape[0]):
            np.testing.assert_array_equal(
                V[b], sj.twist_derivatives(mixed_case.chain, batch[b], frame)
            )
            np.testing.assert_array_equal(
                J[b], sj.jacobian_time_derivatives(mixed_case.chain, batch[b], frame)
            )
            np.testing.assert_array_equal(P[b], sj.point_derivatives(mixed_case.chain, batch[b]))
            np.testing.assert_array_equal(
                A[b], sj.twist_derivatives(mixed_case.chain, batch[b], frame, all_bodies=True)
            )


def _pinocchio_panda(case):
    pin = pytest.importorskip("pinocchio")
    model = pin.Model()
    parent = 0
    for r, B in enumerate(case.chain.relative_placements):
        parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(B[:3, :3], B[:3, 3]), f"j{r}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    tip = case.chain.tip
    frame_id = model.addFrame(
        pin.Frame("tip", parent, 0, pin.SE3(tip[:3, :3], tip[:3, 3]), pin.FrameType.OP_FRAME)
    )
    return pin, model, frame_id


@pytest.mark.parametrize(
    ("frame", "pin_frame"),
    [("spatial", "WORLD"), ("body", "LOCAL"), ("hybrid", "LOCAL_WORLD_ALIGNED")],
)
def test_jacobian_rate_equals_pinocchio(panda_case, frame, pin_frame):
    pin, model, frame_id = _pinocchio_panda(panda_case)
    data = model.createData()
    qs = motion(panda_case, 2)
    pin.computeJointJacobiansTimeVariation(model, data, qs[0], qs[1])
    pin.updateFramePlacements(model, data)
    rf = getattr(pin.ReferenceFrame, pin_frame)
    dJ = pin.getFrameJacobianTimeVariation(model, data, frame_id, rf)
    J = pin.getFrameJacobian(model, data, frame_id, rf)
    ours = sj.jacobian_time_derivatives(panda_case.chain, qs, frame)
    swap = np.r_[3:6, 0:3]  # Pinocchio rows are (v, w)
    np.testing.assert_allclose(ours[0], J[swap], atol=1e-12)
    np.testing.assert_allclose(ours[1], dJ[swap], atol=1e-12)


def test_bad_input():
    chain = sj.models.panda()
    with pytest.raises(ValueError, match=r"qs: expected shape \(k \+ 2, 7\)"):
        sj.twist_derivatives(chain, np.zeros((3, 6)))
    with pytest.raises(ValueError, match="rows"):
        sj.twist_derivatives(chain, np.zeros((1, 7)))
    with pytest.raises(ValueError, match="rows"):
        sj.twist_derivatives(chain, np.zeros((sj.MAX_ORDER + 3, 7)))
    with pytest.raises(ValueError, match="NaN"):
        sj.twist_derivatives(chain, np.full((3, 7), np.nan))
    with pytest.raises(ValueError, match="frame"):
        sj.twist_derivatives(chain, np.zeros((3, 7)), "inertial")
    with pytest.raises(ValueError, match="not both"):
        sj.twist_derivatives(chain, np.zeros((3, 7)), body=2, all_bodies=True)
    with pytest.raises(ValueError, match=r"point: expected shape \(3,\)"):
        sj.point_derivatives(chain, np.zeros((3, 7)), point=np.zeros(4))
    with pytest.raises(ValueError, match="rows"):
        sj.jacobian_time_derivatives(chain, np.zeros((sj.MAX_ORDER + 2, 7)))
    with pytest.raises(ValueError, match="closed forms"):
        sj.twist_derivatives_closed_form(chain, np.zeros((7, 7)))
