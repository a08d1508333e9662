"""Kinematic reports on a robot (embedded model or URDF) and derivative sweeps.

Used by the ``screwjet`` command (:mod:`screwjet.cli`):

- :func:`resolve` turns a robot name (:data:`screwjet.models.NAMES`) or a URDF (path or
  XML) with optional base and tip links into a :class:`Target`;
- :func:`build_report` computes the report at a configuration: the text and the same
  numbers as a JSON-ready dict;
- :func:`write_plots` draws the PNG figures (matplotlib, Agg backend);
- :func:`sweep` evaluates derivative statistics over random configurations and writes a
  CSV file atomically.
"""

from __future__ import annotations

import csv
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core, models
from .loops import Loop, local_mobility
from .motion_spaces import lie_closure, motion_space
from .singularity import singularity_escape

#: The finite-difference check uses dense tensors; it is skipped above this size per tensor.
FD_CHECK_BYTES = 64 * 2**20
FRAMES = ("spatial", "body", "hybrid")


@dataclass(frozen=True)
class Target:
    """What a report is about: a serial chain or a closed loop.

    ``reference`` is the default configuration, ``limits`` (n, 2) the joint ranges
    (-inf/inf where unknown), ``joint_names`` the URDF joint names (or q0, q1, ...).
    """

    name: str
    title: str
    chain: _core.Chain | None = None
    loop: Loop | None = None
    reference: np.ndarray | None = None
    limits: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()
    kinds: tuple[str, ...] = ()

    @property
    def dof(self) -> int:
        return self.chain.dof if self.chain is not None else self.loop.n


def _default_tip(model, base: str) -> str:
    """The last link below ``base`` before the tree branches (or the leaf).

    While no moving joint has been passed, a branching link does not stop the walk if
    exactly one of its subtrees holds moving joints (a fixed base with sensor frames).
    """
    from .urdf import MOVING_TYPES

    def moves(link: str) -> bool:
        return any(
            (model.joints[j].type in MOVING_TYPES and model.joints[j].mimic is None)
            or moves(model.joints[j].child)
            for j in model.child_joints[link]
        )

    link, moved = base, False
    while model.child_joints[link]:
        children = model.child_joints[link]
        if len(children) > 1:
            if moved:
                break
            live = [
                j
                for j in children
                if model.joints[j].type in MOVING_TYPES or moves(model.joints[j].child)
            ]
            if len(live) != 1:
                break
            children = live
        joint = model.joints[children[0]]
        moved = moved or joint.type in MOVING_TYPES
        link = joint.child
    return link


def _is_urdf(spec: str) -> bool:
    return spec.lstrip().startswith("<") or spec.lower().endswith(".urdf") or os.path.isfile(spec)


def resolve(spec: str, base: str | None = None, tip: str | None = None) -> Target:
    """A report target from a robot name or a URDF file (or XML string).

    For a URDF, ``base`` defaults to the root link and ``tip`` to the last link below
    ``base`` before the tree branches (or the leaf); the reference configuration is the middle of the joint
    limits (0 where a joint has none).

    Raises
    ------
    ValueError
        For an unknown name, an unreadable or malformed URDF, unknown links, or
        ``--base``/``--tip`` with an embedded model.
    """
    if spec in models.MODELS or spec in models.MECHANISMS:
        if base is not None or tip is not None:
            raise ValueError(f"--base and --tip apply to URDF files, not to the model '{spec}'")
        if spec in models.MECHANISMS:
            loop = models.by_name(spec)
            return Target(
                spec,
                spec.replace("_", " "),
                loop=loop,
                reference=np.zeros(loop.n),
                limits=np.full((loop.n, 2), np.inf) * [-1, 1],
                joint_names=tuple(f"q{i}" for i in range(loop.n)),
                kinds=tuple(loop.chain.kinds),
            )
        info = models.MODELS[spec]
        chain = info.make()
        return Target(
            spec,
            info.title,
            chain=chain,
            reference=info.reference.copy(),
            limits=np.array(info.limits, dtype=float),
            joint_names=tuple(f"q{i}" for i in range(chain.dof)),
            kinds=tuple(chain.kinds),
        )
    if not _is_urdf(spec):
        raise ValueError(
            f"unknown robot '{spec}'; expected one of: {', '.join(models.NAMES)} or a URDF file"
        )
    from .urdf import load_urdf, parse_urdf

    model = parse_urdf(spec)
    base = model.root if base is None else base
    if base not in model.links:
        raise ValueError(f"unknown base link '{base}'")
    tip = _default_tip(model, base) if tip is None else tip
    uc = load_urdf(spec, base, tip)
    limits = np.array(uc.limits, dtype=float)
    finite = np.isfinite(limits).all(axis=1)
    reference = np.where(finite, limits.mean(axis=1), 0.0)
    name = Path(spec).name if not spec.lstrip().startswith("<") else (uc.robot or "urdf")
    title = f"{uc.robot or name} ({base} -> {tip})"
    return Target(
        name,
        title,
        chain=uc.chain,
        reference=reference,
        limits=limits,
        joint_names=uc.joint_names,
        kinds=uc.kinds,
    )


