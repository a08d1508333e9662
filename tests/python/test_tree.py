"""screwjet.Tree: factories, topology, path chains, and the kinematic functions with body=
against the numpy reference applied to each target's path, finite differences, and the chain
as the tree with one path."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
import reference as ref
import screwjet as sj

FRAMES = ("spatial", "body", "hybrid")


def random_tree(seed, n=8):
    """A random tree: the joints of a random chain, random earlier parents, two named frames."""
    rng = np.random.default_rng(seed)
    Y, _, A, kinds = ref.random_chain(rng, n)
    parents = [int(rng.integers(-1, r)) if r else -1 for r in range(n)]
    frames = [("hand", n - 1, ref.random_pose(rng)), ("world", -1, ref.random_pose(rng))]
    tree = sj.Tree.from_spatial(parents, Y, body_poses=A, kinds=kinds, frames=frames)
    return tree, Y, A, parents, frames, rng


def support(parents, r):
    path = []
    while r >= 0:
        path.insert(0, r)
        r = parents[r]
    return path


def pose_of(Y, A, parents, q, body, placement=None):
    """exp(Y_a q_a) ... exp(Y_r q_r) A_r P over the support of r: the tree's POE."""
    T = np.eye(4)
    for k in support(parents, body):
        T = T @ ref.exp_screw(Y[:, k], q[k])
    T = T @ A[body]
    return T if placement is None else T @ placement


def path_reference(Y, A, parents, body, placement):
    """The numpy reference's chain of a target's path: (Y_path, home, joints)."""
    joints = support(parents, body)
    return Y[:, joints], A[body] @ placement, joints


def test_topology_and_properties():
    tree, _Y, _A, parents, _frames, _ = random_tree(1)
    assert tree.dof == 8
    assert tree.parents == tuple(parents)
    assert tree.joint_names == tuple(f"joint{r}" for r in range(8))
    assert tree.link_names == ("hand", "world")
    assert tree.frame_bodies == (7, -1)
    children = {p for p in parents if p >= 0}
    assert tree.leaves == tuple(r for r in range(8) if r not in children)
    for r in range(8):
        assert tree.support(r) == tuple(support(parents, r))
    assert repr(tree).startswith("Tree(dof=8")


@pytest.mark.parametrize("seed", range(4))
def test_fk_and_body_poses_are_the_product_over_each_support(seed):
    tree, Y, A, parents, frames, rng = random_tree(seed)
    q = rng.normal(size=8)
    np.testing.assert_allclose(
        sj.fk(tree, q, body="hand"), pose_of(Y, A, parents, q, 7, frames[0][2]), atol=1e-12
    )
    np.testing.assert_allclose(sj.fk(tree, q, body="world"), frames[1][2], atol=1e-15)
    poses = sj.body_poses(tree, q)
    for r in range(8):
        np.testing.assert_allclose(sj.fk(tree, q, body=r), pose_of(Y, A, parents, q, r), atol=1e-12)
        np.testing.assert_allclose(poses[r], pose_of(Y, A, parents, q, r), atol=1e-12)
    # A batch, several targets (leading axis per target), threads.
    qs = rng.normal(size=(5, 8))
    got = sj.fk(tree, qs, body=["hand", 0], num_threads=2)
    assert got.shape == (2, 5, 4, 4)
    for b in range(5):
        np.testing.assert_allclose(
            got[0, b], pose_of(Y, A, parents, qs[b], 7, frames[0][2]), atol=1e-12
        )
        np.testing.assert_allclose(got[1, b], pose_of(Y, A, parents, qs[b], 0), atol=1e-12)
    np.testing.assert_allclose(
        sj.body_poses(tree, qs, num_threads=2)[3], poses_batch_row(tree, qs[3])
    )


def poses_batch_row(tree, q):
    return sj.body_poses(tree, q)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_of_every_leaf_against_the_reference(seed, frame):
    tree, Y, A, parents, _, rng = random_tree(seed)
    q = rng.normal(size=8)
    leaves = list(tree.leaves)
    got = sj.jacobian(tree, q, frame, body=leaves)
    assert got.shape == (len(leaves), 6, 8)
    for t, leaf in enumerate(leaves):
        Yp, home, joints = path_reference(Y, A, parents, leaf, np.eye(4))
        expected = np.zeros((6, 8))
        expected[:, joints] = ref.joint_screws(Yp, home, q[joints], frame)
        np.testing.assert_allclose(got[t], expected, atol=1e-12)
    # A batch (each target's path chain) agrees with the single calls (one whole-tree pass).
    qs = rng.normal(size=(3, 8))
    batch = sj.jacobian(tree, qs, frame, body=leaves, num_threads=2)
    for b in range(3):
        np.testing.assert_allclose(
            batch[:, b], sj.jacobian(tree, qs[b], frame, body=leaves), atol=1e-13
        )
    # body: the derivative of the pose (finite differences), zero off the path
    J = sj.jacobian(tree, q, "body", body="hand")
    F = pose_of(Y, A, parents, q, 7, sj_frame_placement(tree, Y, A, parents, q))
    for j in range(8):
        dF = ref.finite_difference(
            lambda x: pose_of(Y, A, parents, x, 7, sj_frame_placement(tree, Y, A, parents, q)), q, j
        )
        np.testing.assert_allclose(J[:, j], ref.vee(ref.inv(F) @ dF), atol=1e-7)


