"""Where the installed package keeps the C++ library: its headers and its CMake package.

The wheel installs the headers the extension was compiled from into ``screwjet/include``
and the CMake package config (``screwjetConfig.cmake``, the ``screwjet::screwjet`` target)
into ``screwjet/share/cmake/screwjet``, next to the extension module, so that::

    cmake -S . -B build -Dscrewjet_DIR="$(python -c 'import screwjet; print(screwjet.get_cmake_dir())')"

finds the same library (the ConfigVersion file carries the package's version). Eigen is
not in the wheel: the consumer's ``find_package(screwjet)`` looks for Eigen 3.3+ itself.
"""

from __future__ import annotations

from pathlib import Path

from . import _core


def _package_dir() -> Path:
    # the extension's directory: the package in site-packages, also for an editable install
    # (whose Python files stay in the source tree)
    return Path(_core.__file__).resolve().parent


def _existing(path: Path, what: str) -> str:
    if not path.is_dir():
        raise FileNotFoundError(
            f"screwjet's {what} is not installed at '{path}': this screwjet was built without "
            "it (install the wheel, or build with scikit-build-core from the repository)"
        )
    return str(path)


def get_include() -> str:
    """The directory holding ``screwjet/screwjet.hpp`` (add it to the include path)."""
    return _existing(_package_dir() / "include", "C++ include directory")


def get_cmake_dir() -> str:
    """The directory of ``screwjetConfig.cmake``: pass it as ``-Dscrewjet_DIR=...``."""
    return _existing(_package_dir() / "share" / "cmake" / "screwjet", "CMake package")


__all__ = ["get_cmake_dir", "get_include"]
