"""The version is defined once (version.hpp) and reported consistently."""

from __future__ import annotations

import importlib.metadata
import re

import screwjet as sj


def test_versions_agree():
    assert sj.__version__ == importlib.metadata.version("screwjet") == sj.CPP_VERSION


def test_version_format():
    assert re.fullmatch(r"\d+\.\d+\.\d+", sj.__version__)


def test_extension_module_reports_the_same_version():
    assert sj._core.__version__ == sj.__version__
    assert sj._core.CPP_VERSION == sj.CPP_VERSION