# ---------------------------------------------------------------------------------------
# the report
# ---------------------------------------------------------------------------------------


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


def sample_motion(n: int, order: int, seed: int = 0) -> np.ndarray:
    """Joint rates q', ..., q^(order) (order, n) of the report's sample motion.

    Drawn uniformly from [-1, 1] (rad/s^m, or m/s^m for prismatic joints) with a fixed seed,
    so every report shows the same motion.
    """
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (order, n))


@dataclass
class Report:
    """A built report: ``text`` (what the command prints) and ``data`` (JSON-ready)."""

    text: str
    data: dict = field(default_factory=dict)


def _tolist(x):
    return np.asarray(x, dtype=float).tolist()


def _check_q(target: Target, q) -> np.ndarray:
    q = target.reference if q is None else np.asarray(q, dtype=float)
    if q.shape != (target.dof,):
        raise ValueError(f"--q needs {target.dof} joint values for {target.name}, got {q.size}")
    if not np.all(np.isfinite(q)):
        raise ValueError("--q: the joint values must be finite")
    return q


def _check_order(order: int) -> int:
    if not 1 <= order <= _core.MAX_ORDER:
        raise ValueError(f"--order must be in 1..{_core.MAX_ORDER}, got {order}")
    return order


def build_report(target: Target, q=None, order: int = 4) -> Report:
    """The report on ``target`` at ``q`` (default: its reference configuration).

    Chains: tip pose, spatial Jacobian and its singular values, the distinct derivative
    entries per order with their norms and a finite-difference check, the twist and tip
    point derivatives along a sample motion, and the mechanism findings (rank, Lie closure
    and motion space of the joint screws, singularity escape when the Jacobian loses rank).
    Loops: the joint screws and their local mobility.
    """
    order = _check_order(order)
    q = _check_q(target, q)
    if target.loop is not None:
        return _loop_report(target, q, order)
    chain = target.chain
    n = chain.dof
    lines: list[str] = []
    data: dict = {
        "robot": target.name,
        "title": target.title,
        "dof": n,
        "kinds": list(target.kinds),
        "joint_names": list(target.joint_names),
        "q": _tolist(q),
        "order": order,
        "version": _core.__version__,
    }
    T = _core.fk(chain, q)
    J = _core.jacobian(chain, q, "spatial")
    sv = np.linalg.svd(J, compute_uv=False)
    data.update(pose=_tolist(T), jacobian=_tolist(J), singular_values=_tolist(sv))
    with np.printoptions(precision=5, suppress=True, linewidth=110):
        lines.append(f"screwjet {_core.__version__}: {target.name}, {n} joints ({chain!r})")
        if target.title != target.name:
            lines.append(target.title)
        lines.append(f"q = {q}")
        lines.append("\ntip pose fk(q) (4 x 4, metres):")
        lines.append(str(T))
        lines.append("\nspatial Jacobian (6 x n, rows w_x w_y w_z v_x v_y v_z):")
        lines.append(str(J))
        lines.append(f"singular values: {sv}")

    # ---- derivative entries, norms and finite-difference gaps ---------------------------
    lines.append("\nderivatives of the joint screws (distinct nonzero entries per order, and the")
    lines.append("relative gap to a central finite difference of the order below, h = 1e-5):")
    lines.append(f"{'order':>5} {'spatial':>9} {'body':>9} {'hybrid':>9}   fd gap (s/b/h)")
    rows = []
    norm_lines = []
    for v in range(1, order + 1):
        counts = [_core.entry_count(n, v, f) for f in FRAMES]
        gaps = None
        if 8 * 6 * n ** (v + 1) <= FD_CHECK_BYTES:
            gaps = [finite_difference_check(chain, q, v, f) for f in FRAMES]
            check = " ".join(f"{g:.1e}" for g in gaps)
        else:
            check = "(dense tensor too large for the check)"
        lines.append(f"{v:>5} {counts[0]:>9} {counts[1]:>9} {counts[2]:>9}   {check}")
        norms, maxima = [], []
        for f in FRAMES:
            vals = _core.screw_derivatives(chain, q, v, f).values
            norms.append(float(np.linalg.norm(vals)))
            maxima.append(float(np.abs(vals).max()) if vals.size else 0.0)
        norm_lines.append(
            f"  order {v}: " + "  ".join(f"{a:10.4g} {b:10.4g}" for a, b in zip(norms, maxima))
        )
        rows.append(
            {
                "order": v,
                "entries": dict(zip(FRAMES, counts)),
                "fd_gap": None if gaps is None else dict(zip(FRAMES, gaps)),
                "norm": dict(zip(FRAMES, norms)),
                "max_abs": dict(zip(FRAMES, maxima)),
            }
        )
    data["derivatives"] = rows
    lines.append(
        "\nsize of the derivatives (Frobenius norm of the distinct entries, largest |entry|;"
    )
    lines.append("units: 1/rad^v for angular rows, m/rad^v for linear rows of revolute joints):")
    lines.append(f"  {'':8} {'spatial':>21} {'body':>21} {'hybrid':>21}")
    lines.extend(norm_lines)

    # ---- time derivatives along a sample motion -------------------------------------------
    rates = sample_motion(n, order)
    qs = np.vstack([q, rates])
    V = _core.twist_derivatives(chain, qs, "spatial")  # (order, 6)
    X = _core.point_derivatives(chain, qs)  # (order + 1, 3)
    names = ["twist", "acceleration", "jerk", "jounce", "crackle", "pop", "lock", "drop"]
    with np.printoptions(precision=4, suppress=True, linewidth=110):
        lines.append("\nalong a sample motion (q', q'', ... uniform in [-1, 1] rad/s^m, seed 0):")
        lines.append(f"  q^(1..{order}) rows:")
        for m, row in enumerate(rates, start=1):
            lines.append(f"    q^({m}) = {row}")
        lines.append("  spatial twist derivatives d^m V / dt^m (w; v), rad/s^(m+1) and m/s^(m+1):")
        for m, row in enumerate(V):
            label = names[m] if m < len(names) else f"d^{m} V"
            lines.append(f"    {label:>13}: {row}")
        lines.append(
            "  tip point (classical): position, velocity, acceleration, jerk, ... (m/s^m):"
        )
        for m, row in enumerate(X):
            lines.append(f"    x^({m}) = {row}   |x^({m})| = {np.linalg.norm(row):.4g}")
    data["sample_motion"] = {
        "rates": _tolist(rates),
        "twist_derivatives": _tolist(V),
        "point_derivatives": _tolist(X),
    }

    # ---- mechanism findings -----------------------------------------------------------------
    findings = _findings(chain, q, J, sv, order)
    data["findings"] = findings
    lines.append("\nmechanism findings:")
    lines.extend("  " + line for line in findings["text"])
    return Report("\n".join(lines), data)


