"""Source layout rules of issue #15: no source file over ~500 lines, and model/ below algorithm/."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_LINES = 500
SOURCE_SUFFIXES = {".hpp", ".h", ".cpp", ".py", ".pyi"}

# Files over the limit today that are not split yet. The list may only shrink: a file that
# drops under the limit must leave it (test_known_long_files_are_still_long).
KNOWN_LONG_FILES = {
    "python/benchmarks/bench_peers.py",
    "python/screwjet/_core.pyi",
    "tests/cpp/test_mechanisms.cpp",
    "tests/cpp/test_screw_derivatives.cpp",
    "tests/cpp/test_utils.hpp",
    "tests/python/reference.py",
    "tests/python/test_errors.py",
    "tests/python/test_fuzz.py",
    "tests/python/test_mechanisms.py",
    "tests/python/test_reference.py",
    "tests/python/test_screw_derivatives.py",
}


def source_files() -> list[Path]:
    files = []
    for top in ("cpp/include", "python", "tests"):
        for path in (ROOT / top).rglob("*"):
            if path.suffix in SOURCE_SUFFIXES and "__pycache__" not in path.parts:
                files.append(path)
    return files


def line_count(path: Path) -> int:
    return len(path.read_text(encoding="utf-8").splitlines())


def test_no_source_file_over_the_limit():
    long_files = {
        path.relative_to(ROOT).as_posix() for path in source_files() if line_count(path) > MAX_LINES
    }
    assert long_files - KNOWN_LONG_FILES == set()


def test_known_long_files_are_still_long():
    for name in sorted(KNOWN_LONG_FILES):
        path = ROOT / name
        assert path.is_file() and line_count(path) > MAX_LINES, (
            f"{name} is gone or within {MAX_LINES} lines: remove it from KNOWN_LONG_FILES"
        )


def test_model_headers_include_nothing_from_algorithm():
    include = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.MULTILINE)
    model = ROOT / "cpp/include/screwjet/model"
    headers = sorted(model.glob("*.hpp"))
    assert headers, "no headers found under cpp/include/screwjet/model"
    offenders = [
        f"{header.name} includes {target}"
        for header in headers
        for target in include.findall(header.read_text(encoding="utf-8"))
        if target.startswith(("screwjet/algorithm/", "../algorithm/", "algorithm/"))
    ]
    assert offenders == []


def test_bindings_call_only_the_public_cpp_api():
    # Issue #15: a binding goes binding -> public C++ function -> kernel, never into the
    # library's internal:: namespace (the bindings' own helpers live in screwjet::python).
    offenders = [
        f"{path.name}:{number}"
        for path in sorted((ROOT / "python/bindings").glob("*.[ch]pp"))
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if "internal::" in line.split("//")[0]
    ]
    assert offenders == []
