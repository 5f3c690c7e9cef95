"""Accessibility: axe-core over every page at two widths, nothing wider than a phone, the
exercise editor's 80 columns, labels, the canvas's text alternative, the keyboard.

axe-core comes from npm (package.json) and is evaluated from disk, so nothing is
fetched and the site never serves it (a script tag it added would be inline, which
the site's Content-Security-Policy refuses).
"""

from __future__ import annotations

from html.parser import HTMLParser

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.exercises.exercise import load_exercises
from server.lessons.catalog import DEMOS
from server.quizzes.quiz import load_quizzes
from server.site.i18n import translate
from server.site.paths import NODE_MODULES
from tests.browser_page import IGNORED_CONSOLE

AXE_SOURCE = (NODE_MODULES / "axe-core" / "axe.min.js").read_text()
BLOCKING = ("serious", "critical")
LESSONS = [demo.slug for demo in DEMOS if demo.built]
EXERCISES = list(load_exercises())
NOT_FOUND = "/demos/no-such-lesson"
# Every page of the site, as it loads (no small canvas: axe must see the real page).
PAGES = [
    "/", "/?lang=en", *[f"{page}{lang}" for demo in DEMOS if demo.built for page in demo.pages for lang in ("", "?lang=en")],
    "/demos/transparency?oit=depth-peeling",  # with the note that points to the page beyond the lecture
    "/exercises/", *[f"/exercises/{exercise}" for exercise in EXERCISES], NOT_FOUND,
    "/quizzes/", *[f"/quizzes/{slug}{lang}" for slug in load_quizzes() for lang in ("", "?lang=en")],
    *[f"/demos/{demo.slug}" for demo in DEMOS if not demo.built],
]
VIEWPORTS = {"1280x720": (1280, 720), "390x844": (390, 844)}
PHONE_WIDTH = 390

# A page is complete with its lesson's first frame (window.demo.ready), an exercise's editor
# and the fonts. A function, not an expression: Playwright would eval that at every poll,
# which the Content-Security-Policy refuses.
STARTED = """() => (!document.getElementById("demo-canvas") || (window.demo !== undefined && window.demo.ready !== null))
    && (!document.getElementById("exercise-editor") || document.querySelector("#exercise-editor .cm-content") !== null)"""
COMPLETE = "async () => { await window.demo?.ready; await document.fonts.ready; return true; }"


def axe_violations(page) -> list[dict]:
    page.evaluate(AXE_SOURCE)
    return page.evaluate(
        """() => axe.run(document, { resultTypes: ["violations"] }).then((results) =>
            results.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help,
                                             nodes: v.nodes.map((node) => node.target.join(" ")) })))"""
    )


def assert_no_blocking(violations: list[dict]) -> None:
    blocking = [v for v in violations if v["impact"] in BLOCKING]
    assert not blocking, "\n".join(f"{v['impact']} {v['id']}: {v['help']} at {v['nodes'][:5]}" for v in blocking)


class ViewportPage:
    """One page of a browser context of its own at one viewport size, loaded anew for each
    path; the errors it logged since the last load are kept."""

    def __init__(self, browser, base_url: str, size: tuple[int, int]):
        width, height = size
        self.context = browser.new_context(viewport={"width": width, "height": height}, device_scale_factor=1,
                                           locale="es-ES")
        self.page = self.context.new_page()
        self.base_url = base_url
        self.problems: list[str] = []
        self.page.on("console", lambda message: message.type == "error" and not any(
            text in message.text for text in IGNORED_CONSOLE) and self.problems.append(message.text))
        self.page.on("pageerror", lambda error: self.problems.append(f"page error: {error}"))

    def load(self, path: str) -> None:
        self.problems.clear()
        response = self.page.goto(self.base_url + path)
        self.page.wait_for_function(STARTED, timeout=30_000)
        self.page.evaluate(COMPLETE)
        if response.status == 404:  # the page itself is the 404: Chromium logs its status, nothing else may
            self.problems = [problem for problem in self.problems if "status of 404" not in problem]


@pytest.fixture(scope="module")
def viewport_pages(browser, server_url):
    pages = {name: ViewportPage(browser, server_url, size) for name, size in VIEWPORTS.items()}
    yield pages
    for page in pages.values():
        page.context.close()


@pytest.mark.parametrize("viewport", VIEWPORTS)
@pytest.mark.parametrize("path", PAGES)
def test_every_page_passes_axe_and_fits_a_phone(viewport_pages, viewport, path):
    """At 390 px nothing is wider than the window: a wide listing or formula scrolls in its own
    box (which the keyboard reaches: axe's scrollable-region-focusable)."""
    site = viewport_pages[viewport]
    site.load(path)
    assert_no_blocking(axe_violations(site.page))
    if VIEWPORTS[viewport][0] == PHONE_WIDTH:
        widths = site.page.evaluate(
            "() => [document.documentElement.scrollWidth, document.documentElement.clientWidth]")
        assert widths == [PHONE_WIDTH, PHONE_WIDTH], f"{path} is {widths[0]} px wide in a {widths[1]} px window"
    assert site.problems == []


