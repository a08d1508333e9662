"""tree_description on small inline URDFs: order, frames, folding, inertias and bad input.

The expected values are written out by hand from the URDF text (products of the origins and
joint motions), not read from screwjet. Pinocchio, where installed, confirms the joint order.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import reference as ref
from reference_tree import ReferenceTree
from screwjet import urdf, urdf_tree
from test_urdf import joint, links, robot

tree_description = urdf_tree.tree_description


def inertial(mass, xyz="0 0 0", diag=(0.01, 0.02, 0.025)):
    ixx, iyy, izz = diag
    return (
        f'<inertial><origin xyz="{xyz}"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def link(name, body=""):
    return f'<link name="{name}">{body}</link>'


LIMIT = '<limit lower="-2" upper="2.5" effort="30" velocity="3"/>'
# base -mount(fixed)- plate; plate -z_shoulder- arm1 -elbow- arm2 -tool_mount(fixed)- tool;
# plate -a_torso- torso -lift(prismatic)- tray -sensor_mount(fixed)- sensor;
# torso -neck(continuous)- head. The file lists z_shoulder before a_torso and neck before
# lift: the joint order follows the names (a_torso, lift, neck, z_shoulder, elbow).
XML = robot(
    link("base", inertial(3.0, "0 0 0.05")),
    link("plate", inertial(1.0, "0.1 0 0")),
    links("arm1", "torso", "sensor"),
    link("arm2", inertial(0.8, "0.2 0 0")),
    link("tool", inertial(0.2, "0 0 0.05", (1e-3, 1e-3, 1e-3))),
    link("tray", inertial(0.5, "0 0.1 0")),
    link("head", inertial(0.0, "0 0 0.1", (2e-4, 3e-4, 4e-4))),  # mass 0, inertia not 0
    joint("mount", "fixed", "base", "plate", "0 0 0.1", "0 0 0.3"),
    joint("z_shoulder", "revolute", "plate", "arm1", "0.3 0 0", "0.2 0 0", "0 1 0", LIMIT),
    joint("elbow", "revolute", "arm1", "arm2", "0.4 0 0", axis="0 0 1", extra=LIMIT),
    joint("tool_mount", "fixed", "arm2", "tool", "0.2 0.05 0", "0 0.5 0"),
    joint("a_torso", "revolute", "plate", "torso", "0 0 0.2", axis="1 1 0", extra=LIMIT),
    joint("neck", "continuous", "torso", "head", "0 0 0.3", axis="0 0 1"),
    joint(
        "lift",
        "prismatic",
        "torso",
        "tray",
        "0.1 0 0",
        axis="0 0 1",
        extra='<limit lower="0" upper="0.3" effort="5" velocity="0.5"/>',
    ),
    joint("sensor_mount", "fixed", "tray", "sensor", "0 0 0.05", "0.1 0 0"),
)
ORDER = ("a_torso", "lift", "neck", "z_shoulder", "elbow")


def origin(xyz, rpy=(0, 0, 0)):
    T = np.eye(4)
    T[:3, :3] = urdf.rpy_matrix(*rpy)
    T[:3, 3] = xyz
    return T


def turn(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return ref.exp_screw(np.concatenate([axis, np.zeros(3)]), angle)


def slide(axis, length):
    return ref.exp_screw(np.concatenate([np.zeros(3), axis]), length)


class TestDescription:
    def test_joint_order_parents_kinds_and_limits(self):
        d = tree_description(XML)
        assert (d.robot, d.root, d.dof) == ("t", "base", 5)
        assert d.joint_names == ORDER
        assert d.parents == (-1, 0, 0, -1, 3)
        assert d.kinds == ("revolute", "prismatic", "revolute", "revolute", "revolute")
        assert d.joint_types[2] == "continuous"
        np.testing.assert_array_equal(d.lower, [-2, 0, -math.inf, -2, -2])
        np.testing.assert_array_equal(d.upper, [2.5, 0.3, math.inf, 2.5, 2.5])
        np.testing.assert_array_equal(d.velocity, [3, 0.5, math.nan, 3, 3])
        np.testing.assert_array_equal(d.effort, [30, 5, math.nan, 30, 30])

    def test_joint_order_is_pinocchios(self):
        pin = pytest.importorskip("pinocchio")
        assert tuple(pin.buildModelFromXML(XML).names[1:]) == ORDER

    def test_screws_offsets_and_frames(self):
        d = tree_description(XML)
        s = 1 / math.sqrt(2)
        columns = [[s, s, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1], [0, 0, 1, 0, 0, 0]]
        columns += [[0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0]]
        expected_screws = np.array(columns).T
        np.testing.assert_allclose(d.body_screws, expected_screws, atol=1e-15)
        mount = origin((0, 0, 0.1), (0, 0, 0.3))
        offsets = [
            mount @ origin((0, 0, 0.2)),
            origin((0.1, 0, 0)),
            origin((0, 0, 0.3)),
            mount @ origin((0.3, 0, 0), (0.2, 0, 0)),
            origin((0.4, 0, 0)),
        ]
        np.testing.assert_allclose(d.offsets, offsets, atol=1e-15)
        frames = {name: (body, placement) for name, body, placement in d.frames}
        assert d.link_names == tuple(name for name, _, _ in d.frames)
        assert d.link_names[0] == "base" and len(d.link_names) == 9
        expected = {
            "base": (-1, np.eye(4)),
            "plate": (-1, mount),
            "torso": (0, np.eye(4)),
            "tray": (1, np.eye(4)),
            "sensor": (1, origin((0, 0, 0.05), (0.1, 0, 0))),
            "head": (2, np.eye(4)),
            "arm1": (3, np.eye(4)),
            "arm2": (4, np.eye(4)),
            "tool": (4, origin((0.2, 0.05, 0), (0, 0.5, 0))),
        }
        assert set(frames) == set(expected)
        for name, (body, placement) in expected.items():
            assert frames[name][0] == body, name
            np.testing.assert_allclose(frames[name][1], placement, atol=1e-15, err_msg=name)

    def test_poses_are_the_urdf_products(self):
        d = tree_description(XML)
        tree = ReferenceTree.from_description(d)
        q = np.array([0.4, 0.12, -0.7, 0.9, -1.3])
        frames = {name: (body, placement) for name, body, placement in d.frames}
        mount = origin((0, 0, 0.1), (0, 0, 0.3))
        tool = (
            mount
            @ origin((0.3, 0, 0), (0.2, 0, 0))
            @ turn((0, 1, 0), q[3])
            @ origin((0.4, 0, 0))
            @ turn((0, 0, 1), q[4])
            @ origin((0.2, 0.05, 0), (0, 0.5, 0))
        )
        torso = mount @ origin((0, 0, 0.2)) @ turn((1, 1, 0), q[0])
        sensor = torso @ origin((0.1, 0, 0)) @ slide((0, 0, 1), q[1]) @ origin((0, 0, 0.05))
        sensor = sensor @ origin((0, 0, 0), (0.1, 0, 0))
        head = torso @ origin((0, 0, 0.3)) @ turn((0, 0, 1), q[2])
        for name, pose in (("tool", tool), ("sensor", sensor), ("head", head)):
            np.testing.assert_allclose(tree.pose(q, frames[name]), pose, atol=1e-14)

    def test_inertias_merge_the_links_of_each_body(self):
        d = tree_description(XML)
        assert d.mass[0] == 0.0 and not d.com[0].any() and not d.inertia[0].any()  # torso
        assert d.mass[1] == 0.5  # the tray; the sensor is massless
        np.testing.assert_allclose(d.com[1], [0, 0.1, 0])
        # the head has mass 0 and keeps its rotational inertia (as Pinocchio does)
        assert d.mass[2] == 0.0 and not d.com[2].any()
        np.testing.assert_allclose(d.inertia[2], np.diag([2e-4, 3e-4, 4e-4]))
        # arm2 and the tool: parallel-axis theorem by hand
        T = origin((0.2, 0.05, 0), (0, 0.5, 0))
        parts = [(0.8, np.array([0.2, 0, 0]), np.diag([0.01, 0.02, 0.025]))]
        R = T[:3, :3]
        parts.append((0.2, (T @ [0, 0, 0.05, 1])[:3], R @ np.diag([1e-3] * 3) @ R.T))
        com = sum(m * c for m, c, _ in parts) / 1.0
        inertia = np.zeros((3, 3))
        for m, c, I in parts:
            arm = c - com
            inertia += I + m * (arm @ arm * np.eye(3) - np.outer(arm, arm))
        assert d.mass[4] == pytest.approx(1.0)
        np.testing.assert_allclose(d.com[4], com, atol=1e-15)
        np.testing.assert_allclose(d.inertia[4], inertia, atol=1e-15)
        # the ground: base and plate
        plate_com = (origin((0, 0, 0.1), (0, 0, 0.3)) @ [0.1, 0, 0, 1])[:3]
        ground_com = (3.0 * np.array([0, 0, 0.05]) + plate_com) / 4.0
        assert d.ground_mass == 4.0
        np.testing.assert_allclose(d.ground_com, ground_com, atol=1e-15)

    def test_chain_inertias_keep_a_massless_links_rotational_inertia(self):
        # regression: urdf_inertias dropped the rotational inertia of a link of mass 0
        (_, (m, c, I)) = urdf.urdf_inertias(XML, "base", "head")
        assert m == 0.0 and not c.any()
        np.testing.assert_allclose(I, np.diag([2e-4, 3e-4, 4e-4]))

    def test_arrays_are_read_only_and_the_result_pickles(self):
        d = tree_description(XML)
        for array in (d.body_screws, d.offsets, d.lower, d.mass, d.inertia, d.frames[1][2]):
            assert not array.flags.writeable
        with pytest.raises(AttributeError):
            d.robot = "x"
        back = pickle.loads(pickle.dumps(d))
        assert back.joint_names == d.joint_names and not back.offsets.flags.writeable
        np.testing.assert_array_equal(back.offsets, d.offsets)

    def test_a_parsed_model_a_file_and_bytes_give_the_same_tree(self, tmp_path):
        path = tmp_path / "t.urdf"
        path.write_text(XML, encoding="utf-8")
        for source in (path, str(path), XML.encode(), urdf.parse_urdf(XML)):
            d = tree_description(source)
            assert d.joint_names == ORDER
            np.testing.assert_array_equal(d.offsets, tree_description(XML).offsets)


class TestLocked:
    def test_a_locked_joint_folds_at_its_value(self):
        d = tree_description(XML, locked={"neck": 0.7, "lift": 0.1})
        assert d.joint_names == ("a_torso", "z_shoulder", "elbow")
        assert d.parents == (-1, -1, 1)
        assert d.locked == {"neck": 0.7, "lift": 0.1}
        frames = {name: (body, placement) for name, body, placement in d.frames}
        assert frames["head"][0] == 0 and frames["sensor"][0] == 0
        head = origin((0, 0, 0.3)) @ turn((0, 0, 1), 0.7)
        np.testing.assert_allclose(frames["head"][1], head, atol=1e-15)
        sensor = origin((0.1, 0, 0)) @ slide((0, 0, 1), 0.1) @ origin((0, 0, 0.05), (0.1, 0, 0))
        np.testing.assert_allclose(frames["sensor"][1], sensor, atol=1e-15)
        # the torso body now carries the tray's and the head's inertias
        assert d.mass[0] == pytest.approx(0.5)

    def test_a_sequence_of_names_locks_at_zero(self):
        d = tree_description(XML, locked=("neck", "lift"))
        assert d.locked == {"neck": 0.0, "lift": 0.0}
        assert d.joint_names == tree_description(XML, {"neck": 0, "lift": 0}).joint_names

    def test_mimic_joints_need_locking(self):
        xml = robot(
            links("a", "b", "c"),
            joint("k", "revolute", "a", "b"),
            joint("m", "revolute", "a", "c", extra='<mimic joint="k" multiplier="1"/>'),
        )
        with pytest.raises(ValueError, match=r"joint 'm': mimic joints are not supported.*'k'"):
            tree_description(xml)
        assert tree_description(xml, locked=["m"]).joint_names == ("k",)

    @pytest.mark.parametrize(
        ("locked", "match"),
        [
            ({"nope": 1.0}, r"locked: unknown joint 'nope'"),
            (["nope"], r"locked: unknown joint 'nope'"),
            ({"mount": 1.0}, r"locked: joint 'mount' is of type 'fixed'"),
            ({"neck": True}, r"locked: the value of joint 'neck' is not a number .*bool"),
            ({"neck": "0.5"}, r"locked: the value of joint 'neck' is not a number .*str"),
            ({"neck": math.nan}, r"locked: the value of joint 'neck' is not finite"),
            ("neck", r"locked: expected a dict .* or a sequence of joint names, got a str"),
            ([3], r"locked: expected joint names \(str\) in the sequence, got int"),
            (3.0, r"locked: expected a dict .* got float"),
        ],
    )
    def test_bad_locked(self, locked, match):
        with pytest.raises(ValueError, match=match):
            tree_description(XML, locked=locked)


class TestBadInput:
    @pytest.mark.parametrize(
        ("xml", "match"),
        [
            (
                robot(links("r", "a", "b"), joint("j", "revolute", "r", "a")) + "",
                r"2 root links \(r, b\)",
            ),
            (
                robot(
                    links("r", "a", "b"),
                    joint("j0", "revolute", "r", "a"),
                    joint("j1", "revolute", "a", "b"),
                    joint("j2", "revolute", "b", "a"),
                ),
                r"joint 'j2': link 'a' already has the parent joint 'j0'",
            ),
            (
                robot(
                    links("r", "x", "a", "b"),
                    joint("j0", "revolute", "r", "x"),
                    joint("j1", "revolute", "a", "b"),
                    joint("j2", "revolute", "b", "a"),
                ),
                r"links in a cycle: a, b",
            ),
            (
                robot(
                    links("r", "a", "b"),
                    joint("j", "revolute", "r", "a"),
                    joint("free", "floating", "a", "b"),
                ),
                r"joint 'free': type 'floating' is not supported in a tree",
            ),
            (
                robot(
                    links("r", "a", "b"),
                    joint("j", "revolute", "r", "a"),
                    joint("flat", "planar", "r", "b"),
                ),
                r"joint 'flat': type 'planar' is not supported in a tree",
            ),
            (
                robot(links("r", "a"), joint("f", "fixed", "r", "a")),
                r"robot 't': no moving joint",
            ),
            (
                robot(
                    links("r", "a", "b", "c"),
                    joint("f1", "fixed", "r", "a", "1e308 0 0"),
                    joint("f2", "fixed", "a", "b", "1e308 0 0"),
                    joint("j", "revolute", "b", "c"),
                ),
                r"joint 'f2': the accumulated transform overflows",
            ),
            (
                robot(
                    links("r", "a"),
                    joint("j", "revolute", "r", "a", extra='<limit velocity="-1"/>'),
                ),
                r"joint 'j' <limit>: negative velocity -1",
            ),
            (
                robot(
                    links("r", "a"),
                    joint("j", "revolute", "r", "a", extra='<limit effort="inf"/>'),
                ),
                r"joint 'j' <limit> attribute 'effort': expected a decimal number",
            ),
        ],
    )
    def test_refused_with_the_element_named(self, xml, match):
        with pytest.raises(ValueError, match=match):
            tree_description(xml)

    def test_max_bytes(self, tmp_path):
        path = tmp_path / "big.urdf"
        path.write_text(XML, encoding="utf-8")
        with pytest.raises(ValueError, match=r"more than max_bytes=100"):
            tree_description(path, max_bytes=100)
        assert tree_description(path, max_bytes=len(XML) + 10).dof == 5

    def test_not_a_source(self):
        with pytest.raises(ValueError, match=r"expected a URDF file path or an XML string"):
            tree_description(42)
