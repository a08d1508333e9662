"""Shared fixtures: a seeded generator and test chains in two forms.

Every chain case holds a :class:`screwjet.Chain` and the inputs of the independent numpy
oracle ``reference.py`` describing the same chain: the spatial screws ``Y`` (6, n), the
tip pose ``home`` and the body poses ``A`` (n, 4, 4) at q = 0. All chains except the Panda
are built with ``Chain.from_spatial(Y, home, body_poses=A)``; the Panda comes from
``screwjet.models.panda()`` and its oracle inputs from an explicit product of modified-DH
matrices written below (numbers typed in from Franka's documentation, not read from
screwjet).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import pytest
import reference as ref
import screwjet as sj

FRAMES = ("spatial", "body", "hybrid")


@dataclass(frozen=True)
class ChainCase:
    """A chain, the oracle's description of it, and a generic configuration q."""

    name: str
    chain: sj.Chain
    Y: np.ndarray
    home: np.ndarray
    A: np.ndarray
    kinds: tuple[str, ...]
    q: np.ndarray
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def n(self) -> int:
        return self.Y.shape[1]

    def ref_dense(self, order: int, frame: str, body: int | None = None) -> np.ndarray:
        """reference.screw_derivative_dense at self.q (memoized; treat as read-only)."""
        key = ("dense", order, frame, body)
        if key not in self._cache:
            D = ref.screw_derivative_dense(
                self.Y, self.home, self.q, order, frame, A=self.A, body=body
            )
            D.flags.writeable = False
            self._cache[key] = D
        return self._cache[key]

    def ref_jacobian(self, frame: str, body: int | None = None, q=None) -> np.ndarray:
        """reference.joint_screws at q (default self.q)."""
        q = self.q if q is None else q
        return ref.joint_screws(self.Y, self.home, q, frame, A=self.A, body=body)

    def bodies(self) -> list[int]:
        """First, middle and last body index (deduplicated)."""
        return sorted({0, self.n // 2, self.n - 1})


# ---------------------------------------------------------------------------
# Chain builders (deterministic: each has its own seed)
# ---------------------------------------------------------------------------


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _random_case(seed, n, kinds):
    rng = np.random.default_rng(seed)
    Y, home, A, kinds = ref.random_chain(rng, n, kinds)
    q = rng.uniform(-math.pi, math.pi, size=n)
    return Y, home, A, kinds, q


def _planar_3r():
    """Planar 3R arm in the xy plane, links 1.0, 0.8, 0.7, body frames at the joints."""
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.8, 0.0, 0.0]])
    z = np.array([0.0, 0.0, 1.0])
    Y = np.stack([np.concatenate([z, np.cross(p, z)]) for p in points], axis=1)
    A = np.stack([_translation(p) for p in points])
    home = _translation([2.5, 0.0, 0.0])
    q = np.array([0.4, -1.1, 0.7])
    return Y, home, A, ["revolute"] * 3, q


def _coaxial_rphr():
    """R, P, H, R joints all along one line: every Lie bracket of two joint screws vanishes."""
    rng = np.random.default_rng(404)
    u = rng.standard_normal(3)
    u /= np.linalg.norm(u)
    p = rng.standard_normal(3) * 0.4
    pxu = np.cross(p, u)
    Y = np.stack(
        [
            np.concatenate([u, pxu]),
            np.concatenate([np.zeros(3), u]),
            np.concatenate([u, pxu + 0.15 * u]),
            np.concatenate([u, pxu]),
        ],
        axis=1,
    )
    home = ref.random_pose(rng)
    A = np.stack([ref.random_pose(rng) for _ in range(4)])
    q = rng.uniform(-math.pi, math.pi, size=4)
    return Y, home, A, ["revolute", "prismatic", "helical", "revolute"], q


def _rotx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rotz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


# Franka Emika Panda, modified (Craig) DH: rows (a_{r-1}, d_r, alpha_{r-1}); flange 0.107 m.
_PANDA_ROWS = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -math.pi / 2),
    (0.0, 0.316, math.pi / 2),
    (0.0825, 0.0, math.pi / 2),
    (-0.0825, 0.384, -math.pi / 2),
    (0.0, 0.0, math.pi / 2),
    (0.088, 0.0, math.pi / 2),
]
_PANDA_LOWER = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
_PANDA_UPPER = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])


