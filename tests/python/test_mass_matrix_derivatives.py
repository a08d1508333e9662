"""mass_matrix_derivatives(..., compact=True): a MassMatrixDerivatives result like the other
compact derivatives (read-only values, the index of its columns, dense(), pickling), checked
against finite differences of mass_matrix (an independent expectation) and the dense form."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import screwjet as sj
from conftest import get_case
from lagrange_reference import jacobian_fd, random_inertias


def build(name="mixed_RPHRP"):
    case = get_case(name)
    bodies = random_inertias(np.random.default_rng(7 + case.n), case.n)
    return case, sj.DynamicModel(case.chain, [sj.Inertia(m, c, I) for m, c, I in bodies])


def mass(model):
    return lambda x: sj.mass_matrix(model, x)


@pytest.mark.parametrize("order", [1, 2])
def test_columns_are_the_partials_named_by_the_index(order):
    case, model = build()
    r = sj.mass_matrix_derivatives(model, case.q, order, compact=True)
    assert isinstance(r, sj.MassMatrixDerivatives)
    assert (r.order, r.dof) == (order, case.n)
    m = len(r)
    assert r.values.shape == (case.n, case.n, m)
    assert r.index.shape == (m, order) and r.index.dtype == np.int64
    # the index rows are every sorted multiset of joints, each once
    rows = {tuple(b) for b in r.index}
    assert len(rows) == m
    assert all(list(b) == sorted(b) for b in rows)
    if order == 1:
        fd = jacobian_fd(mass(model), case.q)  # (n, n, n): [i, j, a] = dM_ij / dq_a
    else:
        fd = jacobian_fd(lambda x: jacobian_fd(mass(model), x), case.q, h=2e-2)
    scale = max(1.0, float(np.abs(fd).max()))
    for c, b in enumerate(r.index):
        np.testing.assert_allclose(r.values[:, :, c], fd[(..., *b)], rtol=0, atol=1e-7 * scale)


def test_the_result_is_read_only_and_its_dense_form_is_the_dense_call():
    case, model = build()
    Q = np.stack([case.q, case.q + 0.1, case.q - 0.2])
    for q in (case.q, Q):
        r = sj.mass_matrix_derivatives(model, q, 2, compact=True)
        for array in (r.values, r.index):
            with pytest.raises(ValueError, match="read-only"):
                array[...] = 0
        dense = sj.mass_matrix_derivatives(model, q, 2)
        assert r.dense().tobytes() == dense.tobytes()
        assert r.dense().shape == dense.shape == np.shape(q)[:-1] + (case.n,) * 4
    with pytest.raises(ValueError, match=r"over the limit of 100 bytes.*compact=True"):
        r.dense(max_bytes=100)


def test_pickles_and_describes_itself():
    case, model = build()
    r = sj.mass_matrix_derivatives(model, case.q, 3, compact=True)
    back = pickle.loads(pickle.dumps(r))
    assert back.values.tobytes() == r.values.tobytes()
    np.testing.assert_array_equal(back.index, r.index)
    assert back.dense().tobytes() == r.dense().tobytes()
    n = case.n
    assert repr(r) == f"MassMatrixDerivatives(order=3, dof={n}, entries={len(r)})"
    assert len(r) == math.comb(n + 2, 3)  # the sorted multisets of 3 joints
