"""The whole course in Chromium, against `python -m server` with its grader, as deployed:
the instructor signs in and creates a class; a student joins with its code and submits;
the instructor finds the cell, opens its images and exports the CSV. axe, at both widths,
on every page of the way."""

from __future__ import annotations

import csv
import io
import re

import pytest

from server.exercises.exercise import load_exercises
from tests.exercises.test_exercise_page import SIZE, type_source, wait_ready
from tests.site.test_accessibility import VIEWPORTS, assert_no_blocking, axe_violations
from tools.live_server import server_process

SECRET = "profe-secreto-de-prueba"
EXERCISE = load_exercises()["transparency-alpha"]


def _context(browser, width: int, height: int):
    context = browser.new_context(viewport={"width": width, "height": height}, device_scale_factor=1, locale="es-ES",
                                  accept_downloads=True)
    page = context.new_page()
    problems: list[str] = []
    page.on("console", lambda message: message.type == "error" and problems.append(message.text))
    page.on("pageerror", lambda error: problems.append(f"page error: {error}"))
    return context, page, problems


def _axe_at_both_widths(browser, url: str, paths: list[str], cookies: list[dict]) -> None:
    for name, (width, height) in VIEWPORTS.items():
        context, page, problems = _context(browser, width, height)
        context.add_cookies(cookies)
        try:
            for path in paths:
                page.goto(url + path)
                assert_no_blocking(axe_violations(page))
                wide = page.evaluate("""() => [...document.querySelectorAll("body *")]
                    .filter((e) => e.getBoundingClientRect().right > window.innerWidth + 0.5)
                    .filter((e) => !e.parentElement.closest(".table-scroll, pre, .cm-editor"))
                    .map((e) => `${e.tagName}.${e.className} ${Math.round(e.getBoundingClientRect().right)}`)""")
                assert wide == [], f"{path} is wider than the {name} window: {wide[:8]}"
                overflow = page.evaluate("() => document.documentElement.scrollWidth - window.innerWidth")
                assert overflow <= 0, f"{path} scrolls {overflow} px sideways in the {name} window"
            assert problems == [], problems
        finally:
            context.close()


@pytest.mark.slow
def test_a_class_from_creation_to_the_moodle_csv(browser, tmp_path):
    with server_process(tmp_path, graders=1, env={"REALISMO_INSTRUCTOR_SECRET": SECRET}) as (url, _):
        teacher_context, teacher, teacher_problems = _context(browser, 1280, 900)
        student_context, student, student_problems = _context(browser, 1280, 900)
        try:
            # The instructor: sent to the sign-in form, then to a new class.
            teacher.goto(f"{url}/instructor")
            assert "/instructor/login" in teacher.url
            teacher.get_by_label("Secreto de profesor").fill(SECRET)
            teacher.get_by_role("button", name="Entrar").click()
            teacher.wait_for_url(f"{url}/instructor")
            teacher.get_by_label("Nombre del grupo").fill("VJ1221 grupo A")
            teacher.get_by_label("Curso académico").fill("2026-2027")
            teacher.get_by_role("button", name="Crear el grupo").click()
            teacher.wait_for_url(re.compile(r".*/instructor/classes/\d+.*"))
            code = teacher.locator("code.join-code").inner_text()
            class_page = teacher.url

            # The student joins with the code and is shown a PIN once.
            student.goto(f"{url}/join?code={code}")
            student.get_by_label("Identificador de la universidad").fill("al123456")
            student.get_by_label("Nombre y apellidos").fill("Ana García")
            student.get_by_role("button", name="Unirme").click()
            assert re.search(r"\b\d{6}\b", student.locator("main").inner_text())
            # … and submits the exercise's solution from its page.
            student.goto(f"{url}/exercises/{EXERCISE.id}?{SIZE}")
            wait_ready(student)
            assert "Ana García" in student.locator("#exercise-submitter").inner_text()
            type_source(student, EXERCISE.solution_source())
            student.locator("#exercise-submit").click()
            student.wait_for_function(
                "() => document.getElementById('exercise-submit-status').textContent.startsWith('Nota: 100')",
                timeout=180_000)

            # The instructor sees the cell and opens it: the images load.
            teacher.goto(f"{url}/instructor")
            row = teacher.locator("table.grades tbody tr", has_text="al123456")
            assert row.locator(".grade-best").inner_text() == "100"
            row.get_by_role("link").click()
            teacher.wait_for_url(re.compile(rf".*/instructor/students/\d+/exercises/{EXERCISE.id}.*"))
            images = teacher.locator(".submission-images img")
            assert images.count() == 3 * (len(EXERCISE.configs) + len(EXERCISE.hidden.draws))
            teacher.wait_for_function(
                "() => [...document.querySelectorAll('.submission-images img')].every((i) => i.complete "
                "&& i.naturalWidth > 0)", timeout=30_000)
            cell_page = teacher.url

            # The CSV, as downloaded.
            teacher.goto(class_page)
            with teacher.expect_download() as download:
                teacher.get_by_role("button", name="Descargar el CSV").click()
            text = download.value.path().read_bytes().decode("utf-8-sig")
            header, *rows = list(csv.reader(io.StringIO(text)))
            column = header.index(next(title for title in header if title.startswith(EXERCISE.title["es"])))
            assert [(row[0], row[column]) for row in rows] == [("al123456", f"{EXERCISE.points:.2f}")]

            # A re-grade, through the real queue and grader: the same solution, the same score.
            regrade = f"Volver a corregir todas las entregas de «{EXERCISE.title['es']}»"
            teacher.get_by_role("button", name=regrade).click()
            teacher.wait_for_url(re.compile(r".*/instructor/regrades/\d+.*"))
            regrade_page = teacher.url
            teacher.wait_for_function(  # the page reloads itself every 3 s until it is finished
                "() => document.querySelector('[role=status]')?.textContent.includes('han cambiado 0 de 1')",
                timeout=120_000)
            teacher.goto(cell_page)
            assert "nueva corrección" in teacher.locator("details").text_content()
            assert teacher_problems == [] and student_problems == []

            teacher_cookies = teacher_context.cookies()
            student_cookies = student_context.cookies()
        finally:
            teacher_context.close()
            student_context.close()
        instructor_pages = [page.removeprefix(url) for page in (f"{url}/instructor", class_page, cell_page, regrade_page)]
        _axe_at_both_widths(browser, url, instructor_pages, teacher_cookies)
        _axe_at_both_widths(browser, url, ["/join", "/instructor/login"], [])
        _axe_at_both_widths(browser, url, ["/exercises/", f"/exercises/{EXERCISE.id}?{SIZE}"], student_cookies)