def _findings(chain, q, J, sv, order) -> dict:
    n = chain.dof
    full = min(6, n)
    rank = int(np.sum(sv > 1e-9 * max(sv.max(), 1e-300)))
    text = []
    out: dict = {"rank": rank, "full_rank": full}
    cond = float(sv.max() / sv.min()) if sv.min() > 0 else math.inf
    manip = float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0))) if n >= 6 else None
    out.update(condition=cond, manipulability=manip)
    text.append(
        f"rank of J: {rank} of {full}"
        + ("" if rank < full else " (not singular)")
        + f"; condition number {cond:.4g}"
        + ("" if manip is None else f"; manipulability sqrt(det J J^T) = {manip:.4g}")
    )
    closure = lie_closure(J)
    ms = motion_space(chain, q, order=min(order, 3))
    out.update(
        lie_closure=closure.kind,
        lie_closure_dim=closure.dim,
        motion_space_dim=ms.dim,
        motion_space_order=ms.order,
    )
    text.append(f"Lie closure of the joint screws: {closure.kind} (dimension {closure.dim})")
    text.append(
        f"motion space to order {ms.order} (screws and their derivatives): dimension {ms.dim}"
    )
    esc = singularity_escape(chain, q, task="pose")
    pos = singularity_escape(chain, q, task="position")
    out["pose_escape"] = {"rank": esc.rank, "sides": list(esc.sides)}
    out["position_escape"] = {"rank": pos.rank, "sides": list(pos.sides)}
    if esc.rank < full:
        text.append(
            f"singular: the tip cannot take {esc.directions.shape[1]} twist direction(s) "
            f"at first order; second order: {', '.join(esc.sides)}"
        )
    else:
        text.append("no twist singularity: every tip twist is reachable at first order")
    if pos.rank < 3:
        with np.printoptions(precision=4, suppress=True):
            dirs = "; ".join(str(d) for d in pos.directions.T)
        text.append(
            f"position singularity: rank {pos.rank} of 3, unreachable tip directions "
            f"{dirs} ({', '.join(pos.sides)})"
        )
    else:
        text.append("the tip point moves in every direction at first order")
    if n > 6 and rank == 6:
        text.append(f"redundant: {n - 6}-dimensional self-motion (ker J)")
    out["text"] = text
    return out


