"""After every frame the GL state is back at its baseline (web/js/core/glState.js): blend,
depth, stencil, culling, front face, scissor, polygon offset, colour mask, the bound
framebuffers, the viewport and the program, as demo.js sets them up before a lesson
draws. Every lesson in every view (each choice of its `view` parameter, each `buffer`),
and in the few other parameters that take it down another GL path; one page per lesson,
its state read after the frame through the page's own glState.js."""

from __future__ import annotations

from urllib.parse import urlencode

import pytest

from server.lessons.catalog import DEMOS, DEMOS_BY_SLUG

LESSONS = [demo.slug for demo in DEMOS if demo.built]
SIZE = {"width": 96, "height": 64}
BUFFERS = ("color", "depth", "stencil")
# Besides the views: the mirror drawn through its texture, two methods or two SSAO
# views side by side, and the depth pass that culls front faces.
OTHER_PATHS = {
    "shadow-mapping": ({"cullFrontInDepthPass": "on"},),
    "mirrors": ({"method": "texture"}, {"compare": "1"}),
    "ssao": ({"compare": "1"}, {"blur": "off"}),
}
# The SSAO views that draw the server's reference once it has arrived (view=error then
# reads SSAO's buffers back to compare them).
REFERENCE_VIEWS = ("ground-truth", "error")

DIFFERENCES = """async () => {
    const { stateDifferences } = await import("/static/js/core/glState.js");
    return stateDifferences(window.demo.gl);
}"""


def views(slug: str) -> list[dict[str, str]]:
    params = {param.name: param for param in DEMOS_BY_SLUG[slug].params}
    choices = params["view"].choices if "view" in params else (None,)
    cases = [{**({"view": view} if view else {}), "buffer": buffer} for view in choices for buffer in BUFFERS]
    return cases + list(OTHER_PATHS.get(slug, ()))


CASES = [(slug, values) for slug in LESSONS for values in views(slug)]
CASE_IDS = [f"{slug}-{urlencode(values)}" for slug, values in CASES]


@pytest.mark.parametrize(("slug", "values"), CASES, ids=CASE_IDS)
def test_every_frame_leaves_the_gl_state_at_its_baseline(demo_page, slug, values):
    demo_page.open(slug, values, **SIZE)
    if values.get("view") in REFERENCE_VIEWS:
        demo_page.page.wait_for_function("() => window.demo.info().reference?.status === 'done'", timeout=60_000)
        demo_page.set()  # one frame with the reference drawn
    assert demo_page.page.evaluate(DIFFERENCES) == []


@pytest.mark.dirty_page
def test_the_differences_name_what_a_frame_left_behind(demo_page):
    """The check can fail: a blend left on, with its function, is named with both values."""
    demo_page.open("transparency", **SIZE)
    differences = demo_page.page.evaluate(
        """async () => {
            const { stateDifferences } = await import("/static/js/core/glState.js");
            const gl = window.demo.gl;
            gl.enable(gl.BLEND);
            gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
            return stateDifferences(gl);
        }"""
    )
    assert differences == [
        "blend: [true], baseline [false]",
        'blendFunc (source and destination RGB, then alpha): ["SRC_ALPHA","ONE_MINUS_SRC_ALPHA","SRC_ALPHA",'
        '"ONE_MINUS_SRC_ALPHA"], baseline ["ONE","ZERO","ONE","ZERO"]',
    ]
