"""The ``screwjet`` command (``python -m screwjet``)."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import screwjet as sj
from screwjet import cli

ROW = re.compile(r"^\s*(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(\S+) (\S+) (\S+)\s*$")
READY = np.array([0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4])


def run(*args, timeout=60):
    return subprocess.run(
        [sys.executable, "-m", "screwjet", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def table_rows(stdout):
    rows = [ROW.match(line) for line in stdout.splitlines()]
    return [
        [int(g) for g in m.groups()[:4]] + [float(g) for g in m.groups()[4:]] for m in rows if m
    ]


def expected_counts(n, v):
    return [math.comb(n + v - 1, v + 1), math.comb(n + v - 1, v + 1), n * math.comb(n + v - 1, v)]


def panda_fk(q):
    """Explicit modified-DH product of the Panda (Franka's numbers), flange 0.107 m."""
    rows = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -math.pi / 2),
        (0.0, 0.316, math.pi / 2),
        (0.0825, 0.0, math.pi / 2),
        (-0.0825, 0.384, -math.pi / 2),
        (0.0, 0.0, math.pi / 2),
        (0.088, 0.0, math.pi / 2),
    ]
    T = np.eye(4)
    for (a, d, alpha), qr in zip(rows, q):
        ca, sa, cq, sq = math.cos(alpha), math.sin(alpha), math.cos(qr), math.sin(qr)
        Rx = np.array([[1, 0, 0, a], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
        Rz = np.array([[cq, -sq, 0, 0], [sq, cq, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]])
        T = T @ Rx @ Rz
    flange = np.eye(4)
    flange[2, 3] = 0.107
    return T @ flange


def printed_matrix(stdout, title, rows):
    lines = stdout.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith(title)) + 1
    text = " ".join(lines[start : start + rows]).replace("[", " ").replace("]", " ")
    return np.array([float(x) for x in text.split()]).reshape(rows, -1)


class TestReport:
    @pytest.fixture(scope="class")
    def default_run(self):
        return run()

    def test_exits_zero_and_prints_the_report(self, default_run):
        r = default_run
        assert r.returncode == 0, r.stderr
        assert r.stderr == ""
        assert r.stdout.startswith(f"screwjet {sj.__version__}: panda, 7 joints")
        assert "tip pose fk(q)" in r.stdout
        assert "spatial Jacobian" in r.stdout

    def test_fd_gaps_are_small_and_counts_right(self, default_run):
        rows = table_rows(default_run.stdout)
        assert [row[0] for row in rows] == [1, 2, 3, 4]
        for v, s, b, h, *gaps in rows:
            assert [s, b, h] == expected_counts(7, v)
            assert all(0 <= g < 1e-6 for g in gaps), gaps

    def test_printed_pose_is_the_panda_at_ready(self, default_run):
        F = printed_matrix(default_run.stdout, "tip pose fk(q)", 4)
        np.testing.assert_allclose(F, panda_fk(READY), rtol=0, atol=1e-5)

    def test_order_and_q_options(self):
        q = [0.1, -0.5, 0.2, -2.0, 0.3, 1.9, -0.4]
        r = run("report", "panda", "--order", "2", "--q", *map(str, q))
        assert r.returncode == 0, r.stderr
        rows = table_rows(r.stdout)
        assert [row[0] for row in rows] == [1, 2]
        assert all(g < 1e-6 for row in rows for g in row[4:])
        F = printed_matrix(r.stdout, "tip pose fk(q)", 4)
        np.testing.assert_allclose(F, panda_fk(q), rtol=0, atol=1e-5)

    def test_robot_without_command(self):
        r = run("panda", "--order", "1")
        assert r.returncode == 0, r.stderr
        assert len(table_rows(r.stdout)) == 1

    def test_main_in_process(self, capsys):
        assert cli.main(["report", "panda", "--order", "3"]) == 0
        out = capsys.readouterr().out
        rows = table_rows(out)
        assert [row[0] for row in rows] == [1, 2, 3]
        assert all(g < 1e-6 for row in rows for g in row[4:])

    def test_finite_difference_check_function(self):
        chain = sj.models.panda()
        for frame in ("spatial", "body", "hybrid"):
            assert cli.finite_difference_check(chain, READY, 2, frame) < 1e-6

    @pytest.mark.skipif(shutil.which("screwjet") is None, reason="console script not on PATH")
    def test_console_script(self):
        r = subprocess.run(
            ["screwjet", "--order", "1"], capture_output=True, text=True, timeout=60, check=False
        )
        assert r.returncode == 0, r.stderr
        assert len(table_rows(r.stdout)) == 1


class TestErrors:
    def assert_one_line_error(self, r, pattern):
        assert r.returncode == 2
        assert r.stdout == ""
        assert "Traceback" not in r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1, r.stderr
        assert re.fullmatch(r"screwjet: error: " + pattern, lines[0]), lines[0]

    @pytest.mark.parametrize("args", [("report", "ur5"), ("ur5",)])
    def test_unknown_robot(self, args):
        self.assert_one_line_error(run(*args), r"unknown robot 'ur5'; expected one of: panda")

    @pytest.mark.parametrize("order", ["0", "-1", str(sj.MAX_ORDER + 1)])
    def test_order_out_of_range(self, order):
        self.assert_one_line_error(
            run("--order", order), rf"--order must be in 1\.\.{sj.MAX_ORDER}, got {order}"
        )

    def test_order_not_an_int(self):
        r = run("--order", "abc")
        assert r.returncode == 2
        assert "Traceback" not in r.stderr
        assert "argument --order: invalid int value: 'abc'" in r.stderr

    def test_wrong_number_of_joint_values(self):
        self.assert_one_line_error(
            run("--q", "0.1", "0.2"), r"--q needs 7 joint values for panda, got 2"
        )

    def test_unknown_command(self):
        r = run("bogus", "panda")
        assert r.returncode == 2
        assert "Traceback" not in r.stderr
        assert "invalid choice: 'bogus'" in r.stderr
