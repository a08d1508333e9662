"""Serial chains (and their inertias) from URDF robot descriptions.

A small strict parser on the standard library's :mod:`xml.etree.ElementTree`: URDF is a
simple tree format and screwjet needs only links, joints, origins, axes, limits and
inertials, so no third-party URDF library is required (and none of their mesh, material or
package:// handling is wanted here). Every malformed or unsupported element is a
``ValueError`` that names it.

Conventions (those of the URDF specification and of Pinocchio's URDF parser):

- a joint's ``origin`` (xyz, rpy) is the pose of the joint frame in the parent link's
  frame, rpy fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll);
- the child link frame is ``parent link frame * origin * motion(axis, q)``, with the axis
  (normalised) given in the joint frame (default (1, 0, 0));
- ``revolute`` and ``continuous`` joints rotate about the axis, ``prismatic`` ones slide
  along it, ``fixed`` ones do not move and are folded into the neighbouring bodies.

The chain between two links ``base`` and ``tip`` (``tip`` below ``base``) has one body per
moving joint of the path; body r's frame is the child link frame of the r-th moving joint,
so its body screw is X_r = (axis, 0) (revolute) or (0, axis) (prismatic). Joints that branch
off the path, and path joints named in ``locked``, are locked at 0 or at their value in
``locked`` (as Pinocchio's reduced models do); for kinematics they do not move the path,
for :func:`urdf_inertias` they decide where the branch links sit.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._core import Chain

#: Joint types of the URDF specification.
URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: The one-DOF types that become joints of a chain.
MOVING_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>`` element: ``origin`` (4, 4) in the parent link frame, unit ``axis``."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    limits: tuple[float, float] | None = None
    mimic: str | None = None

    def motion(self, value: float) -> np.ndarray:
        """The joint's motion (4, 4) at ``value`` (identity for fixed, floating, planar)."""
        T = np.eye(4)
        if self.type in ("revolute", "continuous"):
            T[:3, :3] = rotation(self.axis, value)
        elif self.type == "prismatic":
            T[:3, 3] = self.axis * value
        return T


@dataclass(frozen=True)
class UrdfLink:
    """One ``<link>``: ``inertial`` is (mass, pose of the inertial frame, inertia) or None."""

    name: str
    inertial: tuple[float, np.ndarray, np.ndarray] | None = None


@dataclass(frozen=True)
class UrdfModel:
    """A parsed URDF: links and joints by name, and the tree relations."""

    name: str
    links: dict[str, UrdfLink]
    joints: dict[str, UrdfJoint]
    parent_joint: dict[str, str] = field(default_factory=dict)  # child link -> joint name
    child_joints: dict[str, list[str]] = field(default_factory=dict)  # link -> joint names

    @property
    def root(self) -> str:
        """The link without a parent joint."""
        roots = [name for name in self.links if name not in self.parent_joint]
        return roots[0]


@dataclass(frozen=True)
class UrdfChain:
    """The result of :func:`load_urdf`.

    Attributes
    ----------
    chain : Chain
        The serial chain from ``base`` to ``tip``.
    robot : str
        The ``<robot name>``.
    base, tip : str
        The link names.
    joint_names : tuple of str
        The moving joints of the chain, in order (chain joint r = ``joint_names[r]``).
    kinds : tuple of str
        'revolute' (also for URDF 'continuous') or 'prismatic' per joint.
    limits : (n, 2) array
        (lower, upper) per joint from ``<limit>``; -inf/inf for continuous joints and where
        no limit is given.
    body_links : tuple of tuple of str
        Per body, the links rigidly attached to it (its own link, the fixed links up to the
        next moving joint, and the locked branch links).
    locked : dict
        Every joint of the model that does not move the chain (branch joints and locked
        path joints, fixed ones excluded) and the value it is locked at.
    """

    chain: Chain
    robot: str
    base: str
    tip: str
    joint_names: tuple[str, ...]
    kinds: tuple[str, ...]
    limits: np.ndarray
    body_links: tuple[tuple[str, ...], ...]
    locked: dict[str, float]


# ---------------------------------------------------------------------------------------
# small geometry
# ---------------------------------------------------------------------------------------


