"""sj.inverse_dynamics_second_derivatives against independent oracles.

- central differences (order 4) of sj.inverse_dynamics_derivatives and of sj.mass_matrix, on
  chains (the Panda, a random 10-joint chain) and random trees;
- central differences of Pinocchio's computeRNEADerivatives and crba on the Panda (Pinocchio's
  own second-order derivatives are C++ only: cpp/bench/bench_dynamics_second_derivatives.cpp
  checks screwjet against them before timing);
- the identities: d2tau_dq2 symmetric in (j, k), d2tau_dqd2 symmetric, free of q' and q'' and
  the Christoffel combination of dM/dq, dM_dq symmetric in (i, j) and equal to
  mass_matrix_derivatives(order=1), structural zeros of joints on different branches;
- batches, threads and bad input.
"""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref
import screwjet as sj
from conftest import get_case
from lagrange_reference import random_inertias


def assert_rel(actual, expected, rtol):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale)


def difference(fun, x, h=1e-3):
    """(..., len(x)): order-4 central differences of fun along every coordinate, stacked last."""
    out = []
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = h
        out.append((-fun(x + 2 * e) + 8 * fun(x + e) - 8 * fun(x - e) + fun(x - 2 * e)) / (12 * h))
    return np.stack(out, axis=-1)


def inertias(n, seed):
    bodies = random_inertias(np.random.default_rng(seed), n)
    return [sj.Inertia(m, c, I) for m, c, I in bodies], bodies


def chain_model(name, seed=0):
    case = get_case(name)
    return sj.DynamicModel(case.chain, inertias(case.n, 500 + seed)[0])


def random_chain_model(n=10, seed=3):
    rng = np.random.default_rng(seed)
    Y, home, A, kinds = ref.random_chain(rng, n)
    chain = sj.Chain.from_spatial(Y, home, body_poses=A, kinds=kinds)
    return sj.DynamicModel(chain, inertias(n, seed)[0])


def random_tree_model(n=9, seed=4):
    rng = np.random.default_rng(seed)
    Y, _, A, kinds = ref.random_chain(rng, n)
    parents = [int(rng.integers(-1, r)) if r else -1 for r in range(n)]
    tree = sj.Tree.from_spatial(parents, Y, body_poses=A, kinds=kinds)
    return sj.DynamicModel(tree, inertias(n, seed)[0]), parents


def state(n, seed):
    return np.random.default_rng(seed).uniform(-1.2, 1.2, size=(3, n))


def expected_by_differences(model, q, qd, qdd):
    """The four tensors from differences of the first-order derivatives and of M."""

    def first(x, v):
        return sj.inverse_dynamics_derivatives(model, x, v, qdd)

    d2q = difference(lambda x: first(x, qd)[0], q)  # [i, j, k] = d/dq_k (d tau_i / dq_j)
    d2v = difference(lambda v: first(q, v)[1], qd)
    # [i, k, j] = d/dq_j (d tau_i / dq'_k): swap to [i, j (q), k (q')]
    d2qv = difference(lambda x: first(x, qd)[1], q).transpose(0, 2, 1)
    dM = difference(lambda x: sj.mass_matrix(model, x), q)
    return d2q, d2v, d2qv, dM


MODELS = {
    "panda": lambda: chain_model("panda"),
    "mixed_RPHRP": lambda: chain_model("mixed_RPHRP", 1),
    "random_chain_10": random_chain_model,
    "random_tree_9": lambda: random_tree_model()[0],
    "random_tree_12": lambda: random_tree_model(12, 8)[0],
}


@pytest.mark.parametrize("name", list(MODELS))
def test_matches_differences_of_the_first_derivatives_and_of_the_mass_matrix(name):
    model = MODELS[name]()
    q, qd, qdd = state(model.dof, 11)
    ours = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd)
    expected = expected_by_differences(model, q, qd, qdd)
    for what, a, b in zip(("d2tau_dq2", "d2tau_dqd2", "d2tau_dq_dqd", "dM_dq"), ours, expected):
        assert a.shape == (model.dof,) * 3, what
        assert_rel(a, b, 1e-7)


