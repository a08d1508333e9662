"""Accuracy of screwjet against a 50-digit mpmath evaluation (tests/python/mp_reference.py).

Measures the normwise relative error max|computed - exact| / max|exact| of

- the compact partial derivatives of the joint screws, orders 1..8, small random chains
  (mixed revolute / prismatic / helical joints), every frame;
- the twist derivatives d^m V / dt^m (k up to 8) and the Jacobian time derivatives of
  random 7-joint chains and the Franka Panda, every frame;
- a few order-2 entries of a 200-joint chain;
- the same quantities at singular configurations (stretched arm, Panda at q = 0),

and prints a Markdown table (errors also in units of eps = 2.2e-16). The exact values are
those of the floating-point chain (every input double converted exactly), so the error is
screwjet's own. Run from the repository root:

    python3 python/benchmarks/accuracy.py [--seeds 3] [--quick]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "python"))

import mp_reference as mpr
import reference as ref
import screwjet as sj

EPS = float(np.finfo(float).eps)
FRAMES = ("spatial", "body", "hybrid")


def random_case(seed, n, kinds=None):
    rng = np.random.default_rng(seed)
    Y, home, A, kinds = ref.random_chain(rng, n, kinds)
    chain = sj.Chain.from_spatial(Y, home, body_poses=A)
    q = rng.uniform(-np.pi, np.pi, n)
    return chain, Y, home, A, q, rng


def panda_case():
    chain = sj.models.panda()
    Y = sj.jacobian(chain, np.zeros(7), "spatial")
    home = sj.fk(chain, np.zeros(7))
    return chain, Y, home


def screw_derivative_errors(seeds, n, orders):
    rows = []
    for order in orders:
        worst = dict.fromkeys(FRAMES, 0.0)
        for seed in range(seeds):
            chain, Y, home, _, q, _ = random_case(1000 + seed, n)
            for frame in FRAMES:
                d = sj.screw_derivatives(chain, q, order, frame)
                exact = mpr.screw_derivative_entries(Y, home, q, d.index, frame)
                worst[frame] = max(worst[frame], mpr.rel_error(d.values, exact))
        rows.append((f"screw_derivatives, n = {n}, order {order}", worst))
    return rows


def twist_errors(seeds, n, ks, use_panda=False):
    rows = []
    for k in ks:
        worst_v = dict.fromkeys(FRAMES, 0.0)
        worst_j = dict.fromkeys(FRAMES, 0.0)
        for seed in range(seeds):
            if use_panda:
                chain, Y, home = panda_case()
                rng = np.random.default_rng(2000 + seed)
                q = sj.models.PANDA_READY + rng.uniform(-0.5, 0.5, 7)
            else:
                chain, Y, home, _, q, rng = random_case(2000 + seed, n)
            qs = np.vstack([q, rng.uniform(-1, 1, (k + 1, len(q)))])
            for frame in FRAMES:
                V = sj.twist_derivatives(chain, qs, frame)
                worst_v[frame] = max(
                    worst_v[frame], mpr.rel_error(V, mpr.twist_derivatives(Y, home, qs, frame))
                )
                J = sj.jacobian_time_derivatives(chain, qs[: k + 1], frame)
                exact = mpr.jacobian_time_derivatives(Y, home, qs[: k + 1], frame)
                worst_j[frame] = max(worst_j[frame], mpr.rel_error(J[k], exact[k]))
        name = "Panda" if use_panda else f"n = {n}"
        rows.append((f"twist_derivatives, {name}, d^{k} V/dt^{k} (k = {k})", worst_v))
        rows.append((f"jacobian_time_derivatives, {name}, d^{k} J/dt^{k}", worst_j))
    return rows


def long_chain_errors(n=200, entries=4, seed=3000):
    chain, Y, home, _, q, rng = random_case(seed, n, ["revolute"] * n)
    worst = dict.fromkeys(FRAMES, 0.0)
    for frame in FRAMES:
        d = sj.screw_derivatives(chain, q, 2, frame)
        idx = d.index
        picks = np.concatenate(
            [[0, len(idx) - 1], rng.choice(len(idx), entries - 2, replace=False)]
        )
        exact = mpr.screw_derivative_entries(Y, home, q, idx[picks], frame)
        worst[frame] = mpr.rel_error(d.values[:, picks], exact)
    return [(f"screw_derivatives, n = {n}, order 2 ({entries} entries)", worst)]


def singular_errors():
    rows = []
    # A stretched planar 3R arm (rank 2 position Jacobian at q = 0) and the Panda at q = 0.
    z = np.array([0.0, 0.0, 1.0])
    Y3 = np.stack([np.concatenate([z, np.cross([x, 0, 0], z)]) for x in (0.0, 1.0, 2.0)], axis=1)
    home3 = np.eye(4)
    home3[0, 3] = 3.0
    arm = sj.Chain.from_spatial(Y3, home3)
    panda, Yp, homep = panda_case()
    for name, chain, Y, home, q in (
        ("stretched 3R, q = 0", arm, Y3, home3, np.zeros(3)),
        ("Panda, q = 0", panda, Yp, homep, np.zeros(7)),
    ):
        worst = dict.fromkeys(FRAMES, 0.0)
        order = 6 if chain.dof <= 3 else 3
        for frame in FRAMES:
            d = sj.screw_derivatives(chain, q, order, frame)
            assert np.isfinite(d.values).all()
            exact = mpr.screw_derivative_entries(Y, home, q, d.index, frame)
            err = mpr.rel_error(d.values, exact)
            qs = np.vstack([q, np.random.default_rng(4).uniform(-1, 1, (6, len(q)))])
            V = sj.twist_derivatives(chain, qs, frame)
            assert np.isfinite(V).all()
            err = max(err, mpr.rel_error(V, mpr.twist_derivatives(Y, home, qs, frame)))
            worst[frame] = err
        rows.append((f"singular: {name} (order {order} and k = 5)", worst))
    return rows


def table(rows):
    lines = [
        "| quantity | spatial | body | hybrid |",
        "| --- | --- | --- | --- |",
    ]
    for name, errs in rows:
        cells = [f"{errs[f]:.1e} ({errs[f] / EPS:.0f} eps)" for f in FRAMES]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="random chains per row")
    parser.add_argument("--quick", action="store_true", help="fewer rows (orders 1, 4, 8)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    orders = (1, 4, 8) if args.quick else tuple(range(1, 9))
    ks = (1, 4, 8) if args.quick else (1, 2, 3, 4, 6, 8)
    rows = []
    rows += screw_derivative_errors(args.seeds, 3, orders)
    rows += screw_derivative_errors(args.seeds, 5, (2, 4))
    rows += twist_errors(args.seeds, 7, ks)
    rows += twist_errors(1, 7, (2, 8), use_panda=True)
    rows += long_chain_errors()
    rows += singular_errors()
    print(table(rows))
    worst = max(max(e.values()) for _, e in rows)
    print(
        f"\nworst normwise relative error {worst:.2e} = {worst / EPS:.0f} eps "
        f"(mpmath at {mpr.DPS} digits; {time.perf_counter() - t0:.0f} s)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
