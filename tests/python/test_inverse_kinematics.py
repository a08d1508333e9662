"""Higher-order inverse kinematics: forward/inverse round trips and the singular cases."""

from __future__ import annotations

import numpy as np
import pytest
import screwjet as sj
from conftest import FRAMES, get_case


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("name", ["spatial_6R", "panda", "random_7"])
def test_round_trip_recovers_joint_derivatives(name, frame):
    """q', ..., q'''' -> twists -> inverse kinematics -> the same q', ..., q''''."""
    case = get_case(name)
    rng = np.random.default_rng(3)
    qs = np.vstack([case.q, rng.uniform(-1, 1, size=(4, case.n))])
    twists = sj.twist_derivatives(case.chain, qs, frame)  # V, V', V'', V'''
    if case.n == 6:
        recovered = sj.inverse_kinematics_derivatives(case.chain, case.q, twists, frame)
        np.testing.assert_allclose(recovered, qs[1:], atol=1e-9)
        return
    # Redundant: the minimum-norm solution realises the twists; with the null-space term
    # set to the true q^(m) it recovers them exactly.
    minimum = sj.inverse_kinematics_derivatives(case.chain, case.q, twists, frame)
    np.testing.assert_allclose(
        sj.twist_derivatives(case.chain, np.vstack([case.q, minimum, np.zeros(case.n)]), frame)[:4],
        twists,
        atol=1e-9,
    )
    recovered = sj.inverse_kinematics_derivatives(
        case.chain, case.q, twists, frame, null_space=qs[1:]
    )
    np.testing.assert_allclose(recovered, qs[1:], atol=1e-9)


def test_minimum_norm_velocity_is_pseudo_inverse(panda_case):
    twist = np.array([0.1, -0.2, 0.3, 0.05, 0.0, -0.1])
    qd = sj.inverse_kinematics_derivatives(panda_case.chain, panda_case.q, twist[None])
    J = sj.jacobian(panda_case.chain, panda_case.q)
    np.testing.assert_allclose(qd[0], np.linalg.pinv(J) @ twist, atol=1e-12)


def stretched_planar_arm():
    screws = np.array([[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, -1, 0], [0, 0, 1, 0, -2, 0]], float).T
    home = np.eye(4)
    home[0, 3] = 3.0
    return sj.Chain.from_spatial(screws, home)


def test_singular_jacobian_raises_unless_least_squares():
    chain = stretched_planar_arm()
    twists = np.array([[0, 0, 0.1, 0.2, 0.0, 0.0]])
    with pytest.raises(ValueError, match=r"rank 2 < 6.*least_squares"):
        sj.inverse_kinematics_derivatives(chain, np.zeros(3), twists)
    qd = sj.inverse_kinematics_derivatives(chain, np.zeros(3), twists, mode="least_squares")
    J = sj.jacobian(chain, np.zeros(3))
    np.testing.assert_allclose(qd[0], np.linalg.lstsq(J, twists[0], rcond=None)[0], atol=1e-12)


def test_bad_input(panda_case):
    chain, q = panda_case.chain, panda_case.q
    with pytest.raises(ValueError, match=r"twists: expected shape \(n, 6\)"):
        sj.inverse_kinematics_derivatives(chain, q, np.zeros((2, 5)))
    with pytest.raises(ValueError, match="rows"):
        sj.inverse_kinematics_derivatives(chain, q, np.zeros((sj.MAX_ORDER + 2, 6)))
    with pytest.raises(ValueError, match="NaN"):
        sj.inverse_kinematics_derivatives(chain, q, np.full((2, 6), np.nan))
    with pytest.raises(ValueError, match="mode"):
        sj.inverse_kinematics_derivatives(chain, q, np.zeros((2, 6)), mode="damped")
    with pytest.raises(ValueError, match=r"null_space: expected shape \(2, 7\)"):
        sj.inverse_kinematics_derivatives(chain, q, np.zeros((2, 6)), null_space=np.zeros((2, 6)))