@pytest.mark.parametrize("name", list(MODELS))
def test_identities(name):
    model = MODELS[name]()
    n = model.dof
    q, qd, qdd = state(n, 12)
    d2q, d2v, d2qv, dM = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd)
    np.testing.assert_allclose(d2q, d2q.transpose(0, 2, 1), rtol=0, atol=1e-10 * abs(d2q).max())
    np.testing.assert_allclose(d2v, d2v.transpose(0, 2, 1), rtol=0, atol=1e-12 * abs(d2v).max())
    np.testing.assert_allclose(dM, dM.transpose(1, 0, 2), rtol=0, atol=1e-12 * abs(dM).max())
    # tau is quadratic in q': its second q'-derivative is the Christoffel combination of dM/dq,
    # and depends on q only
    assert_rel(d2v, dM + dM.transpose(0, 2, 1) - dM.transpose(2, 1, 0), 1e-12)
    other = sj.inverse_dynamics_second_derivatives(model, q, 3 * qd + 1, -2 * qdd)
    assert_rel(other[1], d2v, 1e-12)
    assert_rel(other[3], dM, 1e-12)
    # d tau / dq' is linear in q' (d2v q'), so its q-derivative d2qv is too, and free of q''
    dv = sj.inverse_dynamics_derivatives(model, q, qd, qdd)[1]
    assert_rel(np.einsum("ijk,k->ij", d2v, qd), dv, 1e-12)
    scaled = sj.inverse_dynamics_second_derivatives(model, q, 3 * qd, -2 * qdd)[2]
    assert_rel(scaled, 3 * d2qv, 1e-11)
    rest = sj.inverse_dynamics_second_derivatives(model, q, 0 * qd, qdd)[2]
    np.testing.assert_array_equal(rest, 0.0)
    # dM/dq is the mass-matrix derivative of order 1
    assert_rel(dM, sj.mass_matrix_derivatives(model, q, 1), 1e-12)
    # tau is linear in q'': d^2 tau / dq_j dq''_k = dM_ij / dq_k is in dM_dq, and d tau / dq
    # changes with q'' by exactly that
    dq_a = sj.inverse_dynamics_derivatives(model, q, qd, qdd)[0]
    dq_b = sj.inverse_dynamics_derivatives(model, q, qd, qdd + 1.0)[0]
    assert_rel(dq_b - dq_a, np.einsum("ikj,k->ij", dM, np.ones(n)), 1e-10)


def test_a_tree_has_zeros_between_branches():
    model, parents = random_tree_model(12, 8)
    n = model.dof

    def support(r):
        out = set()
        while r >= 0:
            out.add(r)
            r = parents[r]
        return out

    def related(a, b):
        return a in support(b) or b in support(a)

    q, qd, qdd = state(n, 13)
    tensors = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd)
    unrelated = 0
    for i in range(n):
        for j in range(n):
            for k in range(n):
                if not (related(i, j) and related(j, k) and related(i, k)):
                    unrelated += 1
                    for T in tensors:
                        assert T[i, j, k] == 0.0, (i, j, k)
    assert unrelated > 0


def test_batches_and_threads_equal_single_calls():
    model = random_chain_model(7, 21)
    n = model.dof
    rng = np.random.default_rng(22)
    q, qd, qdd = rng.uniform(-1, 1, size=(3, 5, n))
    batch = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd)
    threaded = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd, num_threads=2)
    for b in range(5):
        single = sj.inverse_dynamics_second_derivatives(model, q[b], qd[b], qdd[b])
        for T, Tt, S in zip(batch, threaded, single):
            assert T.shape == (5, n, n, n)
            np.testing.assert_array_equal(T[b], S)
            np.testing.assert_array_equal(Tt[b], S)
    empty = sj.inverse_dynamics_second_derivatives(model, q[:0], qd[:0], qdd[:0])
    assert all(T.shape == (0, n, n, n) for T in empty)


def test_bad_input_is_named():
    model = chain_model("mixed_RPHRP")
    n = model.dof
    z = np.zeros(n)
    with pytest.raises(ValueError, match="qd"):
        sj.inverse_dynamics_second_derivatives(model, z, np.zeros(n + 1), z)
    with pytest.raises(ValueError, match="qdd"):
        sj.inverse_dynamics_second_derivatives(model, z, z, np.zeros((2, n)))
    bad = z.copy()
    bad[1] = np.nan
    with pytest.raises(ValueError, match="q"):
        sj.inverse_dynamics_second_derivatives(model, bad, z, z)
    with pytest.raises(TypeError, match="model"):
        sj.inverse_dynamics_second_derivatives(get_case("mixed_RPHRP").chain, z, z, z)


