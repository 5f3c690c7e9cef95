"""The demo contract (window.demo, URL parameters, panel, errors) in the browser."""

from __future__ import annotations

import base64
from urllib.parse import parse_qs, urlparse

import numpy as np
import pytest

from server.site.paths import WEB_DIR
from server.site.png import decode_png
from tests.expected_images import compare

WEB = WEB_DIR


def test_info_has_the_documented_shape(demo_page):
    demo_page.open("transparency", width=200, height=100)
    info = demo_page.info()
    assert info["canvas"] == [200, 100]
    for matrix in (info["camera"]["view"], info["camera"]["projection"]):
        assert len(matrix) == 16 and all(isinstance(value, (int, float)) for value in matrix)
    assert len(info["light"]["position"]) == 3
    names = [obj["name"] for obj in info["objects"]]
    assert {"floor", "red", "green", "blue"} <= set(names)
    assert all(len(obj["model"]) == 16 for obj in info["objects"])
    # Column-major as gl-matrix stores it: the translation is in elements 12..14.
    floor = info["objects"][names.index("floor")]
    assert floor["model"][12:15] == [0, 0, 0] and floor["model"][15] == 1


def test_context_is_webgl2_with_stencil_and_opaque_canvas(demo_page):
    demo_page.open("transparency")
    assert demo_page.context["stencilBits"] >= 8
    assert demo_page.context["attributes"]["alpha"] is False
    assert demo_page.context["attributes"]["stencil"] is True
    assert (demo_page.snapshot()[..., 3] == 255).all()


def test_what_the_page_shows_is_what_the_framebuffer_holds(demo_page):
    """With alpha: false the compositor adds nothing: the canvas on the page (a
    screenshot, used only for this) has the snapshot's colours."""
    demo_page.open("transparency")
    snapshot = demo_page.snapshot()
    box = demo_page.page.locator("#demo-canvas").bounding_box()
    clip = {"x": round(box["x"]), "y": round(box["y"]), "width": snapshot.shape[1], "height": snapshot.shape[0]}
    shown = decode_png(demo_page.page.screenshot(clip=clip))
    inner = (slice(8, -8), slice(8, -8), slice(0, 3))  # the canvas has rounded corners
    assert shown.shape[:2] == snapshot.shape[:2]
    assert np.abs(shown[inner].astype(int) - snapshot[inner].astype(int)).max() <= 2


def test_url_parameters_set_the_state_and_the_panel(demo_page):
    demo_page.open("transparency", {"alpha": "0.3", "faces": "cull-back", "selected": "red"}, fresh=True)
    params = demo_page.params()
    assert (params["alpha"], params["faces"], params["selected"]) == (0.3, "cull-back", "red")
    assert demo_page.page.locator("select[name=faces]").input_value() == "cull-back"
    assert demo_page.page.locator("input[name=alpha]").input_value() == "0.3"
    assert demo_page.warnings() == []


def test_panel_changes_update_the_url_and_the_image(demo_page):
    demo_page.open("transparency")
    before = demo_page.snapshot()
    demo_page.page.select_option("select[name=faces]", "none")
    demo_page.page.wait_for_function("() => window.demo.params.faces === 'none'")
    demo_page.page.evaluate("() => new Promise(requestAnimationFrame)")
    query = parse_qs(urlparse(demo_page.page.url).query)
    assert query["faces"] == ["none"]
    assert not compare(demo_page.snapshot(), before).matches
    # Choosing another object brings its own alpha (the lecture's) to the slider.
    demo_page.page.select_option("select[name=selected]", "blue")
    demo_page.page.wait_for_function("() => window.demo.params.selected === 'blue'")
    assert demo_page.params()["alpha"] == 0.7
    demo_page.page.click("button[name=reset]")
    demo_page.page.wait_for_function("() => window.demo.params.faces === 'two-pass'")
    assert "faces" not in parse_qs(urlparse(demo_page.page.url).query)


def test_set_resolves_after_the_new_frame_and_updates_the_url(demo_page):
    demo_page.open("transparency")
    demo_page.set(sort="none", depthWrite="on")
    query = parse_qs(urlparse(demo_page.page.url).query)
    assert query["sort"] == ["none"] and query["depthWrite"] == ["on"]
    assert query["width"] == ["240"]


