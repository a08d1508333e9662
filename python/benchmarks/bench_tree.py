#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Tree kinematics of whole robots: screwjet against Pinocchio, in one run, alternating rounds.

    python python/benchmarks/bench_tree.py [--quick]

Talos (example-robot-data ``talos_reduced``, 32 joints) and Baxter (15 joints), fixed base,
mimic joints locked at 0, loaded with ``sj.Tree.from_urdf``; Pinocchio's model is built from
the same description (``screwjet.urdf_tree.tree_description``: one ``JointModelRZ``/``PZ`` per
joint on a joint frame whose z is the joint axis, a frame on each body), so both move the
same bodies. Checked first (Jacobians to 1e-10), then timed in alternating rounds (each round times
screwjet's loop, then Pinocchio's; medians; ratio = median over rounds of screwjet /
Pinocchio):

- the Jacobians of every leaf: ``sj.jacobian(tree, q, "hybrid", body=leaves)`` against
  ``computeJointJacobians`` + ``updateFramePlacements`` + ``getFrameJacobian``
  (LOCAL_WORLD_ALIGNED) per leaf;
- the kinematic Hessian of one leaf (the deepest): ``sj.jacobian_derivative(tree, q, 1,
  "spatial", body=leaf)`` (the (6, n, n) tensor in tree joint numbers) against
  ``computeJointKinematicHessians`` + ``getJointKinematicHessian`` (WORLD) of the leaf's joint,
  and against ``computeJointKinematicHessians`` alone (which returns nothing); checked equal to
  Pinocchio's tensor (1e-12; it comes back column-major: read with
  ``np.asarray(H).ravel().reshape((6, n, n), order="F")``) and to central differences of
  Pinocchio's Jacobian (1e-6).

Microseconds per call, Python call included on both sides (``--cpu-time``: the thread's CPU
time, for a loaded machine). The older synthetic 44-joint
Talos-like tree (``talos_like``) is kept for ``--synthetic``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
import pinocchio as pin
import screwjet as sj
from export_tree_model import find_urdf
from screwjet.urdf_parse import MOVING_TYPES, parse_urdf
from screwjet.urdf_tree import tree_description


def talos_like(rng, n=44):
    parents = [-1, 0]

    def branch(root, length):
        previous = root
        for _ in range(length):
            parents.append(previous)
            previous = len(parents) - 1

    for root, length in [(-1, 6), (-1, 6), (1, 8), (1, 8), (1, 2)]:
        branch(root, length)
    while len(parents) < n:
        branch(1, 1)
    X = np.zeros((6, n))
    offsets = np.zeros((n, 4, 4))
    for r in range(n):
        w = rng.normal(size=3)
        X[:3, r] = w / np.linalg.norm(w)
        R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        if np.linalg.det(R) < 0:
            R[:, 0] *= -1
        offsets[r] = np.eye(4)
        offsets[r][:3, :3] = R
        offsets[r][:3, 3] = rng.normal(size=3) * 0.2
    return parents, X, offsets


def joint_frame(X):
    """Joint frame in the body frame with z on the joint axis (and kind "RZ" or "PZ")."""
    w, v = X[:3], X[3:]
    prismatic = np.linalg.norm(w) < 1e-12
    z = v / np.linalg.norm(v) if prismatic else w
    a = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = a - a.dot(z) * z
    x /= np.linalg.norm(x)
    G = pin.SE3(
        np.column_stack([x, np.cross(z, x), z]), np.zeros(3) if prismatic else np.cross(w, v)
    )
    return G, prismatic


def pinocchio_model(parents, X, offsets, inertias=None):
    model = pin.Model()
    G, ids = [], []
    for r, p in enumerate(parents):
        g, prismatic = joint_frame(X[:, r])
        G.append(g)
        placement = (pin.SE3.Identity() if p < 0 else G[p].inverse()) * pin.SE3(offsets[r]) * g
        joint = pin.JointModelPZ() if prismatic else pin.JointModelRZ()
        ids.append(model.addJoint(0 if p < 0 else ids[p], joint, placement, f"j{r}"))
        inertia = pin.Inertia.Random() if inertias is None else pin.Inertia(*inertias[r])
        model.appendBodyToJoint(ids[-1], inertia, g.inverse())
        model.addFrame(pin.Frame(f"body{r}", ids[-1], 0, g.inverse(), pin.FrameType.OP_FRAME))
    return model


def robot(name):
    path = find_urdf(name)
    urdf = parse_urdf(path)
    mimic = {
        j.name: 0.0 for j in urdf.joints.values() if j.mimic is not None and j.type in MOVING_TYPES
    }
    d = tree_description(path, locked=mimic)
    tree = sj.Tree.from_urdf(path, locked=mimic)
    inertias = [(d.mass[r], d.com[r], d.inertia[r]) for r in range(d.dof)]
    return name, tree, pinocchio_model(list(d.parents), d.body_screws, d.offsets, inertias)


