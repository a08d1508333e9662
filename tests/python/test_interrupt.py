"""Ctrl-C stops a long call that runs with the GIL released.

Each case runs in a child process (a failure cannot wedge pytest): it starts a call that
would last seconds, sends itself a real SIGINT after 0.3 s (from a timer thread, as a
terminal would; ``_thread.interrupt_main`` does not wake C code), and reports when the
KeyboardInterrupt arrived, how much CPU the process used in the 0.5 s after it (a worker
still computing would use it all), and whether the same kind of call made right afterwards,
on the same threads, equals one made before the interrupt. The interrupt may land in the
computation or, for "workspace", while the call's new workspace (gigabytes) is being cleared.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent(
    """
    import json, os, signal, sys, threading, time
    import numpy as np
    import screwjet as sj

    kind, path = sys.argv[1], sys.argv[2]
    cores = len(os.sched_getaffinity(0))
    # the pool serves up to `cores` threads; more take the per-call threads of the fallback
    threads = {"single": 1, "pool": 2, "fallback": cores + 1}[path]
    sj.set_memory_limit(3 << 30)  # address space only: a stopped call touches a fraction
    rng = np.random.default_rng(1)

    def dh_chain(n, alpha=0.3):
        return sj.Chain.from_dh([[0.1 * k, 0.05, 0.2, alpha + 0.1 * k] for k in range(n)])

    chain = dh_chain(30)
    if kind == "kinematics":  # twists and their time derivatives of every body
        def make(count):
            return rng.uniform(-1, 1, (count, 8, 30))
        def call(x, num_threads):
            return sj.twist_derivatives(chain, x, all_bodies=True, num_threads=num_threads)
    elif kind == "dynamics":
        model = sj.DynamicModel(
            chain, [sj.Inertia(1.0, [0.1, 0.0, 0.0], np.eye(3) * 0.01)] * 30
        )
        def make(count):
            return rng.uniform(-1, 1, (count, 8, 30))
        def call(x, num_threads):
            return sj.inverse_dynamics_time_derivatives(model, x, num_threads=num_threads)
    elif kind == "motion_space":  # one call: screw derivatives of 450 joints, then their span
        def make(joints):
            return dh_chain(joints)
        def call(x, num_threads):
            return sj.motion_space(x, np.zeros(x.dof), 2).basis
    elif kind == "workspace":  # one call whose new Data workspace takes seconds to clear
        sj.set_memory_limit(16 << 30)  # address space: the workspace and the output array
        def make(target):  # the chain and order whose workspace is about `target` bytes
            for order in range(3, 12):
                for n in range(8, 200):
                    entries = sum(sj.entry_count(n, u) for u in range(1, order + 1))
                    if entries * 48 >= target:
                        return dh_chain(n), order
        def call(x, num_threads):
            chain, order = x
            return sj.screw_derivatives(chain, np.zeros(chain.dof), order).values
    elif kind == "quadric_cone":  # one call: the least-squares search of local_mobility
        def make(m):
            forms = rng.standard_normal((3, m, m))
            return forms + forms.transpose(0, 2, 1)
        def call(x, num_threads):
            spaces, cone_dim, note = sj._core._quadric_cone(x, 1e-9)
            return np.concatenate([E.ravel() for E in spaces] + [np.array([cone_dim])])

    if kind in ("kinematics", "dynamics"):
        # A batch that lasts about 3 s on its threads (from the time of a small one), with
        # at most 2 GiB of output.
        probe = make(8)
        start = time.perf_counter()
        out_bytes = call(probe, 1).nbytes / len(probe)
        per = (time.perf_counter() - start) / len(probe)
        x = make(max(16, min(int(3.0 * threads / per), int((2 << 30) / out_bytes))))
        small = make(4 * threads + 3)
    elif kind == "workspace":  # building the new workspace alone takes ~2.5 s (at most 6 GB)
        probe, small = make(2e8), make(2e7)
        took = []
        for _ in range(2):  # the first call builds the workspace, the second reuses it
            start = time.perf_counter()
            call(probe, 1)
            took.append(time.perf_counter() - start)
        per = max(took[0] - took[1], 1e-3) / 2e8  # build time per byte (measured 2-4 ns)
        x = make(min(6e9, 2.5 / per))
    else:  # several seconds (0.1-0.3 s for `small`)
        x, small = {"motion_space": (make(450), make(120)), "quadric_cone": (make(38), make(8))}[kind]
    expected = call(small, 1)

    fired = []
    def interrupt():
        fired.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.3, interrupt)
    outcome = "completed"
    returned = None
    try:
        timer.start()
        call(x, threads)
        returned = time.perf_counter()
        time.sleep(5)  # a signal that missed the call lands here
    except KeyboardInterrupt:
        arrived = time.perf_counter()
        outcome = "interrupted" if returned is None else "after the call"
    timer.join()
    before = os.times()
    time.sleep(0.5)
    after = os.times()
    print(json.dumps({
        "outcome": outcome,
        "latency": arrived - fired[0] if outcome != "completed" else None,
        "cpu_after": (after.user - before.user) + (after.system - before.system),
        "same": bool(np.array_equal(call(small, threads), expected)),
    }))
    """
)


def _interrupted(kind, path):
    r = subprocess.run(
        [sys.executable, "-c", CHILD, kind, path],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout.strip().splitlines()[-1])
    assert result["outcome"] == "interrupted", result
    assert result["latency"] < 1.0, result  # generous: measured 10-40 ms
    # No participant still computing: the process idles once the call has raised.
    assert result["cpu_after"] < 0.25, result
    # The pool (or fresh threads, workspaces) serve the next call at once, and correctly.
    assert result["same"], result


pytestmark = pytest.mark.skipif(
    not hasattr(os, "sched_getaffinity"), reason="POSIX signals and CPU affinity"
)


@pytest.mark.parametrize("kind", ["kinematics", "dynamics"])
@pytest.mark.parametrize("path", ["single", "pool", "fallback"])
def test_ctrl_c_stops_a_long_batch(kind, path):
    if path == "pool" and len(os.sched_getaffinity(0)) < 2:
        pytest.skip("the pool path needs two usable cores")
    _interrupted(kind, path)


@pytest.mark.parametrize("kind", ["motion_space", "quadric_cone", "workspace"])
def test_ctrl_c_stops_a_long_single_call(kind):
    # workspace: a batch call's new workspace is built under the call's cancel scope
    _interrupted(kind, "single")