def _loop_report(target: Target, q: np.ndarray, order: int) -> Report:
    loop = target.loop
    mob = local_mobility(loop, q, order=max(order, 2))
    closure = lie_closure(loop.screws)
    lam = 3 if closure.kind in ("planar", "spherical") else 6
    space = "planar" if closure.kind == "planar" else "spherical" if lam == 3 else "spatial"
    mobility_count = lam * (loop.n - 1) - (lam - 1) * loop.n
    lines = [f"screwjet {_core.__version__}: {target.name}, a closed loop of {loop.n} joints"]
    with np.printoptions(precision=5, suppress=True, linewidth=110):
        lines.append(f"q = {q}")
        lines.append("\njoint screws at the closed configuration (6 x n, rows w; v):")
        lines.append(str(loop.screws))
    lines.append("\nmechanism findings:")
    text = [
        (
            f"local mobility (constraints to order {mob.order}): {mob.kind}, "
            f"DOF {mob.dof} (first order {mob.first_order_dof}), {len(mob.branches)} branch(es)"
            + (f", {mob.rulings.shape[1]} sampled ruling(s)" if mob.kind == "cone" else "")
        ),
        f"Chebychev-Grubler-Kutzbach count ({space}): {mobility_count}",
        f"Lie closure of the joint screws: {closure.kind} (dimension {closure.dim})",
    ]
    with np.printoptions(precision=4, suppress=True):
        for k, branch in enumerate(mob.branches):
            text.append(f"branch {k}: tangent {branch[:, 0]}")
    lines.extend("  " + t for t in text)
    data = {
        "robot": target.name,
        "dof": loop.n,
        "q": _tolist(q),
        "order": mob.order,
        "screws": _tolist(loop.screws),
        "mobility": {
            "kind": mob.kind,
            "dof": mob.dof,
            "first_order_dof": mob.first_order_dof,
            "branches": [_tolist(b) for b in mob.branches],
        },
        "lie_closure": closure.kind,
        "findings": {"text": text},
    }
    return Report("\n".join(lines), data)


