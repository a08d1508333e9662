"""The installed package carries the C++ library (headers, CMake package) a consumer builds
against, its metadata, and a command line with --version and a --help per command."""

from __future__ import annotations

import filecmp
import importlib.metadata
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import screwjet as sj

ROOT = Path(__file__).resolve().parents[2]
CONSUMER = ROOT / "tests" / "cmake" / "consumer"


def run(*args, timeout=60):
    return subprocess.run(
        [sys.executable, "-m", "screwjet", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def test_the_headers_are_those_of_the_source_tree():
    include = Path(sj.get_include())
    assert (include / "screwjet" / "screwjet.hpp").is_file()
    source = ROOT / "cpp" / "include" / "screwjet"
    if source.is_dir():  # a test run from the repository: the same files
        cmp = filecmp.dircmp(source, include / "screwjet")
        assert not (cmp.left_only or cmp.right_only or cmp.diff_files), cmp.report()
    version = (include / "screwjet" / "version.hpp").read_text()
    assert f'#define SCREWJET_VERSION_STRING "{sj.__version__}"' in version


def test_the_cmake_package_is_installed():
    cmake_dir = Path(sj.get_cmake_dir())
    for name in ("screwjetConfig.cmake", "screwjetConfigVersion.cmake", "screwjetTargets.cmake"):
        assert (cmake_dir / name).is_file(), name
    assert (
        f'set(PACKAGE_VERSION "{sj.__version__}")'
        in (cmake_dir / "screwjetConfigVersion.cmake").read_text()
    )


@pytest.mark.slow
def test_a_consumer_builds_against_the_installed_package(tmp_path):
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("cmake is not installed")
    build = tmp_path / "build"
    configure = subprocess.run(
        [cmake, "-S", str(CONSUMER), "-B", str(build), f"-Dscrewjet_DIR={sj.get_cmake_dir()}"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    if configure.returncode != 0 and "Eigen3" in configure.stdout + configure.stderr:
        pytest.skip("Eigen 3 is not installed (apt-get install libeigen3-dev)")
    assert configure.returncode == 0, configure.stdout + configure.stderr
    cache = (build / "CMakeCache.txt").read_text()
    assert re.search(rf"^screwjet_DIR:\w+={re.escape(sj.get_cmake_dir())}$", cache, re.MULTILINE)
    compiled = subprocess.run(
        [cmake, "--build", str(build)], capture_output=True, text=True, timeout=600, check=False
    )
    assert compiled.returncode == 0, compiled.stdout + compiled.stderr
    # the headers compiled are those of the package
    assert (
        sj.get_include()
        in (build / "CMakeFiles").joinpath("consumer.dir", "flags.make").read_text()
    )
    ran = subprocess.run(
        [str(build / "consumer")], capture_output=True, text=True, timeout=60, check=False
    )
    assert ran.returncode == 0, ran.stdout + ran.stderr
    assert ran.stdout.startswith(f"screwjet {sj.__version__} consumer: entries 4")


def test_the_package_metadata():
    meta = importlib.metadata.metadata("screwjet")
    classifiers = meta.get_all("Classifier")
    assert "Typing :: Typed" in classifiers
    assert "Programming Language :: Python :: 3.11" in classifiers
    assert "kinematics" in meta["Keywords"]
    assert (Path(sj.__file__).parent / "py.typed").is_file()
    extras = meta.get_all("Provides-Extra")
    assert "distributed" in extras
    requires = meta.get_all("Requires-Dist")
    assert any(r.startswith("pyarrow") and 'extra == "distributed"' in r for r in requires)


def test_version():
    r = run("--version")
    assert (r.returncode, r.stdout, r.stderr) == (0, f"screwjet {sj.__version__}\n", "")


@pytest.mark.parametrize(
    ("command", "present", "absent"),
    [
        ("report", ["--json", "--q", "--out", "--order"], ["--threads", "--scheduler"]),
        ("sweep", ["--threads", "--scheduler", "--resume", "--start", "--samples"], ["--json"]),
    ],
)
def test_each_command_has_its_help(command, present, absent):
    r = run(command, "--help")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"usage: screwjet {command}")
    for option in present:
        assert option in r.stdout, option
    for option in absent:
        assert option not in r.stdout, option


def test_the_top_level_help_lists_the_commands():
    r = run("--help")
    assert r.returncode == 0
    assert "{report,sweep}" in r.stdout and "--version" in r.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("report", "--threads", "2"), "--threads applies to 'sweep'"),
        (("sweep", "--threads", "x"), "argument --threads: invalid int value: 'x'"),
        (("sweep", "ur5", "--threads", "0", "--no-progress"), "num_threads: expected an int in"),
        (("sweep", "ur5", "--out", "x.txt"), "'x.txt' has suffix '.txt'; expected .parquet"),
        (("--order", "2", "sweep", "ur5", "--bogus"), "unrecognized arguments: --bogus"),
    ],
)
def test_sweep_option_errors_are_one_line(tmp_path, args, message):
    r = subprocess.run(
        [sys.executable, "-m", "screwjet", *args],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
        cwd=tmp_path,
    )
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert len(r.stderr.splitlines()) == 1, r.stderr
    assert r.stderr.startswith("screwjet: error: ") and message in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []
