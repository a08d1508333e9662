"""Derivatives of the kinematic mapping and the Taylor polynomials of fk and of the screws."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import reference as ref
import screwjet as sj
import taylor_ad
from conftest import CASE_NAMES, FRAMES, SMALL_CASE_NAMES, get_case


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("order", [1, 2, 3])
def test_fk_derivatives_match_reference(name, order):
    case = get_case(name)
    d = sj.fk_derivatives(case.chain, case.q, order)
    assert d.values.shape == (4, 4, math.comb(case.n + order - 1, order))
    assert d.index.shape == (len(d), order)
    for c, b in enumerate(d.index):
        expected = ref.fk_derivative(case.Y, case.home, case.q, tuple(b))
        np.testing.assert_allclose(d.values[:, :, c], expected, atol=1e-11)
    dense = d.dense()
    assert dense.shape == (4, 4) + (case.n,) * order
    for a in itertools.islice(itertools.product(range(case.n), repeat=order), 50):
        np.testing.assert_allclose(
            dense[(slice(None), slice(None), *a)],
            ref.fk_derivative(case.Y, case.home, case.q, a),
            atol=1e-11,
        )


@pytest.mark.parametrize("name", SMALL_CASE_NAMES)
def test_fk_derivatives_high_order(name):
    case = get_case(name)
    d = sj.fk_derivatives(case.chain, case.q, 6)
    for c in range(0, len(d), max(1, len(d) // 10)):
        b = tuple(d.index[c])
        np.testing.assert_allclose(
            d.values[:, :, c], ref.fk_derivative(case.Y, case.home, case.q, b), atol=1e-10
        )


def test_fk_derivatives_index_is_colex_multisets():
    chain = sj.models.panda()
    index = sj.fk_derivatives(chain, sj.models.PANDA_READY, 2).index
    keys = [tuple(reversed(row)) for row in index]
    assert keys == sorted(keys)
    assert all(row[0] <= row[1] for row in index)


@pytest.mark.parametrize("name", ["planar_3R", "mixed_RPHRP", "panda", "random_7"])
@pytest.mark.parametrize("order", [1, 2, 3, 4, 5])
def test_fk_taylor_error_falls_like_step_power(name, order):
    case = get_case(name)
    rng = np.random.default_rng(order)
    direction = rng.standard_normal(case.n)
    direction /= np.linalg.norm(direction)
    errors = []
    steps = [0.2, 0.1, 0.05]
    for h in steps:
        exact = ref.fk_spatial(case.Y, case.home, case.q + h * direction)
        errors.append(np.abs(sj.fk_taylor(case.chain, case.q, h * direction, order) - exact).max())
    slopes = np.diff(np.log(errors)) / np.diff(np.log(steps))
    assert np.all(slopes > order + 0.6), (errors, slopes)


@pytest.mark.parametrize("name", ["mixed_HRP", "panda"])
def test_fk_taylor_terms_are_directional_derivatives(name):
    """The degree-d term is d^d/dt^d f(q + t dq) / d! at t = 0 (Taylor-mode AD)."""
    case = get_case(name)
    dq = np.linspace(-0.3, 0.4, case.n)
    order = 5
    terms = sj.fk_taylor(case.chain, case.q, dq, order, terms=True)
    qs = np.zeros((order + 1, case.n))
    qs[0], qs[1] = case.q, dq
    series = taylor_ad.pose_series(case.Y, case.home, taylor_ad.motion_series(qs, order), case.n)[
        -1
    ]
    np.testing.assert_allclose(terms, series, atol=1e-12)
    np.testing.assert_allclose(terms.sum(axis=0), sj.fk_taylor(case.chain, case.q, dq, order))
    batch = sj.fk_taylor(case.chain, case.q, np.stack([dq, 2 * dq]), order)
    np.testing.assert_allclose(batch[1], sj.fk_taylor(case.chain, case.q, 2 * dq, order))


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
def test_screw_taylor_matches_directional_series(name, frame):
    case = get_case(name)
    dq = np.linspace(0.2, -0.1, case.n)
    order = 4
    series = taylor_ad.directional_screw_derivatives(case.Y, case.home, case.q, dq, order, frame)
    expected = sum(series[v] / math.factorial(v) for v in range(order + 1))
    np.testing.assert_allclose(
        sj.screw_taylor(case.chain, case.q, dq, order, frame), expected, atol=1e-11
    )


@pytest.mark.parametrize("frame", FRAMES)
def test_screw_taylor_converges_to_the_shifted_jacobian(frame):
    case = get_case("spatial_6R")
    dq = np.full(case.n, 0.05)
    errors = [
        np.abs(
            sj.screw_taylor(case.chain, case.q, dq, k, frame)
            - sj.jacobian(case.chain, case.q + dq, frame)
        ).max()
        for k in range(5)
    ]
    assert all(b < a for a, b in itertools.pairwise(errors))
    assert errors[-1] < 1e-6


@pytest.mark.parametrize("name", CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_partial_derivatives_match_directional_taylor_ad(name, frame, order):
    """Full contraction of the dense tensor = d^v/dt^v X(q + t d): an AD check of the brackets."""
    case = get_case(name)
    d = np.random.default_rng(order).uniform(-1, 1, case.n)
    expected = taylor_ad.directional_screw_derivatives(case.Y, case.home, case.q, d, order, frame)
    D = sj.jacobian_derivative(case.chain, case.q, order, frame)
    contracted = D
    for _ in range(order):
        contracted = contracted @ d
    scale = max(1.0, np.abs(expected[order]).max())
    np.testing.assert_allclose(contracted, expected[order], rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("name", SMALL_CASE_NAMES)
@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("order", [5, 6, 7, 8])
def test_high_order_partials_match_directional_taylor_ad(name, frame, order):
    case = get_case(name)
    d = np.random.default_rng(order).uniform(-1, 1, case.n)
    expected = taylor_ad.directional_screw_derivatives(case.Y, case.home, case.q, d, order, frame)
    contracted = sj.jacobian_derivative(case.chain, case.q, order, frame)
    for _ in range(order):
        contracted = contracted @ d
    scale = max(1.0, np.abs(expected[order]).max())
    np.testing.assert_allclose(contracted, expected[order], rtol=0, atol=1e-10 * scale)


def test_bad_input():
    chain = sj.models.panda()
    q = sj.models.PANDA_READY
    with pytest.raises(ValueError, match="order"):
        sj.fk_derivatives(chain, q, 0)
    with pytest.raises(ValueError, match="order"):
        sj.fk_taylor(chain, q, q, sj.MAX_ORDER + 1)
    with pytest.raises(ValueError, match=r"dq: expected shape \(7,\)"):
        sj.fk_taylor(chain, q, np.zeros(6), 2)
    with pytest.raises(ValueError, match="NaN"):
        sj.fk_taylor(chain, q, np.full(7, np.inf), 2)
    with pytest.raises(ValueError, match="order"):
        sj.screw_taylor(chain, q, q, -1)
    with pytest.raises(ValueError, match="limit"):
        sj.fk_derivatives(chain, q, 2).dense(max_bytes=100)
