"""The student's side of an exercise page: who submits, their class's settings before
they submit, and the anonymous visitor told that no class keeps their grade."""

from __future__ import annotations

import json
import uuid
from datetime import datetime, timedelta, timezone
from types import SimpleNamespace
from typing import Iterator

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.classroom import classes, exercise_settings
from server.classroom.exercise_settings import LATE_POLICIES, ExerciseSettings
from server.grading.queue import QUEUE_VARIABLE
from server.records.database import SQLITE_FILE, create_database_engine
from server.records.storage import DATA_VARIABLE
from server.site.i18n import load_catalog
from tests.classroom.test_class_submissions import Clock, as_student
from tests.exercises.test_exercise_page import SIZE, wait_ready
from tests.site.test_accessibility import assert_no_blocking, axe_violations
from tests.site.test_server import page_data

EXERCISE = "transparency-alpha"
OTHER_EXERCISE = "mirror-clip"
PAGE = f"/exercises/{EXERCISE}"
NOW = datetime(2027, 3, 1, 12, 0, tzinfo=timezone.utc)
DEADLINE = datetime(2027, 3, 15, 22, 59, 59, tzinfo=timezone.utc)  # 23:59:59 in Madrid (CET)


@pytest.fixture
def client(tmp_path, monkeypatch) -> Iterator[TestClient]:
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    app = create_app(database_url=f"sqlite:///{tmp_path / SQLITE_FILE}", clock=Clock(NOW))
    with TestClient(app, raise_server_exceptions=False) as client:
        yield client


def a_class(engine, *names: str) -> tuple[int, list[int]]:
    """A new class with these students in it: its id and theirs. University IDs are unique:
    the shared test server's database outlives the run."""
    class_id = classes.create_class(engine, "VJ1221 A", "2026-2027")
    with engine.connect() as connection:
        code = connection.execute(classes.classes.select().where(classes.classes.c.id == class_id)).first().join_code
    return class_id, [classes.join(engine, code, uuid.uuid4().hex, name).student_id for name in names]


def test_an_anonymous_visitor_has_no_student_and_the_page_may_be_cached(client):
    page = client.get(PAGE)
    assert page.status_code == 200 and page_data(page.text)["student"] is None
    assert "no-store" not in page.headers.get("cache-control", "")
    listing = client.get("/exercises/")
    assert "exercise-class-settings" not in listing.text


def test_a_student_sees_their_name_token_and_class_settings(client):
    engine = client.app.state.database
    class_id, (ana, luis) = a_class(engine, "Ana Pérez", "Luis")
    exercise_settings.save(engine, class_id, EXERCISE, ExerciseSettings(
        deadline=DEADLINE, late_policy="accept-penalty", penalty_percent=20, max_attempts=3))
    headers = as_student(client, ana, class_id)
    for exercise in (EXERCISE, EXERCISE, OTHER_EXERCISE):  # the other exercise's attempt is not this one's
        answer = client.post(f"/api/exercises/{exercise}/submissions", json={"source": "x"}, headers=headers)
        assert answer.status_code == 202

    page = client.get(PAGE, headers={"cookie": headers["cookie"]})
    assert page.headers["cache-control"] == "no-store"
    assert page_data(page.text)["student"] == {"name": "Ana Pérez", "csrf": headers["x-csrf-token"], "settings": {
        "open": True, "opens": None, "deadline": "15/03/2027 23:59:59 CET", "latePolicy": "accept-penalty",
        "penaltyPercent": 20, "maxAttempts": 3, "attemptsUsed": 2}}
    other = page_data(client.get(f"/exercises/{OTHER_EXERCISE}", headers={"cookie": headers["cookie"]}).text)
    assert other["student"]["settings"] == {"open": True, "opens": None, "deadline": None, "latePolicy": "accept-marked",
                                            "penaltyPercent": 0, "maxAttempts": None, "attemptsUsed": 1}
    # Another student of the class has used none of their attempts.
    luis_page = page_data(client.get(PAGE, headers=as_student(client, luis, class_id)).text)["student"]
    assert (luis_page["name"], luis_page["settings"]["attemptsUsed"]) == ("Luis", 0)
    # A cookie whose student no longer exists is anonymous: nobody's token is handed out.
    assert page_data(client.get(PAGE, headers=as_student(client, 9999, class_id)).text)["student"] is None


def test_the_opening_time_is_shown_only_while_it_is_ahead(client):
    engine = client.app.state.database
    class_id, (ana,) = a_class(engine, "Ana")
    headers = {"cookie": as_student(client, ana, class_id)["cookie"]}
    opens = datetime(2027, 7, 1, 8, 0, tzinfo=timezone.utc)  # 10:00 in Madrid (CEST)
    exercise_settings.save(engine, class_id, EXERCISE, ExerciseSettings(opens_at=opens))
    settings = page_data(client.get(PAGE, headers=headers).text)["student"]["settings"]
    assert (settings["open"], settings["opens"]) == (True, "01/07/2027 10:00:00 CEST")
    client.app.state.clock.now = opens + timedelta(seconds=1)
    assert page_data(client.get(PAGE, headers=headers).text)["student"]["settings"]["opens"] is None