# ---------------------------------------------------------------------------------------
# plots
# ---------------------------------------------------------------------------------------


def _pyplot():
    try:
        import matplotlib
    except ImportError as err:
        raise ImportError(
            "the report plots need matplotlib: pip install 'screwjet[report]'"
        ) from err
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def path_motion(target: Target, q: np.ndarray, samples: int = 241, duration: float = 4.0):
    """A smooth periodic joint motion through q: times (S,) and qs (S, 4, n).

    q_i(t) = q_i + A_i sin(2 pi k_i t / T + phi_i) - A_i sin(phi_i), k_i = 1, 2, 1, 2, ...,
    amplitudes 0.4 rad (0.05 m for prismatic joints) reduced to stay within the joint limits;
    rows q, q', q'', q''' (jerk needs q''').
    """
    n = target.dof
    kinds = target.kinds or ("revolute",) * n
    amp = np.array([0.05 if k == "prismatic" else 0.4 for k in kinds])
    if target.limits is not None:
        lo, hi = target.limits[:, 0], target.limits[:, 1]
        room = np.minimum(q - lo, hi - q)
        amp = np.where(np.isfinite(room), np.clip(np.minimum(amp, 0.45 * room), 0.0, None), amp)
    k = 1.0 + (np.arange(n) % 2)
    phi = np.linspace(0, np.pi, n, endpoint=False)
    t = np.linspace(0.0, duration, samples)
    w = 2 * np.pi * k / duration
    arg = np.outer(t, w) + phi
    qs = np.empty((samples, 4, n))
    qs[:, 0] = q + amp * (np.sin(arg) - np.sin(phi))
    qs[:, 1] = amp * w * np.cos(arg)
    qs[:, 2] = -amp * w**2 * np.sin(arg)
    qs[:, 3] = -amp * w**3 * np.cos(arg)
    return t, qs


def taylor_errors(chain: _core.Chain, q: np.ndarray, order: int, steps: np.ndarray, seed: int = 1):
    """Max-abs error of the order-k Taylor polynomial of fk along a random unit direction.

    Returns the direction u (n,) and errors (order, len(steps)): row k - 1 is
    max |fk_taylor(q, t u, k) - fk(q + t u)| for each step t.
    """
    u = np.random.default_rng(seed).standard_normal(chain.dof)
    u /= np.linalg.norm(u)
    dq = np.outer(steps, u)
    exact = _core.fk(chain, q + dq)
    errors = np.empty((order, steps.size))
    for k in range(1, order + 1):
        approx = _core.fk_taylor(chain, q, dq, k)
        errors[k - 1] = np.abs(approx - exact).reshape(steps.size, -1).max(axis=1)
    return u, errors


def fitted_slope(steps: np.ndarray, errors: np.ndarray, floor: float = 1e-12) -> float:
    """Least-squares slope of log(error) against log(step) over the points above ``floor``."""
    keep = errors > floor
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log10(steps[keep]), np.log10(errors[keep]), 1)[0])