@pytest.mark.parametrize("exercise", EXERCISES)
def test_the_exercise_editor_shows_80_columns_beside_the_canvas(viewport_pages, exercise):
    """At 1280×720, 80 columns of the editor's own monospace text fit in what its box shows
    beside the gutters (measured on a line of the starter), and the canvas stands beside it."""
    site = viewport_pages["1280x720"]
    site.load(f"/exercises/{exercise}")
    measured = site.page.evaluate(
        """() => {
            const box = document.getElementById("exercise-editor");
            const line = [...box.querySelectorAll(".cm-line")]
                .reduce((longest, next) => (next.textContent.length > longest.textContent.length ? next : longest));
            const text = document.createRange();
            text.selectNodeContents(line);
            const style = getComputedStyle(line);
            const boxRect = box.getBoundingClientRect();
            const visibleRight = boxRect.left + box.clientLeft + box.clientWidth - parseFloat(style.paddingRight);
            const textLeft = line.getBoundingClientRect().left + parseFloat(style.paddingLeft);
            return {
                column: text.getBoundingClientRect().width / line.textContent.length,
                visible: visibleRight - textLeft,
                scrolled: box.scrollLeft,
                editorRight: boxRect.right,
                canvasLeft: document.getElementById("demo-canvas").getBoundingClientRect().left,
            };
        }"""
    )
    assert measured["scrolled"] == 0
    assert 80 * measured["column"] <= measured["visible"], measured
    assert measured["canvasLeft"] >= measured["editorRight"], measured
    assert site.problems == []


class _ListingParser(HTMLParser):
    """Each <pre> of a page, its attributes and the text of the <summary> before it (in a
    listing's <details>, its title)."""

    def __init__(self):
        super().__init__()
        self.listings: list[tuple[dict[str, str | None], str]] = []
        self._summary: str | None = None
        self._last_summary = ""

    def handle_starttag(self, tag, attrs):
        if tag == "summary":
            self._summary = ""
        elif tag == "pre":
            self.listings.append((dict(attrs), self._last_summary))

    def handle_endtag(self, tag):
        if tag == "summary":
            self._last_summary, self._summary = self._summary or "", None

    def handle_data(self, data):
        if self._summary is not None:
            self._summary += data


@pytest.mark.parametrize("lang", ["es", "en"])
def test_every_listing_is_focusable_and_named_after_its_file(lang):
    """A listing wider than its column scrolls: the keyboard reaches it and it says which
    file it shows (server/templates/demo.html). A lesson page has no other <pre>."""
    client = TestClient(create_app())
    for slug in LESSONS:
        html = client.get(f"/demos/{slug}?lang={lang}").text
        parser = _ListingParser()
        parser.feed(html)
        assert len(parser.listings) == html.count('<code class="listing '), slug
        for pre, title in parser.listings:
            assert pre["tabindex"] == "0" and pre["role"] == "region", slug
            assert pre["aria-label"] == translate("code.listing", lang).format(file=title), slug


@pytest.mark.parametrize("slug", LESSONS)
def test_each_lesson_passes_axe_labels_its_controls_and_describes_its_canvas(demo_page, slug):
    """At its defaults (in Spanish; one lesson in English below), then with a mistake on."""
    demo_page.open(slug, fresh=True)
    page = demo_page.page
    assert_no_blocking(axe_violations(page))
    unlabelled = page.evaluate(
        """() => [...document.querySelectorAll("#demo-panel input, #demo-panel select, #demo-panel button")]
            .filter((control) => !(control.labels?.length && control.labels[0].textContent.trim())
                                 && !control.textContent.trim() && !control.getAttribute("aria-label"))
            .map((control) => control.name || control.outerHTML)"""
    )
    assert unlabelled == []
    canvas = page.locator("#demo-canvas")
    assert canvas.get_attribute("role") == "img" and canvas.get_attribute("aria-label")
    description = page.locator("#" + canvas.get_attribute("aria-describedby")).inner_text()
    assert len(description) > 60 and "correcto" in description
    mistake = next(p for p in page.evaluate("() => JSON.parse(document.getElementById('page-data').textContent)")
                   ["demo"]["params"] if p["group"] == "mistakes" and p["type"] == "choice")
    wrong = next(choice for choice in mistake["choices"] if choice["value"] != mistake["default"])
    demo_page.set(**{mistake["name"]: wrong["value"]})
    description = page.locator("#demo-description").inner_text()
    assert mistake["label"]["es"] in description and wrong["label"]["es"] in description


def test_a_lesson_in_english_with_warnings_and_the_stencil_legend_passes_axe(demo_page):
    demo_page.open("projective-shadows", {"lang": "en", "buffer": "stencil", "shadowAlpha": "abc"}, fresh=True)
    assert demo_page.warnings() and demo_page.page.locator("#demo-legend").is_visible()
    assert demo_page.page.locator("html").get_attribute("lang") == "en"
    assert_no_blocking(axe_violations(demo_page.page))


def test_the_panel_works_from_the_keyboard(demo_page):
    """Tab reaches the controls; arrows change a list, a slider and the camera; Space a checkbox."""
    demo_page.open("transparency", fresh=True)
    page = demo_page.page
    page.locator("#demo-canvas").focus()
    page.keyboard.press("Tab")
    first = page.evaluate("() => document.activeElement.name")
    assert first == "selected", "Tab from the canvas goes to the panel's first control"
    page.locator("select[name=faces]").focus()
    page.keyboard.press("ArrowUp")
    page.wait_for_function("() => window.demo.params.faces === 'cull-back'")
    page.locator("input[name=alpha]").focus()
    page.keyboard.press("ArrowRight")
    page.wait_for_function("() => window.demo.params.alpha === 0.51")
    page.locator("input[name=animate]").focus()
    page.keyboard.press("Space")
    page.wait_for_function("() => window.demo.params.animate === true")
    page.keyboard.press("Space")
    page.locator("button[name=reset]").focus()
    page.keyboard.press("Enter")
    page.wait_for_function("() => window.demo.params.faces === 'two-pass' && window.demo.params.alpha === 0.5")
