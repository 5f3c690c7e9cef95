"""Accessibility: axe-core over every page, labels, the canvas's text alternative, the keyboard.

axe-core comes from npm (package.json) and is injected from disk, so nothing is
fetched and the site never serves it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from server.catalog import DEMOS

AXE = Path(__file__).resolve().parent.parent / "node_modules" / "axe-core" / "axe.min.js"
BLOCKING = ("serious", "critical")
LESSONS = [demo.slug for demo in DEMOS if demo.built]
PAGES = ["/", "/?lang=en", "/demos/no-such-lesson", *[f"/demos/{demo.slug}" for demo in DEMOS if not demo.built]]


def axe_violations(page) -> list[dict]:
    page.add_script_tag(path=str(AXE))
    return page.evaluate(
        """() => axe.run(document, { resultTypes: ["violations"] }).then((results) =>
            results.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help,
                                             nodes: v.nodes.map((node) => node.target.join(" ")) })))"""
    )


def assert_no_blocking(violations: list[dict]) -> None:
    blocking = [v for v in violations if v["impact"] in BLOCKING]
    assert not blocking, "\n".join(f"{v['impact']} {v['id']}: {v['help']} at {v['nodes'][:5]}" for v in blocking)


@pytest.mark.parametrize("path", PAGES)
def test_static_pages_pass_axe(demo_page, path):
    response = demo_page.page.goto(demo_page.base_url + path)
    if response.status == 404:  # the page itself is the 404: Chromium logs its status, nothing else may
        demo_page.problems = [problem for problem in demo_page.problems if "status of 404" not in problem]
    assert_no_blocking(axe_violations(demo_page.page))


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
