"""URDF import: Chain.from_urdf / load_urdf / urdf_inertias (screwjet.urdf)."""

from __future__ import annotations

import importlib.metadata
import math
from pathlib import Path

import numpy as np
import pytest
import screwjet as sj
from screwjet import urdf


def robots_dir() -> Path | None:
    """example-robot-data's robots/ folder (a cmeel package), or None if not installed."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    path = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    return path if path.is_dir() else None


ROBOTS = robots_dir()
needs_erd = pytest.mark.skipif(ROBOTS is None, reason="example-robot-data is not installed")

# (file, base, tip, joint path length)
SHIPPED = [
    ("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp", 7),
    ("ur_description/urdf/ur5_robot.urdf", "world", "tool0", 6),
]
# the tips at the last moving joint's own frame (Pinocchio's joint Hessians are per joint)
JOINT_TIPS = {"panda.urdf": "panda_link7", "ur5_robot.urdf": "wrist_3_link"}


def rot(axis, angle):
    return urdf.rotation(np.asarray(axis, float) / np.linalg.norm(axis), angle)


def pose(R=None, p=(0, 0, 0)):
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def robot(*parts: str) -> str:
    return '<robot name="t">' + "".join(parts) + "</robot>"


def links(*names: str) -> str:
    return "".join(f'<link name="{n}"/>' for n in names)


def joint(name, jtype, parent, child, xyz="0 0 0", rpy="0 0 0", axis="0 0 1", extra=""):
    return (
        f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{extra}</joint>'
    )


# a small tree: a - j1 (rev) - b - f1 (fixed) - c - j2 (prismatic) - d - f2 (fixed) - e
# with a branch c - br (revolute) - g - brf (fixed) - h
TREE = robot(
    links("a", "b", "c", "d", "e", "g", "h"),
    joint(
        "j1",
        "revolute",
        "a",
        "b",
        "0.1 0.2 0.3",
        "0.3 -0.2 0.5",
        "1 1 0",
        '<limit lower="-1" upper="2" effort="1" velocity="1"/>',
    ),
    joint("f1", "fixed", "b", "c", "0 0 0.4", "0 0.5 0"),
    joint(
        "j2",
        "prismatic",
        "c",
        "d",
        "0.2 0 0",
        "0.1 0 0",
        "0 3 4",
        '<limit lower="0" upper="0.5" effort="1" velocity="1"/>',
    ),
    joint("f2", "fixed", "d", "e", "0 0.1 0", "0 0 1.0"),
    joint("br", "revolute", "c", "g", "0.5 0 0", "0 0 0", "0 0 1"),
    joint("brf", "fixed", "g", "h", "0.3 0 0"),
)


def explicit_fk(q):
    """The tree's tip pose by the URDF rule child = parent * origin * motion."""
    T1 = pose(urdf.rpy_matrix(0.3, -0.2, 0.5), (0.1, 0.2, 0.3)) @ pose(rot([1, 1, 0], q[0]))
    F1 = pose(urdf.rpy_matrix(0, 0.5, 0), (0, 0, 0.4))
    a2 = np.array([0, 0.6, 0.8])
    T2 = pose(urdf.rpy_matrix(0.1, 0, 0), (0.2, 0, 0)) @ pose(None, a2 * q[1])
    F2 = pose(urdf.rpy_matrix(0, 0, 1.0), (0, 0.1, 0))
    return T1 @ F1 @ T2 @ F2


