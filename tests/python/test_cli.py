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


SMALL_URDF = """<robot name="arm">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="1.5707963 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
</robot>
"""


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


@pytest.fixture(scope="module")
def default_run():
    return run()


class TestReport:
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

    @pytest.mark.parametrize("args", [("report", "abb"), ("abb",), ("sweep", "abb")])
    def test_unknown_robot(self, args):
        self.assert_one_line_error(
            run(*args),
            r"unknown robot 'abb'; expected one of: bennett, four_bar, iiwa14, panda, puma560, "
            r"stanford, ur5 or a URDF file",
        )

    def test_missing_urdf_file(self, tmp_path):
        self.assert_one_line_error(
            run("report", str(tmp_path / "none.urdf")), r"cannot read URDF file '.*none\.urdf'.*"
        )

    def test_malformed_urdf_file(self, tmp_path):
        f = tmp_path / "bad.urdf"
        f.write_text("<robot><link name='a'>")
        self.assert_one_line_error(run("report", str(f)), r"malformed URDF XML: .*")

    def test_unknown_tip_link(self, tmp_path):
        f = tmp_path / "arm.urdf"
        f.write_text(SMALL_URDF)
        self.assert_one_line_error(
            run("report", str(f), "--tip", "nope"), r"unknown tip link 'nope'"
        )

    def test_base_with_a_model(self):
        self.assert_one_line_error(
            run("report", "ur5", "--base", "x"),
            r"--base and --tip apply to URDF files, not to the model 'ur5'",
        )

    def test_sweep_of_a_loop(self, tmp_path):
        self.assert_one_line_error(
            run("sweep", "four_bar", "--out", str(tmp_path)),
            r"sweep needs a serial robot; 'four_bar' is a closed loop",
        )

    def test_sweep_samples(self, tmp_path):
        self.assert_one_line_error(
            run("sweep", "ur5", "--samples", "0", "--out", str(tmp_path)),
            r"--samples must be at least 1, got 0",
        )

    def test_out_is_a_file(self, tmp_path):
        f = tmp_path / "x"
        f.write_text("")
        self.assert_one_line_error(
            run("report", "ur5", "--order", "1", "--out", str(f)),
            r"--out: '.*' exists and is not a directory",
        )

    def test_missing_matplotlib(self, tmp_path, monkeypatch, capsys):
        monkeypatch.setitem(sys.modules, "matplotlib", None)
        assert cli.main(["report", "ur5", "--order", "1", "--out", str(tmp_path)]) == 2
        err = capsys.readouterr().err.strip()
        assert (
            err == "screwjet: error: the report plots need matplotlib: "
            "pip install 'screwjet[report]'"
        )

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