def test_the_list_shows_each_exercises_state_and_deadline_to_a_student(client):
    engine = client.app.state.database
    class_id, (ana,) = a_class(engine, "Ana")
    exercise_settings.save(engine, class_id, EXERCISE, ExerciseSettings(deadline=DEADLINE))
    exercise_settings.save(engine, class_id, OTHER_EXERCISE, ExerciseSettings(is_open=False))
    listing = client.get("/exercises/", headers={"cookie": as_student(client, ana, class_id)["cookie"]})
    assert listing.headers["cache-control"] == "no-store"

    def settings_of(exercise: str) -> str:
        item = listing.text.split(f'data-exercise="{exercise}"')[1].split("</li>")[0]
        return " ".join(item.split('class="exercise-class-settings">')[1].split("</p>")[0].split())

    assert settings_of(EXERCISE) == "Abierto · Plazo: 15/03/2027 23:59:59 CET"
    assert settings_of(OTHER_EXERCISE) == "Cerrado para tu grupo · Sin plazo"


def test_every_late_policy_is_said_in_words():
    """The page composes exercise.student.policy.<policy> (web/js/exercise.js)."""
    assert [policy for policy in LATE_POLICIES if f"exercise.student.policy.{policy}" not in load_catalog()] == []


@pytest.mark.dirty_page
def test_an_anonymous_visitor_reads_that_no_class_keeps_the_grade(demo_page, server_url):
    """In Chromium: the note and the way to join before «Entregar»; a late result (the
    server's answers stood in for by routes) shows the penalty beside the score."""
    page = demo_page.page
    submission = "0123456789abcdef0123456789abcdef"
    page.route(f"**/api/exercises/{EXERCISE}/submissions", lambda route: route.fulfill(
        status=202, content_type="application/json", body=json.dumps(
            {"id": submission, "status": "queued", "position": 0, "late": True, "penalty_percent": 20, "kept": False})))
    page.route(f"**/api/submissions/{submission}", lambda route: route.fulfill(
        content_type="application/json", body=json.dumps({
            "id": submission, "status": "done", "late": True, "penalty_percent": 20, "images": [],
            "result": {"status": "graded", "score": 90, "passed": True, "log": "", "configs": []}})))
    page.goto(f"{server_url}{PAGE}?{SIZE}")
    wait_ready(page)
    note = page.locator("#exercise-submitter")
    assert "no se guarda para ningún grupo" in note.inner_text()
    assert note.get_by_role("link", name="Únete a tu grupo para que cuente").get_attribute("href") == "/join?lang=es"
    with page.expect_request(f"**/api/exercises/{EXERCISE}/submissions") as sent:
        page.locator("#exercise-submit").click()
    assert "x-csrf-token" not in sent.value.all_headers()
    page.wait_for_function("() => document.getElementById('exercise-submit-status').textContent.includes('Nota')")
    assert page.locator("#exercise-submit-status").inner_text() == (
        "Entregada fuera de plazo: 90 → 72 (un 20 % menos). Nota: 90 / 100 (aprobado).")


def test_a_student_reads_their_name_and_the_classes_refusal(browser, server_url):
    """In Chromium, against the shared server (whose database is data/'s), in a browser
    context of the student's own: their name and their class's settings before «Entregar»,
    and the server's refusal of a closed exercise after it, asked with their token."""
    engine = create_database_engine()
    class_id, (ana,) = a_class(engine, "Ana Pérez")
    exercise_settings.save(engine, class_id, EXERCISE, ExerciseSettings(
        is_open=False, deadline=DEADLINE, late_policy="accept-penalty", penalty_percent=20, max_attempts=2))
    # as_student reads only the client's database, for the key the shared server signs with.
    headers = as_student(SimpleNamespace(app=SimpleNamespace(state=SimpleNamespace(database=engine))), ana, class_id)
    name, _, value = headers["cookie"].partition("=")
    context = browser.new_context(viewport={"width": 1000, "height": 800}, device_scale_factor=1, locale="es-ES")
    try:
        context.add_cookies([{"name": name, "value": value, "url": server_url}])
        page = context.new_page()
        problems = []
        page.on("console", lambda message: message.type == "error" and problems.append(message.text))
        page.on("pageerror", lambda error: problems.append(f"page error: {error}"))
        page.goto(f"{server_url}{PAGE}?{SIZE}")
        wait_ready(page)
        submitter = page.locator("#exercise-submitter").inner_text()
        assert "Entregas como Ana Pérez." in submitter
        assert "Plazo: 15/03/2027 23:59:59 CET; después se acepta con un 20 % menos." in submitter
        assert "Intentos: 0 de 2." in submitter and "está cerrado para tu grupo" in submitter
        with page.expect_request(f"**/api/exercises/{EXERCISE}/submissions") as sent:
            page.locator("#exercise-submit").click()
        assert sent.value.all_headers().get("x-csrf-token") == headers["x-csrf-token"]
        page.wait_for_function("() => document.getElementById('exercise-submit-status').textContent !== ''")
        assert page.locator("#exercise-submit-status").inner_text() == (
            "No se ha podido entregar: Este ejercicio está cerrado para tu grupo: no admite entregas.")
        assert_no_blocking(axe_violations(page))
        assert [problem for problem in problems if "status of 403" not in problem] == []
    finally:
        context.close()