class TestSmallUrdf:
    def test_rpy_is_fixed_axis_zyx(self):
        r, p, y = 0.3, -0.7, 1.1
        np.testing.assert_allclose(
            urdf.rpy_matrix(r, p, y), rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)
        )

    def test_fixed_joints_folded_and_fk(self):
        uc = urdf.load_urdf(TREE, "a", "e")
        assert uc.joint_names == ("j1", "j2")
        assert uc.kinds == ("revolute", "prismatic")
        assert uc.chain.kinds == ["revolute", "prismatic"]
        np.testing.assert_allclose(uc.limits, [[-1, 2], [0, 0.5]])
        for q in ([0, 0], [0.4, 0.2], [-0.9, 0.45]):
            np.testing.assert_allclose(sj.fk(uc.chain, q), explicit_fk(q), atol=1e-14)
        # the body screws in the child link frames: (axis, 0) and (0, axis), axes normalised
        np.testing.assert_allclose(
            uc.chain.body_screws[:, 0], [1 / math.sqrt(2), 1 / math.sqrt(2), 0, 0, 0, 0]
        )
        np.testing.assert_allclose(uc.chain.body_screws[:, 1], [0, 0, 0, 0, 0.6, 0.8])
        # offsets: the fixed transform f1 is folded into body 1's offset; f2 is the tip
        np.testing.assert_allclose(
            uc.chain.tip, pose(urdf.rpy_matrix(0, 0, 1.0), (0, 0.1, 0)), atol=1e-15
        )
        assert uc.body_links == (("b", "c", "g", "h"), ("d", "e"))
        assert uc.locked == {"br": 0.0}

    def test_chain_from_urdf_staticmethod_and_export(self):
        chain = sj.Chain.from_urdf(TREE, "a", "e")
        assert isinstance(chain, sj.Chain)
        np.testing.assert_allclose(sj.fk(chain, [0.2, 0.1]), explicit_fk([0.2, 0.1]))
        assert sj.from_urdf is urdf.from_urdf

    def test_file_path(self, tmp_path):
        f = tmp_path / "t.urdf"
        f.write_text(TREE)
        for src in (f, str(f)):
            np.testing.assert_allclose(
                sj.fk(sj.from_urdf(src, "a", "e"), [0.3, 0.1]), explicit_fk([0.3, 0.1])
            )

    def test_sub_chain_and_continuous(self):
        xml = TREE.replace('type="revolute"', 'type="continuous"', 1)
        uc = urdf.load_urdf(xml, "b", "d")
        assert uc.joint_names == ("j2",)
        assert urdf.load_urdf(xml, "a", "b").limits.tolist() == [[-math.inf, math.inf]]
        # b -> d: the fixed f1 becomes part of the first offset
        np.testing.assert_allclose(
            uc.chain.relative_placements[0],
            pose(urdf.rpy_matrix(0, 0.5, 0), (0, 0, 0.4))
            @ pose(urdf.rpy_matrix(0.1, 0, 0), (0.2, 0, 0)),
        )

    def test_locking_a_path_joint(self):
        uc = urdf.load_urdf(TREE, "a", "e", locked={"j2": 0.3})
        assert uc.joint_names == ("j1",)
        assert uc.locked == {"j2": 0.3, "br": 0.0}
        for q in (0.0, 0.7):
            np.testing.assert_allclose(sj.fk(uc.chain, [q]), explicit_fk([q, 0.3]), atol=1e-14)

    def test_locked_branch_moves_its_links_not_the_path(self):
        a = urdf.load_urdf(TREE, "a", "e", locked={"br": 1.2})
        b = urdf.load_urdf(TREE, "a", "e")
        np.testing.assert_allclose(sj.fk(a.chain, [0.3, 0.2]), sj.fk(b.chain, [0.3, 0.2]))
        assert a.locked["br"] == 1.2

    def test_inertias_fold_fixed_and_locked_links(self):
        def inertial(m, xyz, rpy="0 0 0", I=(2, 2.5, 3, 0.1, 0.2, 0.3)):
            ixx, iyy, izz, ixy, ixz, iyz = I
            return (
                f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{m}"/>'
                f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="{ixz}" '
                f'iyz="{iyz}"/></inertial>'
            )

        xml = robot(
            '<link name="a"/>',
            f'<link name="b">{inertial(2.0, "0.1 0 0", "0.2 0 0")}</link>',
            f'<link name="c">{inertial(1.0, "0 0.2 0")}</link>',
            f'<link name="g">{inertial(0.5, "0 0 0.1", "0 0 0.4", (0.01, 0.02, 0.03, 0, 0, 0))}'
            "</link>",
            joint("j1", "revolute", "a", "b", "0 0 1"),
            joint("f", "fixed", "b", "c", "0.3 0 0", "0 0 0.7"),
            joint("br", "revolute", "c", "g", "0 0.2 0", axis="1 0 0"),
        )
        ((m, c, I),) = urdf.urdf_inertias(xml, "a", "c", locked={"br": 0.6})
        # by hand: each part's com and inertia in b's frame, then the parallel-axis theorem
        Ib = np.array([[2, 0.1, 0.2], [0.1, 2.5, 0.3], [0.2, 0.3, 3]])
        Tf = pose(rot([0, 0, 1], 0.7), (0.3, 0, 0))
        Tg = Tf @ pose(None, (0, 0.2, 0)) @ pose(rot([1, 0, 0], 0.6))
        parts = [
            (2.0, np.array([0.1, 0, 0]), rot([1, 0, 0], 0.2) @ Ib @ rot([1, 0, 0], 0.2).T),
            (1.0, (Tf @ [0, 0.2, 0, 1])[:3], Tf[:3, :3] @ Ib @ Tf[:3, :3].T),
        ]
        Rg = Tg[:3, :3] @ rot([0, 0, 1], 0.4)
        parts.append((0.5, (Tg @ [0, 0, 0.1, 1])[:3], Rg @ np.diag([0.01, 0.02, 0.03]) @ Rg.T))
        M = sum(p[0] for p in parts)
        com = sum(p[0] * p[1] for p in parts) / M
        expected = sum(
            p[2]
            + p[0] * ((p[1] - com) @ (p[1] - com) * np.eye(3) - np.outer(p[1] - com, p[1] - com))
            for p in parts
        )
        assert m == pytest.approx(M)
        np.testing.assert_allclose(c, com, atol=1e-15)
        np.testing.assert_allclose(I, expected, atol=1e-14)
        # a massless body
        ((m0, c0, I0),) = urdf.urdf_inertias(TREE, "a", "b")
        assert m0 == 0.0
        assert not c0.any()
        assert not I0.any()


