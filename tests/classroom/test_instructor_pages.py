"""The instructor's pages: who may see them (every route refused without a real instructor
session), what they show (the students × exercises table, a cell's submissions), what
they change (classes, codes, PINs, exercise settings, under the CSRF token), the Moodle
CSV read back, and a re-grade through the real queue's bookkeeping."""

from __future__ import annotations

import csv
import io
import re
import time
from datetime import timedelta

import pytest
from fastapi.testclient import TestClient
from itsdangerous import URLSafeTimedSerializer

from server.classroom import classes, exercise_settings
from server.classroom.exercise_settings import ExerciseSettings
from server.classroom.sessions import INSTRUCTOR_COOKIE, INSTRUCTOR_SALT, INSTRUCTOR_SESSION_SECONDS, signing_key
from server.records import submission_store as store
from tests.classroom.test_class_submissions import DEADLINE, EXERCISE, SECOND, a_class, as_instructor, as_student, site, submit  # noqa: F401

CLASS_ROUTES = ["/instructor/classes/{c}", "/instructor/classes/{c}/grades.csv"]
PAGES = ["/instructor", *CLASS_ROUTES, "/instructor/students/{s}/exercises/" + EXERCISE, "/instructor/regrades/1"]
FORMS = ["/instructor/classes", "/instructor/classes/{c}/code", "/instructor/classes/{c}/joining",
         "/instructor/classes/{c}/students/{s}/pin", "/instructor/classes/{c}/exercises/" + EXERCISE,
         f"/instructor/exercises/{EXERCISE}/regrade"]
APIS = ["/api/instructor/regrades/1"]


def grade(client: TestClient, submission_id: str, score: int, minutes: int = 0) -> None:
    """A grader's result, stored as the queue stores it (no browser here)."""
    sent = store.find_submission(client.app.state.database, submission_id)
    store.add_grading(client.app.state.database, store.Grading(
        submission_id, submission_id, None, sent.submitted_at + timedelta(minutes=minutes), 0.5, "graded", score,
        score >= 80, None, [{"flip": 0.1, "score": score, "params": {}}], 0, None))


def forged_cookies(client: TestClient) -> list[dict[str, str]]:
    key = signing_key(client.app.state.database)
    genuine = URLSafeTimedSerializer(key, salt=INSTRUCTOR_SALT).dumps({"csrf": "i"})
    expired = URLSafeTimedSerializer(key, salt=INSTRUCTOR_SALT)
    expired_value = expired.dumps({"csrf": "i"})
    # Nine hours old: itsdangerous reads the time from the signature, so the clock is the signer's.
    real_time = time.time
    try:
        time.time = lambda: real_time() - INSTRUCTOR_SESSION_SECONDS - 3600
        expired_value = expired.dumps({"csrf": "i"})
    finally:
        time.time = real_time
    altered = genuine[:-2] + ("AA" if not genuine.endswith("AA") else "BB")
    other_key = URLSafeTimedSerializer(b"another site's key", salt=INSTRUCTOR_SALT).dumps({"csrf": "i"})
    return [{"cookie": f"{INSTRUCTOR_COOKIE}={value}", "x-csrf-token": "i"}
            for value in (altered, other_key, expired_value, "not-even-signed")]


def test_every_instructor_route_refuses_everyone_but_the_instructor(site):
    client, _ = site
    class_id, (ana,) = a_class(client, "al1")
    fill = {"c": class_id, "s": ana}
    strangers = [{}, as_student(client, ana, class_id), *forged_cookies(client)]
    for headers in strangers:
        for path in PAGES:
            answer = client.get(path.format(**fill), headers=headers, follow_redirects=False)
            assert answer.status_code == 303, (path, headers, answer.status_code)
            assert answer.headers["location"].startswith("/instructor/login?next=")
        for path in FORMS:
            answer = client.post(path.format(**fill), data={"csrf": headers.get("x-csrf-token", "")},
                                 headers=headers, follow_redirects=False)
            assert answer.status_code == 303 and "/instructor/login" in answer.headers["location"], path
        for path in APIS:
            assert client.get(path, headers=headers).status_code == 401
    # The real session passes (the page exists) …
    assert client.get("/instructor", headers=as_instructor(client)).status_code == 200


def test_a_change_without_the_token_is_refused(site):
    client, _ = site
    class_id, (ana,) = a_class(client, "al1")
    cookie = {"cookie": as_instructor(client)["cookie"]}
    for path in FORMS:
        for token in ({}, {"csrf": "wrong"}):
            answer = client.post(path.format(c=class_id, s=ana), data=token, headers=cookie, follow_redirects=False)
            assert answer.status_code == 403, path


def _instructor_post(client: TestClient, path: str, **fields):
    headers = as_instructor(client)
    return client.post(path, data={"csrf": headers["x-csrf-token"], **fields}, headers={"cookie": headers["cookie"]},
                       follow_redirects=False)


