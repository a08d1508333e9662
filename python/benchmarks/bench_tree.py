#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Jacobians of every leaf of a 44-joint tree: screwjet against Pinocchio, in one run.

    python python/benchmarks/bench_tree.py

A Talos-like fixed-base tree (a 2-joint torso carrying two 8-joint arms and a 2-joint head,
two 6-joint legs on the ground, one-joint fingers up to 44 joints: 17 leaves) with seeded
random revolute axes through each body origin and random offsets, built identically in both
libraries (one ``JointModelRevoluteUnaligned`` per joint). Checked first (1e-12), then timed:
``sj.jacobian(tree, q, "hybrid", body=leaves)`` against ``computeJointJacobians`` +
``updateFramePlacements`` + ``getFrameJacobian(LOCAL_WORLD_ALIGNED)`` per leaf, microseconds
per call (best of 5 loops), Python call included on both sides.
"""

from __future__ import annotations

import timeit

import numpy as np
import pinocchio as pin
import screwjet as sj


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


def main():
    rng = np.random.default_rng(0)
    parents, X, offsets = talos_like(rng)
    n = len(parents)
    tree = sj.Tree.from_body(parents, X, offsets)
    leaves = list(tree.leaves)
    model = pin.Model()
    ids = []
    for r in range(n):
        parent = 0 if parents[r] < 0 else ids[parents[r]]
        placement = pin.SE3(offsets[r][:3, :3], offsets[r][:3, 3])
        joint = pin.JointModelRevoluteUnaligned(X[:3, r])
        ids.append(model.addJoint(parent, joint, placement, f"j{r}"))
        model.appendBodyToJoint(ids[-1], pin.Inertia.Random(), pin.SE3.Identity())
    frames = [
        model.addFrame(pin.Frame(f"leaf{r}", ids[r], 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        for r in leaves
    ]
    data = model.createData()
    q = rng.normal(size=n)

    def pinocchio_all():
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        return [pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED) for f in frames]

    def screwjet_all():
        return sj.jacobian(tree, q, "hybrid", body=leaves)

    ours, theirs = screwjet_all(), pinocchio_all()
    for k in range(len(leaves)):  # Pinocchio's rows are (v, w)
        np.testing.assert_allclose(ours[k][[3, 4, 5, 0, 1, 2]], theirs[k], atol=1e-12)
    times = {}
    for name, f in [("pinocchio", pinocchio_all), ("screwjet", screwjet_all)]:
        times[name] = min(timeit.repeat(f, number=2000, repeat=5)) / 2000 * 1e6
    print(f"{n} joints, {len(leaves)} leaves: Jacobians of every leaf (hybrid)")
    print(f"  pinocchio  {times['pinocchio']:8.2f} us")
    print(
        f"  screwjet   {times['screwjet']:8.2f} us  ({times['screwjet'] / times['pinocchio']:.2f}x)"
    )


if __name__ == "__main__":
    main()
