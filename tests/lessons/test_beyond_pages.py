"""Each lesson's page beyond the lecture (server/lessons/routes.py, `/demos/<slug>/beyond`, declared by
its manifest's [beyond]): the same page and module as the lesson's, with the explanation the
lecture leaves out. The lesson page keeps the lecture's text and its quiz; the two pages link
to each other keeping the state, and the lesson page points to the other one when its state
uses what only the other explains. Its accessibility is tests/site/test_accessibility.py's."""

from __future__ import annotations

import dataclasses
import re
from urllib.parse import parse_qsl, urlsplit

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.lessons import routes as lesson_routes
from server.lessons.catalog import DEMOS_BY_SLUG
from server.site.i18n import LANGUAGES, translate

# What moved, by the message key of each paragraph, and the live formulas that moved with it.
MOVED = {
    "transparency": ["transparency.oit-intro", "transparency.peeling", "transparency.peeling-blend",
                     "transparency.weighted", "transparency.weighted-resolve", "transparency.weighted-extension",
                     "transparency.oit-error", "transparency.oit-legend", "transparency.oit-cost"],
    "shadow-mapping": ["shadowmap.soft-intro", "shadowmap.pcss", "shadowmap.pcss-depths", "shadowmap.vsm",
                       "shadowmap.bleeding", "shadowmap.ground-truth"],
}
MOVED_FORMULAS = {"transparency": ["formula-live-peels"], "shadow-mapping": ["formula-live-pcss", "formula-live-vsm"]}
# What stays, among what used to stand beside the moved paragraphs.
KEPT = {"transparency": ["transparency.limit"], "shadow-mapping": ["shadowmap.filter", "shadowmap.include"]}


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app(), raise_server_exceptions=False)


def shown(key: str, lang: str) -> str:
    """A message as its page holds it, up to its first placeholder (the PCSS paragraph has some)."""
    return translate(key, lang).split("{")[0]


def explanation(html: str) -> str:
    return html.split('<div class="lesson-text">', 1)[1].split('<section class="listings">', 1)[0]


def page_data(html: str) -> str:
    return re.search(r'<script type="application/json" id="page-data">(.*?)</script>', html, re.S).group(1)


def test_only_the_lessons_whose_manifest_has_a_beyond_have_the_page():
    assert [slug for slug, demo in DEMOS_BY_SLUG.items() if demo.beyond] == list(MOVED)


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("slug", MOVED)
def test_the_beyond_page_holds_what_moved_and_the_lesson_page_no_longer_does(client, slug, lang):
    demo = DEMOS_BY_SLUG[slug]
    lesson = client.get(f"/demos/{slug}?lang={lang}")
    beyond = client.get(f"/demos/{slug}/beyond?lang={lang}")
    assert lesson.status_code == beyond.status_code == 200
    assert f'<html lang="{lang}">' in beyond.text
    title = translate(demo.beyond_title_key, lang)
    assert f"<title>{title} · " in beyond.text and f"<h1>{title}</h1>" in beyond.text
    for key in MOVED[slug]:
        assert shown(key, lang) in explanation(beyond.text), key
        assert shown(key, lang) not in lesson.text, key
    for key in KEPT[slug]:
        assert shown(key, lang) in explanation(lesson.text), key
        assert shown(key, lang) not in beyond.text, key
    for formula in MOVED_FORMULAS[slug]:
        assert f'id="{formula}"' in beyond.text and f'id="{formula}"' not in lesson.text


@pytest.mark.parametrize("slug", MOVED)
def test_the_beyond_page_is_the_lesson_page_with_its_own_explanation_and_no_quiz(client, slug):
    """The same page data (module, schema, messages), listings and pipeline diagram; the quiz,
    whose answers are kept per lesson, only on the lesson's page."""
    lesson, beyond = client.get(f"/demos/{slug}").text, client.get(f"/demos/{slug}/beyond").text
    assert page_data(beyond) == page_data(lesson)
    listings_and_diagram = [html.split('<section class="listings">', 1)[1] for html in (beyond, lesson)]
    assert listings_and_diagram[0] == listings_and_diagram[1]
    assert 'class="questions quiz"' in lesson and 'class="questions quiz"' not in beyond


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("slug", MOVED)
def test_the_two_pages_and_the_index_link_to_each_other(client, slug, lang):
    demo = DEMOS_BY_SLUG[slug]
    to_beyond, to_lesson = f'href="/demos/{slug}/beyond?lang={lang}"', f'href="/demos/{slug}?lang={lang}"'
    lesson, beyond = client.get(f"/demos/{slug}?lang={lang}").text, client.get(f"/demos/{slug}/beyond?lang={lang}").text
    assert to_beyond in explanation(lesson), "the short paragraph where the beyond part was"
    note = re.search(r'<p id="beyond-note"[^>]*>(.*?)</p>', lesson).group(0)
    assert " hidden>" in note and to_beyond in note, "the note, hidden until the state needs it"
    assert to_lesson in beyond and 'id="beyond-note"' not in beyond
    index = client.get(f"/?lang={lang}").text
    card = re.search(rf'<li class="lesson built" data-slug="{slug}">(.*?)</li>', index, re.S).group(1)
    assert to_beyond in card and translate(demo.beyond_title_key, lang) in card


