"""The documentation site under docs/ cannot rot: its examples run and its API reference is whole.

- Every ```python block of every Markdown page under docs/ runs, in order, in one namespace
  per page (as test_readme.py does for the README): a page may build on its own earlier
  blocks, never on another page's. A block that must not run is written as
  ```{code-block} python instead, which renders the same and is not collected here.
- Every name of screwjet.__all__ is listed in the API reference (docs/api/*.rst), and every
  submodule has its automodule page.
- The set-up commands and the command that builds the documentation are the same
  everywhere they are given (README, docs/getting-started.md, .ci/run).

It reads the sources only; nothing is built (.ci/run builds the site with -W).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
import screwjet

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if not ({"_build", "_generated"} & set(p.parts)))
#: A ```python block; ```{code-block} python and other fences are not matched.
PYTHON_BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)
BASH_BLOCK = re.compile(r"^```bash\n(.*?)^```", re.DOTALL | re.MULTILINE)
#: Entries of ".. autosummary::" lists, ".. py:data::" and ".. automodule::" directives.
AUTOSUMMARY = re.compile(r"^\.\. autosummary::\n((?:[ \t]+.*\n|\n)+)", re.MULTILINE)
DIRECTIVE = re.compile(r"^\.\. (?:py:data|automodule)::\s+(\S+)", re.MULTILINE)
#: The theory page predates the site and is included as it is (its sections are cited).
LONG_PAGES = {"docs/MATH.md"}
SUBMODULES = ("models", "conventions", "urdf", "urdf_tree", "report", "cli")


def page_id(path: Path) -> str:
    return path.relative_to(DOCS).as_posix()


def python_blocks(path: Path) -> list[str]:
    return PYTHON_BLOCK.findall(path.read_text(encoding="utf-8"))


def section(text: str, heading: str) -> str:
    """The text of the section under the '## heading' line, up to the next '## '."""
    return text.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]


def bash_commands(text: str, heading: str) -> list[str]:
    return [b.strip() for b in BASH_BLOCK.findall(section(text, heading))]


def read(name: str) -> str:
    return (ROOT / name).read_text(encoding="utf-8")


@pytest.mark.parametrize("path", PAGES, ids=page_id)
def test_page_examples_run(path, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # an example that writes a file writes it here
    namespace: dict = {"__name__": f"docs_{path.stem.replace('-', '_')}"}
    for block in python_blocks(path):
        exec(compile(block, str(path), "exec"), namespace)  # noqa: S102 (our own pages)


def test_the_guide_has_examples():
    counted = {page_id(p): len(python_blocks(p)) for p in PAGES}
    assert sum(counted.values()) >= 30
    for name in ("getting-started.md", "conventions.md", "guide/derivatives.md"):
        assert counted[name] > 0, name


def documented_names() -> set[str]:
    names = set()
    for rst in (DOCS / "api").glob("*.rst"):
        text = rst.read_text(encoding="utf-8")
        for block in AUTOSUMMARY.findall(text):
            for line in block.splitlines():
                entry = line.strip()
                if entry and not entry.startswith(":"):
                    names.add(entry.removeprefix("screwjet."))
        names.update(m.removeprefix("screwjet.") for m in DIRECTIVE.findall(text))
    return names


def test_every_public_name_is_in_the_api_reference():
    missing = sorted(set(screwjet.__all__) - documented_names())
    assert not missing, f"names of screwjet.__all__ missing from docs/api/*.rst: {missing}"


def test_every_submodule_has_its_page():
    for name in SUBMODULES:
        page = DOCS / "api" / f"{name}.rst"
        assert f".. automodule:: screwjet.{name}" in page.read_text(encoding="utf-8"), name
    assert {"conventions", "models", "urdf"} <= set(screwjet.__all__)


def test_no_page_is_longer_than_500_lines():
    lines = {p.relative_to(ROOT).as_posix(): len(p.read_text("utf-8").splitlines()) for p in PAGES}
    long = [name for name, count in lines.items() if count > 500 and name not in LONG_PAGES]
    assert not long, f"split these pages (one concept per page): {long}"


def test_getting_started_gives_the_readme_set_up_commands():
    readme = bash_commands(read("README.md"), "Set-up")
    assert len(readme) == 2
    assert bash_commands(read("docs/getting-started.md"), "Set-up") == readme


def test_the_readme_is_a_short_front_page_and_keeps_what_test_readme_needs():
    """The README is the front page (at most ~300 lines); the guide lives in docs/."""
    page = ROOT / "README.md"
    assert len(page.read_text(encoding="utf-8").splitlines()) <= 300
    assert len(python_blocks(page)) >= 5  # test_readme.py's threshold
    assert "docs/MATH.md" in page.read_text(encoding="utf-8")  # test_citations.py's check


def test_the_docs_build_command_is_the_one_ci_runs():
    (command,) = bash_commands(read("docs/getting-started.md"), "Building this documentation")
    assert "\n" not in command
    assert command.endswith("sphinx-build -W --keep-going -b html docs build/docs")
    assert command in read("README.md")
    assert command in read(".ci/run")


def test_the_docs_extra_has_lower_bounds_only():
    if sys.version_info < (3, 11):
        pytest.skip("tomllib is Python 3.11+")
    import tomllib

    extras = tomllib.loads(read("pyproject.toml"))["project"]["optional-dependencies"]
    docs = extras["docs"]
    names = {re.split(r"[<>=!~ \[]", spec, maxsplit=1)[0] for spec in docs}
    assert {"sphinx", "myst-parser", "numpydoc", "matplotlib"} <= names
    assert all(">=" in spec and "<" not in spec and "==" not in spec for spec in docs), docs
