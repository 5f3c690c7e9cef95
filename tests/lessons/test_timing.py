"""timing=on: each pass of a lesson's listing in one timer query (web/js/core/timing.js),
shown beside the pipeline diagram and in info().timing; timing=off costs nothing.

The page is instrumented by an init script that wraps WebGL's query calls, so the
tests see every query the page makes; it can also hide the extension or make the GPU
report disjoint results. No assertion is on how long anything takes: only on whether a
time is there, finite, and said to be what it is.
"""

from __future__ import annotations

import json
import math
import re

import pytest

from server.lessons.catalog import DEMOS
from tests.site.test_accessibility import PHONE_WIDTH, VIEWPORTS, assert_no_blocking, axe_violations, viewport_pages  # noqa: F401 (a fixture)

TIME_ELAPSED_EXT = 0x88BF
GPU_DISJOINT_EXT = 0x8FBB
SIZE = {"width": 96, "height": 64}

# Every timer query the page begins, whether one begins inside another, and two switches the
# tests flip: the extension hidden, the GPU's clock disturbed.
INSTRUMENT = """(() => {
  const proto = WebGL2RenderingContext.prototype;
  const { beginQuery, endQuery, getParameter, getExtension } = proto;
  const log = (window.__timing = { begun: [], nested: 0, active: false, disjoint: %(disjoint)s, hidden: %(hidden)s });
  proto.beginQuery = function (target, query) {
    // Only the timer's queries: a lesson's own (depth peeling's ANY_SAMPLES_PASSED) are not timing.
    if (target !== %(timeElapsed)d) return beginQuery.call(this, target, query);
    if (log.active) log.nested++;
    log.active = true;
    log.begun.push(target);
    return beginQuery.call(this, target, query);
  };
  proto.endQuery = function (target) {
    if (target === %(timeElapsed)d) log.active = false;
    return endQuery.call(this, target);
  };
  proto.getParameter = function (name) {
    return name === %(disjointName)d && log.disjoint ? true : getParameter.call(this, name);
  };
  proto.getExtension = function (name) {
    return name === "EXT_disjoint_timer_query_webgl2" && log.hidden ? null : getExtension.call(this, name);
  };
})();"""

# One synchronous frame, and what it did: the queries begun, and the passes the timer saw.
ONE_FRAME = """() => {
  window.__timing.begun = [];
  window.demo.snapshot();
  const timing = window.demo.info().timing;
  return { begun: window.__timing.begun, nested: window.__timing.nested, passes: timing ? timing.passes.map((pass) => pass.id) : null };
}"""

# The page's next frames have been drawn (a promise that a few animation frames resolve).
FRAMES = """(count) => new Promise((resolve) => {
  const next = (left) => (left ? requestAnimationFrame(() => next(left - 1)) : resolve(true));
  next(count);
})"""

# What the page shows beside the diagram.
SHOWN = """() => {
  const box = document.getElementById("timing");
  const table = document.getElementById("timing-passes");
  return {
    hidden: box.hidden,
    tableHidden: table.hidden,
    source: document.getElementById("timing-source").textContent,
    frame: document.getElementById("timing-frame").textContent,
    rows: [...table.tBodies[0].rows].map((row) => ({
      id: row.dataset.pass, name: row.cells[0].textContent, ms: row.cells[1].dataset.ms ?? null, text: row.cells[1].textContent,
    })),
  };
}"""

ALL_MEASURED = """() => {
  const timing = window.demo.info().timing;
  return Boolean(timing && timing.passes.length && timing.passes.every((pass) => pass.ms !== null));
}"""


def instrument(demo_page, *, disjoint: bool = False, hidden: bool = False) -> None:
    script = INSTRUMENT % {
        "disjoint": json.dumps(disjoint), "hidden": json.dumps(hidden), "disjointName": GPU_DISJOINT_EXT, "timeElapsed": TIME_ELAPSED_EXT,
    }
    demo_page.page.add_init_script(script)


def messages(demo_page) -> dict[str, str]:
    return demo_page.page.evaluate("() => JSON.parse(document.getElementById('page-data').textContent).messages")


def label(catalog: dict[str, str], pass_id: str) -> str:
    """timing.pass.<id>, or timing.pass.<base> with {n} for an id ending in -<n>."""
    numbered = re.fullmatch(r"(.+)-(\d+)", pass_id)
    if numbered:
        return catalog[f"timing.pass.{numbered[1]}"].replace("{n}", numbered[2])
    return catalog[f"timing.pass.{pass_id}"]


def listed_pass_patterns(demo_page) -> list[re.Pattern]:
    """The pass ids the listing on the page names: the strings frame.timer.begin() is
    called with, a template literal's ${…} as any number, and (for an id taken from a
    variable, as in a loop over passes) every other string literal of the listing."""
    code = demo_page.page.evaluate("() => [...document.querySelectorAll('code.listing')].map((c) => c.textContent).join('\\n')")
    if "frame.timer.begin(" not in code:
        return []
    templates = [text for call in re.findall(r"frame\.timer\.begin\((.*?)\);", code) for text in re.findall(r"`(.*?)`", call)]
    strings = [text for _, text in re.findall(r"([\"'])([a-z0-9-]+)\1", code)]
    return [re.compile(r"\d+".join(re.escape(piece) for piece in re.split(r"\$\{.*?\}", text))) for text in templates + strings]


