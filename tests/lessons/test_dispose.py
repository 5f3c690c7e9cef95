"""demo.reload() frees what the lesson's previous init made (lesson.dispose): a page
that a grader keeps open for hundreds of submissions stays the size of one load.

Every WebGL object the page creates or deletes is counted by an init script, which
has to run before the page's own scripts: each test loads a page of its own
(dirty_page), so no other test inherits the patched context."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from server.site.png import encode_png

RELOADS = 5
SIZE = {"width": 96, "height": 64}

# One query per lesson that draws through every object its init makes (the mirror's
# FBO only with method=texture, the light's frustum only with frustum=on).
LESSONS = {
    "transparency": {},
    "projective-shadows": {},
    "shadow-mapping": {"frustum": "on"},
    "mirrors": {"method": "texture"},
    "ssao": {},
}

# The live objects of each kind (created and not yet deleted) and how many were
# ever created, in window.glObjects().
COUNT_GL_OBJECTS = """(() => {
    const kinds = ["Program", "Shader", "Buffer", "VertexArray", "Texture", "Framebuffer", "Renderbuffer", "Sampler"];
    const live = Object.fromEntries(kinds.map((kind) => [kind, new Set()]));
    const created = Object.fromEntries(kinds.map((kind) => [kind, 0]));
    const prototype = WebGL2RenderingContext.prototype;
    for (const kind of kinds) {
        const create = prototype[`create${kind}`];
        const remove = prototype[`delete${kind}`];
        prototype[`create${kind}`] = function (...args) {
            const object = create.apply(this, args);
            if (object) {
                live[kind].add(object);
                created[kind] += 1;
            }
            return object;
        };
        prototype[`delete${kind}`] = function (object) {
            live[kind].delete(object);
            return remove.call(this, object);
        };
    }
    window.glObjects = () => ({
        live: Object.fromEntries(kinds.map((kind) => [kind, live[kind].size])),
        created: { ...created },
    });
})();"""


def gl_objects(demo_page) -> dict:
    return demo_page.page.evaluate("() => window.glObjects()")


def reload(demo_page) -> None:
    demo_page.page.evaluate("() => window.demo.reload()")


@pytest.mark.dirty_page
@pytest.mark.parametrize("slug", LESSONS)
def test_reloading_keeps_the_live_gl_objects_of_one_load(demo_page, slug):
    demo_page.page.add_init_script(COUNT_GL_OBJECTS)
    demo_page.open(slug, LESSONS[slug], fresh=True, **SIZE)
    first = demo_page.snapshot()
    loaded = gl_objects(demo_page)
    for _ in range(RELOADS):
        reload(demo_page)
    reloaded = gl_objects(demo_page)
    assert reloaded["live"] == loaded["live"]
    # Each reload did make (and free) objects of its own: equal counts are not a reload that did nothing.
    assert reloaded["created"]["Program"] >= loaded["created"]["Program"] + RELOADS
    assert reloaded["created"]["VertexArray"] >= loaded["created"]["VertexArray"] + RELOADS
    # Linked programs keep no shader of their own alive.
    assert reloaded["live"]["Shader"] == 0
    assert np.array_equal(demo_page.snapshot(), first), "the reloaded lesson draws another image"
    assert demo_page.gl_error() == 0


@pytest.mark.dirty_page
@pytest.mark.parametrize(("slug", "params", "programs"), [
    ("transparency", {"oit": "depth-peeling"}, 3),  # the peel, the layer's composite, the sum over the opaque scene
    ("shadow-mapping", {"softness": "pcss"}, 1),
    ("shadow-mapping", {"softness": "vsm"}, 3),  # the camera pass, the moments, the blur
], ids=["depth-peeling", "pcss", "vsm"])
def test_what_the_defaults_never_draw_compiles_when_first_drawn(demo_page, slug, params, programs):
    """The programs of a mode the defaults do not use are compiled the first time it is
    drawn, not by init: a page that reloads the lesson (an exercise's, a grader's) pays
    for what it draws. Once compiled they stay, and a reload frees them with the rest."""
    demo_page.page.add_init_script(COUNT_GL_OBJECTS)
    demo_page.open(slug, {}, fresh=True, **SIZE)
    defaults = gl_objects(demo_page)["live"]["Program"]
    demo_page.set(**params)
    assert gl_objects(demo_page)["live"]["Program"] == defaults + programs
    demo_page.set(**params)  # drawn again: nothing new
    assert gl_objects(demo_page)["live"]["Program"] == defaults + programs
    reload(demo_page)
    assert gl_objects(demo_page)["live"]["Program"] == defaults + programs
    assert demo_page.gl_error() == 0


@pytest.mark.dirty_page
def test_a_reference_arriving_after_reload_leaves_the_freed_texture_alone(demo_page):
    """SSAO's poll for the ray-traced reference, still in flight when its state is
    freed: dispose() aborts the request (the browser reports it failed), so no answer
    reaches the deleted texture (a GL error), not even one the server sends after;
    the new state asks for the same reference and shows it."""
    page = demo_page.page
    released = {"done": False}
    held = []  # the old state's request, left unanswered until its state is freed
    asked = {"count": 0}
    # A grey ramp, left to right, with a surface on every pixel.
    ramp = np.linspace(0, 255, SIZE["width"]).round().astype(np.uint8)
    reference = np.empty((SIZE["height"], SIZE["width"], 4), np.uint8)
    reference[..., :3] = ramp[None, :, None]
    reference[..., 3] = 255
    done = {"status": "done", "progress": 1, "image": "/api/ssao/reference/test.png", "seconds": 0.1}

    def answer(route):
        if released["done"]:
            route.fulfill(status=200, body=json.dumps(done), content_type="application/json")
        elif asked["count"] == 1:
            asked["count"] += 1
            held.append(route)  # the poll's second question: in flight when the state goes
        else:
            asked["count"] += 1
            route.fulfill(status=202, body=json.dumps({"status": "computing", "progress": 0.5}),
                          content_type="application/json")

    page.route(re.compile(r"/api/ssao/reference\?"), answer)
    image = encode_png(reference)
    page.route("**/api/ssao/reference/test.png", lambda route: route.fulfill(body=image, content_type="image/png"))
    questions = []

    def second_question(request) -> bool:  # listened for from before the page loads: no race
        if "/api/ssao/reference?" in request.url:
            questions.append(request)
        return len(questions) == 2

    with page.expect_request(second_question):  # the poll's next question, after its pause
        demo_page.open("ssao", {"view": "ground-truth"}, fresh=True, **SIZE)
    with page.expect_event("requestfailed", lambda request: request == questions[1]) as failed:
        reload(demo_page)
    assert "ABORTED" in (failed.value.failure or "").upper()
    released["done"] = True
    for route in held:  # the old question's answer, too late
        try:
            route.fulfill(status=200, body=json.dumps(done), content_type="application/json")
        except Exception:  # noqa: BLE001 - Playwright may refuse to answer an aborted request: lost either way
            pass
    page.wait_for_function("() => window.demo.info().reference.status === 'done'")
    page.evaluate("() => window.demo.set({})")
    assert demo_page.gl_error() == 0
    assert not demo_page.problems  # demo.js logs a frame's GL error
    assert np.array_equal(demo_page.snapshot(), reference), "the new state shows the reference"


@pytest.mark.dirty_page
def test_a_shader_that_fails_leaves_no_program_of_its_lesson_behind(demo_page):
    """A grader's page meets shaders that do not compile: the lesson's other programs,
    built beside the broken one, are freed with it (web/js/core/program.js: allPrograms)."""
    demo_page.page.add_init_script(COUNT_GL_OBJECTS)
    demo_page.open("shadow-mapping", {}, fresh=True, **SIZE)
    first = demo_page.snapshot()
    loaded = gl_objects(demo_page)
    broken = {"url": "/static/shaders/shadow-lit.frag", "source": "#version 300 es\nvoid main() { syntax error }"}
    failures = sum(demo_page.page.evaluate("(shader) => demo.useShader(shader).then(() => 0, () => 1)", broken)
                   for _ in range(RELOADS))
    demo_page.page.evaluate("() => demo.resetShaders()")
    assert failures == RELOADS
    assert gl_objects(demo_page)["live"] == loaded["live"]
    assert np.array_equal(demo_page.snapshot(), first)
    demo_page.problems.clear()  # the broken shader's error, shown and logged as it should be
    assert demo_page.gl_error() == 0
