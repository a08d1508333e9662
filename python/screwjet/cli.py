"""The ``screwjet`` command: a kinematic report on an embedded robot.

``screwjet`` (or ``python -m screwjet``) prints, for the Panda at its ready configuration:
the tip pose, the spatial Jacobian, the number of distinct derivative entries per order,
and how each order agrees with a central finite difference of the order below.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

import numpy as np

from . import _core, models

ROBOTS: dict[str, tuple[Callable[[], _core.Chain], np.ndarray]] = {
    "panda": (models.panda, models.PANDA_READY),
}


#: The finite-difference check uses dense tensors; it is skipped above this size per tensor.
FD_CHECK_BYTES = 64 * 2**20


class CliError(Exception):
    """An error reported as one line on stderr with exit status 2."""


def finite_difference_check(
    chain: _core.Chain, q: np.ndarray, order: int, frame: str, step: float = 1e-5
) -> float:
    """Largest relative gap between the order-v tensor and the central difference of order v-1.

    D_v[:, i, a_1..a_{v-1}, j] is compared with (D_{v-1}(q + h e_j) - D_{v-1}(q - h e_j)) / 2h,
    relative to the largest entry of D_v (the difference has an O(h^2) error).
    """

    def lower(x: np.ndarray) -> np.ndarray:
        if order == 1:
            return _core.jacobian(chain, x, frame)
        return _core.jacobian_derivative(chain, x, order - 1, frame)

    exact = _core.jacobian_derivative(chain, q, order, frame)
    approx = np.empty_like(exact)
    for j in range(chain.dof):
        e = np.zeros(chain.dof)
        e[j] = step
        approx[..., j] = (lower(q + e) - lower(q - e)) / (2 * step)
    scale = max(float(np.abs(exact).max()), 1e-300)
    return float(np.abs(exact - approx).max() / scale)


def report(robot: str, q: np.ndarray | None, max_order: int) -> str:
    """The text of the report (see the module docstring)."""
    if robot not in ROBOTS:
        raise CliError(f"unknown robot '{robot}'; expected one of: {', '.join(sorted(ROBOTS))}")
    if not 1 <= max_order <= _core.MAX_ORDER:
        raise CliError(f"--order must be in 1..{_core.MAX_ORDER}, got {max_order}")
    make, ready = ROBOTS[robot]
    chain = make()
    q = ready if q is None else q
    if q.shape != (chain.dof,):
        raise CliError(f"--q needs {chain.dof} joint values for {robot}, got {q.size}")
    lines = []
    with np.printoptions(precision=5, suppress=True, linewidth=110):
        lines.append(f"screwjet {_core.__version__}: {robot}, {chain.dof} joints ({chain!r})")
        lines.append(f"q = {q}")
        lines.append("\ntip pose fk(q) (4 x 4, metres):")
        lines.append(str(_core.fk(chain, q)))
        lines.append("\nspatial Jacobian (6 x n, rows w_x w_y w_z v_x v_y v_z):")
        lines.append(str(_core.jacobian(chain, q, "spatial")))
        sv = np.linalg.svd(_core.jacobian(chain, q, "spatial"), compute_uv=False)
        lines.append(f"singular values: {sv}")
    lines.append("\nderivatives of the joint screws (distinct nonzero entries per order, and the")
    lines.append("relative gap to a central finite difference of the order below, h = 1e-5):")
    lines.append(f"{'order':>5} {'spatial':>9} {'body':>9} {'hybrid':>9}   fd gap (s/b/h)")
    for v in range(1, max_order + 1):
        counts = [_core.entry_count(chain.dof, v, f) for f in ("spatial", "body", "hybrid")]
        if 8 * 6 * chain.dof ** (v + 1) <= FD_CHECK_BYTES:
            gaps = [finite_difference_check(chain, q, v, f) for f in ("spatial", "body", "hybrid")]
            check = " ".join(f"{g:.1e}" for g in gaps)
        else:
            check = "(dense tensor too large for the check)"
        lines.append(f"{v:>5} {counts[0]:>9} {counts[1]:>9} {counts[2]:>9}   {check}")
    return "\n".join(lines)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="screwjet", description="Kinematic report on an embedded robot model."
    )
    parser.add_argument("command", nargs="?", default="report", help="'report' (may be omitted)")
    parser.add_argument("robot", nargs="?", default=None, help="robot model (default: panda)")
    parser.add_argument("--order", type=int, default=4, help="highest derivative order (4)")
    parser.add_argument("--q", type=float, nargs="+", help="joint values (default: ready pose)")
    args = parser.parse_args(argv)
    # `screwjet panda`: a single positional that is not a command names the robot.
    if args.command != "report":
        if args.robot is not None:
            parser.error(
                f"argument command: invalid choice: {args.command!r} (choose from 'report')"
            )
        args.command, args.robot = "report", args.command
    if args.robot is None:
        args.robot = "panda"
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``screwjet`` and ``python -m screwjet``; returns the exit status."""
    args = parse_args(argv)
    try:
        q = None if args.q is None else np.asarray(args.q, dtype=float)
        print(report(args.robot, q, args.order))
    except (CliError, ValueError) as error:
        print(f"screwjet: error: {error}", file=sys.stderr)
        return 2
    return 0