def test_the_beyond_page_keeps_the_query_as_the_lesson_page_does(client):
    html = client.get("/demos/shadow-mapping/beyond?softness=pcss&lightSize=1").text
    link = re.search(r'class="lang-switch" href="([^"]+)"', html).group(1).replace("&amp;", "&")
    assert link == "?softness=pcss&lightSize=1&lang=en"


@pytest.mark.parametrize("lang", LANGUAGES)
def test_a_lesson_without_a_beyond_page_answers_the_sites_404(client, lang):
    response = client.get(f"/demos/ssao/beyond?lang={lang}")
    assert response.status_code == 404
    assert translate("notfound.title", lang) in response.text
    ssao = translate("demo.ssao.title", lang)
    assert translate("notfound.beyond", lang).format(title=ssao) in response.text
    unknown = client.get(f"/demos/teapot/beyond?lang={lang}")
    assert unknown.status_code == 404 and translate("notfound.demo", lang).format(slug="teapot") in unknown.text


def test_a_lesson_not_built_yet_has_no_beyond_page_either(client, monkeypatch):
    demo = DEMOS_BY_SLUG["transparency"]
    monkeypatch.setitem(lesson_routes.DEMOS_BY_SLUG, "transparency", dataclasses.replace(demo, built=False))
    response = client.get("/demos/transparency/beyond")
    assert response.status_code == 404 and "todavía no está disponible" in response.text


# In the browser: the note, the links' query and the live formulas follow the state.

def note_link(page) -> str | None:
    """The href of the lesson page's note, or None while it is hidden."""
    note = page.locator("#beyond-note")
    return note.locator("a").get_attribute("href") if note.is_visible() else None


def query_of(url: str) -> dict[str, str]:
    return dict(parse_qsl(urlsplit(url).query))


@pytest.mark.parametrize("slug, beyond", [
    ("transparency", {"oit": "depth-peeling"}), ("transparency", {"oit": "weighted-blended"}),
    ("transparency", {"peels": "3"}), ("transparency", {"view": "compare-oit"}),
    ("shadow-mapping", {"softness": "pcss"}), ("shadow-mapping", {"softness": "vsm"}),
    ("shadow-mapping", {"bleedReduction": "0"}), ("shadow-mapping", {"view": "ground-truth"}),
])
def test_a_beyond_parameter_shows_the_note_linking_to_the_same_state(demo_page, slug, beyond):
    page = demo_page.open(slug).page
    assert note_link(page) is None, "at the lecture's values, no note"
    demo_page.open(slug, {"alpha": "0.3"} if slug == "transparency" else {"bias": "0.01"})
    assert note_link(page) is None, "a lecture's parameter is the lesson page's to explain"
    demo_page.open(slug, beyond)
    link = note_link(page)
    assert link is not None and urlsplit(link).path == f"/demos/{slug}/beyond"
    assert query_of(link) == {**query_of(page.url), "lang": "es"}
    assert beyond.items() <= query_of(link).items()
    demo_page.assert_clean()


def test_the_note_follows_the_panel_and_the_beyond_page_links_back_with_its_state(demo_page):
    page = demo_page.open("transparency", fresh=True).page
    page.locator("select[name=oit]").select_option("weighted-blended")
    page.wait_for_function("() => !document.getElementById('beyond-note').hidden")
    page.locator("#beyond-note a").click()
    page.wait_for_url("**/demos/transparency/beyond?**")
    page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
    page.evaluate("window.demo.ready.then(() => true)")
    assert page.evaluate("() => window.demo.info().oit.mode") == "weighted-blended"
    back = page.locator(".beyond-link a").get_attribute("href")
    assert urlsplit(back).path == "/demos/transparency" and query_of(back)["oit"] == "weighted-blended"
    demo_page.assert_clean()


@pytest.mark.parametrize("slug, params, mode", [
    ("transparency", {"oit": "weighted-blended"}, ("oit", "weighted-blended")),
    ("shadow-mapping", {"softness": "vsm"}, ("softness", "vsm")),
])
def test_both_pages_draw_what_the_url_asks(demo_page, slug, params, mode):
    """Every URL of the lesson page works on both: the same module reads the same parameters."""
    for page in (slug, f"{slug}/beyond"):
        demo_page.open(page, params, fresh=True)
        assert demo_page.info()[mode[0]]["mode"] == mode[1], page
    demo_page.assert_clean()


def live_formula(demo_page, formula: str) -> str:
    return demo_page.page.locator(f"#{formula}").get_attribute("data-shown")


def test_the_beyond_pages_live_formulas_follow_the_parameters(demo_page):
    demo_page.open("shadow-mapping/beyond", {"softness": "pcss"})
    assert "l = 0.50" in live_formula(demo_page, "formula-live-pcss")
    demo_page.set(lightSize=1.25, bleedReduction=0.6)
    assert "l = 1.25" in live_formula(demo_page, "formula-live-pcss")
    assert "= 0.60" in live_formula(demo_page, "formula-live-vsm")
    assert demo_page.page.locator("#formula-live-pcss .katex").count() == 1
    demo_page.open("transparency/beyond", {"oit": "depth-peeling"})
    assert live_formula(demo_page, "formula-live-peels").endswith("= 4")
    demo_page.set(peels=6)
    assert live_formula(demo_page, "formula-live-peels").endswith("= 6")
    demo_page.assert_clean()