def test_the_table_shows_each_students_best_score_attempts_and_lateness(site):
    client, clock = site
    class_id, (ana, luis, eva) = a_class(client, "al1", "al2", "al3")
    exercise_settings.save(client.app.state.database, class_id, EXERCISE,
                           ExerciseSettings(deadline=DEADLINE, late_policy="accept-penalty", penalty_percent=50))
    clock.now = DEADLINE - SECOND
    first = submit(client, as_student(client, ana, class_id)).json()["id"]
    clock.now = DEADLINE + SECOND
    late = submit(client, as_student(client, ana, class_id)).json()["id"]
    grade(client, first, 60)
    grade(client, late, 100)  # 50 after the penalty: the on-time 60 is the best
    clock.now = DEADLINE - timedelta(hours=3)
    grade(client, submit(client, as_student(client, luis, class_id)).json()["id"], 95)
    page = client.get(f"/instructor?class={class_id}&sort={EXERCISE}&order=desc", headers=as_instructor(client))
    assert page.status_code == 200 and page.headers["cache-control"] == "no-store"
    rows = re.findall(r'<tr>\s*<td>(al\d)</td>.*?</tr>', page.text, re.S)
    assert rows == ["al2", "al1", "al3"]  # 95, 60, nothing
    ana_row = re.search(r"<td>al1</td>.*?</tr>", page.text, re.S).group(0)
    assert '<span class="grade-best">60</span>' in ana_row and "2 intentos" in ana_row and "fuera de plazo" in ana_row
    assert f'/instructor/students/{ana}/exercises/{EXERCISE}' in ana_row
    assert 'aria-sort="descending"' in page.text
    by_name = client.get(f"/instructor?class={class_id}&sort=name", headers=as_instructor(client)).text
    assert re.findall(r'<tr>\s*<td>(al\d)</td>', by_name) == ["al1", "al2", "al3"]
    only = client.get(f"/instructor?class={class_id}&exercise=mirror-clip", headers=as_instructor(client)).text
    assert "Transparencia" not in re.search(r"<thead>.*?</thead>", only, re.S).group(0)
    cell = client.get(f"/instructor/students/{ana}/exercises/{EXERCISE}", headers=as_instructor(client))
    assert cell.status_code == 200 and "Entrega 2" in cell.text and "Entrega 1" in cell.text
    assert "void main() {}" in cell.text and "con un 50 % de penalización: 50" in cell.text


def test_the_moodle_csv_carries_the_same_grades(site):
    client, _ = site
    class_id, (ana, luis) = a_class(client, "al1", "al2")
    grade(client, submit(client, as_student(client, ana, class_id)).json()["id"], 85)
    answer = client.get(f"/instructor/classes/{class_id}/grades.csv?identifier=university_id&delimiter=semicolon",
                        headers=as_instructor(client))
    assert answer.status_code == 200 and answer.content.startswith(b"\xef\xbb\xbf")
    rows = list(csv.reader(io.StringIO(answer.content.decode("utf-8-sig")), delimiter=";"))
    header, *body = rows
    column = next(i for i, title in enumerate(header) if title.startswith("Transparencia"))
    grades = {row[0]: row[column] for row in body}
    assert grades == {"al1": "8.50", "al2": "-"}  # 85 of 100 on a scale of 10; no submission: no grade
    assert answer.headers["content-disposition"] == (
        "attachment; filename=\"notas-VJ1221-A-2026-2027.csv\"; filename*=UTF-8''notas-VJ1221%20A-2026-2027.csv")
    assert client.get(f"/instructor/classes/{class_id}/grades.csv?identifier=phone",
                      headers=as_instructor(client)).status_code == 422
    by_email = client.get(f"/instructor/classes/{class_id}/grades.csv?identifier=email", headers=as_instructor(client))
    assert by_email.headers["x-left-out"] == "2"  # nobody gave an email: nobody can be matched by it
    page = client.get(f"/instructor/classes/{class_id}", headers=as_instructor(client)).text
    assert "Sin correo (no irán en el CSV por correo; sí por identificador): al1, al2." in page


