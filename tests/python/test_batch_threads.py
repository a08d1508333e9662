"""Batches (leading B axis), worker threads, and Python threads sharing one Chain."""

from __future__ import annotations

import math
import multiprocessing
import os
import pickle
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import screwjet as sj

FRAMES = ("spatial", "body", "hybrid")


def batch_of(case, rng, count=5):
    return rng.uniform(-math.pi, math.pi, size=(count, case.n))


def all_results(chain, q, num_threads=1):
    """Every value-returning function at q (single or batch), as a dict of arrays."""
    n = chain.dof
    out = {
        "fk": sj.fk(chain, q, num_threads=num_threads),
        "body_poses": sj.body_poses(chain, q, num_threads=num_threads),
    }
    for frame in FRAMES:
        for body in (None, n // 2):
            key = f"{frame}/{body}"
            out["jacobian/" + key] = sj.jacobian(chain, q, frame, body, num_threads=num_threads)
            for order in (1, 2, 3):
                d = sj.screw_derivatives(chain, q, order, frame, body, num_threads=num_threads)
                out[f"values/{key}/{order}"] = d.values
                out[f"index/{key}/{order}"] = d.index
                out[f"dense/{key}/{order}"] = d.dense()
                out[f"jd/{key}/{order}"] = sj.jacobian_derivative(
                    chain, q, order, frame, body, num_threads=num_threads
                )
    return out


def _dense_batch(chain, Q):
    """Module level, so that a forked pool worker can run it."""
    return sj.jacobian_derivative(chain, Q, 1, num_threads=2)


def assert_same(a, b):
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


class TestBatch:
    def test_batch_equals_loop_of_singles(self, case, rng):
        Q = batch_of(case, rng)
        batch = all_results(case.chain, Q)
        singles = [all_results(case.chain, q) for q in Q]
        for key, value in batch.items():
            if key.startswith("index/"):
                np.testing.assert_array_equal(value, singles[0][key])
                continue
            assert value.shape[0] == len(Q), key
            np.testing.assert_array_equal(value, np.stack([s[key] for s in singles]), err_msg=key)

    def test_batch_shapes(self, mixed_case):
        c, n = mixed_case.chain, mixed_case.n
        for B in (0, 1, 4):
            Q = np.zeros((B, n))
            assert sj.fk(c, Q).shape == (B, 4, 4)
            assert sj.body_poses(c, Q).shape == (B, n, 4, 4)
            assert sj.jacobian(c, Q).shape == (B, 6, n)
            for frame in FRAMES:
                d = sj.screw_derivatives(c, Q, 2, frame)
                m = sj.entry_count(n, 2, frame)
                assert d.values.shape == (B, 6, m)
                assert d.index.shape == (m, 3)
                assert len(d) == m
                assert d.dense().shape == (B, 6, n, n, n)
                assert sj.jacobian_derivative(c, Q, 2, frame).shape == (B, 6, n, n, n)

    def test_batch_layouts(self, mixed_case, rng):
        """Lists, Fortran order and strided views give the same batch results."""
        c = mixed_case.chain
        Q = batch_of(mixed_case, rng, 6)
        expected = sj.screw_derivatives(c, Q, 2, "hybrid").values
        variants = [Q.tolist(), np.asfortranarray(Q), np.repeat(Q, 2, axis=0)[::2]]
        for variant in variants:
            np.testing.assert_array_equal(
                sj.screw_derivatives(c, variant, 2, "hybrid").values, expected
            )
            np.testing.assert_array_equal(sj.fk(c, variant), sj.fk(c, Q))
        Q32 = Q.astype(np.float32)
        np.testing.assert_array_equal(sj.jacobian(c, Q32), sj.jacobian(c, Q32.astype(float)))

    def test_batch_row_view_and_dense_of_one_sample(self, mixed_case, rng):
        c = mixed_case.chain
        Q = batch_of(mixed_case, rng, 3)
        d = sj.screw_derivatives(c, Q, 3, "body")
        D = d.dense()
        for b in range(3):
            single = sj.screw_derivatives(c, Q[b], 3, "body")
            np.testing.assert_array_equal(d.values[b], single.values)
            np.testing.assert_array_equal(D[b], single.dense())


@pytest.mark.threads
class TestWorkerThreads:
    @pytest.mark.parametrize("num_threads", [2, 3, 8])
    def test_num_threads_equals_one(self, case, rng, num_threads):
        Q = batch_of(case, rng, 7)
        assert_same(all_results(case.chain, Q, num_threads), all_results(case.chain, Q, 1))

    def test_more_threads_than_samples(self, mixed_case, rng):
        c = mixed_case.chain
        for B in (0, 1, 2):
            Q = batch_of(mixed_case, rng, B)
            assert_same(all_results(c, Q, 16), all_results(c, Q, 1))

    def test_single_q_ignores_num_threads(self, mixed_case):
        c, q = mixed_case.chain, mixed_case.q
        assert_same(all_results(c, q, 4), all_results(c, q, 1))

    def test_pool_reused_across_sizes_and_thread_counts(self, case_by_name, rng):
        """Back-to-back batches on the persistent workers, sizes that do not split evenly into
        chunks, thread counts that grow and shrink: every row equals its single call."""
        c = case_by_name("panda").chain
        for B in (2, 3, 17, 129, 1001):
            Q = rng.uniform(-2, 2, (B, 7))
            expected = np.stack([sj.jacobian_derivative(c, q, 1) for q in Q])
            for num_threads in (2, 2, 1, 2):
                np.testing.assert_array_equal(
                    sj.jacobian_derivative(c, Q, 1, num_threads=num_threads), expected
                )

    @pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
    def test_batch_in_forked_child(self, case_by_name, rng):
        """A child forked after the parent's workers exist has none of them: its batches must
        run (on workers of its own), not wait for threads that were not forked."""
        c = case_by_name("panda").chain
        Q = rng.uniform(-2, 2, (400, 7))
        expected = sj.jacobian_derivative(c, Q, 1, num_threads=2)  # parent's workers started
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # fork with threads, 3.12+
            ctx = multiprocessing.get_context("fork")
            with ctx.Pool(1) as pool:
                result = pool.apply_async(_dense_batch, (c, Q))
                got = result.get(timeout=60)
        np.testing.assert_array_equal(got, expected)

    def test_large_batch(self, case_by_name, rng):
        c = case_by_name("panda")
        Q = rng.uniform(-2, 2, (200, 7))
        for frame in FRAMES:
            np.testing.assert_array_equal(
                sj.screw_derivatives(c.chain, Q, 4, frame, num_threads=4).values,
                sj.screw_derivatives(c.chain, Q, 4, frame).values,
            )


@pytest.mark.threads
class TestPythonThreads:
    """Several Python threads share one Chain (and its workspace pool) and call everything."""

    @pytest.mark.parametrize("name", ["panda", "mixed_RPHRP"])
    def test_concurrent_calls_match_serial(self, case_by_name, name, rng):
        case = case_by_name(name)
        chain = case.chain
        configs = [rng.uniform(-3, 3, case.n) for _ in range(12)]
        batches = [rng.uniform(-3, 3, (3, case.n)) for _ in range(4)]
        serial = [all_results(chain, q) for q in configs]
        serial_batches = [all_results(chain, Q, 2) for Q in batches]

        def task(k):
            if k < len(configs):
                return all_results(chain, configs[k])
            return all_results(chain, batches[k - len(configs)], 2)

        for _ in range(3):
            with ThreadPoolExecutor(max_workers=6) as pool:
                results = list(pool.map(task, range(len(configs) + len(batches))))
            for got, expected in zip(results, serial + serial_batches):
                assert_same(got, expected)

    def test_threads_building_chains_and_pickling(self, case_by_name):
        """Factories and pickling from several threads at once."""
        case = case_by_name("random_7")

        def task(_):
            c = sj.Chain.from_spatial(case.Y, case.home, body_poses=case.A)
            c2 = pickle.loads(pickle.dumps(c))
            return sj.fk(c, case.q), sj.fk(c2, case.q)

        expected = sj.fk(case.chain, case.q)
        with ThreadPoolExecutor(max_workers=4) as pool:
            for a, b in pool.map(task, range(16)):
                np.testing.assert_array_equal(a, expected)
                np.testing.assert_allclose(b, expected, rtol=0, atol=1e-14)
