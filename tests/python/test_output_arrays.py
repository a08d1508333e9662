"""jacobian_derivative(..., out=): results written into the caller's array."""

from __future__ import annotations

import numpy as np
import pytest
import screwjet as sj


@pytest.fixture(scope="module")
def panda():
    return sj.models.panda()


@pytest.mark.parametrize("frame", ["spatial", "body", "hybrid"])
@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("batch", [None, 9])
@pytest.mark.parametrize("num_threads", [1, 2])
def test_out_holds_what_a_new_array_would(panda, frame, order, batch, num_threads):
    rng = np.random.default_rng(order * 10 + (batch or 0))
    q = rng.uniform(-3, 3, 7 if batch is None else (batch, 7))
    expected = sj.jacobian_derivative(panda, q, order, frame)
    out = np.full(expected.shape, np.nan)
    got = sj.jacobian_derivative(panda, q, order, frame, None, None, num_threads, out)
    assert got is out
    np.testing.assert_array_equal(out, expected)


def test_out_is_overwritten_on_reuse(panda):
    rng = np.random.default_rng(1)
    q1, q2 = rng.uniform(-3, 3, (2, 4, 7))
    out = np.empty((4, 6, 7, 7))
    sj.jacobian_derivative(panda, q1, 1, out=out)
    sj.jacobian_derivative(panda, q2, 1, out=out)
    np.testing.assert_array_equal(out, sj.jacobian_derivative(panda, q2, 1))


def test_out_is_not_held_to_max_bytes(panda):
    q = np.zeros(7)
    with pytest.raises(ValueError, match="over the limit"):
        sj.jacobian_derivative(panda, q, 1, max_bytes=100)
    out = np.empty((6, 7, 7))
    sj.jacobian_derivative(panda, q, 1, max_bytes=100, out=out)  # nothing is allocated
    np.testing.assert_array_equal(out, sj.jacobian_derivative(panda, q, 1))


def read_only(shape):
    a = np.empty(shape)
    a.flags.writeable = False
    return a


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: np.empty((3, 6, 7, 6)),
            r"shape \(3, 6, 7, 7\), got a float64 array of shape \(3, 6, 7, 6\)",
        ),
        (lambda: np.empty((6, 7, 7)), r"got a float64 array of shape \(6, 7, 7\)"),
        (lambda: np.empty((3, 6, 7, 7), dtype=np.float32), "got a float32 array"),
        (lambda: np.empty((3, 6, 7, 7), order="F"), "not C-contiguous"),
        (lambda: np.empty((3, 7, 6, 7)).transpose(0, 2, 1, 3), "not C-contiguous"),
        (lambda: read_only((3, 6, 7, 7)), "read-only"),
        (lambda: np.empty((3, 6, 7, 7)).tolist(), "got list"),
    ],
)
def test_bad_out_is_a_value_error(panda, make, message):
    q = np.zeros((3, 7))
    with pytest.raises(ValueError, match=message):
        sj.jacobian_derivative(panda, q, 1, out=make())


def test_out_overlapping_q_is_refused(panda):
    buffer = np.zeros(3 * 6 * 7 * 7)
    q = buffer[:21].reshape(3, 7)  # q is read while the results are written
    with pytest.raises(ValueError, match="overlaps the input q"):
        sj.jacobian_derivative(panda, q, 1, out=buffer.reshape(3, 6, 7, 7))