@pytest.mark.parametrize(
    "query, name",
    [
        ("alpha=abc", "alpha"),
        ("alpha=7", "alpha"),
        ("faces=everything", "faces"),
        ("width=-5", "width"),
        ("animate=maybe", "animate"),
        ("colour=red", "colour"),
    ],
)
def test_invalid_parameters_warn_and_fall_back(demo_page, query, name):
    demo_page.open("transparency", query, fresh=True)
    warnings = demo_page.warnings()
    assert len(warnings) == 1 and f"«{name}»" in warnings[0]
    defaults = {"alpha": 0.5, "faces": "two-pass", "animate": False}
    if name in defaults:
        assert demo_page.params()[name] == defaults[name]
    demo_page.snapshot()  # not blank: snapshot() asserts it


def test_set_rejects_bad_values_and_keeps_the_state(demo_page):
    demo_page.open("transparency")
    for bad in ({"alpha": 2}, {"faces": "sideways"}, {"nonsense": 1}):
        message = demo_page.page.evaluate(
            "p => window.demo.set(p).then(() => 'accepted', (error) => error.message)", bad
        )
        assert message != "accepted" and "«" in message
    assert demo_page.params()["alpha"] == 0.5 and demo_page.params()["faces"] == "two-pass"


def test_load_is_the_defaults_then_the_values_or_nothing(demo_page):
    """demo.load(): every parameter not given goes back to its default, in one frame;
    a bad value rejects and changes nothing."""
    demo_page.open("transparency", "sort=none&alpha=0.3")
    demo_page.page.evaluate("() => window.demo.load({ faces: 'none', width: 240, height: 180 })")
    params = demo_page.params()
    assert (params["faces"], params["sort"], params["alpha"]) == ("none", "back-to-front", 0.5)
    message = demo_page.page.evaluate(
        "() => window.demo.load({ alpha: 2 }).then(() => 'accepted', (error) => error.message)"
    )
    assert message != "accepted" and "«alpha»" in message
    assert demo_page.params() == params


def test_keyboard_and_mouse_orbit_the_camera(demo_page):
    demo_page.open("transparency", fresh=True)
    canvas = demo_page.page.locator("#demo-canvas")
    canvas.focus()
    demo_page.page.keyboard.press("ArrowRight")
    demo_page.page.wait_for_function("() => window.demo.params.yaw !== 35")
    yaw = demo_page.params()["yaw"]
    assert yaw == pytest.approx(35 - 12 * 0.4)
    box = canvas.bounding_box()
    demo_page.page.mouse.move(box["x"] + 100, box["y"] + 90)
    demo_page.page.mouse.down()
    demo_page.page.mouse.move(box["x"] + 150, box["y"] + 90, steps=5)
    demo_page.page.mouse.up()
    demo_page.page.wait_for_function(f"() => window.demo.params.yaw < {yaw - 10}")
    demo_page.page.mouse.wheel(0, 300)
    demo_page.page.wait_for_function("() => window.demo.params.distance > 9")
    assert "yaw" in parse_qs(urlparse(demo_page.page.url).query)


@pytest.mark.dirty_page
def test_a_shader_that_does_not_compile_is_reported_with_file_and_line(demo_page):
    source = (WEB / "shaders" / "phong.frag").read_text()
    broken = source.replace("vec3 n = normalize(N);", "vec3 n = normalise(N);")
    line = broken.splitlines().index("  vec3 n = normalise(N);") + 1
    demo_page.page.route("**/shaders/phong.frag", lambda route: route.fulfill(body=broken, content_type="text/plain"))
    demo_page.page.goto(f"{demo_page.base_url}/demos/transparency?width=160&height=120")
    error = demo_page.page.locator("#demo-error")
    error.wait_for(state="visible")
    text = error.inner_text()
    assert "shaders/phong.frag" in text and f"línea {line}" in text and "normalise" in text
    assert f"→ {line:>3} │   vec3 n = normalise(N);" in text  # the line itself, with context
    demo_page.problems.clear()  # the error was the point


