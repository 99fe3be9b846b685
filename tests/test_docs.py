"""The documentation is executed: docstring examples, the Python examples of the README and docs/,
and the README's test command is CI's."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re

import pytest
import utilitor
from conftest import REPO

MODULES = sorted(m.name for m in pkgutil.iter_modules(utilitor.__path__, "utilitor.") if m.name != "utilitor._core")


@pytest.mark.parametrize("name", ["utilitor", *MODULES])
def test_docstring_examples_hold(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_readme_starts_with_the_two_commands_and_ci_runs_the_test_one():
    readme = (REPO / "README.md").read_text()
    commands = re.findall(r"^```(?:sh|bash)\n(.+?)\n```", readme, flags=re.M | re.S)[:2]
    assert len(commands) == 2
    main, tests = commands
    assert "utilitor" in main and "pip install ." in main
    assert "pytest" in tests and "cargo test" in tests
    assert tests in (REPO / ".ci" / "run").read_text()


DOCUMENTS = ["README.md", *sorted(str(p.relative_to(REPO)) for p in (REPO / "docs").glob("*.md"))]


@pytest.mark.parametrize("document", DOCUMENTS)
def test_python_examples_of_the_docs_run(document, tmp_path, monkeypatch):
    """Every ```python block runs, in a fresh folder that sees the repository's examples/ (a
    ```py block is a sketch, not run)."""
    (tmp_path / "examples").symlink_to(REPO / "examples")
    monkeypatch.chdir(tmp_path)
    for code in re.findall(r"^```python\n(.+?)\n```", (REPO / document).read_text(), flags=re.M | re.S):
        exec(compile(code, document, "exec"), {})
