"""The messages a page's scripts ask for, and only those, go into its page data.

A lesson's page and an exercise's page carry the messages their JavaScript translates
(`t("key")`, or a family of keys such as `panel.${group}` in a template literal), found in the scripts
themselves: the shared ones (web/js/*.js, web/js/core/) and the lesson's own modules
(web/js/lessons/<module>*.js). Whatever else the catalog holds (the explanations the
server renders, another lesson's texts, the questions) stays out of the page.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

from server.site.i18n import load_catalog, translate
from server.site.paths import WEB_DIR

# "a.b.c" or 'a.b' (a whole key), or `a.b.${ (every key under a.b.)
KEY = re.compile(r"""["'`]([a-z][\w-]*(?:\.[\w-]+)*)(["'`]|\.\$\{)""")


def _scripts(module: str) -> list[Path]:
    js = WEB_DIR / "js"
    lesson = Path(module)
    return [*sorted(js.glob("*.js")), *sorted((js / "core").rglob("*.js")),
            *sorted((WEB_DIR / lesson.parent).glob(f"{lesson.stem}*.js"))]


@cache
def script_keys(module: str) -> frozenset[str]:
    """The catalog's keys that the scripts of the page of `module` (a lesson's, relative to web/) name."""
    catalog = load_catalog()
    whole, families = set(), set()
    for path in _scripts(module):
        for key, end in KEY.findall(path.read_text(encoding="utf-8")):
            (families if end == ".${" else whole).add(key if end != ".${" else f"{key}.")
    return frozenset(key for key in catalog if key in whole or key.startswith(tuple(families)))


def script_messages(module: str, lang: str, families: tuple[str, ...] = ()) -> dict[str, str]:
    """The scripts' messages, and every message under `families` (prefixes such as "grading.")."""
    keys = script_keys(module) | {key for key in load_catalog() if families and key.startswith(families)}
    return {key: translate(key, lang) for key in sorted(keys)}