@pytest.mark.dirty_page
def test_missing_webgl2_is_reported(demo_page):
    demo_page.page.add_init_script(
        """const original = HTMLCanvasElement.prototype.getContext;
        HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
            return kind === "webgl2" ? null : original.call(this, kind, ...rest);
        };"""
    )
    demo_page.page.goto(f"{demo_page.base_url}/demos/transparency")
    error = demo_page.page.locator("#demo-error")
    error.wait_for(state="visible")
    assert "WebGL 2" in error.inner_text()
    demo_page.problems.clear()


def test_the_listing_on_the_page_is_the_code_that_runs(demo_page):
    demo_page.open("transparency")
    listing = demo_page.page.locator("code.listing").first.inner_text()
    assert "gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA)" in listing
    assert "gl.cullFace(gl.FRONT)" in listing and "drawSolid(object.mesh)" in listing
    source = (WEB / "js" / "lessons" / "transparency.js").read_text()
    assert all(line.strip() in source for line in listing.splitlines() if line.strip())
    # The browser executed this very module: its source is what the page shows.
    served = demo_page.page.evaluate("() => fetch('/static/js/lessons/transparency.js').then(r => r.text())")
    assert served == source


def test_the_pipeline_diagram_flags_the_current_mistake(demo_page):
    demo_page.open("transparency")
    wrong = demo_page.page.locator("#pipeline-diagram .stage.wrong")
    assert wrong.count() == 0
    demo_page.set(depthWrite="on")
    assert demo_page.page.locator("#pipeline-diagram .stage.wrong").all_inner_texts()[0].count("depthMask(true)") == 1


def test_default_canvas_fits_the_page_at_the_device_pixel_ratio(browser, server_url):
    context = browser.new_context(viewport={"width": 900, "height": 700}, device_scale_factor=2)
    try:
        page = context.new_page()
        page.goto(f"{server_url}/demos/transparency")
        page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
        size = page.evaluate(
            "window.demo.ready.then((demo) => [demo.canvas.width, demo.canvas.height, demo.canvas.clientWidth])"
        )
        assert size[0] == 2 * size[2] and size[1] == round(2 * size[2] * 2 / 3)
    finally:
        context.close()


def test_nothing_moves_unless_animate(demo_page):
    demo_page.open("transparency")
    first = demo_page.snapshot()
    demo_page.page.wait_for_timeout(200)
    assert (demo_page.snapshot() == first).all()
    demo_page.set(animate=True)
    demo_page.page.wait_for_timeout(200)
    assert not (demo_page.snapshot() == first).all()
    assert demo_page.params()["yaw"] == 35, "animation must not rewrite the shared state"


def test_one_finger_orbits_and_two_fingers_pinch(browser, server_url):
    """Real touch input through the DevTools protocol, as a phone would send it."""
    context = browser.new_context(viewport={"width": 900, "height": 700}, has_touch=True)
    try:
        page = context.new_page()
        page.goto(f"{server_url}/demos/transparency?width=300&height=200")
        page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
        page.evaluate("window.demo.ready.then(() => true)")
        box = page.locator("#demo-canvas").bounding_box()
        x, y = box["x"] + 150, box["y"] + 100
        cdp = context.new_cdp_session(page)

        def touch(kind, *points):
            cdp.send("Input.dispatchTouchEvent", {"type": kind, "touchPoints": [
                {"x": px, "y": y, "id": index} for index, px in enumerate(points)]})

        touch("touchStart", x)
        touch("touchMove", x + 30)
        touch("touchEnd")
        page.wait_for_function("() => window.demo.params.yaw < 35")
        touch("touchStart", x - 20, x + 20)
        touch("touchMove", x - 40, x + 40)
        touch("touchMove", x - 60, x + 60)
        touch("touchEnd")
        page.wait_for_function("() => window.demo.params.distance < 9")
    finally:
        context.close()


def test_the_language_switch_keeps_the_state(demo_page):
    demo_page.open("transparency")
    demo_page.set(faces="none")
    demo_page.page.click("a.lang-switch")
    demo_page.page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
    demo_page.page.evaluate("window.demo.ready.then(() => true)")
    assert demo_page.params()["faces"] == "none"
    assert demo_page.page.locator("html").get_attribute("lang") == "en"
    assert "Closed objects" in demo_page.page.locator("#demo-panel").inner_text()