def png_size(path):
    """(width, height) from a PNG's IHDR chunk; asserts the signature."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    assert data[12:16] == b"IHDR"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    r = run("report", "panda", "--out", str(out), timeout=120)
    assert r.returncode == 0, r.stderr
    return out, r


class TestReportFiles:
    PLOTS = ("taylor_error.png", "singular_values.png", "tip_derivatives.png")

    def test_report_text_and_plots(self, report_dir):
        out, r = report_dir
        text = (out / "report.txt").read_text()
        assert text.startswith(f"screwjet {sj.__version__}: panda, 7 joints")
        assert "mechanism findings:" in text
        assert "tip point (classical)" in text
        for name in self.PLOTS:
            f = out / name
            assert f.stat().st_size > 20_000, name  # a real figure, not an empty canvas
            w, h = png_size(f)
            assert 600 <= w <= 2000, (name, w, h)
            assert 400 <= h <= 2000, (name, w, h)
            assert str(f) in r.stdout
        # the stdout table is unchanged
        assert [row[0] for row in table_rows(r.stdout)] == [1, 2, 3, 4]

    def test_fitted_taylor_slopes_show_the_order(self):
        from screwjet import report

        chain = sj.models.panda()
        steps = np.logspace(-2, 0, 21)
        _, errors = report.taylor_errors(chain, READY, 4, steps)
        slopes = [report.fitted_slope(steps, e) for e in errors]
        np.testing.assert_allclose(slopes, [2, 3, 4, 5], atol=0.15)

    def test_json(self, tmp_path):
        import json

        r = run("report", "ur5", "--order", "2", "--json", "--out", str(tmp_path))
        assert r.returncode == 0, r.stderr
        data = json.loads(r.stdout)
        assert data == json.loads((tmp_path / "report.json").read_text())
        assert (data["robot"], data["dof"]) == ("ur5", 6)
        np.testing.assert_allclose(data["pose"], sj.fk(sj.models.ur5(), sj.models.UR5_HOME))
        assert [d["order"] for d in data["derivatives"]] == [1, 2]
        assert data["derivatives"][1]["entries"]["spatial"] == math.comb(7, 3)
        assert data["findings"]["rank"] == 6

    def test_json_at_a_singularity_is_strict_json(self):
        import json

        def refuse(name):
            raise AssertionError(f"not JSON: {name}")

        # the stretched UR5 at q = 0 is singular: its condition number is infinite
        r = run("report", "ur5", "--order", "1", "--json", "--q", *["0"] * 6)
        assert r.returncode == 0, r.stderr
        data = json.loads(r.stdout, parse_constant=refuse)
        assert data["findings"]["rank"] < 6
        # an exactly singular Jacobian gives an infinite condition number: null, not Infinity
        from screwjet import cli

        text = cli._json_text({"condition": math.inf, "x": [math.nan, 1.5, {"y": -math.inf}]})
        assert json.loads(text, parse_constant=refuse) == {
            "condition": None,
            "x": [None, 1.5, {"y": None}],
        }

    @pytest.mark.parametrize("name", ["iiwa14", "puma560", "stanford", "ur5"])
    def test_every_model(self, name, capsys):
        assert cli.main(["report", name, "--order", "2"]) == 0
        out = capsys.readouterr().out
        assert out.startswith(f"screwjet {sj.__version__}: {name}")
        assert all(g < 1e-6 for row in table_rows(out) for g in row[4:])

    @pytest.mark.parametrize("name", ["four_bar", "bennett"])
    def test_mechanisms(self, name, capsys):
        assert cli.main(["report", name]) == 0
        out = capsys.readouterr().out
        assert "local mobility" in out
        assert "regular, DOF 1" in out

    def test_singular_configuration_findings(self, capsys):
        # UR5 stretched out (q = 0): elbow and wrist singular
        assert cli.main(["report", "ur5", "--order", "2", "--q", "0", "0", "0", "0", "0", "0"]) == 0
        out = capsys.readouterr().out
        assert "rank of J: 5 of 6" in out
        assert "singular: the tip cannot take 1 twist direction(s)" in out

    def test_urdf_report(self, tmp_path, capsys):
        f = tmp_path / "arm.urdf"
        f.write_text(SMALL_URDF)
        assert cli.main(["report", str(f), "--order", "2", "--out", str(tmp_path / "o")]) == 0
        out = capsys.readouterr().out
        assert "arm (base -> tool)" in out
        assert all((tmp_path / "o" / name).is_file() for name in self.PLOTS)


class TestSweep:
    def test_csv_is_complete(self, tmp_path):
        import csv

        r = run("sweep", "panda", "--samples", "70", "--order", "2", "--out", str(tmp_path))
        assert r.returncode == 0, r.stderr
        path = tmp_path / "panda_sweep.csv"
        assert r.stdout.strip() == f"wrote {path} (70 configurations, orders 1..2)"
        with path.open() as fh:
            rows = list(csv.reader(fh))
        header, body = rows[0], rows[1:]
        assert header[:8] == ["sample", "q0", "q1", "q2", "q3", "q4", "q5", "q6"]
        assert len(header) == 1 + 7 + 4 + 2 * 6
        assert [int(row[0]) for row in body] == list(range(70))
        assert all(len(row) == len(header) for row in body)
        Q = np.array([[float(x) for x in row[1:8]] for row in body])
        lim = sj.models.PANDA_LIMITS
        assert np.all((Q >= lim[:, 0]) & (Q <= lim[:, 1]))
        # spot check a row against the library
        k = 37
        sv = np.linalg.svd(sj.jacobian(sj.models.panda(), Q[k]), compute_uv=False)
        assert float(body[k][8]) == pytest.approx(sv.min(), rel=1e-8)
        d2 = sj.screw_derivatives(sj.models.panda(), Q[k], 2, "body").values
        assert float(body[k][header.index("norm_body_2")]) == pytest.approx(
            np.linalg.norm(d2), rel=1e-8
        )
        # no temp file; the run's metadata is the CSV's sidecar
        assert sorted(p.name for p in tmp_path.iterdir()) == [
            "panda_sweep.csv",
            "panda_sweep.csv.meta.json",
        ]

    def test_explicit_file_and_urdf(self, tmp_path):
        f = tmp_path / "arm.urdf"
        f.write_text(SMALL_URDF)
        target = tmp_path / "stats.csv"
        assert (
            cli.main(["sweep", str(f), "--samples", "5", "--out", str(target), "--no-progress"])
            == 0
        )
        assert len(target.read_text().splitlines()) == 6

    def test_interrupted_sweep_leaves_nothing(self, tmp_path, monkeypatch):
        from screwjet import report, report_sweep

        calls = []

        def failing(*args):
            calls.append(1)
            if len(calls) > 1:
                raise RuntimeError("interrupted")
            return real(*args)

        real = report_sweep._sweep_rows
        monkeypatch.setattr(report_sweep, "_sweep_rows", failing)
        target = report.resolve("ur5")
        with pytest.raises(RuntimeError, match="interrupted"):
            report.sweep(target, 200, 1, path=tmp_path, progress=False, chunk=64)
        assert list(tmp_path.iterdir()) == []
