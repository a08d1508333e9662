"""Embedded models: the new robots against explicit DH products, data, mechanisms, lookup."""

from __future__ import annotations

import math

import numpy as np
import pytest
import screwjet as sj
from screwjet import models


def dh_standard(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def product(table, q, prismatic=()):
    T = np.eye(4)
    for r, (theta, d, a, alpha) in enumerate(table):
        if r in prismatic:
            T = T @ dh_standard(theta, d + q[r], a, alpha)
        else:
            T = T @ dh_standard(theta + q[r], d, a, alpha)
    return T


# the published numbers, typed again from the sources (see third_party_notes.md)
PUMA = [
    (0, 0, 0, math.pi / 2),
    (0, 0, 0.4318, 0),
    (0, 0.15005, 0.0203, -math.pi / 2),
    (0, 0.4318, 0, math.pi / 2),
    (0, 0, 0, -math.pi / 2),
    (0, 0, 0, 0),
]
IIWA = [
    (0, d, 0, al)
    for d, al in zip(
        (0.36, 0, 0.42, 0, 0.4, 0, 0.126),
        (-math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, math.pi / 2, 0),
    )
]
STANFORD = [
    (0, 0.412, 0, -math.pi / 2),
    (0, 0.154, 0, math.pi / 2),
    (-math.pi / 2, 0, 0.0203, 0),
    (0, 0, 0, -math.pi / 2),
    (0, 0, 0, math.pi / 2),
    (0, 0, 0, 0),
]


@pytest.mark.parametrize(
    ("make", "table", "prismatic"),
    [(models.puma560, PUMA, ()), (models.iiwa14, IIWA, ()), (models.stanford, STANFORD, (2,))],
)
def test_fk_is_the_dh_product(make, table, prismatic):
    chain = make()
    assert chain.dof == len(table)
    rng = np.random.default_rng(0)
    for q in rng.uniform(-1.5, 1.5, (6, chain.dof)):
        np.testing.assert_allclose(sj.fk(chain, q), product(table, q, prismatic), atol=1e-13)


def test_stanford_has_the_prismatic_joint():
    assert models.stanford().kinds == [
        "revolute",
        "revolute",
        "prismatic",
        "revolute",
        "revolute",
        "revolute",
    ]


def test_puma_geometry():
    """At q = 0 the wrist centre is at (a2 + a3, -d3, d4) (Corke's zero-angle 'L' pose)."""
    T = sj.fk(models.puma560(), np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [0.4318 + 0.0203, -0.15005, 0.4318], atol=1e-12)
    # spherical wrist: the last three axes meet at the wrist centre
    assert (
        sj.lie_closure(sj.jacobian(models.puma560(), models.PUMA560_READY)[:, 3:]).kind
        == "spherical"
    )


@pytest.mark.parametrize("name", sorted(models.MODELS))
def test_model_info(name):
    info = models.MODELS[name]
    chain = models.by_name(name)
    n = chain.dof
    assert info.limits.shape == (n, 2)
    assert np.all(info.limits[:, 0] < info.limits[:, 1])
    assert np.all((info.reference >= info.limits[:, 0]) & (info.reference <= info.limits[:, 1]))
    sv = np.linalg.svd(sj.jacobian(chain, info.reference), compute_uv=False)
    assert sv.min() > 0.05  # the reference configurations are away from singularities
    if info.inertias is not None:
        assert len(info.inertias) == n
        for m, c, I in info.inertias:
            assert m >= 0
            assert (c.shape, I.shape) == ((3,), (3, 3))
            np.testing.assert_array_equal(I, I.T)
            assert np.all(np.linalg.eigvalsh(I) >= 0)


def test_published_inertias():
    m, c, I = models.PUMA560_INERTIAS[1]
    assert m == 17.4
    np.testing.assert_array_equal(c, [-0.3638, 0.006, 0.2275])
    np.testing.assert_array_equal(np.diag(I), [0.13, 0.524, 0.539])
    assert models.STANFORD_INERTIAS[0][0] == 9.29
    assert models.IIWA14_INERTIAS is None


def test_names_and_lookup():
    assert models.NAMES == tuple(sorted(models.NAMES))
    assert set(models.NAMES) == {
        "bennett",
        "four_bar",
        "iiwa14",
        "panda",
        "puma560",
        "stanford",
        "ur5",
    }
    assert isinstance(models.by_name("ur5"), sj.Chain)
    assert isinstance(models.by_name("bennett"), sj.Loop)
    with pytest.raises(ValueError, match=r"unknown robot 'abb'; expected one of: bennett"):
        models.by_name("abb")


class TestMechanisms:
    def test_four_bar(self):
        loop = models.four_bar()
        assert isinstance(loop, sj.Loop)
        assert loop.screws.shape == (6, 4)
        P = models.four_bar_points()
        lengths = [
            np.linalg.norm(P[1] - P[0]),
            np.linalg.norm(P[2] - P[1]),
            np.linalg.norm(P[3] - P[2]),
            np.linalg.norm(P[0] - P[3]),
        ]
        np.testing.assert_allclose(lengths, [1.0, 2.0, 1.6, 2.5])
        m = sj.local_mobility(loop, np.zeros(4), order=4)
        assert (m.kind, m.first_order_dof, m.dof) == ("regular", 1, 1)
        assert sj.lie_closure(loop.screws).kind == "planar"

    def test_four_bar_that_cannot_close(self):
        with pytest.raises(ValueError, match=r"does not close"):
            models.four_bar(ground=10.0)

    def test_bennett(self):
        loop = models.bennett()
        assert loop.screws.shape == (6, 4)
        m = sj.local_mobility(loop, np.zeros(4), order=5)
        assert (m.kind, m.first_order_dof, m.dof) == ("regular", 1, 1)
        assert sj.lie_closure(loop.screws).kind == "se3"

    def test_bennett_bad_parameters(self):
        with pytest.raises(ValueError, match=r"0 < alpha < beta < pi"):
            models.bennett(alpha=1.2, beta=1.1)