def test_classes_codes_pins_and_settings_are_changed_from_the_forms(site):
    client, _ = site
    created = _instructor_post(client, "/instructor/classes", name="VJ1221 B", course_year="2026-2027")
    assert created.status_code == 303
    class_id = int(created.headers["location"].rsplit("/", 1)[1])
    page = client.get(created.headers["location"], headers=as_instructor(client)).text
    code = re.search(r'<code class="join-code">(\w{6})</code>', page).group(1)
    assert _instructor_post(client, f"/instructor/classes/{class_id}/code").status_code == 303
    assert code not in client.get(created.headers["location"], headers=as_instructor(client)).text
    assert _instructor_post(client, f"/instructor/classes/{class_id}/joining", open="0").status_code == 303
    saved = _instructor_post(client, f"/instructor/classes/{class_id}/exercises/{EXERCISE}", is_open="1",
                             deadline="2027-03-15T23:59:59", late_policy="refuse", max_attempts="3")
    assert saved.status_code == 303
    settings = exercise_settings.load(client.app.state.database, class_id, EXERCISE)
    assert settings.deadline == DEADLINE and settings.late_policy == "refuse" and settings.max_attempts == 3
    wrong = _instructor_post(client, f"/instructor/classes/{class_id}/exercises/{EXERCISE}", penalty_percent="300")
    assert wrong.status_code == 303 and "error=" in wrong.headers["location"]
    assert exercise_settings.load(client.app.state.database, class_id, EXERCISE) == settings  # nothing lost
    assert _instructor_post(client, "/instructor/classes", name="", course_year="").status_code == 422
    assert _instructor_post(client, "/instructor/classes/999/code").status_code == 404


def test_a_reset_pin_replaces_the_old_one(site):
    client, _ = site
    class_id, (ana,) = a_class(client, "al1")
    answer = _instructor_post(client, f"/instructor/classes/{class_id}/students/{ana}/pin")
    assert answer.status_code == 200
    pin = re.search(r"<code>(\d{6})</code>", answer.text).group(1)
    with client.app.state.database.connect() as connection:
        code = connection.execute(classes.classes.select()).first().join_code
    assert classes.join(client.app.state.database, code, "al1", "Ana", pin=pin).student_id == ana
    other_class, (luis,) = a_class(client, "al2")
    assert _instructor_post(client, f"/instructor/classes/{class_id}/students/{luis}/pin").status_code == 404


def test_a_regrade_counts_its_progress_and_the_changed_scores(site):
    client, _ = site
    class_id, (ana, luis) = a_class(client, "al1", "al2")
    ids = [submit(client, as_student(client, student, class_id)).json()["id"] for student in (ana, luis)]
    for submission_id, score in zip(ids, (40, 90)):
        grade(client, submission_id, score)
    started = _instructor_post(client, f"/instructor/exercises/{EXERCISE}/regrade")
    assert started.status_code == 303
    regrade_id = int(started.headers["location"].rsplit("/", 1)[1])
    progress = client.get(f"/api/instructor/regrades/{regrade_id}", headers=as_instructor(client)).json()
    assert (progress["total"], progress["done"], progress["finished"]) == (2, 0, False)
    pending = {task.id for task in client.app.state.queue.huey.pending()}
    assert {store.regrading_id(sid, regrade_id) for sid in ids} <= pending  # queued, behind the students'
    for submission_id, score in zip(ids, (70, 90)):  # what the graders would store
        regraded = store.regrading_id(submission_id, regrade_id)
        store.add_grading(client.app.state.database, store.Grading(
            regraded, submission_id, regrade_id, DEADLINE + timedelta(days=30), 0.5, "graded", score, True, None,
            [], 0, None))
    progress = client.get(f"/api/instructor/regrades/{regrade_id}", headers=as_instructor(client)).json()
    assert progress == {"id": regrade_id, "exercise": EXERCISE, "total": 2, "done": 2, "changed": 1, "finished": True}
    page = client.get(f"/instructor/regrades/{regrade_id}", headers=as_instructor(client)).text
    assert "han cambiado 1 de 2 notas" in page
    assert [g.score for g in store.history(client.app.state.database, ids[0])] == [40, 70]  # the earlier kept
    assert client.get(f"/api/submissions/{ids[0]}", headers=as_student(client, ana, class_id)).json()["result"][
        "score"] == 70


@pytest.mark.parametrize("path", ["/instructor/classes/abc", "/instructor/classes/999", "/instructor/regrades/999",
                                  "/instructor/students/999/exercises/x", "/instructor/classes/999/grades.csv"])
def test_unknown_ids_are_404s_or_422s_never_500s(site, path):
    client, _ = site
    assert client.get(path, headers=as_instructor(client)).status_code in (404, 422)


def test_a_class_named_in_any_script_downloads_its_csv(site):
    client, _ = site
    created = _instructor_post(client, "/instructor/classes", name="Gráficos Γ 图形 🎨", course_year="2026/27")
    class_id = int(created.headers["location"].rsplit("/", 1)[1])
    answer = client.get(f"/instructor/classes/{class_id}/grades.csv", headers=as_instructor(client))
    assert answer.status_code == 200
    assert answer.headers["content-disposition"] == (
        "attachment; filename=\"notas-Graficos-2026-27.csv\"; "
        "filename*=UTF-8''notas-Gr%C3%A1ficos%20%CE%93%20%E5%9B%BE%E5%BD%A2%20%F0%9F%8E%A8-2026%2F27.csv")
