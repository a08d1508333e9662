"""screwjet: higher-order kinematics of lower-pair chains.

Closed-form partial derivatives of any order of the joint screws of a serial chain, as
nested Lie brackets (A. Müller, Mechanism and Machine Theory 76, 2014), computed by a
header-only C++17/Eigen library.

Conventions
-----------
- A screw or twist is (w, v): angular part first, then linear. Pinocchio and Drake put the
  linear part first; never mix the two silently.
- Sets of screws are (6, n) arrays, one screw per column; poses are (4, 4); a batch of
  configurations q of shape (B, n) gives results with a leading B axis.
- Frames: 'spatial' (Pinocchio WORLD), 'body' (LOCAL: the tip frame, or body r),
  'hybrid' (LOCAL_WORLD_ALIGNED: the target origin with spatial axes).
- Derivatives are compact: ScrewDerivatives.values (6, m) with .index rows
  (i, b_1, ..., b_v); .dense() gives (6, n, n, ..., n) with
  dense[:, i, a_1, ..., a_v] = d^v X_i / dq_a1 ... dq_av.
- Every returned array is new (or read-only); a Chain is immutable and may be shared
  across threads.
"""

from __future__ import annotations

from . import models
from ._core import (
    CPP_VERSION,
    MAX_ORDER,
    Chain,
    FkDerivatives,
    Frame,
    ScrewDerivatives,
    __version__,
    ad_matrix,
    adjoint_matrix,
    body_poses,
    derivative_index,
    entry_count,
    exp_screw,
    fk,
    fk_derivatives,
    fk_taylor,
    get_memory_limit,
    hat,
    inverse_kinematics_derivatives,
    jacobian,
    jacobian_derivative,
    jacobian_time_derivatives,
    lie_bracket,
    point_derivatives,
    screw_derivatives,
    screw_taylor,
    se3_inverse,
    set_memory_limit,
    skew,
    twist_derivatives,
    vee,
)
from .closed_forms import twist_derivatives_closed_form
from .loops import CompatibilityCondition, LocalMobility, Loop, local_mobility
from .motion_spaces import LieClosure, MotionSpace, lie_closure, motion_space
from .singularity import SingularityEscape, singularity_escape

__all__ = [
    "CPP_VERSION",
    "MAX_ORDER",
    "Chain",
    "CompatibilityCondition",
    "FkDerivatives",
    "Frame",
    "LieClosure",
    "LocalMobility",
    "Loop",
    "MotionSpace",
    "ScrewDerivatives",
    "SingularityEscape",
    "__version__",
    "ad_matrix",
    "adjoint_matrix",
    "body_poses",
    "derivative_index",
    "entry_count",
    "exp_screw",
    "fk",
    "fk_derivatives",
    "fk_taylor",
    "get_memory_limit",
    "hat",
    "inverse_kinematics_derivatives",
    "jacobian",
    "jacobian_derivative",
    "jacobian_time_derivatives",
    "lie_bracket",
    "lie_closure",
    "local_mobility",
    "models",
    "motion_space",
    "point_derivatives",
    "screw_derivatives",
    "screw_taylor",
    "se3_inverse",
    "set_memory_limit",
    "singularity_escape",
    "skew",
    "twist_derivatives",
    "twist_derivatives_closed_form",
    "vee",
]
