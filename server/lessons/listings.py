"""Code listings shown next to the canvas, read from the files the browser runs.

A module marks its listing with `// #region NAME` and `// #endregion`; shaders are
shown whole. Reading them on each request means the page can never show code
that is not the code executing.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from server.site.paths import WEB_DIR


@dataclass(frozen=True)
class Listing:
    title: str  # file path shown to the student, relative to web/
    language: str  # highlight.js language name
    code: str


def region(relative_path: str, name: str) -> Listing:
    source = (WEB_DIR / relative_path).read_text(encoding="utf-8")
    match = re.search(
        rf"^[ \t]*// #region {re.escape(name)}\n(.*?)^[ \t]*// #endregion", source, re.MULTILINE | re.DOTALL
    )
    if match is None:
        raise LookupError(f"{relative_path} has no '// #region {name}'")
    return Listing(f"{relative_path} · {name}", "javascript", _dedent(match.group(1)))


def whole_file(relative_path: str) -> Listing:
    source = (WEB_DIR / relative_path).read_text(encoding="utf-8")
    language = "glsl" if Path(relative_path).suffix in (".vert", ".frag", ".glsl") else "javascript"
    return Listing(relative_path, language, source.rstrip() + "\n")


def shader_constant(relative_path: str, name: str) -> int:
    """`const int NAME = N;` of a shader under web/shaders/: a number the page's text gives
    (PCSS's lookups) is read where the GPU reads it, so the two cannot drift apart."""
    source = (WEB_DIR / "shaders" / relative_path).read_text(encoding="utf-8")
    match = re.search(rf"\bconst int {re.escape(name)} = (\d+);", source)
    if match is None:
        raise LookupError(f"shaders/{relative_path} has no 'const int {name} = …;'")
    return int(match.group(1))


def _dedent(block: str) -> str:
    lines = block.rstrip().splitlines()
    indents = [len(line) - len(line.lstrip()) for line in lines if line.strip()]
    cut = min(indents, default=0)
    return "\n".join(line[cut:] for line in lines) + "\n"