def write_plots(target: Target, q, order: int, out_dir) -> list[Path]:
    """Draw the report's figures into ``out_dir``; returns the PNG paths.

    - ``taylor_error.png``: error of the order-1..K Taylor polynomials of fk against the step
      size on log-log axes, with the fitted slopes (order k: slope k + 1);
    - ``singular_values.png``: the singular values of the spatial Jacobian along a
      periodic joint-space path through q (:func:`path_motion`);
    - ``tip_derivatives.png``: the tip's speed, acceleration and jerk along that path.
    """
    if target.chain is None:
        return []
    plt = _pyplot()
    order = _check_order(order)
    q = _check_q(target, q)
    chain = target.chain
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []

    # Taylor error
    steps = np.logspace(-2.0, 0.0, 21)
    _, errors = taylor_errors(chain, q, order, steps)
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=110)
    colors = plt.cm.viridis(np.linspace(0, 0.9, order))
    for k in range(1, order + 1):
        e = np.maximum(errors[k - 1], 1e-17)
        slope = fitted_slope(steps, errors[k - 1])
        ax.loglog(
            steps,
            e,
            "o-",
            ms=3,
            color=colors[k - 1],
            label=f"order {k}: fitted slope {slope:.2f} (expected {k + 1})",
        )
        visible = np.flatnonzero(errors[k - 1] > 1e-13)
        if visible.size:
            i = visible[len(visible) // 3]
            ax.annotate(
                f"slope {slope:.2f}",
                (steps[i], e[i]),
                textcoords="offset points",
                xytext=(-6, 8),
                ha="right",
                fontsize=8,
                color=colors[k - 1],
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
            )
    ax.axhspan(1e-17, 1e-13, color="0.9", zorder=0)
    ax.text(steps[0], 3e-16, "round-off level", fontsize=8, color="0.4")
    unit = "rad; m for prismatic joints" if "prismatic" in target.kinds else "rad"
    ax.set_xlabel(f"step size |Δq| ({unit}), along a random unit direction")
    ax.set_ylabel("max |fk_taylor(q, Δq, k) − fk(q + Δq)|\n(4×4 pose entries; m for the position)")
    ax.set_title(f"{target.name}: Taylor approximation of fk, orders 1..{order}")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_ylim(1e-17, max(10.0, float(errors.max()) * 3))
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    paths.append(out / "taylor_error.png")
    fig.savefig(paths[-1])
    plt.close(fig)

    # singular values along a path
    t, qs = path_motion(target, q)
    Js = _core.jacobian(chain, qs[:, 0], "spatial")
    svs = np.linalg.svd(Js, compute_uv=False)  # (S, min(6, n))
    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=110)
    for i in range(svs.shape[1]):
        ax.semilogy(t, svs[:, i], label=f"σ{i + 1}")
    ax.set_xlabel("time t (s) along the joint-space path")
    ax.set_ylabel("singular value of the spatial Jacobian\n(m/rad for linear, 1 for angular rows)")
    ax.set_title(f"{target.name}: singular values of J along a periodic path through q")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    paths.append(out / "singular_values.png")
    fig.savefig(paths[-1])
    plt.close(fig)

    # tip speed, acceleration, jerk
    X = _core.point_derivatives(chain, qs)  # (S, 4, 3)
    mags = np.linalg.norm(X[:, 1:], axis=2)
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.0), dpi=110, sharex=True)
    labels = [
        ("speed |dx/dt|", "m/s"),
        ("acceleration |d²x/dt²|", "m/s²"),
        ("jerk |d³x/dt³|", "m/s³"),
    ]
    for ax, y, (label, unit) in zip(axes, mags.T, labels):
        ax.plot(t, y)
        ax.set_ylabel(f"{label}\n({unit})")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time t (s) along the joint-space path")
    axes[0].set_title(f"{target.name}: tip point derivatives (screwjet.point_derivatives)")
    fig.tight_layout()
    paths.append(out / "tip_derivatives.png")
    fig.savefig(paths[-1])
    plt.close(fig)
    return paths


# ---------------------------------------------------------------------------------------
# sweep
# ---------------------------------------------------------------------------------------


def sample_configurations(target: Target, samples: int, seed: int = 0) -> np.ndarray:
    """Uniform random configurations (samples, n) within the joint limits.

    Joints without finite limits are drawn from [-pi, pi] (revolute) or [-1, 1] m
    (prismatic).
    """
    n = target.dof
    lo = np.full(n, -np.pi)
    hi = np.full(n, np.pi)
    for i, kind in enumerate(target.kinds):
        if kind == "prismatic":
            lo[i], hi[i] = -1.0, 1.0
    if target.limits is not None:
        finite = np.isfinite(target.limits).all(axis=1)
        lo = np.where(finite, target.limits[:, 0], lo)
        hi = np.where(finite, target.limits[:, 1], hi)
    return np.random.default_rng(seed).uniform(lo, hi, (samples, n))