class TestErrors:
    @pytest.mark.parametrize(
        ("xml", "base", "tip", "match"),
        [
            ("<robot><link name='a'>", "a", "a", r"malformed URDF XML"),
            ("<model><link name='a'/></model>", "a", "a", r"root element is <model>"),
            (
                robot(links("a", "b"), joint("j", "revolute", "a", "b")),
                "a",
                "zz",
                r"unknown tip link 'zz'",
            ),
            (
                robot(links("a", "b"), joint("j", "revolute", "a", "b")),
                "zz",
                "a",
                r"unknown base link 'zz'",
            ),
            (robot(links("a", "b")), "a", "b", r"2 root links \(a, b\); expected one tree"),
            (
                robot(links("a"), joint("j", "revolute", "a", "q")),
                "a",
                "a",
                r"joint 'j': unknown child link 'q'",
            ),
            (
                robot(links("a", "b"), joint("j", "revolute", "a", "b")),
                "b",
                "a",
                r"tip link 'a' is not below base link 'b'",
            ),
            (
                robot(links("a", "b"), joint("j", "floating", "a", "b")),
                "a",
                "b",
                r"joint 'j': type 'floating' is not supported",
            ),
            (
                robot(links("a", "b"), joint("j", "planar", "a", "b")),
                "a",
                "b",
                r"joint 'j': type 'planar' is not supported",
            ),
            (
                robot(
                    links("a", "b", "c"),
                    joint("k", "revolute", "a", "b"),
                    joint("j", "revolute", "b", "c", extra='<mimic joint="k"/>'),
                ),
                "a",
                "c",
                r"joint 'j': mimic joints are not supported",
            ),
            (
                robot(links("a", "b"), joint("j", "ball", "a", "b")),
                "a",
                "b",
                r"joint 'j': unknown joint type 'ball'",
            ),
            (
                robot(links("a", "b"), joint("j", "revolute", "a", "b", axis="0 0 0")),
                "a",
                "b",
                r"joint 'j' <axis>: the axis is zero",
            ),
            (
                robot(links("a", "b"), joint("j", "revolute", "a", "b", xyz="1 2")),
                "a",
                "b",
                r"joint 'j' <origin xyz>: expected 3",
            ),
            (
                robot(links("a", "b"), joint("j", "revolute", "a", "b", rpy="x 0 0")),
                "a",
                "b",
                r"joint 'j' <origin rpy>",
            ),
            (
                robot(links("a", "b"), joint("j", "fixed", "a", "b")),
                "a",
                "b",
                r"no moving joint between base link 'a' and tip link 'b'",
            ),
            (robot(links("a", "a")), "a", "a", r"link 'a' is defined twice"),
            (
                robot(
                    links("a", "b", "c"),
                    joint("j", "revolute", "a", "c"),
                    joint("k", "revolute", "b", "c"),
                ),
                "a",
                "c",
                r"joint 'k': link 'c' already has the parent joint 'j'",
            ),
            (
                robot(
                    links("a", "b"),
                    joint("j", "revolute", "a", "b"),
                    joint("k", "revolute", "b", "a"),
                ),
                "a",
                "b",
                r"cycle",
            ),
            (
                robot('<link name="a"><inertial><mass value="-1"/></inertial></link>'),
                "a",
                "a",
                r"link 'a' <inertial> <mass>: negative mass",
            ),
        ],
    )
    def test_bad_urdf(self, xml, base, tip, match):
        with pytest.raises(ValueError, match=match):
            sj.from_urdf(xml, base, tip)

    def test_mimic_off_the_path_is_locked(self):
        xml = robot(
            links("a", "b", "c"),
            joint("k", "revolute", "a", "b"),
            joint("j", "revolute", "a", "c", extra='<mimic joint="k"/>'),
        )
        assert urdf.load_urdf(xml, "a", "b").locked == {"j": 0.0}

    @pytest.mark.parametrize(
        ("locked", "match"),
        [
            ({"nope": 1.0}, r"locked: unknown joint 'nope'"),
            ({"f1": 1.0}, r"locked: joint 'f1' is of type 'fixed'"),
            ({"br": "x"}, r"locked: the value of joint 'br' is not a number"),
            ({"br": math.inf}, r"locked: the value of joint 'br' is not finite"),
            # a bool or a numeric string is a mistake, not a joint value (both were taken)
            ({"br": True}, r"locked: the value of joint 'br' is not a number .*got bool"),
            ({"br": "0.5"}, r"locked: the value of joint 'br' is not a number .*got str"),
            ([("br", 1.0)], r"locked: expected a dict"),
        ],
    )
    def test_bad_locked(self, locked, match):
        with pytest.raises(ValueError, match=match):
            sj.from_urdf(TREE, "a", "e", locked=locked)

    def test_missing_file(self, tmp_path):
        with pytest.raises(ValueError, match=r"cannot read URDF file"):
            sj.from_urdf(tmp_path / "none.urdf", "a", "b")

    def test_not_a_source(self):
        with pytest.raises(ValueError, match=r"expected a URDF file path or an XML string"):
            sj.from_urdf(42, "a", "b")