def sj_frame_placement(tree, Y, A, parents, q):
    """The placement of 'hand' in its body, read back from the tree's own poses."""
    return ref.inv(sj.fk(tree, q, body=7)) @ sj.fk(tree, q, body="hand")


def test_a_frame_on_the_ground_has_a_zero_jacobian():
    tree, *_, rng = random_tree(3)
    q = rng.normal(size=(2, 8))
    np.testing.assert_array_equal(sj.jacobian(tree, q, body="world"), np.zeros((2, 6, 8)))
    with pytest.raises(ValueError, match="fixed on the ground"):
        sj.screw_derivatives(tree, q, 1, body="world")


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("order", [1, 2])
def test_screw_derivatives_in_tree_joint_numbers(frame, order):
    tree, Y, A, parents, _frames, rng = random_tree(5)
    q = rng.normal(size=8)
    leaf = tree.leaves[-1]
    Yp, home, joints = path_reference(Y, A, parents, leaf, np.eye(4))
    path_dense = ref.screw_derivative_dense(Yp, home, q[joints], order, frame)
    expected = np.zeros((6,) + (8,) * (order + 1))
    expected[np.ix_(range(6), *[joints] * (order + 1))] = path_dense
    d = sj.screw_derivatives(tree, q, order, frame, body=leaf)
    assert d.dof == 8 and d.body == leaf
    np.testing.assert_allclose(d.dense(), expected, atol=1e-10)
    # Each index row names the dense entry its value column holds, in tree numbers, sorted.
    index = d.index
    assert set(index.ravel()) <= set(joints)
    assert np.all(np.diff(index[:, 1:], axis=1) >= 0)
    for c, row in enumerate(index):
        np.testing.assert_allclose(d.values[:, c], expected[(slice(None), *row)], atol=1e-10)
    dense = sj.jacobian_derivative(tree, q, order, frame, body=leaf)
    np.testing.assert_allclose(dense, expected, atol=1e-10)
    out = np.empty_like(dense)
    assert sj.jacobian_derivative(tree, q, order, frame, body=leaf, out=out) is out
    np.testing.assert_array_equal(out, dense)


def test_hessian_is_the_difference_of_the_jacobian():
    tree, _Y, _A, _parents, _frames, rng = random_tree(6)
    q = rng.normal(size=8)
    for frame in FRAMES:
        H = sj.jacobian_derivative(tree, q, 1, frame, body="hand")
        for a in range(8):
            dJ = ref.finite_difference(
                lambda x, frame=frame: sj.jacobian(tree, x, frame, body="hand"), q, a
            )
            np.testing.assert_allclose(H[:, :, a], dJ, atol=1e-7)


def test_several_targets_and_batches_of_derivatives():
    tree, *_, rng = random_tree(7)
    qs = rng.normal(size=(3, 8))
    found = sj.screw_derivatives(tree, qs, 2, "body", body=list(tree.leaves), num_threads=2)
    assert isinstance(found, list) and len(found) == len(tree.leaves)
    for d, leaf in zip(found, tree.leaves):
        one = sj.screw_derivatives(tree, qs[1], 2, "body", body=leaf)
        np.testing.assert_array_equal(d.values[1], one.values)
        np.testing.assert_array_equal(d.dense()[1], one.dense())
    dense = sj.jacobian_derivative(tree, qs, 1, body=list(tree.leaves))
    assert dense.shape == (len(tree.leaves), 3, 6, 8, 8)