def synthetic():
    parents, X, offsets = talos_like(np.random.default_rng(0))
    return (
        "talos-like (44)",
        sj.Tree.from_body(parents, X, offsets),
        pinocchio_model(parents, X, offsets),
    )


def alternate(ours, peer, quick, clock=time.perf_counter):
    def loop(fn, number):
        t0 = clock()
        for _ in range(number):
            fn()
        return (clock() - t0) / number

    number = 1
    while loop(ours, number) * number < (0.02 if quick else 0.1):
        number *= 2
    t_s, t_p = [], []
    for _ in range(3 if quick else 11):
        t_s.append(loop(ours, number))
        t_p.append(loop(peer, number))
    med = statistics.median
    return med(t_s) * 1e6, med(t_p) * 1e6, med([a / b for a, b in zip(t_s, t_p)])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--synthetic", action="store_true", help="the 44-joint Talos-like tree too")
    ap.add_argument(
        "--cpu-time",
        action="store_true",
        help="time with the thread's CPU clock (a loaded machine: a preempted round then costs "
        "nothing) instead of the wall clock",
    )
    args = ap.parse_args()
    clock = time.thread_time if args.cpu_time else time.perf_counter
    robots = [robot("talos_reduced"), robot("baxter")] + ([synthetic()] if args.synthetic else [])
    print(f"load average before {os.getloadavg()[0]:.2f}")
    print("| robot | quantity | screwjet µs | Pinocchio µs | screwjet / Pinocchio |")
    print("|---|---|---:|---:|---:|")
    for name, tree, model in robots:
        data = model.createData()
        n = tree.dof
        leaves = list(tree.leaves)
        frames = [model.getFrameId(f"body{r}") for r in leaves]
        q = np.random.default_rng(3).uniform(-1.2, 1.2, n)
        leaf = max(leaves, key=lambda r: (len(tree.support(r)), -r))

        def pinocchio_all(data=data, model=model, q=q, frames=frames):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            return [pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED) for f in frames]

        def screwjet_all(tree=tree, q=q, leaves=leaves):
            return sj.jacobian(tree, q, "hybrid", body=leaves)

        joint = model.frames[frames[leaves.index(leaf)]].parentJoint

        def pinocchio_hessian(data=data, model=model, q=q, joint=joint):
            pin.computeJointKinematicHessians(model, data, q)
            return pin.getJointKinematicHessian(model, data, joint, pin.WORLD)

        def pinocchio_hessians_only(data=data, model=model, q=q):
            pin.computeJointKinematicHessians(model, data, q)

        def screwjet_hessian(tree=tree, q=q, leaf=leaf):
            return sj.jacobian_derivative(tree, q, 1, "spatial", body=leaf)

        ours, theirs = screwjet_all(), pinocchio_all()
        for k in range(len(leaves)):  # Pinocchio's rows are (v, w)
            np.testing.assert_allclose(ours[k][[3, 4, 5, 0, 1, 2]], theirs[k], atol=1e-10)
        # the Hessian against central differences of Pinocchio's WORLD Jacobian of the leaf
        fid, h, H = frames[leaves.index(leaf)], 1e-6, screwjet_hessian()
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            diff = []
            for x in (q + e, q - e):
                pin.computeJointJacobians(model, data, x)
                pin.updateFramePlacements(model, data)
                diff.append(pin.getFrameJacobian(model, data, fid, pin.WORLD))
            fd = (diff[0] - diff[1]) / (2 * h)
            np.testing.assert_allclose(H[[3, 4, 5, 0, 1, 2], :, j], fd, atol=1e-6)
        # Pinocchio's tensor is column-major (6, n, n), rows (v, w), [:, i, j] = dJ_i / dq_j
        theirs = np.asarray(pinocchio_hessian()).ravel().reshape((6, n, n), order="F")
        np.testing.assert_allclose(H[[3, 4, 5, 0, 1, 2]], theirs, rtol=0, atol=1e-12)
        rows = [
            (f"Jacobians of all {len(leaves)} leaves (hybrid)", screwjet_all, pinocchio_all),
            (
                f"kinematic Hessian of a leaf ({len(tree.support(leaf))} joints)",
                screwjet_hessian,
                pinocchio_hessian,
            ),
            (
                "the same Hessian, against computeJointKinematicHessians alone",
                screwjet_hessian,
                pinocchio_hessians_only,
            ),
        ]
        for what, ours_fn, peer_fn in rows:
            t_s, t_p, ratio = alternate(ours_fn, peer_fn, args.quick, clock)
            print(f"| {name} ({n}) | {what} | {t_s:.2f} | {t_p:.2f} | {ratio:.2f} |", flush=True)
    print(f"load average after {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
