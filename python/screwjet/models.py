"""Embedded robot models and classic mechanisms: nothing to download.

Each robot function returns a fresh :class:`screwjet.Chain`, each mechanism function a
:class:`screwjet.Loop` at a closed configuration. The numbers and their sources are listed
in ``third_party_notes.md``; :func:`by_name` looks any of them up by a name in
:data:`NAMES`, and :data:`MODELS` holds each robot's reference configuration, joint limits
and (where published) inertias.

Inertia data are plain lists, one ``(mass, com, inertia)`` per body: mass in kg, the centre
of mass (3,) in m and the inertia (3, 3) in kg m^2 about the centre of mass, both in the
body's frame (body r = DH frame r of the table, the frame the joint r moves); None where no
published values are known.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._core import Chain, Loop

_DEG = math.pi / 180
_INCH = 0.0254

#: Franka Emika Panda, modified (Craig) DH rows (theta_offset, d, a, alpha) in metres and
#: radians, as published in Franka's robot documentation; the row for joint r holds
#: a_{r-1} and alpha_{r-1}.
PANDA_DH = np.array(
    [
        [0.0, 0.333, 0.0, 0.0],
        [0.0, 0.0, 0.0, -np.pi / 2],
        [0.0, 0.316, 0.0, np.pi / 2],
        [0.0, 0.0, 0.0825, np.pi / 2],
        [0.0, 0.384, -0.0825, -np.pi / 2],
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.0, 0.0, 0.088, np.pi / 2],
    ]
)

#: The flange frame relative to DH frame 7: a translation of 0.107 m along z.
PANDA_FLANGE = np.array(
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.107],
        [0.0, 0.0, 0.0, 1.0],
    ]
)

#: Joint limits (rad), rows (lower, upper), from the same documentation.
PANDA_LIMITS = np.array(
    [
        [-2.8973, 2.8973],
        [-1.7628, 1.7628],
        [-2.8973, 2.8973],
        [-3.0718, -0.0698],
        [-2.8973, 2.8973],
        [-0.0175, 3.7525],
        [-2.8973, 2.8973],
    ]
)

#: Franka's "ready" configuration, a common non-singular reference pose.
PANDA_READY = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])


#: Universal Robots UR5, standard DH rows (theta_offset, d, a, alpha), metres and radians,
#: as published by Universal Robots ("DH parameters for calculations of kinematics and
#: dynamics").
UR5_DH = np.array(
    [
        [0.0, 0.089159, 0.0, np.pi / 2],
        [0.0, 0.0, -0.425, 0.0],
        [0.0, 0.0, -0.39225, 0.0],
        [0.0, 0.10915, 0.0, np.pi / 2],
        [0.0, 0.09465, 0.0, -np.pi / 2],
        [0.0, 0.0823, 0.0, 0.0],
    ]
)


def panda() -> Chain:
    """Franka Emika Panda arm (7 revolute joints), tip at the flange.

    Returns
    -------
    Chain
        Built from :data:`PANDA_DH` (modified convention) with :data:`PANDA_FLANGE` as tip;
        body r's frame is DH frame r + 1 of the documentation.
    """
    return Chain.from_dh(PANDA_DH, convention="modified", tip=PANDA_FLANGE)


def ur5() -> Chain:
    """Universal Robots UR5 (6 revolute joints), tip at the tool flange (DH frame 6).

    Returns
    -------
    Chain
        Built from :data:`UR5_DH` (standard convention).
    """
    return Chain.from_dh(UR5_DH, convention="standard")


#: A UR5 configuration away from its singularities (elbow bent, wrist not aligned).
UR5_HOME = np.array([0.0, -1.2, 1.4, -1.8, -np.pi / 2, 0.3])

#: UR5 joint ranges (rad): +-360 degrees on every joint (Universal Robots' specification).
UR5_LIMITS = np.tile([-2 * np.pi, 2 * np.pi], (6, 1))


# ---------------------------------------------------------------------------------------
# KUKA LBR iiwa 14 R820
# ---------------------------------------------------------------------------------------

#: KUKA LBR iiwa 14 R820, standard DH rows (theta_offset, d, a, alpha) in m and rad: the
#: axis distances of KUKA's specification (base to A2 0.36 m, A2-A4 0.42 m, A4-A6 0.40 m,
#: A6 to the flange 0.126 m), a = 0, alternating twists.
IIWA14_DH = np.array(
    [
        [0.0, 0.36, 0.0, -np.pi / 2],
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.0, 0.42, 0.0, np.pi / 2],
        [0.0, 0.0, 0.0, -np.pi / 2],
        [0.0, 0.4, 0.0, -np.pi / 2],
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.0, 0.126, 0.0, 0.0],
    ]
)

#: Joint limits (rad) from KUKA's specification: +-170, 120, 170, 120, 170, 120, 175 deg.
IIWA14_LIMITS = np.array([[-a, a] for a in (170, 120, 170, 120, 170, 120, 175)]) * _DEG

#: A bent, non-singular reference configuration.
IIWA14_READY = np.array([0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0])

#: KUKA publishes no link inertias for the iiwa (the values found in community URDFs are
#: CAD estimates), so none are embedded.
IIWA14_INERTIAS = None


def iiwa14() -> Chain:
    """KUKA LBR iiwa 14 R820 (7 revolute joints), tip at the flange (DH frame 7).

    Returns
    -------
    Chain
        Built from :data:`IIWA14_DH` (standard convention).
    """
    return Chain.from_dh(IIWA14_DH, convention="standard")


# ---------------------------------------------------------------------------------------
# Unimation PUMA 560
# ---------------------------------------------------------------------------------------

#: Unimation PUMA 560, standard DH rows (theta_offset, d, a, alpha) as in P. Corke's
#: Robotics Toolbox (``mdl_puma560`` / ``models.DH.Puma560``), from Corke and
#: Armstrong-Helouvry, "A search for consensus among model parameters reported for the
#: PUMA 560 robot", ICRA 1994: a2 = 0.4318, a3 = 0.0203, d3 = 0.15005, d4 = 0.4318 m.
#: The shoulder is the origin (d1 = 0; recent toolbox versions add the 0.672 m pedestal,
#: a base offset that changes no derivative).
PUMA560_DH = np.array(
    [
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.0, 0.0, 0.4318, 0.0],
        [0.0, 0.15005, 0.0203, -np.pi / 2],
        [0.0, 0.4318, 0.0, np.pi / 2],
        [0.0, 0.0, 0.0, -np.pi / 2],
        [0.0, 0.0, 0.0, 0.0],
    ]
)

#: Joint limits (rad) as in the Robotics Toolbox (from Wang and Chen, IEEE Trans. Robotics
#: and Automation 7(4), 1991): +-160, 110, 135, 266, 100, 266 deg.
PUMA560_LIMITS = np.array([[-a, a] for a in (160, 110, 135, 266, 100, 266)]) * _DEG

#: The toolbox's "nominal" table-top configuration qn = (0, pi/4, pi, 0, pi/4, 0).
PUMA560_NOMINAL = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])

#: A non-singular reference configuration inside :data:`PUMA560_LIMITS` (qn with the elbow
#: at 2.2 rad instead of pi, which is outside the toolbox's +-135 degree range).
PUMA560_READY = np.array([0.0, np.pi / 4, 2.2, 0.0, np.pi / 4, 0.0])


def _rtb_inertia(m, r, I):
    """Robotics Toolbox link data: I = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] about the com."""
    xx, yy, zz, xy, yz, xz = I
    return (
        float(m),
        np.array(r, dtype=float),
        np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]], dtype=float),
    )


#: PUMA 560 link inertias (mass kg, com m, inertia about the com kg m^2, in the link's DH
#: frame) as in the Robotics Toolbox (Armstrong, Khatib and Burdick 1986 via Corke and
#: Armstrong-Helouvry 1994). Link 1 has mass 0 and Iyy = 0.35: only its inertia about the
#: joint-1 axis was identified.
PUMA560_INERTIAS = [
    _rtb_inertia(0.0, [0, 0, 0], [0, 0.35, 0, 0, 0, 0]),
    _rtb_inertia(17.4, [-0.3638, 0.006, 0.2275], [0.13, 0.524, 0.539, 0, 0, 0]),
    _rtb_inertia(4.8, [-0.0203, -0.0141, 0.070], [0.066, 0.086, 0.0125, 0, 0, 0]),
    _rtb_inertia(0.82, [0, 0.019, 0], [1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0]),
    _rtb_inertia(0.34, [0, 0, 0], [0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0]),
    _rtb_inertia(0.09, [0, 0, 0.032], [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0]),
]


def puma560() -> Chain:
    """Unimation PUMA 560 (6 revolute joints, spherical wrist), tip at DH frame 6.

    Returns
    -------
    Chain
        Built from :data:`PUMA560_DH` (standard convention).
    """
    return Chain.from_dh(PUMA560_DH, convention="standard")


# ---------------------------------------------------------------------------------------
# Stanford arm
# ---------------------------------------------------------------------------------------

#: Stanford arm (Scheinman), standard DH rows (theta_offset, d, a, alpha) as in the
#: Robotics Toolbox (``models.DH.Stanford``, kinematics from Stanford AIM-177, fig. 2.3):
#: d1 = 0.412, d2 = 0.154 m, joint 3 prismatic (theta = -pi/2, a = 0.0203 m, q3 = d3).
STANFORD_DH = np.array(
    [
        [0.0, 0.412, 0.0, -np.pi / 2],
        [0.0, 0.154, 0.0, np.pi / 2],
        [-np.pi / 2, 0.0, 0.0203, 0.0],
        [0.0, 0.0, 0.0, -np.pi / 2],
        [0.0, 0.0, 0.0, np.pi / 2],
        [0.0, 0.0, 0.0, 0.0],
    ]
)

#: Joint types of :data:`STANFORD_DH`.
STANFORD_JOINT_TYPES = ("revolute", "revolute", "prismatic", "revolute", "revolute", "revolute")

#: Joint limits as in the Robotics Toolbox: +-170, 170 deg, 12 to 50 inch (m), +-170, 90,
#: 170 deg.
STANFORD_LIMITS = np.array(
    [
        [-170 * _DEG, 170 * _DEG],
        [-170 * _DEG, 170 * _DEG],
        [12 * _INCH, 50 * _INCH],
        [-170 * _DEG, 170 * _DEG],
        [-90 * _DEG, 90 * _DEG],
        [-170 * _DEG, 170 * _DEG],
    ]
)

#: A reference configuration inside the limits, away from the wrist singularity.
STANFORD_READY = np.array([0.0, 0.5, 0.6, 0.3, 0.7, 0.0])

#: Stanford arm link inertias as in the Robotics Toolbox (Paul 1981, "Robot manipulators",
#: tables 6.5 and 6.6), typed as published. Caution: several centres of mass (link 2 at
#: -1.054 m, link 3 at -6.447 m, link 6 at 1.554 m) are implausible for this arm; they are
#: the toolbox's numbers, kept for comparisons with it, not physical data.
STANFORD_INERTIAS = [
    _rtb_inertia(9.29, [0, 0.0175, -0.1105], [0.276, 0.255, 0.071, 0, 0, 0]),
    _rtb_inertia(5.01, [0, -1.054, 0], [0.108, 0.018, 0.100, 0, 0, 0]),
    _rtb_inertia(4.25, [0, 0, -6.447], [2.51, 2.51, 0.006, 0, 0, 0]),
    _rtb_inertia(1.08, [0, 0.092, -0.054], [0.002, 0.001, 0.001, 0, 0, 0]),
    _rtb_inertia(0.630, [0, 0.566, 0.003], [0.003, 0.0004, 0, 0, 0, 0]),
    _rtb_inertia(0.51, [0, 0, 1.554], [0.013, 0.013, 0.0003, 0, 0, 0]),
]


def stanford() -> Chain:
    """Stanford arm (R R P R R R), tip at DH frame 6.

    Returns
    -------
    Chain
        Built from :data:`STANFORD_DH` (standard convention, joint 3 prismatic).
    """
    return Chain.from_dh(STANFORD_DH, convention="standard", joint_types=STANFORD_JOINT_TYPES)


# ---------------------------------------------------------------------------------------
# classic mechanisms (single closed loops)
# ---------------------------------------------------------------------------------------


def _revolute(axis, point) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    return np.concatenate([axis, np.cross(np.asarray(point, dtype=float), axis)])


def four_bar_points(
    ground: float = 2.5,
    crank: float = 1.0,
    coupler: float = 2.0,
    rocker: float = 1.6,
    crank_angle: float = 1.1,
) -> np.ndarray:
    """The joint centres A, B, C, D (4, 2) of a planar four-bar (see :func:`four_bar`)."""
    lengths = np.array([ground, crank, coupler, rocker], dtype=float)
    if not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError(f"four_bar: link lengths must be positive, got {lengths.tolist()}")
    A = np.array([0.0, 0.0])
    D = np.array([ground, 0.0])
    B = A + crank * np.array([math.cos(crank_angle), math.sin(crank_angle)])
    d = float(np.linalg.norm(D - B))
    if d > coupler + rocker or d < abs(coupler - rocker) or d == 0.0:
        raise ValueError(
            f"four_bar: the loop does not close at crank_angle={crank_angle} "
            f"(|BD| = {d:.4g}, coupler {coupler}, rocker {rocker})"
        )
    a = (coupler**2 - rocker**2 + d**2) / (2 * d)
    h = math.sqrt(max(coupler**2 - a**2, 0.0))
    e = (D - B) / d
    C = B + a * e + h * np.array([-e[1], e[0]])
    return np.array([A, B, C, D])


def four_bar(
    ground: float = 2.5,
    crank: float = 1.0,
    coupler: float = 2.0,
    rocker: float = 1.6,
    crank_angle: float = 1.1,
) -> Loop:
    """A planar four-bar linkage at a closed configuration (revolute joints along z).

    Ground pivots A = (0, 0) and D = (ground, 0); the crank AB at ``crank_angle`` from the
    ground line, the coupler BC and the rocker CD (C on the left of B -> D). The loop runs
    A, B, C, D; a generic four-bar is regular with one degree of freedom.

    Returns
    -------
    Loop
        ``Loop.from_spatial`` of the four joint screws (w, v) at this configuration (q = 0).
    """
    P = four_bar_points(ground, crank, coupler, rocker, crank_angle)
    Y = np.column_stack([_revolute([0, 0, 1], [x, y, 0]) for x, y in P])
    return Loop.from_spatial(Y)


def _dh_frame(theta: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, 0],
            [0, 0, 0, 1],
        ]
    )


def bennett(a: float = 1.0, alpha: float = 0.5, beta: float = 1.1, theta: float = 0.9) -> Loop:
    """The Bennett linkage (a mobile spatial 4R loop) at a closed configuration.

    Opposite links are equal, (a, alpha) and (b, beta) with a / sin(alpha) = b / sin(beta);
    the joint angles satisfy tan(t1/2) tan(t2/2) = sin((beta + alpha)/2) /
    sin((beta - alpha)/2), t3 = -t1, t4 = -t2 (Bennett 1903). The Chebychev-Grubler-Kutzbach
    count gives -2, yet the loop moves with one degree of freedom.

    Parameters
    ----------
    a : float
        Length of links 1 and 3 (b follows).
    alpha, beta : float
        Twists of links 1, 3 and 2, 4 (rad), 0 < alpha < beta < pi.
    theta : float
        The first joint angle of the configuration, in (0, pi).

    Returns
    -------
    Loop
        ``Loop.from_spatial`` of the joint screws (joint i about z of DH frame i - 1).
    """
    if not (0 < alpha < beta < math.pi) or a <= 0 or not (0 < theta < math.pi):
        raise ValueError(
            "bennett: expected a > 0, 0 < alpha < beta < pi and 0 < theta < pi, got "
            f"a={a}, alpha={alpha}, beta={beta}, theta={theta}"
        )
    b = a * math.sin(beta) / math.sin(alpha)
    k = math.sin((beta + alpha) / 2) / math.sin((beta - alpha) / 2)
    theta2 = 2 * math.atan(k / math.tan(theta / 2))
    F = np.eye(4)
    cols = []
    for t, (length, twist) in zip(
        (theta, theta2, -theta, -theta2), ((a, alpha), (b, beta), (a, alpha), (b, beta))
    ):
        cols.append(_revolute(F[:3, 2], F[:3, 3]))
        F = F @ _dh_frame(t, length, twist)
    return Loop.from_spatial(np.column_stack(cols), home=F)


# ---------------------------------------------------------------------------------------
# lookup
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ModelInfo:
    """An embedded robot: its constructor, a reference configuration, limits, inertias."""

    name: str
    title: str
    make: Callable[[], Chain]
    reference: np.ndarray
    limits: np.ndarray
    inertias: list | None


#: The embedded robots by name.
MODELS: dict[str, ModelInfo] = {
    "iiwa14": ModelInfo(
        "iiwa14", "KUKA LBR iiwa 14 R820", iiwa14, IIWA14_READY, IIWA14_LIMITS, IIWA14_INERTIAS
    ),
    "panda": ModelInfo("panda", "Franka Emika Panda", panda, PANDA_READY, PANDA_LIMITS, None),
    "puma560": ModelInfo(
        "puma560", "Unimation PUMA 560", puma560, PUMA560_READY, PUMA560_LIMITS, PUMA560_INERTIAS
    ),
    "stanford": ModelInfo(
        "stanford", "Stanford arm", stanford, STANFORD_READY, STANFORD_LIMITS, STANFORD_INERTIAS
    ),
    "ur5": ModelInfo("ur5", "Universal Robots UR5", ur5, UR5_HOME, UR5_LIMITS, None),
}

#: The embedded closed-loop mechanisms by name.
MECHANISMS: dict[str, Callable[[], Loop]] = {"bennett": bennett, "four_bar": four_bar}

#: Every name :func:`by_name` knows, sorted.
NAMES: tuple[str, ...] = tuple(sorted([*MODELS, *MECHANISMS]))


def by_name(name: str) -> Chain | Loop:
    """The embedded robot (a Chain) or mechanism (a Loop) called ``name`` (see NAMES).

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones).
    """
    if name in MODELS:
        return MODELS[name].make()
    if name in MECHANISMS:
        return MECHANISMS[name]()
    raise ValueError(f"unknown robot '{name}'; expected one of: {', '.join(NAMES)}")


__all__ = [
    "IIWA14_DH",
    "IIWA14_INERTIAS",
    "IIWA14_LIMITS",
    "IIWA14_READY",
    "MECHANISMS",
    "MODELS",
    "NAMES",
    "PANDA_DH",
    "PANDA_FLANGE",
    "PANDA_LIMITS",
    "PANDA_READY",
    "PUMA560_DH",
    "PUMA560_INERTIAS",
    "PUMA560_LIMITS",
    "PUMA560_NOMINAL",
    "PUMA560_READY",
    "STANFORD_DH",
    "STANFORD_INERTIAS",
    "STANFORD_JOINT_TYPES",
    "STANFORD_LIMITS",
    "STANFORD_READY",
    "UR5_DH",
    "UR5_HOME",
    "UR5_LIMITS",
    "ModelInfo",
    "bennett",
    "by_name",
    "four_bar",
    "four_bar_points",
    "iiwa14",
    "panda",
    "puma560",
    "stanford",
    "ur5",
]