def _panda():
    """Oracle inputs of the Panda from explicit modified-DH products at q = 0."""
    A = []
    T = np.eye(4)
    for a, d, alpha in _PANDA_ROWS:
        T = T @ _rotx(alpha) @ _translation([a, 0, 0]) @ _rotz(0.0) @ _translation([0, 0, d])
        A.append(T.copy())
    A = np.stack(A)
    home = A[-1] @ _translation([0, 0, 0.107])
    # joint r turns about the z axis of DH frame r, through its origin
    Y = np.stack([ref.adjoint(A[r]) @ np.array([0, 0, 1.0, 0, 0, 0]) for r in range(7)], axis=1)
    rng = np.random.default_rng(7)
    q = rng.uniform(_PANDA_LOWER, _PANDA_UPPER)
    return Y, home, A, ["revolute"] * 7, q


_BUILDERS = {
    "single_R": lambda: _random_case(101, 1, ["revolute"]),
    "single_P": lambda: _random_case(102, 1, ["prismatic"]),
    "single_H": lambda: _random_case(103, 1, ["helical"]),
    "planar_3R": _planar_3r,
    "mixed_HRP": lambda: _random_case(104, 3, ["helical", "revolute", "prismatic"]),
    "prismatic_3": lambda: _random_case(105, 3, ["prismatic"] * 3),
    "coaxial_RPHR": _coaxial_rphr,
    "mixed_RPHRP": lambda: _random_case(
        106, 5, ["revolute", "prismatic", "helical", "revolute", "prismatic"]
    ),
    "spatial_6R": lambda: _random_case(107, 6, ["revolute"] * 6),
    "random_7": lambda: _random_case(108, 7, None),
    "panda": _panda,
}

#: Chains for orders 1..4 (1 to 7 joints).
CASE_NAMES = tuple(_BUILDERS)
#: Chains of at most 3 joints, for orders 5..MAX_ORDER.
SMALL_CASE_NAMES = ("single_R", "single_P", "single_H", "planar_3R", "mixed_HRP", "prismatic_3")


@functools.cache
def get_case(name: str) -> ChainCase:
    Y, home, A, kinds, q = _BUILDERS[name]()
    for arr in (Y, home, A, q):
        arr.flags.writeable = False
    if name == "panda":
        chain = sj.models.panda()
    else:
        chain = sj.Chain.from_spatial(Y, home, body_poses=A)
    return ChainCase(name, chain, Y, home, A, tuple(kinds), q)


# ---------------------------------------------------------------------------
# Fixtures
# ---------------------------------------------------------------------------


@pytest.fixture
def rng() -> np.random.Generator:
    """A freshly seeded generator (the same numbers in every test)."""
    return np.random.default_rng(20140301)


@pytest.fixture(params=CASE_NAMES)
def case(request) -> ChainCase:
    """Every test chain: 1 to 7 joints, R/P/H, commuting screws, the Panda."""
    return get_case(request.param)


@pytest.fixture(params=SMALL_CASE_NAMES)
def small_case(request) -> ChainCase:
    """The chains of at most 3 joints (for high orders)."""
    return get_case(request.param)


@pytest.fixture(params=FRAMES)
def frame(request) -> str:
    return request.param


@pytest.fixture
def case_by_name():
    """The case builder itself: case_by_name("panda") -> ChainCase."""
    return get_case


@pytest.fixture
def panda_case() -> ChainCase:
    return get_case("panda")


@pytest.fixture
def planar_case() -> ChainCase:
    return get_case("planar_3R")


@pytest.fixture
def mixed_case() -> ChainCase:
    return get_case("mixed_RPHRP")


@pytest.fixture
def restore_memory_limit():
    """Restores screwjet's memory limit after the test, whatever it did."""
    old = sj.get_memory_limit()
    yield old
    sj.set_memory_limit(old)
