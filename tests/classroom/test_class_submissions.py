"""A class's submissions: whose they are (404 to anyone else), the class's settings (closed,
not yet open, deadlines under each late policy, attempts), judged by a clock the test sets."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from datetime import datetime, timedelta, timezone
from typing import Iterator

import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient
from itsdangerous import URLSafeTimedSerializer

from server.app import create_app
from server.classroom import classes, exercise_settings
from server.classroom.exercise_settings import ExerciseSettings, SubmissionRefused
from server.classroom.sessions import (
    INSTRUCTOR_COOKIE,
    INSTRUCTOR_SALT,
    STUDENT_COOKIE,
    STUDENT_SALT,
    instructor_version,
    signing_key,
)
from server.grading.queue import QUEUE_VARIABLE
from server.records import submission_store as store
from server.records.database import SQLITE_FILE, migrate
from server.records.storage import DATA_VARIABLE
from server.records.tables import students
from tests.records.test_database import engine, postgres_url  # noqa: F401 (fixtures: both engines)

EXERCISE = "transparency-alpha"
OTHER_EXERCISE = "mirror-clip"
SUBMIT = f"/api/exercises/{EXERCISE}/submissions"
DEADLINE = datetime(2027, 3, 15, 22, 59, 59, tzinfo=timezone.utc)  # 23:59:59 in Madrid (CET)
SECOND = timedelta(seconds=1)


class Clock:
    """The time the server judges by: set by the test, never slept for."""

    def __init__(self, now: datetime):
        self.now = now

    def __call__(self) -> datetime:
        return self.now


@pytest.fixture
def site(tmp_path, monkeypatch) -> Iterator[tuple[TestClient, Clock]]:
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    clock = Clock(DEADLINE - timedelta(days=1))
    app = create_app(database_url=f"sqlite:///{tmp_path / SQLITE_FILE}", clock=clock)
    with TestClient(app, raise_server_exceptions=False) as client:
        yield client, clock


def _signed(client: TestClient, salt: str, payload: dict) -> str:
    return URLSafeTimedSerializer(signing_key(client.app.state.database), salt=salt).dumps(payload)


def as_student(client: TestClient, student_id: int, class_id: int) -> dict[str, str]:
    """The headers of that student's requests: their session cookie (of their session's
    current version) and its CSRF token."""
    token = f"token-{student_id}"
    with client.app.state.database.connect() as connection:
        version = connection.execute(sa.select(students.c.session_version)
                                     .where(students.c.id == student_id)).scalar() or 0  # 0: a student who is not there
    cookie = _signed(client, STUDENT_SALT, {"student": student_id, "class": class_id, "csrf": token,
                                            "version": version})
    return {"cookie": f"{STUDENT_COOKIE}={cookie}", "x-csrf-token": token}


def as_instructor(client: TestClient) -> dict[str, str]:
    payload = {"csrf": "i", "version": instructor_version(client.app.state.database)}
    return {"cookie": f"{INSTRUCTOR_COOKIE}={_signed(client, INSTRUCTOR_SALT, payload)}", "x-csrf-token": "i"}


def a_class(client: TestClient, *students: str) -> tuple[int, list[int]]:
    database = client.app.state.database
    class_id = classes.create_class(database, "VJ1221 A", "2026-2027")
    with database.connect() as connection:
        code = connection.execute(classes.classes.select().where(classes.classes.c.id == class_id)).first().join_code
    return class_id, [classes.join(database, code, university_id, university_id).student_id for university_id in students]


def one_student(engine) -> tuple[int, int]:
    """A migrated database with one class and one student in it: their ids."""
    migrate(engine)
    class_id = classes.create_class(engine, "VJ1221 A", "2026-2027")
    with engine.connect() as connection:
        code = connection.execute(classes.classes.select()).first().join_code
    return class_id, classes.join(engine, code, "al1", "Ana").student_id


def submit(client: TestClient, headers: dict[str, str]):
    return client.post(SUBMIT, json={"source": "void main() {}"}, headers=headers)


def test_a_students_submission_and_images_are_theirs_and_the_instructors_only(site):
    client, _ = site
    class_id, (ana, luis) = a_class(client, "al1", "al2")
    answer = submit(client, as_student(client, ana, class_id))
    assert answer.status_code == 202 and answer.json()["kept"] is True
    submission = answer.json()["id"]
    status = f"/api/submissions/{submission}"
    assert client.get(status, headers=as_student(client, ana, class_id)).status_code == 200
    assert client.get(status, headers=as_instructor(client)).status_code == 200
    for stranger in (as_student(client, luis, class_id), {}, {"cookie": f"{STUDENT_COOKIE}=forged"}):
        refused = client.get(status, headers=stranger)
        assert refused.status_code == 404 and refused.json() == {"detail": "no such submission"}  # as if unknown
        assert client.get(f"{status}/image/0.png", headers=stranger).status_code == 404
    unknown = client.get(f"/api/submissions/{'0' * 32}", headers=as_student(client, luis, class_id))
    assert unknown.status_code == refused.status_code and unknown.json() == refused.json()
    # Stored under Ana, counted against Ana.
    assert store.find_submission(client.app.state.database, submission).student_id == ana


def test_an_anonymous_submission_is_kept_for_no_class(site):
    client, _ = site
    answer = submit(client, {})
    assert answer.status_code == 202 and answer.json()["kept"] is False
    assert store.find_submission(client.app.state.database, answer.json()["id"]).student_id is None
    assert client.get(f"/api/submissions/{answer.json()['id']}").status_code == 200


def test_a_students_submission_needs_their_csrf_token(site):
    client, _ = site
    class_id, (ana,) = a_class(client, "al1")
    headers = as_student(client, ana, class_id)
    for token in (None, "", "token-999"):
        sent = {"cookie": headers["cookie"], **({"x-csrf-token": token} if token is not None else {})}
        refused = submit(client, sent)
        assert refused.status_code == 403 and "no viene de este sitio" in refused.json()["detail"]
    assert store.ungraded(client.app.state.database) == []


@pytest.mark.parametrize("policy", ["accept-marked", "accept-penalty", "refuse"])
def test_one_second_before_the_deadline_is_on_time_and_one_after_is_late(site, policy):
    client, clock = site
    class_id, (ana,) = a_class(client, "al1")
    exercise_settings.save(client.app.state.database, class_id, EXERCISE,
                           ExerciseSettings(deadline=DEADLINE, late_policy=policy, penalty_percent=30))
    headers = as_student(client, ana, class_id)
    clock.now = DEADLINE - SECOND
    on_time = submit(client, headers)
    assert on_time.status_code == 202 and (on_time.json()["late"], on_time.json()["penalty_percent"]) == (False, 0)
    clock.now = DEADLINE
    assert submit(client, headers).json()["late"] is False  # the deadline's own second is still on time
    clock.now = DEADLINE + SECOND
    late = submit(client, headers)
    if policy == "refuse":
        assert late.status_code == 403
        assert late.json()["message"] == {"key": "submission.too-late", "values": {"deadline": "15/03/2027 23:59:59 CET"}}
        assert "no admite entregas tardías" in late.json()["detail"]
    else:
        assert late.status_code == 202 and late.json()["late"] is True
        assert late.json()["penalty_percent"] == (30 if policy == "accept-penalty" else 0)
        stored = store.find_submission(client.app.state.database, late.json()["id"])
        assert (stored.late, stored.penalty_percent) == (True, late.json()["penalty_percent"])


def test_a_closed_or_not_yet_open_exercise_refuses_and_keeps_nothing(site):
    client, clock = site
    class_id, (ana,) = a_class(client, "al1")
    database = client.app.state.database
    headers = as_student(client, ana, class_id)
    exercise_settings.save(database, class_id, EXERCISE, ExerciseSettings(is_open=False))
    closed = submit(client, headers)
    assert closed.status_code == 403 and closed.json()["message"]["key"] == "submission.closed"
    assert "está cerrado" in closed.json()["detail"] and "is closed" in closed.json()["detail"]
    opens = datetime(2027, 7, 1, 8, 0, tzinfo=timezone.utc)  # 10:00 in Madrid (CEST)
    exercise_settings.save(database, class_id, EXERCISE, ExerciseSettings(opens_at=opens))
    clock.now = opens - SECOND
    early = submit(client, headers)
    assert early.status_code == 403 and early.json()["message"]["values"] == {"opens": "01/07/2027 10:00:00 CEST"}
    clock.now = opens
    assert submit(client, headers).status_code == 202
    assert len(store.ungraded(database)) == 1  # only the one accepted
    # Another class's settings are not this one's.
    other_class, (luis,) = a_class(client, "al2")
    exercise_settings.save(database, class_id, EXERCISE, ExerciseSettings(is_open=False))
    assert submit(client, as_student(client, luis, other_class)).status_code == 202


def test_the_attempts_are_counted_per_student_and_exercise(site):
    client, _ = site
    class_id, (ana, luis) = a_class(client, "al1", "al2")
    exercise_settings.save(client.app.state.database, class_id, EXERCISE, ExerciseSettings(max_attempts=2))
    for _ in range(2):
        assert submit(client, as_student(client, ana, class_id)).status_code == 202
    third = submit(client, as_student(client, ana, class_id))
    assert third.status_code == 403 and third.json()["message"] == {
        "key": "submission.no-attempts-left", "values": {"attempts": 2}}
    assert submit(client, as_student(client, luis, class_id)).status_code == 202
    other = client.post(f"/api/exercises/{OTHER_EXERCISE}/submissions", json={"source": "x"},
                        headers=as_student(client, ana, class_id))
    assert other.status_code == 202


def test_the_last_attempt_cannot_be_taken_twice_at_once(engine):
    """Eight submissions at the same moment for one remaining attempt: exactly one is stored."""
    class_id, ana = one_student(engine)
    exercise_settings.save(engine, class_id, EXERCISE, ExerciseSettings(max_attempts=1))
    now = datetime.now(timezone.utc)

    def attempt(number: int) -> bool:
        submission = store.Submission(f"{number:032x}", EXERCISE, ana, f"student:{ana}", "x", now, number, False, 0)
        try:
            store.add_submission(engine, submission, lambda connection: exercise_settings.admit(
                connection, ana, class_id, EXERCISE, now))
        except SubmissionRefused:
            return False
        return True

    with ThreadPoolExecutor(max_workers=8) as pool:
        accepted = list(pool.map(attempt, range(8)))
    assert accepted.count(True) == 1


def test_settings_are_checked_when_made():
    for wrong in ({"late_policy": "accept-late"}, {"penalty_percent": 120}, {"max_attempts": 0},
                  {"deadline": datetime(2027, 1, 1)}):
        with pytest.raises(ValueError):
            ExerciseSettings(**wrong)