@pytest.mark.parametrize("frame", FRAMES)
def test_several_targets_write_one_dense_result(frame):
    """body=[...] with a batch: each target's slice of the one (T, B, 6, n, n, n) result is the
    reference's path tensor in tree numbers, zero elsewhere, also into an out= full of NaN."""
    tree, Y, A, parents, _frames, rng = random_tree(9)
    qs = rng.normal(size=(2, 8))
    leaves = list(tree.leaves)
    dense = sj.jacobian_derivative(tree, qs, 2, frame, body=leaves)
    assert dense.shape == (len(leaves), 2, 6, 8, 8, 8)
    for t, leaf in enumerate(leaves):
        Yp, home, joints = path_reference(Y, A, parents, leaf, np.eye(4))
        for b in range(2):
            expected = np.zeros((6, 8, 8, 8))
            expected[np.ix_(range(6), joints, joints, joints)] = ref.screw_derivative_dense(
                Yp, home, qs[b, joints], 2, frame
            )
            np.testing.assert_allclose(dense[t, b], expected, atol=1e-10)
    out = np.full_like(dense, np.nan)
    assert sj.jacobian_derivative(tree, qs, 2, frame, body=leaves, out=out) is out
    np.testing.assert_array_equal(out, dense)
    many = rng.normal(size=(40, 8))  # worker threads write their configurations' slices
    threaded = sj.jacobian_derivative(tree, many, 1, frame, body=leaves, num_threads=2)
    np.testing.assert_array_equal(
        threaded, sj.jacobian_derivative(tree, many, 1, frame, body=leaves)
    )
    np.testing.assert_array_equal(
        threaded[:, 7], sj.jacobian_derivative(tree, many[7], 1, frame, body=leaves)
    )


def test_several_targets_dense_size_is_checked_whole():
    """max_bytes bounds the stacked result of body=[...], not each target's tensor alone."""
    tree, *_, rng = random_tree(9)
    q = rng.normal(size=8)
    one = 6 * 8 * 8 * 8  # bytes of one target's (6, 8, 8) tensor
    leaves = list(tree.leaves)[:2]
    assert sj.jacobian_derivative(tree, q, 1, body=leaves, max_bytes=2 * one).shape == (2, 6, 8, 8)
    with pytest.raises(ValueError, match=r"tensors of the 2 targets \(2, 6, 8, 8\) need"):
        sj.jacobian_derivative(tree, q, 1, body=leaves, max_bytes=2 * one - 1)
    with pytest.raises(ValueError, match="compact form"):
        sj.jacobian_derivative(tree, q, 1, body=leaves, max_bytes=one - 1)


def test_the_chain_is_the_tree_with_one_path():
    rng = np.random.default_rng(11)
    Y, home, A, kinds = ref.random_chain(rng, 6)
    chain = sj.Chain.from_spatial(Y, home, body_poses=A, kinds=kinds)
    placement = ref.inv(A[-1]) @ home
    tree = sj.Tree.from_spatial(
        list(range(-1, 5)), Y, body_poses=A, kinds=kinds, frames=[("tip", 5, placement)]
    )
    q = rng.normal(size=(4, 6))
    np.testing.assert_allclose(sj.fk(tree, q, body="tip"), sj.fk(chain, q), atol=1e-12)
    np.testing.assert_allclose(sj.body_poses(tree, q), sj.body_poses(chain, q), atol=1e-12)
    for frame in FRAMES:
        np.testing.assert_allclose(
            sj.jacobian(tree, q, frame, body="tip"), sj.jacobian(chain, q, frame), atol=1e-12
        )
        a = sj.screw_derivatives(tree, q, 3, frame, body="tip")
        b = sj.screw_derivatives(chain, q, 3, frame)
        np.testing.assert_allclose(a.values, b.values, atol=1e-12)
        np.testing.assert_array_equal(a.index, b.index)
    # body= on a Chain keeps its meaning: body r instead of the tip.
    np.testing.assert_allclose(sj.fk(chain, q[0], body=2), sj.fk(tree, q[0], body=2), atol=1e-12)


def test_from_body_matches_from_spatial():
    tree, Y, A, parents, frames, rng = random_tree(8)
    offsets = np.stack(
        [A[r] if parents[r] < 0 else ref.inv(A[parents[r]]) @ A[r] for r in range(8)]
    )
    X = np.stack([ref.adjoint(ref.inv(A[r])) @ Y[:, r] for r in range(8)], axis=1)
    other = sj.Tree.from_body(
        parents, X, offsets, joint_names=[f"j{r}" for r in range(8)], frames=frames
    )
    assert other.joint_names[3] == "j3"
    q = rng.normal(size=8)
    np.testing.assert_allclose(sj.body_poses(other, q), sj.body_poses(tree, q), atol=1e-12)


def test_chain_along_a_path():
    tree, _Y, _A, _parents, _frames, rng = random_tree(2)
    q = rng.normal(size=8)
    joints = list(tree.support(7))
    whole = tree.chain("hand")
    assert whole.dof == len(joints)
    np.testing.assert_allclose(sj.fk(whole, q[joints]), sj.fk(tree, q, body="hand"), atol=1e-12)
    if len(joints) >= 2:
        base = joints[-2]
        part = tree.chain("hand", base=base)
        expected = ref.inv(sj.fk(tree, q, body=base)) @ sj.fk(tree, q, body="hand")
        np.testing.assert_allclose(sj.fk(part, q[joints[-1:]]), expected, atol=1e-12)
    with pytest.raises(ValueError, match="tip: no frame \\(link\\) called 'nowhere'"):
        tree.chain("nowhere")


