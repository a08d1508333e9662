"""Embedded robot models: nothing to download.

Each function returns a fresh :class:`screwjet.Chain`. The numbers and their sources are
listed in ``third_party_notes.md``.
"""

from __future__ import annotations

import numpy as np

from ._core import Chain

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


__all__ = ["PANDA_DH", "PANDA_FLANGE", "PANDA_LIMITS", "PANDA_READY", "UR5_DH", "panda", "ur5"]
