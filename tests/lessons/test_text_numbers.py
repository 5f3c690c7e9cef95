"""The numbers the text gives are the code's and the pages' own: how many lookups a filter
makes is the shader's constant, and every formula a text cites by number is on the page
it sends the reader to, numbered as cited. The lecture numbers its formulas (1) and (2);
the lesson's own carry an L, (L1), so that neither is taken for the other."""

from __future__ import annotations

import html
import re

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.exercises.exercise import load_exercises
from server.lessons.catalog import DEMOS
from server.lessons.listings import shader_constant
from server.quizzes.quiz import load_quizzes
from server.site.i18n import LANGUAGES
from server.site.paths import WEB_DIR

# Every page with a lesson's text, and its lesson: the lesson's page and its page beyond the lecture.
TEXT_PAGES = {page: demo.slug for demo in DEMOS if demo.built for page in demo.pages}
PCSS_PAGE = "/demos/shadow-mapping/beyond"
# «N lookups» and its kin, as the lesson pages write them.
COUNTED = re.compile(r"(\d+) (consultas|lookups|profundidades del mapa|depths of the map|taps)\b")
CITED = re.compile(r"\b(?:fórmula|formula) \(([A-Z]?\d+)\)", re.IGNORECASE)
TAG = re.compile(r"\\tag\{([^}]*)\}")
LECTURE_FORMULAS = {"1": "transparency", "2": "projective-shadows"}  # where each of the lecture's formulas is shown


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app())


def page_text(client: TestClient, path: str, lang: str) -> str:
    """A page's lesson text as a reader reads it (not its listings): tags gone, entities read."""
    page = client.get(f"{path}?lang={lang}")
    assert page.status_code == 200
    explanation = page.text.split('<div class="lesson-text">', 1)[1].split('<section class="listings">', 1)[0]
    return html.unescape(re.sub(r"<[^>]+>", "", explanation))


def tags(client: TestClient, path: str) -> set[str]:
    page = client.get(f"{path}?lang=es").text
    return {tag for tex in re.findall(r'data-tex="([^"]*)"', page) for tag in TAG.findall(html.unescape(tex))}


def lesson_tags(client: TestClient, slug: str) -> set[str]:
    """The numbers of the formulas a lesson shows, on its page or on its page beyond the lecture."""
    return {tag for path, lesson in TEXT_PAGES.items() if lesson == slug for tag in tags(client, path)}


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_pcss_lookups_the_text_counts_are_the_shaders(client, lang):
    """The blocker search reads BLOCKER_TAPS depths and the filter makes FILTER_TAPS
    lookups, divided by FILTER_TAPS: the text and the formula say the same numbers."""
    blocker, filter_ = (shader_constant("shadow-soft.glsl", name) for name in ("BLOCKER_TAPS", "FILTER_TAPS"))
    text = page_text(client, PCSS_PAGE, lang)
    pcss = text[text.index("PCSS (percentage-closer"):]
    pcss = pcss[:pcss.index("\n")]
    assert [int(number) for number, _ in COUNTED.findall(pcss)] == [blocker, filter_]
    page = client.get(f"{PCSS_PAGE}?lang={lang}").text
    assert f"\\frac{{1}}{{{filter_}}} \\sum_{{k}}" in html.unescape(page)


def test_the_lessons_module_sizes_its_discs_as_the_shader_does():
    """shadow-mapping.js makes the Poisson discs the shader's uniform arrays hold."""
    module = (WEB_DIR / "js" / "lessons" / "shadow-mapping.js").read_text(encoding="utf-8")
    for name in ("BLOCKER_TAPS", "FILTER_TAPS"):
        assert re.search(rf"\bconst {name} = (\d+);", module).group(1) == str(shader_constant("shadow-soft.glsl", name))


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("path", TEXT_PAGES)
def test_every_count_of_lookups_on_a_page_is_accounted_for(client, path, lang):
    """Besides PCSS's (beyond the lecture), the one count a page gives is PCF's example: N = 5,
    so 5² lookups and 5² + 1 levels. A new count in the text must be added here with its source."""
    text = page_text(client, path, lang)
    counts = [int(number) for number, _ in COUNTED.findall(text)]
    expected = {"/demos/shadow-mapping": [5 * 5],
                PCSS_PAGE: [shader_constant("shadow-soft.glsl", "BLOCKER_TAPS"),
                            shader_constant("shadow-soft.glsl", "FILTER_TAPS")]}.get(path, [])
    assert counts == expected
    if path == "/demos/shadow-mapping":
        assert re.search(r"5, (la media de|the mean of) 25 (consultas|lookups) .{0,40}26 (valores|values)", text)


def citations() -> list[tuple[str, str, str]]:
    """(where, the lesson it sends the reader to, the number): lesson pages (and beyond the
    lecture), quizzes, exercises (their statements and starters)."""
    found = []
    with TestClient(create_app()) as client:
        for path, slug in TEXT_PAGES.items():
            for lang in LANGUAGES:
                found += [(f"{path}?lang={lang}", slug, number) for number in CITED.findall(page_text(client, path, lang))]
    for quiz in load_quizzes().values():
        for item in quiz.items:
            texts = [item.question, item.explanation or {}, item.model_answer or {},
                     *(option.text for option in item.options)]
            found += [(f"quiz {quiz.lesson}: {item.id}", quiz.lesson, number)
                      for text in texts for value in text.values() for number in CITED.findall(value)]
    for exercise in load_exercises().values():
        found += [(f"exercise {exercise.id}", exercise.lesson, number)
                  for value in (*exercise.statement.values(), exercise.starter_source())
                  for number in CITED.findall(value)]
    return found


def test_every_formula_cited_by_number_is_on_the_page_it_belongs_to(client):
    cited = citations()
    assert {number for _, _, number in cited} >= {"1", "2", "L1"}  # the check reads the texts that cite
    for where, slug, number in cited:
        shown_on = LECTURE_FORMULAS.get(number, slug)
        assert number in lesson_tags(client, shown_on), f"{where} cites formula ({number}), which lesson {shown_on} does not number"


def test_the_lectures_numbers_and_the_lessons_cannot_be_confused(client):
    """Only the lecture's formulas carry a bare number, each on its own lesson's page; the
    lesson's carry L and a number, once each across the site."""
    numbered = {path: tags(client, path) for path in TEXT_PAGES}
    for path, numbers in numbered.items():
        for number in numbers:
            lecture_page = f"/demos/{LECTURE_FORMULAS[number]}" if number in LECTURE_FORMULAS else None
            assert lecture_page == path or re.fullmatch(r"L\d+", number), (path, number)
    own = [number for numbers in numbered.values() for number in numbers if number.startswith("L")]
    assert len(own) == len(set(own))
    assert set(LECTURE_FORMULAS) <= {number for numbers in numbered.values() for number in numbers}
