"""Thread stress: Python threads share one Chain and call every function at once.

Each of 8 threads gets its own inputs, calls every public function of screwjet on the one
shared Chain (the compute calls release the GIL, so the C++ work overlaps; batch calls
start worker threads of their own), in a thread-specific shuffled order, several rounds,
and must get exactly what a serial call returns. The Chain is immutable and every result
is a new array; the workspaces behind a call are pooled per chain and never shared.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
import screwjet as sj

pytestmark = pytest.mark.threads

THREADS = 8
ROUNDS = 3
FRAMES = ("spatial", "body", "hybrid")


def _revolute(axis, point):
    axis = np.asarray(axis, float)
    return np.concatenate([axis, np.cross(point, axis)])


def _loop():
    z = np.array([0.0, 0.0, 1.0])
    return sj.Loop.from_spatial(np.column_stack([_revolute(z, [x, 0, 0]) for x in (0, 1, 3, 2)]))


LOOP = _loop()


def _flatten(result):
    """Arrays (and plain values) of any screwjet result, for comparison."""
    if isinstance(result, np.ndarray):
        return [result]
    if isinstance(result, (sj.ScrewDerivatives, sj.FkDerivatives)):
        return [result.values, result.index, result.dense()]
    if isinstance(result, (sj.LieClosure, sj.MotionSpace)):
        return [result.basis, result.dim, getattr(result, "kind", None)]
    if isinstance(result, sj.SingularityEscape):
        return [result.rank, result.directions, result.forms, result.sides, result.kernel]
    if isinstance(result, sj.LocalMobility):
        return [result.first_order_dof, result.dof, result.kind, result.kernel, *result.branches]
    return [result]


def _calls(chain, seed):
    """(name, thunk) for every public function, with inputs drawn from seed."""
    rng = np.random.default_rng(seed)
    n = chain.dof
    q = rng.uniform(-2.5, 2.5, n)
    Q = rng.uniform(-2.5, 2.5, (5, n))
    qs = np.vstack([q, rng.uniform(-1, 1, (5, n))])
    QS = np.stack([np.vstack([Q[b], rng.uniform(-1, 1, (4, n))]) for b in range(5)])
    dq = 0.05 * rng.standard_normal(n)
    X1, X2 = rng.standard_normal(6), rng.standard_normal(6)
    T = sj.fk(chain, q)
    body = int(rng.integers(0, n))
    calls = [
        ("fk", lambda: sj.fk(chain, q)),
        ("fk batch", lambda: sj.fk(chain, Q, num_threads=2)),
        ("body_poses", lambda: sj.body_poses(chain, Q, num_threads=3)),
        ("fk_derivatives", lambda: sj.fk_derivatives(chain, q, 3)),
        ("fk_derivatives batch", lambda: sj.fk_derivatives(chain, Q, 2, body=body, num_threads=2)),
        ("fk_taylor", lambda: sj.fk_taylor(chain, q, dq, 4)),
        ("fk_taylor terms", lambda: sj.fk_taylor(chain, q, dq, 3, terms=True)),
        ("point_derivatives", lambda: sj.point_derivatives(chain, qs, point=[0, 0, 0.1])),
        ("point_derivatives batch", lambda: sj.point_derivatives(chain, QS, num_threads=2)),
        (
            "inverse_kinematics_derivatives",
            lambda: sj.inverse_kinematics_derivatives(
                chain, q, sj.twist_derivatives(chain, qs)[:3], mode="least_squares"
            ),
        ),
        ("motion_space", lambda: sj.motion_space(chain, q, 2)),
        ("singularity_escape", lambda: sj.singularity_escape(chain, np.zeros(n), task="position")),
        ("lie_closure", lambda: sj.lie_closure(sj.jacobian(chain, q)[:, :3])),
        ("local_mobility", lambda: sj.local_mobility(LOOP, np.zeros(4), order=3)),
        ("lie_bracket", lambda: sj.lie_bracket(X1, X2)),
        (
            "ad/adjoint/hat/vee/skew",
            lambda: np.concatenate(
                [
                    sj.ad_matrix(X1).ravel(),
                    sj.adjoint_matrix(T).ravel(),
                    sj.hat(X1).ravel(),
                    sj.vee(sj.hat(X2)).ravel(),
                    sj.skew(X1[:3]).ravel(),
                    sj.exp_screw(np.r_[X1[:3] / np.linalg.norm(X1[:3]), X1[3:]], 0.3).ravel(),
                    sj.se3_inverse(T).ravel(),
                ]
            ),
        ),
        ("derivative_index", lambda: sj.derivative_index(n, 2, "body")),
        (
            "entry_count",
            lambda: np.array([sj.entry_count(n, v, f) for v in range(4) for f in FRAMES]),
        ),
    ]
    for frame in FRAMES:
        calls += [
            (f"jacobian {frame}", lambda f=frame: sj.jacobian(chain, Q, f, num_threads=2)),
            (f"jacobian body {frame}", lambda f=frame: sj.jacobian(chain, q, f, body=body)),
            (f"screw_derivatives {frame}", lambda f=frame: sj.screw_derivatives(chain, q, 3, f)),
            (
                f"screw_derivatives batch {frame}",
                lambda f=frame: sj.screw_derivatives(chain, Q, 2, f, body=body, num_threads=2),
            ),
            (
                f"jacobian_derivative {frame}",
                lambda f=frame: sj.jacobian_derivative(chain, q, 2, f),
            ),
            (f"screw_taylor {frame}", lambda f=frame: sj.screw_taylor(chain, q, dq, 3, f)),
            (f"twist_derivatives {frame}", lambda f=frame: sj.twist_derivatives(chain, qs, f)),
            (
                f"twist_derivatives all {frame}",
                lambda f=frame: sj.twist_derivatives(chain, QS, f, all_bodies=True, num_threads=2),
            ),
            (
                f"twist_derivatives_closed_form {frame}",
                lambda f=frame: sj.twist_derivatives_closed_form(chain, qs[:5], f),
            ),
            (
                f"jacobian_time_derivatives {frame}",
                lambda f=frame: sj.jacobian_time_derivatives(
                    chain, QS[:, :4], f, body=body, num_threads=2
                ),
            ),
        ]
    return calls


def _assert_same(expected, got, name):
    a, b = _flatten(expected), _flatten(got)
    assert len(a) == len(b), name
    for x, y in zip(a, b):
        if isinstance(x, np.ndarray):
            # C++ results are deterministic bit for bit; numpy linear algebra (the Python
            # mechanism functions) may round differently between threads.
            np.testing.assert_allclose(y, x, rtol=1e-12, atol=1e-12, err_msg=name)
        else:
            assert x == y, name


def _stress(chain):
    serial = {}
    for t in range(THREADS):
        serial[t] = {name: fn() for name, fn in _calls(chain, 1000 + t)}
    barrier = threading.Barrier(THREADS)
    errors: list[BaseException] = []

    def worker(t):
        try:
            calls = _calls(chain, 1000 + t)
            order = np.random.default_rng(t).permutation(len(calls))
            barrier.wait(timeout=60)
            for _ in range(ROUNDS):
                for k in order:
                    name, fn = calls[k]
                    _assert_same(serial[t][name], fn(), f"thread {t}: {name}")
        except BaseException as e:  # noqa: BLE001 - reported in the main thread
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(t,)) for t in range(THREADS)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=300)
        assert not th.is_alive(), "a thread hung"
    if errors:
        raise errors[0]


def test_every_function_from_many_threads_panda():
    _stress(sj.models.panda())


def test_every_function_from_many_threads_mixed_chain():
    rng = np.random.default_rng(11)
    import reference as ref

    Y, home, A, _ = ref.random_chain(
        rng, 5, ["revolute", "prismatic", "helical", "revolute", "revolute"]
    )
    _stress(sj.Chain.from_spatial(Y, home, body_poses=A))


def test_chain_shared_while_memory_limit_refuses():
    """A refused call (ValueError) in one thread leaves the others' results intact."""
    chain = sj.models.panda()
    q = sj.models.PANDA_READY
    expected = sj.screw_derivatives(chain, q, 2).values
    errors: list[BaseException] = []

    def good():
        try:
            for _ in range(50):
                np.testing.assert_array_equal(sj.screw_derivatives(chain, q, 2).values, expected)
        except BaseException as e:  # noqa: BLE001 - reported in the main thread
            errors.append(e)

    def refused():
        try:
            for _ in range(50):
                with pytest.raises(ValueError, match="over the limit"):
                    sj.screw_derivatives(chain, q, 2).dense(max_bytes=100)
        except BaseException as e:  # noqa: BLE001 - reported in the main thread
            errors.append(e)

    threads = [threading.Thread(target=good if t % 2 else refused) for t in range(6)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
    assert not errors, errors[0]