def rotation(axis, angle: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues)."""
    w = np.asarray(axis, dtype=float)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


# ---------------------------------------------------------------------------------------
# parsing
# ---------------------------------------------------------------------------------------


def _floats(text: str | None, count: int, what: str, default: tuple[float, ...]) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    parts = text.split()
    try:
        values = np.array([float(p) for p in parts], dtype=float)
    except ValueError:
        raise ValueError(f"{what}: expected {count} numbers, got {text!r}") from None
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise ValueError(f"{what}: expected {count} finite numbers, got {text!r}")
    return values


def _float(element: ET.Element, attr: str, what: str, default: float | None = None) -> float:
    text = element.get(attr)
    if text is None:
        if default is None:
            raise ValueError(f"{what}: missing attribute '{attr}'")
        return default
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{what}: attribute '{attr}' is not a number: {text!r}") from None
    if math.isnan(value):
        raise ValueError(f"{what}: attribute '{attr}' is NaN")
    return value


def _origin(parent: ET.Element, what: str) -> np.ndarray:
    T = np.eye(4)
    el = parent.find("origin")
    if el is not None:
        xyz = _floats(el.get("xyz"), 3, f"{what} <origin xyz>", (0.0, 0.0, 0.0))
        rpy = _floats(el.get("rpy"), 3, f"{what} <origin rpy>", (0.0, 0.0, 0.0))
        T[:3, :3] = rpy_matrix(*rpy)
        T[:3, 3] = xyz
    return T


def _read_source(path_or_xml) -> str:
    if isinstance(path_or_xml, bytes):
        return path_or_xml.decode("utf-8")
    if isinstance(path_or_xml, str) and path_or_xml.lstrip().startswith("<"):
        return path_or_xml
    if isinstance(path_or_xml, (str, os.PathLike)):
        path = Path(path_or_xml)
        try:
            return path.read_text(encoding="utf-8")
        except OSError as err:
            raise ValueError(f"cannot read URDF file '{path}': {err.strerror or err}") from None
        except UnicodeDecodeError:
            raise ValueError(f"URDF file '{path}' is not UTF-8 text") from None
    raise ValueError(
        "expected a URDF file path or an XML string, got " + type(path_or_xml).__name__
    )


def parse_urdf(path_or_xml) -> UrdfModel:
    """Parse a URDF file (path) or XML string into a :class:`UrdfModel`.

    Raises
    ------
    ValueError
        Malformed XML, a root that is not ``<robot>``, a link or joint without a name or
        with a duplicate name, an unknown joint type, a joint whose parent or child link
        does not exist, a link with two parent joints, a cycle, a zero axis, or a malformed
        number (each message names the element).
    """
    text = _read_source(path_or_xml)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise ValueError(f"malformed URDF XML: {err}") from None
    if root.tag != "robot":
        raise ValueError(f"malformed URDF: the root element is <{root.tag}>, expected <robot>")
    links: dict[str, UrdfLink] = {}
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise ValueError("malformed URDF: a <link> without a name")
        if name in links:
            raise ValueError(f"malformed URDF: link '{name}' is defined twice")
        inertial = None
        iel = el.find("inertial")
        if iel is not None:
            what = f"link '{name}' <inertial>"
            mel = iel.find("mass")
            mass = 0.0 if mel is None else _float(mel, "value", f"{what} <mass>")
            if mass < 0:
                raise ValueError(f"{what} <mass>: negative mass {mass}")
            I = np.zeros((3, 3))
            inel = iel.find("inertia")
            if inel is not None:
                w = f"{what} <inertia>"
                ixx, iyy, izz = (_float(inel, k, w, 0.0) for k in ("ixx", "iyy", "izz"))
                ixy, ixz, iyz = (_float(inel, k, w, 0.0) for k in ("ixy", "ixz", "iyz"))
                I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            inertial = (mass, _origin(iel, what), I)
        links[name] = UrdfLink(name, inertial)
    joints: dict[str, UrdfJoint] = {}
    parent_joint: dict[str, str] = {}
    child_joints: dict[str, list[str]] = {name: [] for name in links}
    for el in root.findall("joint"):
        name = el.get("name")
        if not name:
            raise ValueError("malformed URDF: a <joint> without a name")
        if name in joints:
            raise ValueError(f"malformed URDF: joint '{name}' is defined twice")
        what = f"joint '{name}'"
        jtype = el.get("type")
        if jtype not in URDF_JOINT_TYPES:
            raise ValueError(
                f"{what}: unknown joint type {jtype!r}; expected one of {', '.join(URDF_JOINT_TYPES)}"
            )
        ends = {}
        for tag in ("parent", "child"):
            sub = el.find(tag)
            link = None if sub is None else sub.get("link")
            if not link:
                raise ValueError(f"{what}: missing <{tag} link=...>")
            if link not in links:
                raise ValueError(f"{what}: unknown {tag} link '{link}'")
            ends[tag] = link
        axis = _floats(
            None if el.find("axis") is None else el.find("axis").get("xyz"),
            3,
            f"{what} <axis xyz>",
            (1.0, 0.0, 0.0),
        )
        norm = float(np.linalg.norm(axis))
        if jtype in MOVING_TYPES and norm < 1e-12:
            raise ValueError(f"{what} <axis>: the axis is zero")
        if norm > 0:
            axis = axis / norm
        limits = None
        lel = el.find("limit")
        if jtype == "continuous":
            limits = (-math.inf, math.inf)
        elif lel is not None and jtype in ("revolute", "prismatic"):
            limits = (
                _float(lel, "lower", f"{what} <limit>", 0.0),
                _float(lel, "upper", f"{what} <limit>", 0.0),
            )
        mel = el.find("mimic")
        mimic = None
        if mel is not None:
            mimic = mel.get("joint") or ""
        joint = UrdfJoint(
            name, jtype, ends["parent"], ends["child"], _origin(el, what), axis, limits, mimic
        )
        if joint.child in parent_joint:
            raise ValueError(
                f"{what}: link '{joint.child}' already has the parent joint "
                f"'{parent_joint[joint.child]}' (a URDF is a tree)"
            )
        joints[name] = joint
        parent_joint[joint.child] = name
        child_joints[joint.parent].append(name)
    if not links:
        raise ValueError("malformed URDF: no <link> elements")
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        if not roots:
            raise ValueError("malformed URDF: the joints form a cycle (no root link)")
        raise ValueError(
            f"malformed URDF: {len(roots)} root links ({', '.join(roots[:5])}); expected one tree"
        )
    # every link must be reachable from the root (otherwise there is a cycle)
    seen, stack = set(), [roots[0]]
    while stack:
        link = stack.pop()
        seen.add(link)
        stack.extend(joints[j].child for j in child_joints[link])
    if len(seen) != len(links):
        cyc = sorted(set(links) - seen)
        raise ValueError(f"malformed URDF: links in a cycle: {', '.join(cyc[:5])}")
    return UrdfModel(root.get("name", ""), links, joints, parent_joint, child_joints)


# ---------------------------------------------------------------------------------------
# chains
# ---------------------------------------------------------------------------------------


def _check_locked(model: UrdfModel, locked) -> dict[str, float]:
    if locked is None:
        return {}
    if not isinstance(locked, dict):
        raise ValueError(
            f"locked: expected a dict joint name -> value, got {type(locked).__name__}"
        )
    out = {}
    for name, value in locked.items():
        if name not in model.joints:
            raise ValueError(f"locked: unknown joint '{name}'")
        joint = model.joints[name]
        if joint.type not in MOVING_TYPES:
            raise ValueError(
                f"locked: joint '{name}' is of type '{joint.type}'; only revolute, continuous "
                "and prismatic joints take a value"
            )
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"locked: the value of joint '{name}' is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"locked: the value of joint '{name}' is not finite")
        out[name] = v
    return out


@dataclass
class _Walk:
    """The path and the bodies, shared by load_urdf and urdf_inertias."""

    model: UrdfModel
    moving: list[UrdfJoint]
    offsets: list[np.ndarray]
    tip: np.ndarray
    # per body: list of (link name, pose of the link in the body frame)
    bodies: list[list[tuple[str, np.ndarray]]]
    locked: dict[str, float]


def _walk(path_or_xml, base: str, tip: str, locked) -> _Walk:
    model = parse_urdf(path_or_xml)
    for what, link in (("base", base), ("tip", tip)):
        if not isinstance(link, str):
            raise ValueError(f"{what}: expected a link name, got {type(link).__name__}")
        if link not in model.links:
            raise ValueError(f"unknown {what} link '{link}'")
    values = _check_locked(model, locked)
    # the path, tip upwards
    path: list[UrdfJoint] = []
    link = tip
    while link != base:
        if link not in model.parent_joint:
            raise ValueError(f"tip link '{tip}' is not below base link '{base}'")
        joint = model.joints[model.parent_joint[link]]
        path.append(joint)
        link = joint.parent
    path.reverse()
    on_path = {j.name for j in path}
    path_links = {base} | {j.child for j in path}
    for joint in path:
        if joint.type in ("floating", "planar"):
            raise ValueError(
                f"joint '{joint.name}': type '{joint.type}' is not supported on the path "
                f"from '{base}' to '{tip}' (only revolute, continuous, prismatic and fixed)"
            )
        if joint.mimic is not None and joint.name not in values:
            raise ValueError(
                f"joint '{joint.name}': mimic joints are not supported on the path from "
                f"'{base}' to '{tip}' (lock it with locked={{'{joint.name}': value}})"
            )
    moving: list[UrdfJoint] = []
    offsets: list[np.ndarray] = []
    bodies: list[list[tuple[str, np.ndarray]]] = []
    acc = np.eye(4)  # pose of the current link in the frame of the current body (or base)
    for joint in path:
        if joint.type in MOVING_TYPES and joint.name not in values:
            moving.append(joint)
            offsets.append(acc @ joint.origin)
            acc = np.eye(4)
            bodies.append([])
        else:
            acc = acc @ joint.origin @ joint.motion(values.get(joint.name, 0.0))
        if bodies:
            bodies[-1].append((joint.child, acc.copy()))
    if not moving:
        raise ValueError(f"no moving joint between base link '{base}' and tip link '{tip}'")
    # locked branches, merged into the body they hang from
    record = {
        name: values.get(name, 0.0)
        for name, j in model.joints.items()
        if j.type in MOVING_TYPES and (name not in on_path or name in values)
    }
    for body in bodies:
        stack = list(body)
        while stack:
            link, pose = stack.pop()
            for jname in model.child_joints[link]:
                joint = model.joints[jname]
                if joint.child in path_links:
                    continue
                child_pose = pose @ joint.origin @ joint.motion(values.get(jname, 0.0))
                body.append((joint.child, child_pose))
                stack.append((joint.child, child_pose))
    return _Walk(model, moving, offsets, acc, bodies, record)


def load_urdf(path_or_xml, base: str, tip: str, locked=None) -> UrdfChain:
    """The serial chain between two links of a URDF, with its joint names and limits.

    Parameters
    ----------
    path_or_xml : str or path-like
        A URDF file path, or the XML itself (a string starting with '<').
    base, tip : str
        Link names; ``tip`` must be below ``base`` in the tree.
    locked : dict, optional
        Joint name -> value for joints that are held still: branch joints (0 by default)
        and path joints, which then count as fixed.

    Returns
    -------
    UrdfChain
        ``.chain`` (``Chain.from_body(screws, offsets, tip)``: body r is the child link of
        the r-th moving joint, offsets the accumulated fixed transforms between moving
        joints, tip the transform from the last moving joint's child link to ``tip``),
        ``.joint_names``, ``.kinds``, ``.limits``, ``.body_links`` and ``.locked``.

    Raises
    ------
    ValueError
        Malformed XML, an unknown link or joint, a tip not below the base, no moving joint
        on the path, a floating, planar or mimic joint on the path, bad ``locked`` values.
    """
    w = _walk(path_or_xml, base, tip, locked)
    screws = np.zeros((6, len(w.moving)))
    kinds = []
    limits = np.empty((len(w.moving), 2))
    for r, joint in enumerate(w.moving):
        if joint.type == "prismatic":
            screws[3:, r] = joint.axis
            kinds.append("prismatic")
        else:
            screws[:3, r] = joint.axis
            kinds.append("revolute")
        limits[r] = joint.limits if joint.limits is not None else (-math.inf, math.inf)
    chain = Chain.from_body(screws, np.array(w.offsets), tip=w.tip, kinds=kinds)
    limits.setflags(write=False)
    return UrdfChain(
        chain=chain,
        robot=w.model.name,
        base=base,
        tip=tip,
        joint_names=tuple(j.name for j in w.moving),
        kinds=tuple(kinds),
        limits=limits,
        body_links=tuple(tuple(name for name, _ in body) for body in w.bodies),
        locked=w.locked,
    )


def from_urdf(path_or_xml, base: str, tip: str, locked=None) -> Chain:
    """``Chain.from_urdf``: the serial chain between links ``base`` and ``tip`` of a URDF.

    See :func:`load_urdf` (which also returns the joint names, limits and locked values)
    for the parameters and the conventions.
    """
    return load_urdf(path_or_xml, base, tip, locked).chain


def urdf_inertias(
    path_or_xml, base: str, tip: str, locked=None
) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Mass, centre of mass and rotational inertia of every body of the URDF chain.

    Returns
    -------
    list of (mass, com (3,), inertia (3, 3))
        One per moving joint (body r as in :func:`load_urdf`), expressed in body r's frame:
        the inertia is about the centre of mass. Every link rigidly attached to the body
        (fixed links up to the next moving joint, the links below the tip, and the locked
        branch links at their locked values) is merged in with the parallel-axis theorem.
        A body without mass has com 0 and inertia 0.
    """
    w = _walk(path_or_xml, base, tip, locked)
    out = []
    for body in w.bodies:
        parts = []
        for name, pose in body:
            inertial = w.model.links[name].inertial
            if inertial is None or inertial[0] == 0.0:
                continue
            mass, T_in, I = inertial
            T = pose @ T_in
            R = T[:3, :3]
            parts.append((mass, T[:3, 3], R @ I @ R.T))
        total = sum(m for m, _, _ in parts)
        if total == 0.0:
            out.append((0.0, np.zeros(3), np.zeros((3, 3))))
            continue
        com = sum(m * c for m, c, _ in parts) / total
        inertia = np.zeros((3, 3))
        for m, c, I in parts:
            d = c - com
            inertia += I + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
        out.append((float(total), com, inertia))
    return out


Chain.from_urdf = staticmethod(from_urdf)

__all__ = [
    "UrdfChain",
    "UrdfJoint",
    "UrdfLink",
    "UrdfModel",
    "from_urdf",
    "load_urdf",
    "parse_urdf",
    "rpy_matrix",
    "urdf_inertias",
]