def sweep_columns(target: Target, order: int) -> list[str]:
    """The CSV header of :func:`sweep`."""
    cols = [
        "sample",
        *[f"q{i}" for i in range(target.dof)],
        "sigma_min",
        "sigma_max",
        "condition",
        "manipulability",
    ]
    for v in range(1, order + 1):
        cols += [f"norm_{f}_{v}" for f in FRAMES] + [f"max_{f}_{v}" for f in FRAMES]
    return cols


def _sweep_rows(chain: _core.Chain, block: np.ndarray, order: int, start: int) -> list[list]:
    J = _core.jacobian(chain, block, "spatial")
    sv = np.linalg.svd(J, compute_uv=False)
    smin, smax = sv.min(axis=1), sv.max(axis=1)
    cond = np.full(smin.shape, np.inf)
    np.divide(smax, smin, out=cond, where=smin > 0)
    manip = np.sqrt(np.clip(np.linalg.det(J @ np.swapaxes(J, 1, 2)), 0, None))
    stats = []
    for v in range(1, order + 1):
        norms, maxima = [], []
        for f in FRAMES:
            vals = _core.screw_derivatives(chain, block, v, f).values
            flat = vals.reshape(vals.shape[0], -1)
            norms.append(np.linalg.norm(flat, axis=1))
            maxima.append(np.abs(flat).max(axis=1))
        stats += norms + maxima
    rows = []
    for r in range(block.shape[0]):
        rows.append(
            [
                start + r,
                *(f"{x:.17g}" for x in block[r]),
                *(f"{x[r]:.10g}" for x in (smin, smax, cond, manip)),
                *(f"{s[r]:.10g}" for s in stats),
            ]
        )
    return rows


def sweep(
    target: Target,
    samples: int,
    order: int = 3,
    seed: int = 0,
    path=None,
    progress: bool = True,
    chunk: int = 64,
) -> Path:
    """Derivative statistics over random configurations, written to a CSV file.

    One row per configuration: q, the extreme singular values, condition number and
    manipulability of the spatial Jacobian, and per order v and frame the Frobenius norm and
    the largest |entry| of the distinct derivative entries. The file is written to a
    temporary file in the same directory and renamed at the end, so it is complete or absent.

    Parameters
    ----------
    path : path-like, optional
        The CSV file, or an existing directory for ``<name>_sweep.csv`` (default: the
        current directory).
    progress : bool
        Show a tqdm progress bar on stderr.
    """
    if target.chain is None:
        raise ValueError(f"sweep needs a serial robot; '{target.name}' is a closed loop")
    if samples < 1:
        raise ValueError(f"--samples must be at least 1, got {samples}")
    order = _check_order(order)
    chain = target.chain
    stem = f"{Path(target.name).stem}_sweep.csv"
    path = Path.cwd() / stem if path is None else Path(path)
    if path.is_dir():
        path = path / stem
    if not path.parent.is_dir():
        raise ValueError(f"--out: directory '{path.parent}' does not exist")
    Q = sample_configurations(target, samples, seed)
    bar = None
    if progress:
        try:
            from tqdm import tqdm
        except ImportError as err:
            raise ImportError(
                "the sweep progress bar needs tqdm: pip install 'screwjet[report]'"
            ) from err
        bar = tqdm(total=samples, desc=f"sweep {target.name}", unit="q", leave=False)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(sweep_columns(target, order))
            for start in range(0, samples, chunk):
                block = Q[start : start + chunk]
                for row in _sweep_rows(chain, block, order, start):
                    writer.writerow(row)
                if bar is not None:
                    bar.update(block.shape[0])
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        if bar is not None:
            bar.close()
    return path


__all__ = [
    "FD_CHECK_BYTES",
    "Report",
    "Target",
    "build_report",
    "finite_difference_check",
    "fitted_slope",
    "path_motion",
    "resolve",
    "sample_configurations",
    "sample_motion",
    "sweep",
    "sweep_columns",
    "taylor_errors",
    "write_plots",
]