def test_clicking_a_pixel_shows_its_colour(demo_page):
    demo_page.open("transparency")
    image = demo_page.snapshot()
    box = demo_page.page.locator("#demo-canvas").bounding_box()
    demo_page.page.mouse.click(box["x"] + 120.5, box["y"] + 100.5)
    text = demo_page.page.locator("#demo-pixel").inner_text()
    r, g, b = image[100, 120, :3]
    assert f"(120, 100): RGB = ({r}, {g}, {b})" in text
    assert demo_page.params()["yaw"] == 35, "a click is not a drag"


def test_controls_a_view_overrides_are_disabled(demo_page):
    demo_page.open("transparency")
    faces = demo_page.page.locator("select[name=faces]")
    assert faces.is_enabled()
    demo_page.set(view="compare-faces")
    assert faces.is_disabled()


def test_a_lost_context_is_reported_and_restored(demo_page):
    demo_page.open("transparency")
    demo_page.page.evaluate("() => { window.lose = window.demo.gl.getExtension('WEBGL_lose_context'); window.lose.loseContext(); }")
    error = demo_page.page.locator("#demo-error")
    error.wait_for(state="visible")
    assert "contexto WebGL" in error.inner_text()
    with demo_page.page.expect_navigation():
        demo_page.page.evaluate("() => window.lose.restoreContext()")
    demo_page.page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
    demo_page.page.evaluate("window.demo.ready.then(() => true)")
    demo_page.snapshot()


def test_stencil_view_paints_each_value_and_counts_it(demo_page):
    """buffer=stencil paints every stencil value in the palette's colour; the transparency
    lesson never writes the stencil, so every pixel holds 0 and the legend says so."""
    demo_page.open("transparency", {"buffer": "stencil"}, width=120, height=90)
    shot = demo_page.page.evaluate("() => window.demo.snapshot()")  # one colour: not snapshot()'s "not blank"
    image = np.frombuffer(base64.b64decode(shot["rgba"]), np.uint8).reshape(90, 120, 4)
    view = demo_page.info()["stencilView"]
    assert (image[..., :3] == view["palette"][0]).all()
    assert view["counts"] == [120 * 90] + [0] * (len(view["palette"]) - 1)
    legend = demo_page.page.locator("#demo-legend")
    assert legend.is_visible() and "0: 10.800 px" in legend.inner_text()
    demo_page.set(buffer="color")
    assert legend.is_hidden() and "stencilView" not in demo_page.info()


def test_stencil_view_counts_every_value_it_is_given(demo_page):
    """The counting pass alone, on a stencil written by hand: ten vertical bands holding
    0..9 (scissored gl.clear), painted and counted; 8 and 9 share the last colour."""
    demo_page.open("transparency", width=100, height=20)
    result = demo_page.page.evaluate(
        """async () => {
            const { loadBufferViews } = await import("/static/js/core/bufferView.js");
            const { CONTEXT_ATTRIBUTES } = await import("/static/js/core/context.js");
            const canvas = Object.assign(document.createElement("canvas"), { width: 100, height: 20 });
            const gl = canvas.getContext("webgl2", CONTEXT_ATTRIBUTES);
            const views = await loadBufferViews(gl);
            views.target.resize(100, 20);
            gl.bindFramebuffer(gl.FRAMEBUFFER, views.target.framebuffer);
            gl.enable(gl.SCISSOR_TEST);
            for (let value = 0; value < 10; value++) {
                gl.scissor(10 * value, 0, 10, 20);
                gl.clearStencil(value);
                gl.clear(gl.STENCIL_BUFFER_BIT);
            }
            gl.disable(gl.SCISSOR_TEST);
            const counts = views.showStencil();
            const pixels = new Uint8Array(100 * 20 * 4);
            gl.bindFramebuffer(gl.FRAMEBUFFER, views.target.framebuffer);
            gl.readPixels(0, 0, 100, 20, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
            return { counts, row: Array.from(pixels.subarray(0, 400)), error: gl.getError() };
        }"""
    )
    from_module = demo_page.page.evaluate("() => import('/static/js/core/bufferView.js').then((m) => m.STENCIL_PALETTE)")
    assert result["error"] == 0
    assert result["counts"] == [200] * 8 + [400]
    row = np.array(result["row"]).reshape(100, 4)[:, :3]
    for value in range(10):
        assert (row[10 * value : 10 * value + 10] == from_module[min(value, 8)]).all(), value