def test_pickle_copy_and_deepcopy_rebuild_the_same_tree():
    tree, *_, rng = random_tree(4)
    q = rng.normal(size=8)
    for other in (pickle.loads(pickle.dumps(tree)), copy.copy(tree), copy.deepcopy(tree)):
        assert other.__getstate__().__repr__() == tree.__getstate__().__repr__()
        assert (
            sj.jacobian(other, q, body="hand").tobytes()
            == sj.jacobian(tree, q, body="hand").tobytes()
        )
    d = sj.screw_derivatives(tree, q, 2, "hybrid", body="hand")
    again = pickle.loads(pickle.dumps(d))
    np.testing.assert_array_equal(again.index, d.index)
    np.testing.assert_array_equal(again.dense(), d.dense())


def test_bad_input_names_the_argument():
    tree, *_ = random_tree(9)
    q = np.zeros(8)
    with pytest.raises(ValueError, match="body: no frame \\(link\\) called 'elbow'"):
        sj.jacobian(tree, q, body="elbow")
    with pytest.raises(ValueError, match="body: a Tree needs a target"):
        sj.fk(tree, q)
    with pytest.raises(ValueError, match="body\\[1\\]: expected a link name"):
        sj.jacobian(tree, q, body=[0, 8])
    with pytest.raises(ValueError, match="body\\[1\\]: no frame \\(link\\) called 'knee'"):
        sj.jacobian(tree, q, body=["hand", "knee"])
    with pytest.raises(ValueError, match="body: expected"):
        sj.fk(tree, q, body=True)
    with pytest.raises(ValueError, match="q: expected"):
        sj.jacobian(tree, np.zeros(7), body=0)
    Y = np.zeros((6, 2))
    Y[2, :] = 1
    with pytest.raises(ValueError, match="parents\\[1\\]"):
        sj.Tree.from_spatial([-1, 1], Y)
    with pytest.raises(ValueError, match="parents\\[0\\]"):
        sj.Tree.from_spatial([False, 0], Y)
    with pytest.raises(ValueError, match="frames\\[0\\]\\[1\\]"):
        sj.Tree.from_spatial([-1, 0], Y, frames=[("a", "b", np.eye(4))])
    with pytest.raises(ValueError, match="joint_names\\[1\\]"):
        sj.Tree.from_spatial([-1, 0], Y, joint_names=["a", "a"])
    with pytest.raises(ValueError, match="offsets"):
        sj.Tree.from_body([-1, 0], Y, None)
    with pytest.raises(ValueError, match="Tree state"):
        sj.Tree.__new__(sj.Tree).__setstate__(
            (1, "spatial", (-1,), np.zeros((6, 1)), None, None, ("a",), ())
        )


@pytest.mark.parametrize("frame", FRAMES)
def test_time_derivatives_on_a_tree(frame):
    """Along q(t) = q + q' t + q'' t^2 / 2: J' (central differences in t of the tree Jacobian),
    the twist J q' and its derivative, the target point's velocity; zero columns off the path."""
    tree, *_, rng = random_tree(12)
    q, qd, qdd = rng.normal(size=(3, 8))

    def J_at(t):
        return sj.jacobian(tree, q + qd * t + qdd * t * t / 2, frame, body="hand")

    h = 1e-4
    Jd = (J_at(h) - J_at(-h)) / (2 * h)
    got = sj.jacobian_time_derivatives(tree, np.array([q, qd]), frame, body="hand")
    assert got.shape == (2, 6, 8)
    np.testing.assert_allclose(got[0], J_at(0.0), atol=1e-12)
    np.testing.assert_allclose(got[1], Jd, atol=1e-7)
    twist = sj.twist_derivatives(tree, np.array([q, qd, qdd]), frame, body="hand")
    np.testing.assert_allclose(twist[0], J_at(0.0) @ qd, atol=1e-12)
    np.testing.assert_allclose(twist[1], Jd @ qd + J_at(0.0) @ qdd, atol=1e-6)
    point = sj.point_derivatives(tree, np.array([q, qd]), body=["hand", 3])
    assert point.shape == (2, 2, 3)  # (targets, k + 2 rows: position, velocity, 3)
    np.testing.assert_allclose(point[0, 0], sj.fk(tree, q, body="hand")[:3, 3], atol=1e-12)
    hybrid = sj.jacobian(tree, q, "hybrid", body="hand")
    np.testing.assert_allclose(point[0, 1], hybrid[3:] @ qd, atol=1e-12)
    with pytest.raises(ValueError, match="all_bodies: not on a Tree"):
        sj.twist_derivatives(tree, np.array([q, qd]), body="hand", all_bodies=True)
    with pytest.raises(ValueError, match="fixed on the ground"):
        sj.twist_derivatives(tree, np.array([q, qd]), body="world")
