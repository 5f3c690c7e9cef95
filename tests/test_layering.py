"""The server's packages stand in layers: each imports only its own package and those below
it, lowest first as in LAYERS, so a newcomer can read them bottom up and a change to a page
cannot break what the pages stand on. Only the entry points (server/app.py, which wires the
packages together, the commands and each package's `__main__`) import from any of them. No
module imports the tools or the tests, so a deployment needs neither folder, and no two
modules import each other, however far round."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SERVER = Path(__file__).resolve().parent.parent / "server"
FORBIDDEN = {"tools", "tests"}
# Lowest first: the site's HTTP policy and pages; the database; the lessons' manifests and
# pages; the ray-traced references; the classes and their people; the exercises; the
# quizzes; the grading of submissions.
LAYERS = ("site", "records", "lessons", "references", "classroom", "exercises", "quizzes", "grading")
ENTRY_POINTS = {"server.app", "server.admin", "server.local_site", "server.__main__"}


def module_name(path: Path) -> str:
    parts = path.relative_to(SERVER.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(path): path for path in sorted(SERVER.rglob("*.py"))
           if "migrations" not in path.relative_to(SERVER).parts}


def imported_modules(source: str, package: str = "") -> set[str]:
    """Every module `source` imports, at any depth of it, by its full name (a relative import
    resolved against `package`; `from a import b` names a.b when that is a module)."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in MODULES)
    return found


def imports_of(name: str) -> set[str]:
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    return imported_modules(path.read_text(encoding="utf-8"), package)


def layer(name: str) -> int | None:
    """A module's layer: its package's place in LAYERS (None for the server's own top level)."""
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def is_entry_point(name: str) -> bool:
    return name in ENTRY_POINTS or name.endswith(".__main__")


@pytest.mark.parametrize("name", MODULES)
def test_no_server_module_imports_the_tools_or_the_tests(name):
    found = {module.split(".")[0] for module in imports_of(name)} & FORBIDDEN
    assert not found, f"{name} imports {sorted(found)}"


def test_every_module_is_in_a_layer_or_is_an_entry_point():
    loose = [name for name in MODULES if layer(name) is None and not is_entry_point(name)
             and name not in {"server", *(f"server.{package}" for package in LAYERS)}]
    assert not loose, f"modules in no package of LAYERS: {loose}"


@pytest.mark.parametrize("name", [name for name in MODULES if not is_entry_point(name)])
def test_a_module_imports_only_its_layer_and_those_below(name):
    upward = sorted(module for module in imports_of(name) if module.startswith("server.")
                    and module in MODULES and (layer(module) is None or layer(module) > layer(name)))
    assert not upward, f"{name} ({LAYERS[layer(name)]}) imports from above: {upward}"


def test_no_two_modules_import_each_other():
    graph = {name: {module for module in imports_of(name) if module in MODULES and module != name} for name in MODULES}
    circles = []

    def visit(name: str, path: list[str]) -> None:
        for module in graph[name]:
            if module in path:
                circles.append(path[path.index(module):] + [module])
            elif module not in done:
                visit(module, [*path, module])
        done.add(name)

    done: set[str] = set()
    for name in graph:
        if name not in done:
            visit(name, [name])
    assert not circles, f"import circles: {circles[:3]}"


def test_every_kind_of_import_is_seen():
    """Else the tests above would pass whatever the server imported."""
    source = """
import json, tests.oracle
from . import sibling
from .routes import router


def later():
    from tools.live_server import server_process
    from server.site import pages
"""
    assert imported_modules(source, "server.grading") == {
        "json", "tests.oracle", "server.grading", "server.grading.routes", "tools.live_server", "server.site",
        "server.site.pages"}


def test_an_upward_import_is_found():
    assert layer("server.site.pages") < layer("server.grading.queue")
    assert "server.grading.queue" in imported_modules("from server.grading import queue")
