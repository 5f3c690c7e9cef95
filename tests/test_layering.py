"""The server stands on its own: nothing under server/ imports the tools or the tests, so a
deployment needs neither folder (the grader's browser launcher is server/browser.py)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SERVER = Path(__file__).resolve().parent.parent / "server"
FORBIDDEN = {"tools", "tests"}


def imported_packages(source: str) -> set[str]:
    """The top-level package of every absolute import in `source`, at any depth of it."""
    packages = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            packages.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            packages.add(node.module.split(".")[0])
    return packages


@pytest.mark.parametrize("path", sorted(SERVER.rglob("*.py")), ids=lambda path: str(path.relative_to(SERVER)))
def test_no_server_module_imports_the_tools_or_the_tests(path):
    found = imported_packages(path.read_text(encoding="utf-8")) & FORBIDDEN
    assert not found, f"{path.relative_to(SERVER.parent)} imports {sorted(found)}"


def test_every_kind_of_import_is_seen():
    """Else the test above would pass whatever the server imported."""
    source = """
import json, tests.oracle
from . import sibling


def later():
    from tools.live_server import server_process
"""
    assert imported_packages(source) == {"json", "tests", "tools"}  # `tools` only in the function