@needs_erd
class TestShippedUrdfs:
    @pytest.mark.parametrize(("rel", "base", "tip", "n"), SHIPPED)
    def test_loads(self, rel, base, tip, n):
        uc = sj.load_urdf(ROBOTS / rel, base, tip)
        assert uc.chain.dof == n
        assert all(k == "revolute" for k in uc.kinds)

    def test_panda_urdf_matches_the_dh_model(self):
        chain = sj.from_urdf(ROBOTS / SHIPPED[0][0], "panda_link0", "panda_link8")
        rng = np.random.default_rng(3)
        for q in rng.uniform(-1, 1, (5, 7)):
            np.testing.assert_allclose(sj.fk(chain, q), sj.fk(sj.models.panda(), q), atol=1e-12)

    def test_panda_inertias_match_pinocchio_reduced_model(self):
        pin = pytest.importorskip("pinocchio")
        path = ROBOTS / SHIPPED[0][0]
        ours = sj.urdf_inertias(
            path,
            "panda_link0",
            "panda_hand",
            locked={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.01},
        )
        model = pin.buildModelFromUrdf(str(path))
        q_ref = pin.neutral(model)
        q_ref[7], q_ref[8] = 0.02, 0.01
        reduced = pin.buildReducedModel(model, [8, 9], q_ref)
        for r, (m, c, I) in enumerate(ours):
            Y = reduced.inertias[r + 1]
            assert m == pytest.approx(Y.mass, abs=1e-12)
            np.testing.assert_allclose(c, Y.lever, atol=1e-12)
            np.testing.assert_allclose(I, Y.inertia, atol=1e-12)


@needs_erd
class TestAgainstPinocchio:
    @pytest.fixture(params=SHIPPED, ids=lambda s: Path(s[0]).stem)
    def case(self, request):
        pin = pytest.importorskip("pinocchio")
        rel, base, tip, n = request.param
        path = ROBOTS / rel
        model = pin.buildModelFromUrdf(str(path))
        return pin, path, model, base, tip, n

    def configurations(self, model, n):
        rng = np.random.default_rng(7)
        for _ in range(4):
            q = rng.uniform(-1.5, 1.5, n)
            qp = np.zeros(model.nq)
            qp[:n] = q
            yield q, qp

    def test_poses_and_jacobians(self, case):
        pin, path, model, base, tip, n = case
        chain = sj.from_urdf(path, base, tip)
        data = model.createData()
        fid = model.getFrameId(tip)
        frames = {"spatial": pin.WORLD, "body": pin.LOCAL, "hybrid": pin.LOCAL_WORLD_ALIGNED}
        for q, qp in self.configurations(model, n):
            pin.computeJointJacobians(model, data, qp)
            pin.updateFramePlacements(model, data)
            np.testing.assert_allclose(sj.fk(chain, q), data.oMf[fid].homogeneous, atol=1e-12)
            for frame, rf in frames.items():
                Jp = pin.getFrameJacobian(model, data, fid, rf)[:, :n]
                J = sj.jacobian(chain, q, frame)
                np.testing.assert_allclose(sj.conventions.wv_to_vw(J), Jp, atol=1e-12)

    def test_kinematic_hessians(self, case):
        pin, path, model, base, _, n = case
        chain = sj.from_urdf(path, base, JOINT_TIPS[path.name])
        data = model.createData()
        frames = {"spatial": pin.WORLD, "body": pin.LOCAL, "hybrid": pin.LOCAL_WORLD_ALIGNED}
        for q, qp in self.configurations(model, n):
            pin.computeJointKinematicHessians(model, data, qp)
            for frame, rf in frames.items():
                H = sj.conventions.from_pinocchio_hessian(
                    pin.getJointKinematicHessian(model, data, n, rf)
                )[:, :n, :n]
                np.testing.assert_allclose(
                    sj.jacobian_derivative(chain, q, 1, frame), H, atol=1e-12
                )
