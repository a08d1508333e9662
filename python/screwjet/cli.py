"""The ``screwjet`` command: kinematic reports and derivative sweeps.

``screwjet`` (or ``python -m screwjet``) prints the report on the Panda at its ready
configuration: the tip pose, the spatial Jacobian, the number of distinct derivative entries
per order and how each order agrees with a central finite difference of the order below,
the derivative norms, twist and tip derivatives along a sample motion and the mechanism
findings. The commands:

- ``screwjet report ROBOT_OR_URDF [--base LINK] [--tip LINK] [--order K] [--q ...]
  [--out DIR] [--json]``: the report (text, or JSON with ``--json``); with ``--out`` also
  ``report.txt`` (or ``report.json``) and the PNG plots in DIR;
- ``screwjet sweep ROBOT_OR_URDF --samples N [--order K] [--seed S] [--out PATH]``:
  derivative statistics over N random configurations within the joint limits, as a CSV.

ROBOT is one of :data:`screwjet.models.NAMES`; errors print one line and exit with 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import _core, models
from .report import FD_CHECK_BYTES, build_report, finite_difference_check, resolve, sweep
from .report import write_plots as _write_plots

COMMANDS = ("report", "sweep")


class CliError(Exception):
    """An error reported as one line on stderr with exit status 2."""


def report(robot: str, q: np.ndarray | None, max_order: int, base=None, tip=None) -> str:
    """The text of the report on ``robot`` (a model name or a URDF) at q."""
    return build_report(resolve(robot, base, tip), q, max_order).text


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="screwjet",
        description="Kinematic report (or derivative sweep) on an embedded robot model or a URDF.",
        epilog=f"robots: {', '.join(models.NAMES)}, or a URDF file",
    )
    parser.add_argument(
        "command", nargs="?", default="report", help="'report' (default, may be omitted) or 'sweep'"
    )
    parser.add_argument(
        "robot", nargs="?", default=None, help="robot model name or URDF file (default: panda)"
    )
    parser.add_argument("--base", help="URDF: base link (default: the root link)")
    parser.add_argument(
        "--tip", help="URDF: tip link (default: the last link before the tree branches)"
    )
    parser.add_argument(
        "--order", type=int, default=None, help="highest derivative order (report: 4, sweep: 3)"
    )
    parser.add_argument("--q", type=float, nargs="+", help="joint values (default: reference pose)")
    parser.add_argument("--out", help="report: directory for report and plots; sweep: CSV path")
    parser.add_argument("--json", action="store_true", help="report: JSON instead of text")
    parser.add_argument("--samples", type=int, default=None, help="sweep: configurations (100)")
    parser.add_argument("--seed", type=int, default=0, help="sweep: random seed (0)")
    parser.add_argument("--no-progress", action="store_true", help="sweep: no progress bar")
    args = parser.parse_args(argv)
    # `screwjet panda`: a single positional that is not a command names the robot.
    if args.command not in COMMANDS:
        if args.robot is not None:
            parser.error(
                f"argument command: invalid choice: {args.command!r} "
                f"(choose from {', '.join(repr(c) for c in COMMANDS)})"
            )
        args.command, args.robot = "report", args.command
    if args.robot is None:
        args.robot = "panda"
    if args.order is None:
        args.order = 4 if args.command == "report" else 3
    if args.command == "report" and args.samples is not None:
        parser.error("--samples applies to 'sweep'")
    if args.command == "sweep":
        if args.json:
            parser.error("--json applies to 'report'")
        if args.q is not None:
            parser.error("--q applies to 'report'")
        if args.samples is None:
            args.samples = 100
    return args


def _run(args: argparse.Namespace) -> int:
    if not 1 <= args.order <= _core.MAX_ORDER:
        raise CliError(f"--order must be in 1..{_core.MAX_ORDER}, got {args.order}")
    target = resolve(args.robot, args.base, args.tip)
    if args.command == "sweep":
        path = sweep(
            target, args.samples, args.order, args.seed, args.out, progress=not args.no_progress
        )
        print(f"wrote {path} ({args.samples} configurations, orders 1..{args.order})")
        return 0
    q = None if args.q is None else np.asarray(args.q, dtype=float)
    rep = build_report(target, q, args.order)
    written = []
    if args.out is not None:
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise CliError(f"--out: '{out}' exists and is not a directory")
        q_used = np.asarray(rep.data["q"])
        written = _write_plots(target, q_used, args.order, out)
        name = "report.json" if args.json else "report.txt"
        written.insert(0, out / name)
        rep.data["files"] = [str(p) for p in written]
        body = json.dumps(rep.data, indent=2) if args.json else rep.text + _files(written)
        (out / name).write_text(body + "\n", encoding="utf-8")
    if args.json:
        print(json.dumps(rep.data, indent=2))
    else:
        print(rep.text + _files(written))
    return 0


def _files(paths) -> str:
    if not paths:
        return ""
    return "\n\nfiles:\n" + "\n".join(f"  {p}" for p in paths)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``screwjet`` and ``python -m screwjet``; returns the exit status."""
    args = parse_args(argv)
    try:
        return _run(args)
    except BrokenPipeError:  # `screwjet | head`: the reader left
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except (CliError, ValueError, ImportError, OSError) as error:
        message = str(error).splitlines()[0] if str(error) else type(error).__name__
        print(f"screwjet: error: {message}", file=sys.stderr)
        return 2


__all__ = [
    "COMMANDS",
    "FD_CHECK_BYTES",
    "CliError",
    "finite_difference_check",
    "main",
    "parse_args",
    "report",
]
