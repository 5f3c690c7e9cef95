"""The grader's core: the lesson page renders the student's shader in headless Chromium,
FLIP compares it with the solution's render, and the score follows the calibration."""

from __future__ import annotations

import json
import socket

import numpy as np
import pytest

from server.exercises import load_exercises
from server.grading import grade as grading
from server.grading.check import answers, expected
from server.grading.grade import MAX_SOURCE_BYTES, config_score, grade, reference_image, reference_path
from server.grading.renderer import LOADED_SNAPSHOT, Renderer, config_query, route_request
from server.png import decode_png

EXERCISES = load_exercises()
FIRST = EXERCISES["transparency-alpha"]
# Every fragment loops forever: `x` only grows, so the break never comes (and the
# result is used, so the compiler cannot drop the loop).
ENDLESS = FIRST.solution_source().replace(
    "void main() {", "void main() {\n  float x = 0.0;\n  while (true) { x += material.alpha; if (x < -1.0) break; }"
).replace("material.alpha);\n}", "material.alpha + x * 1e-30);\n}")


@pytest.fixture(scope="module")
def renderer(server_url, playwright):
    renderer = Renderer(server_url, playwright=playwright)
    yield renderer
    renderer.close()


@pytest.mark.parametrize("exercise_id", EXERCISES)
def test_known_answers(renderer, exercise_id):
    """The solution scores 100, the starter and every wrong answer below the pass mark."""
    exercise = EXERCISES[exercise_id]
    for name, path in answers(exercise):
        result = grade(renderer, exercise, path.read_text(encoding="utf-8"))
        right = expected(name, result, exercise)
        assert right, f"{exercise_id}/{path.name}: {result.summary()}"
    width, height = exercise.size
    summary = json.loads(json.dumps(result.summary()))
    assert [config["params"] for config in summary["configs"]] == list(exercise.configs)
    for config in result.configs:
        for png in (config.image, config.reference, config.heatmap):
            assert decode_png(png).shape == (height, width, 4)


def test_score_mapping():
    assert config_score(0.0) == config_score(grading.F_EQUAL) == 100
    assert config_score(grading.F_WRONG) == config_score(1.0) == 0
    assert config_score((grading.F_EQUAL + grading.F_WRONG) / 2) == pytest.approx(50)


def test_a_shader_that_does_not_compile_scores_zero_with_its_log(renderer):
    broken = FIRST.solution_source().replace("material.alpha);", "material.alpha)")
    result = grade(renderer, FIRST, broken)
    assert (result.status, result.score, result.passed, result.configs) == ("compile-error", 0, False, [])
    assert "phong.frag" in result.log and "syntax error" in result.log


def test_an_endless_loop_times_out_and_the_browser_is_replaced(renderer):
    limit = 3.0
    launches = renderer.launches
    # The watchdog ends the render at the limit: without it, grade() would never return.
    result = grade(renderer, FIRST, ENDLESS, timeout=limit)
    assert (result.status, result.score, result.passed) == ("timeout", 0, False)
    assert "Tiempo agotado" in result.log and "Timed out" in result.log
    assert renderer.launches == launches + 1
    assert grade(renderer, FIRST, FIRST.solution_source()).score == 100


def test_source_over_64_kb_is_refused_unrendered():
    too_large = "x" * (MAX_SOURCE_BYTES + 1)
    result = grade(None, FIRST, too_large)  # never rendered: no renderer needed
    assert (result.status, result.score, result.configs) == ("too-large", 0, [])


@pytest.mark.parametrize(
    ("url", "method", "verdict"),
    [
        ("http://127.0.0.1:5000/demos/transparency?alpha=0.5", "GET", "allow"),
        ("http://127.0.0.1:5000/static/js/core/demo.js", "GET", "allow"),
        ("http://127.0.0.1:5000/vendor/gl-matrix/index.js", "GET", "allow"),
        ("http://127.0.0.1:5000/static/shaders/phong.frag", "GET", "source"),
        ("http://127.0.0.1:5000/static/shaders/phong.frag", "POST", "refuse"),
        ("http://127.0.0.1:5000/demos/mirrors", "GET", "refuse"),
        ("http://127.0.0.1:5000/api/demos", "GET", "refuse"),
        ("http://127.0.0.1:5000/api/exercises/transparency-alpha/submissions", "POST", "refuse"),
        ("http://127.0.0.1:5000/exercises/transparency-alpha", "GET", "refuse"),
        ("http://127.0.0.1:5001/static/js/core/demo.js", "GET", "refuse"),
        ("http://localhost:5000/static/js/core/demo.js", "GET", "refuse"),
        ("https://example.com/static/js/core/demo.js", "GET", "refuse"),
        ("data:text/javascript,alert(1)", "GET", "refuse"),
        ("ws://127.0.0.1:5000/static/", "GET", "refuse"),
    ],
)
def test_route_policy(url, method, verdict):
    assert route_request(url, method, "http://127.0.0.1:5000", "transparency", "shaders/phong.frag") == verdict


def test_the_grader_page_refuses_outside_requests(renderer, server_url):
    """In a real grader page, with its real routes: whatever script ran there (none of
    the student's can) reaches only the lesson's files, and gets the student's shader.
    Each refused address is one the page could reach without the routes: the site's own
    server under another name, its API, another page, a listening socket."""
    source = FIRST.starter_source() + "\n// the student's\n"
    other_name = server_url.replace("127.0.0.1", "localhost")
    page = renderer.open_page(FIRST, source, config_query(FIRST.configs[0], FIRST.size))
    with socket.create_server(("127.0.0.1", 0)) as listener:
        try:
            assert "shot" in page.wait_for_function(LOADED_SNAPSHOT).json_value()
            # no-cors: without the routes, another origin's answer would arrive (opaque), not fail
            reached = page.evaluate(
                """async (urls) => {
                    const outcomes = {};
                    for (const url of urls) {
                        outcomes[url] = await fetch(url, { mode: "no-cors" }).then(() => "reached", () => "refused");
                    }
                    return outcomes;
                }""",
                ["/static/js/page.js", f"{other_name}/static/js/page.js", f"{other_name}/api/demos", "/api/demos",
                 "/exercises/transparency-alpha", "/demos/mirrors", "http://example.com/"],
            )
            assert reached.pop("/static/js/page.js") == "reached"
            assert set(reached.values()) == {"refused"}, reached
            closed = page.evaluate(
                """(url) => new Promise((resolve) => { new WebSocket(url).onclose = () => resolve(true); })""",
                f"ws://127.0.0.1:{listener.getsockname()[1]}/",
            )
            listener.settimeout(0.2)
            with pytest.raises(TimeoutError):
                listener.accept()  # the WebSocket never reached the socket
            assert closed
            assert page.evaluate(f"() => fetch('/static/{FIRST.shader}').then((answer) => answer.text())") == source
        finally:
            page.close()


def test_references_are_cached_on_disk(renderer, tmp_path, monkeypatch):
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    png = reference_image(renderer, FIRST, 1)
    key = grading.reference_key(FIRST, renderer.browser_version)
    assert reference_path(FIRST, key, 1).read_bytes() == png
    assert reference_path(FIRST, key, 1).is_relative_to(tmp_path / "exercise-references" / FIRST.id)

    class NoBrowser:  # the second time, nothing is rendered
        browser_version = renderer.browser_version

        def render(self, *args):
            raise AssertionError("rendered again")

    assert reference_image(NoBrowser(), FIRST, 1) == png
    image = decode_png(png)
    assert image.shape == (FIRST.size[1], FIRST.size[0], 4) and len(np.unique(image.reshape(-1, 4), axis=0)) > 16