def test_refuses_results_over_the_memory_limit():
    model = random_chain_model(10, 3)
    z = np.zeros((50, 10))
    old = sj.get_memory_limit()
    try:
        sj.set_memory_limit(100_000)
        with pytest.raises(ValueError, match="memory limit"):
            sj.inverse_dynamics_second_derivatives(model, z, z, z)
    finally:
        sj.set_memory_limit(old)


def test_workspaces_are_pooled_with_the_model():
    """The second-order workspace (four (n n, n) tensors, 4 n^3 doubles) goes back to the model's
    pool after a call, as the other dynamics calls' DynamicsData do, and repeated calls reuse it:
    the idle pooled bytes grow by it once and then stay put. A reused workspace gives the
    numbers a new model's gives."""
    n = 12
    model = random_chain_model(n, 5)
    tensors = 4 * n**3 * 8
    before = sj._core._pooled_bytes()
    q, qd, qdd = state(n, 21)
    first = sj.inverse_dynamics_second_derivatives(model, qd, q, qdd)
    held = sj._core._pooled_bytes() - before
    assert held >= tensors
    for _ in range(3):
        again = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd)
        assert sj._core._pooled_bytes() - before == held
    fresh = sj.inverse_dynamics_second_derivatives(random_chain_model(n, 5), q, qd, qdd)
    for a, b in zip(again, fresh):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(first[0], again[0])
    del model
    # Two threads lease two workspaces; a tree's structural zeros survive reuse.
    tree, _ = random_tree_model(9, 6)
    batch = np.random.default_rng(22).uniform(-1.2, 1.2, size=(3, 5, 9))
    sj.inverse_dynamics_second_derivatives(tree, *batch[:, ::-1], num_threads=2)
    got = sj.inverse_dynamics_second_derivatives(tree, *batch, num_threads=2)
    fresh = sj.inverse_dynamics_second_derivatives(random_tree_model(9, 6)[0], *batch)
    for a, b in zip(got, fresh):
        np.testing.assert_array_equal(a, b)


def pinocchio_panda():
    pin = pytest.importorskip("pinocchio")
    case = get_case("panda")
    sj_inertias, bodies = inertias(case.n, 500)
    model = sj.DynamicModel(case.chain, sj_inertias)
    pm = pin.Model()
    parent = 0
    for r in range(case.n):
        placement = pin.SE3(np.asarray(case.chain.relative_placements[r]))
        parent = pm.addJoint(parent, pin.JointModelRZ(), placement, f"j{r}")
        m, c, I = bodies[r]
        pm.appendBodyToJoint(parent, pin.Inertia(m, c, I), pin.SE3.Identity())
    return model, pm, pm.createData()


def test_panda_matches_differences_of_pinocchio():
    pin = pytest.importorskip("pinocchio")
    model, pm, pd = pinocchio_panda()
    n = model.dof
    q, qd, qdd = state(n, 14)

    def first(x, v):
        dq, dv, _ = pin.computeRNEADerivatives(pm, pd, x, v, qdd)
        return np.array(dq), np.array(dv)

    np.testing.assert_allclose(
        first(q, qd)[0], sj.inverse_dynamics_derivatives(model, q, qd, qdd)[0], atol=1e-9
    )
    d2q, d2v, d2qv, dM = sj.inverse_dynamics_second_derivatives(model, q, qd, qdd)
    assert_rel(d2q, difference(lambda x: first(x, qd)[0], q), 1e-7)
    assert_rel(d2v, difference(lambda v: first(q, v)[1], qd), 1e-7)
    assert_rel(d2qv, difference(lambda x: first(x, qd)[1], q).transpose(0, 2, 1), 1e-7)

    def mass(x):
        M = pin.crba(pm, pd, x)
        return np.triu(M) + np.triu(M, 1).T

    assert_rel(dM, difference(mass, q), 1e-7)
