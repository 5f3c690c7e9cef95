"""An open exercise's answer is nowhere on the site: what the start-up checks.

An exercise of `kind = "open"` asks for something the lesson does not show. Its answer is
what its solution adds to its starter: every line of the solution that the starter does
not have (a line with a letter or a digit in it: a lone brace gives nothing away). None of
those may appear, whitespace aside, in anything the site serves: the files under web/
(the lessons' modules, shaders, scenes, pages' scripts, styles) but the exercises' own
folders, the page templates, the message catalog, and the other exercises' starters and
statements, which their pages carry. The libraries under /vendor/ are npm's, not ours.

tests/exercises/test_secrecy.py checks the same thing on the served responses themselves, by
crawling every page, listing, static file and API answer in both languages.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from server.site.paths import ROOT, SERVER_DIR, WEB_DIR

TEXT_SUFFIXES = {".js", ".mjs", ".html", ".css", ".frag", ".vert", ".glsl", ".json", ".toml", ".svg", ".txt", ".md"}
WHITESPACE = re.compile(r"\s+")
SAYS_SOMETHING = re.compile(r"[A-Za-z0-9]")


@dataclass(frozen=True)
class Leak:
    line: str  # the solution's line, as written
    where: str  # the served file (or exercise page) that holds it


def normalized(text: str) -> str:
    return WHITESPACE.sub(" ", text).strip()


def answer_lines(solution: str, starter: str) -> list[str]:
    """The solution's lines that the starter does not have, each once, in order."""
    given = {normalized(line) for line in starter.splitlines()}
    lines: list[str] = []
    for line in solution.splitlines():
        shown = normalized(line)
        if shown and SAYS_SOMETHING.search(shown) and shown not in given and shown not in lines:
            lines.append(shown)
    return lines


def served_files(exercises_dir: Path) -> Iterator[Path]:
    """Our own files that the site serves, or that its pages are made of."""
    for path in sorted(WEB_DIR.rglob("*")):
        if path.is_file() and path.suffix in TEXT_SUFFIXES and not path.is_relative_to(exercises_dir):
            yield path
    yield from sorted((SERVER_DIR / "templates").rglob("*.html"))
    yield SERVER_DIR / "messages.toml"


def served_texts(exercises_dir: Path, pages: Iterable[tuple[str, str]] = ()) -> dict[str, str]:
    """Where → its text with whitespace runs as one space; `pages` adds what the exercise pages carry."""
    texts = {str(path.relative_to(ROOT)): normalized(path.read_text(encoding="utf-8", errors="replace"))
             for path in served_files(exercises_dir)}
    texts.update((where, normalized(text)) for where, text in pages)
    return texts


def leaks(solution: str, starter: str, texts: dict[str, str]) -> list[Leak]:
    return [Leak(line, where) for line in answer_lines(solution, starter)
            for where, text in texts.items() if line in text]