def message_template(catalog: dict[str, str], key: str) -> re.Pattern:
    """A message with its {values} as anything."""
    return re.compile(".+".join(re.escape(piece) for piece in re.split(r"\{\w+\}", catalog[key])), re.S)


def schema_choices(slug: str, name: str) -> list[str]:
    demo = next(demo for demo in DEMOS if demo.slug == slug)
    return [choice for param in demo.params if param.name == name for choice in param.choices]


# The configurations whose passes differ: each lesson at its defaults, the other methods
# and views of D's lessons, and every choice of the techniques A and B add (read from
# the schema, so that a new choice is checked too).
CONFIGS = {
    "transparency": [{}, *({"oit": oit} for oit in schema_choices("transparency", "oit"))],
    "projective-shadows": [{}, {"stencil": "off"}],
    "shadow-mapping": [{}, *({"softness": softness} for softness in schema_choices("shadow-mapping", "softness"))],
    "mirrors": [{}, {"method": "texture"}, {"view": "mirror-texture"}],
    "ssao": [{}, {"blur": "off"}, {"view": "normals"}, {"view": "no-ao"}],
}


@pytest.mark.dirty_page
@pytest.mark.parametrize("slug", [demo.slug for demo in DEMOS if demo.built])
def test_one_query_per_pass_named_as_the_listing_names_it(demo_page, slug):
    instrument(demo_page)
    demo_page.open(slug, {"timing": "on"}, fresh=True, **SIZE)
    catalog = messages(demo_page)
    listed = listed_pass_patterns(demo_page)
    assert listed, f"the listing of {slug} times no pass"
    for config in CONFIGS.get(slug, [{}]):
        demo_page.page.evaluate("(values) => window.demo.load(values)", {**SIZE, "timing": "on", **config})
        frame = demo_page.page.evaluate(ONE_FRAME)
        passes = frame["passes"]
        assert passes, f"{slug} {config}: no pass timed"
        # One TIME_ELAPSED_EXT query per pass, one at a time.
        assert frame["begun"] == [TIME_ELAPSED_EXT] * len(passes), f"{slug} {config}: {frame['begun']} for {passes}"
        assert frame["nested"] == 0
        for pass_id in passes:
            assert any(pattern.fullmatch(pass_id) for pattern in listed), f"{slug}: «{pass_id}» is not in the listing"
        # The page shows the same passes, in drawing order, named by their messages, each measured.
        demo_page.page.wait_for_function(ALL_MEASURED, timeout=30_000)
        timing = demo_page.info()["timing"]
        assert timing["available"] is True and timing["source"] == "gpu"
        assert [entry["id"] for entry in timing["passes"]] == passes
        for entry in timing["passes"]:
            assert entry["label"] == label(catalog, entry["id"])
            assert math.isfinite(entry["ms"]) and entry["ms"] >= 0 and entry["frames"] >= 1
        shown = demo_page.page.evaluate(SHOWN)
        assert not shown["hidden"] and not shown["tableHidden"]
        assert [(row["id"], row["name"]) for row in shown["rows"]] == [(entry["id"], entry["label"]) for entry in timing["passes"]]
        assert all(row["ms"] is not None and row["text"].endswith(" ms") for row in shown["rows"])
        assert message_template(catalog, "timing.gpu").fullmatch(shown["source"])
        assert message_template(catalog, "timing.cpu-frame").fullmatch(shown["frame"])


@pytest.mark.dirty_page
@pytest.mark.parametrize("slug", [demo.slug for demo in DEMOS if demo.built])
def test_timing_off_makes_no_query_and_changes_no_pixel(demo_page, slug):
    instrument(demo_page)
    demo_page.open(slug, {"timing": "on"}, fresh=True, **SIZE)
    for config in CONFIGS.get(slug, [{}]):
        demo_page.page.evaluate("(values) => window.demo.load(values)", {**SIZE, "timing": "on", **config})
        timed = demo_page.page.evaluate("() => window.demo.snapshot().rgba")
        demo_page.page.evaluate("(values) => window.demo.load(values)", {**SIZE, **config})  # timing=off, the default
        demo_page.page.evaluate("() => { window.__timing.begun = []; }")
        plain = demo_page.page.evaluate("() => window.demo.snapshot().rgba")
        demo_page.page.evaluate(FRAMES, 3)
        assert demo_page.page.evaluate("() => window.__timing.begun") == [], f"{slug} {config}: timing=off made queries"
        assert plain == timed, f"{slug} {config}: timing=on changed the pixels"
        assert "timing" not in demo_page.info()
        assert demo_page.page.evaluate(SHOWN)["hidden"]


