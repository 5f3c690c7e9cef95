"""Every text the site shows is in both languages, and the two say the same thing where
a translation must not change a character: the code (`<code>`), the subscripts and
superscripts of formulas written in HTML, and the TeX of each lesson's formulas, whose
only words come from the catalog's `tex.*` messages."""

from __future__ import annotations

import re
import tomllib
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.lessons.catalog import DEMOS
from server.site.i18n import CATALOG_PATH, LANGUAGES
from server.site.paths import ROOT, WEB_DIR

CATALOG = CATALOG_PATH
TEXT_FILES = [CATALOG, *sorted((WEB_DIR / "quizzes").glob("*.toml")), *sorted((WEB_DIR / "exercises").glob("*/exercise.toml"))]
# What a translation keeps as it is: code, and the sub- and superscripts of a formula.
VERBATIM = re.compile(r"<(code|sub|sup)>(.*?)</\1>", re.S)
TEX = re.compile(r'data-tex="([^"]*)"')
# Every page with a lesson's formulas: the lesson's, and its page beyond the lecture.
FORMULA_PAGES = [page for demo in DEMOS if demo.built for page in demo.pages]


def texts(node: object, path: str = "") -> Iterator[tuple[str, dict]]:
    """Every table with a text in some language, wherever it is in the file."""
    if isinstance(node, dict):
        if set(node) & set(LANGUAGES):
            yield path, node
            return
        for key, value in node.items():
            yield from texts(value, f"{path}.{key}" if path else key)
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from texts(value, f"{path}[{index}]")


def all_texts() -> list[tuple[str, dict]]:
    return [(f"{file.relative_to(ROOT)}: {key}", node) for file in TEXT_FILES
            for key, node in texts(tomllib.loads(file.read_text(encoding="utf-8")))]


TEXTS = all_texts()


def test_the_files_hold_texts():
    assert len(TEXTS) > 500 and any("quizzes" in where for where, _ in TEXTS)
    assert any("exercises" in where for where, _ in TEXTS)


def test_every_text_is_in_both_languages():
    missing = [where for where, node in TEXTS
               if set(node) != set(LANGUAGES) or not all(isinstance(node[lang], str) and node[lang].strip()
                                                        for lang in LANGUAGES)]
    assert not missing, f"not in exactly {LANGUAGES}, or empty: {missing}"


def test_both_languages_have_the_same_code_and_formula_markup():
    differing = []
    for where, node in TEXTS:
        spans = {lang: sorted(VERBATIM.findall(node[lang])) for lang in LANGUAGES}
        if len({tuple(found) for found in spans.values()}) > 1:
            differing.append(f"{where}: {spans}")
    assert not differing, "\n".join(differing)


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app())


def words_of_formulas() -> dict[str, list[str]]:
    catalog = tomllib.loads(CATALOG.read_text(encoding="utf-8"))
    return {lang: [word[lang] for word in catalog["tex"].values()] for lang in LANGUAGES}


@pytest.mark.parametrize("path", FORMULA_PAGES)
def test_a_lessons_formulas_are_the_same_tex_in_both_languages(client, path):
    words = words_of_formulas()
    formulas = {}
    for lang in LANGUAGES:
        page = client.get(f"{path}?lang={lang}")
        assert page.status_code == 200
        found = TEX.findall(page.text)
        assert found, f"{path} shows no formula"
        # The catalog's words for formulas, and only those, may differ between languages.
        for index, word in enumerate(words[lang]):
            found = [re.sub(rf"\\text{{(\s*){re.escape(word)}(\s*)}}", rf"\\text{{\1#{index}\2}}", tex) for tex in found]
        formulas[lang] = found
    first, *others = LANGUAGES
    for lang in others:
        assert formulas[lang] == formulas[first]
    english_tex = " ".join(TEX.findall(client.get(f"{path}?lang=en").text))
    spanish_only = [word for word in words["es"] if word not in words["en"]]
    assert not [word for word in spanish_only if re.search(rf"\\text{{\s*{re.escape(word)}\s*}}", english_tex)]
