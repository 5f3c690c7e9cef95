"""An exercise's page in Chromium: the editor holds the starter, the lesson's module
draws the student's shader live, errors land on their line, work survives a reload."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pytest

from server.exercises.exercise import load_exercises
from tests.browser_page import assert_not_blank
from tests.site.test_accessibility import assert_no_blocking, axe_violations
from tools.live_server import server_process

EXERCISE = "transparency-alpha"
SIZE = "width=160&height=120"


def snapshot(page) -> np.ndarray:
    shot = page.evaluate("() => window.demo.snapshot()")
    return np.frombuffer(base64.b64decode(shot["rgba"]), np.uint8).reshape(shot["height"], shot["width"], 4)


def wait_ready(page) -> None:
    page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null", timeout=30_000)
    page.evaluate("window.demo.ready.then(() => true)")
    page.locator(".cm-content").wait_for()


def type_source(page, text: str) -> None:
    """Replaces the editor's text as a student would (select all, type), then waits for the recompile."""
    page.locator(".cm-content").click()
    page.keyboard.press("Control+a")
    page.keyboard.insert_text(text)
    wait_compiled(page, text)


def wait_compiled(page, text: str) -> None:
    """Until the page has recompiled `text` (after its 400 ms debounce) and shown the outcome."""
    page.wait_for_function("(text) => window.exerciseCompiled === text", arg=text, timeout=60_000)


@pytest.mark.dirty_page
def test_the_exercise_page_draws_the_students_shader_live(demo_page, server_url):
    exercise = load_exercises()[EXERCISE]
    page = demo_page.page
    page.goto(f"{server_url}/demos/{exercise.lesson}?{SIZE}")
    page.wait_for_function("() => window.demo !== undefined && window.demo.ready !== null")
    page.evaluate("window.demo.ready.then(() => true)")
    lesson_image = snapshot(page)

    page.goto(f"{server_url}/exercises/{EXERCISE}?{SIZE}")
    page.evaluate("() => localStorage.clear()")
    page.reload()
    wait_ready(page)
    assert page.evaluate("() => window.demo.gl instanceof WebGL2RenderingContext")
    assert "TODO" in page.locator(".cm-content").inner_text()
    starter_image = snapshot(page)
    assert_not_blank(starter_image)
    assert (starter_image != lesson_image).any(), "the starter draws everything opaque"
    assert_no_blocking(axe_violations(page))

    # A compile error: on its line in the editor, listed under it, shown on the canvas.
    broken = exercise.starter_source().replace("vec3 n = normalize(N);", "vec3 n = normalise(N);")
    line = broken.splitlines().index("  vec3 n = normalise(N);") + 1
    type_source(page, broken)
    problems = page.locator("#exercise-problems").inner_text()
    assert f"Línea {line}" in problems and "normalise" in problems
    assert page.locator(".cm-lintRange-error, .cm-lint-marker-error").count() > 0
    assert page.locator("#demo-error").is_visible()

    # The solution: the lesson's own image, byte for byte; the error is gone.
    type_source(page, exercise.solution_source())
    assert "compila" in page.locator("#exercise-problems").inner_text()
    assert not page.locator("#demo-error").is_visible()
    assert (snapshot(page) == lesson_image).all()

    # Work in progress survives a reload; «back to the starter» brings the starter back.
    page.reload()
    wait_ready(page)
    assert "material.alpha);" in page.locator(".cm-content").inner_text()
    assert (snapshot(page) == lesson_image).all()
    page.locator("#exercise-reset").click()
    wait_compiled(page, exercise.starter_source())
    assert "TODO" in page.locator(".cm-content").inner_text()
    assert (snapshot(page) == starter_image).all()
    page.evaluate("() => localStorage.clear()")
    demo_page.problems = [problem for problem in demo_page.problems if "normalise" not in problem]


@pytest.mark.dirty_page
def test_submitting_shows_the_queue_then_the_score_and_the_images(demo_page, tmp_path):
    """«Entregar» on the page, against `python -m server --graders 1` (it serves and grades):
    the status goes through the queue to the score, with the three images per configuration."""
    exercise = load_exercises()[EXERCISE]
    with server_process(tmp_path, graders=1) as (url, _):
        page = demo_page.page
        page.goto(f"{url}/exercises/{EXERCISE}?{SIZE}")
        page.evaluate("() => localStorage.clear()")
        page.reload()
        wait_ready(page)
        statuses = []
        page.expose_function("recordStatus", lambda text: statuses.append(text))
        page.evaluate("""() => new MutationObserver(() => window.recordStatus(
            document.getElementById("exercise-submit-status").textContent)).observe(
            document.getElementById("exercise-submit-status"), { childList: true, characterData: true, subtree: true })""")
        page.locator("#exercise-submit").click()
        page.wait_for_function("() => document.querySelectorAll('#exercise-result figure').length > 0", timeout=60_000)
        final = page.locator("#exercise-submit-status").inner_text()
        assert final.startswith("Nota:") and "suspenso" in final, final  # the starter fails
        assert any("Recibido" in status or "Corrigiendo" in status for status in statuses), statuses
        figures = page.locator("#exercise-result figure")
        drawn = len(exercise.hidden.draws)
        assert figures.count() == len(exercise.configs) + drawn  # and the hidden ones, last, without parameters
        images = page.locator("#exercise-result img")
        assert images.count() == 3 * (len(exercise.configs) + drawn)
        for number in range(1, drawn + 1):
            figure = figures.nth(len(exercise.configs) + number - 1)
            caption = figure.locator("figcaption").inner_text()
            assert caption.startswith(f"Configuración oculta {number}, elegida al azar"), caption
            width, height = map(int, re.search(r"a (\d+)×(\d+)", caption).groups())
            assert (width, height) in exercise.hidden.sizes
            assert figure.locator("img").first.get_attribute("width") == str(width)
            assert figure.locator("img").first.get_attribute("height") == str(height)
        page.wait_for_function("() => [...document.querySelectorAll('#exercise-result img')].every((i) => i.complete && i.naturalWidth > 0)")
        assert_no_blocking(axe_violations(page))
        page.evaluate("() => localStorage.clear()")


@pytest.mark.dirty_page
def test_a_full_queue_is_said_in_the_pages_language(demo_page, server_url):
    """The server's 429 (this student has three waiting) shown in Spanish, with when to retry."""
    page = demo_page.page
    refusal = {"detail": "…", "message": {"key": "grading.busy-client", "values": {"pending": 3, "seconds": 5}}}
    page.route(f"**/api/exercises/{EXERCISE}/submissions", lambda route: route.fulfill(
        status=429, headers={"Retry-After": "5"}, content_type="application/json", body=json.dumps(refusal)))
    page.goto(f"{server_url}/exercises/{EXERCISE}?{SIZE}")
    wait_ready(page)
    page.locator("#exercise-submit").click()
    status = page.locator("#exercise-submit-status")
    status.filter(has_text="Ya tienes 3 entregas").wait_for()
    assert "Ya tienes 3 entregas esperando nota" in status.inner_text() and "unos 5 s" in status.inner_text()
    assert "You already" not in status.inner_text()
    assert page.locator("#exercise-submit").is_enabled()
    demo_page.problems[:] = [problem for problem in demo_page.problems if "status of 429" not in problem]