def shown_without_gpu_times(demo_page, slug: str, ready: str) -> tuple[dict, dict, dict[str, str]]:
    """`slug` with timing=on once `ready`, where no GPU time may be shown: no pass has a
    number, the table is hidden, and the CPU's frame time is there, said to be that.
    Returns info().timing, what the page shows, and the page's messages."""
    demo_page.open(slug, {"timing": "on"}, fresh=True, **SIZE)
    catalog = messages(demo_page)
    demo_page.page.wait_for_function(ready, timeout=30_000)
    timing = demo_page.info()["timing"]
    assert timing["source"] == "cpu"
    assert timing["passes"] and all(entry["ms"] is None and entry["frames"] == 0 for entry in timing["passes"])
    assert math.isfinite(timing["frameMs"]) and timing["frameMs"] >= 0 and timing["cpuFrames"] >= 1
    shown = demo_page.page.evaluate(SHOWN)
    assert not shown["hidden"] and shown["tableHidden"]
    assert all(row["ms"] is None for row in shown["rows"]), "a number that was not measured is shown"
    assert message_template(catalog, "timing.cpu-frame").fullmatch(shown["frame"])
    assert " ms" in shown["frame"] and "—" not in shown["frame"]
    return timing, shown, catalog


@pytest.mark.dirty_page
def test_disjoint_results_are_discarded_and_said(demo_page):
    instrument(demo_page, disjoint=True)
    ready = "() => window.demo.info().timing.disjointFrames >= 3"
    timing, shown, catalog = shown_without_gpu_times(demo_page, "ssao", ready)
    assert timing["available"] is True
    assert message_template(catalog, "timing.disjoint").fullmatch(shown["source"])
    # Once the GPU's clock is steady again, new results are kept and shown.
    demo_page.page.evaluate("() => { window.__timing.disjoint = false; }")
    demo_page.page.wait_for_function(ALL_MEASURED, timeout=30_000)
    timing = demo_page.info()["timing"]
    assert timing["source"] == "gpu" and timing["disjointFrames"] >= 3
    assert message_template(catalog, "timing.gpu").fullmatch(demo_page.page.evaluate(SHOWN)["source"])


@pytest.mark.dirty_page
def test_without_the_extension_only_cpu_frame_time_is_shown(demo_page):
    instrument(demo_page, hidden=True)
    timing, shown, catalog = shown_without_gpu_times(demo_page, "mirrors", "() => window.demo.info().timing.cpuFrames >= 3")
    assert timing["available"] is False
    assert demo_page.page.evaluate("() => window.__timing.begun") == []
    assert shown["source"] == catalog["timing.no-extension"]


def test_results_arrive_while_timing_and_frames_stop_after(demo_page):
    """The page keeps drawing while timing=on (a query answers frames later) and stops
    once timing is off again."""
    demo_page.open("projective-shadows", {"timing": "on"}, **SIZE)
    demo_page.page.wait_for_function(ALL_MEASURED, timeout=30_000)
    demo_page.set(timing="off")
    count = """() => new Promise((resolve) => {
      let frames = 0;
      const original = window.demo.info;
      window.demo.info = () => { frames++; return original(); };  // the page asks for info() once per frame it draws
      requestAnimationFrame(() => requestAnimationFrame(() => requestAnimationFrame(() => { window.demo.info = original; resolve(frames); })));
    })"""
    assert demo_page.page.evaluate(count) == 0


@pytest.mark.parametrize("viewport", VIEWPORTS)
def test_the_pass_times_pass_axe_and_fit_a_phone(viewport_pages, viewport):
    """The chart and its table, measured and shown on the real page (no small canvas), in
    Spanish and in English."""
    site = viewport_pages[viewport]
    for lang in ("es", "en"):
        site.load(f"/demos/mirrors?timing=on&lang={lang}")
        site.page.wait_for_function(ALL_MEASURED, timeout=60_000)
        assert site.page.locator("#timing-passes tbody tr").count() > 0
        assert_no_blocking(axe_violations(site.page))
        if VIEWPORTS[viewport][0] == PHONE_WIDTH:
            widths = site.page.evaluate("() => [document.documentElement.scrollWidth, document.documentElement.clientWidth]")
            assert widths == [PHONE_WIDTH, PHONE_WIDTH], f"the page is {widths[0]} px wide in a {widths[1]} px window"
        assert site.problems == []


def test_an_exercise_page_shows_what_the_students_passes_cost(viewport_pages):
    """An exercise's page takes the same timing=on as its lesson's, and shows the same
    table under the canvas: what the student's shader costs, pass by pass."""
    site = viewport_pages[next(iter(VIEWPORTS))]
    site.load("/exercises/ssao-term?timing=on")
    site.page.wait_for_function(ALL_MEASURED, timeout=60_000)
    assert site.page.locator("#timing-passes tbody tr").count() > 0
    assert_no_blocking(axe_violations(site.page))
    assert site.problems == []
