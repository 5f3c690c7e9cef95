"""What a class of curious students tries, each as a test: guessing a classmate's PIN, a
class code or the instructor secret; old cookies after signing out; look-alike IDs; bodies
and inputs out of bounds; an anonymous flood of the grading queue; page data that breaks
out of its element; a forged Host header and X-Forwarded-For; a backup left readable.

The throttles, the sessions' revocation and the IDs' normalisation run on SQLite and on
PostgreSQL (the `engine` fixture of tests/records/test_database.py)."""

from __future__ import annotations

import json
import re
import stat
import unicodedata
import uuid
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime, timedelta, timezone
from typing import Iterator

import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient

from server.app import create_app
from server.classroom import classes
from server.classroom.sessions import INSTRUCTOR_COOKIE, STUDENT_COOKIE
from server.grading.queue import QUEUE_VARIABLE
from server.records.database import SQLITE_FILE
from server.records.storage import DATA_VARIABLE
from server.records.tables import students, submissions
from tests.classroom.test_class_submissions import Clock
from tests.records.test_database import engine, postgres_url  # noqa: F401 (fixtures: both engines)

SECRET = "a long enough instructor secret"
NOW = datetime(2027, 3, 1, 10, 0, tzinfo=timezone.utc)
SUBMIT = "/api/exercises/transparency-alpha/submissions"
LAB = ("150.128.97.10", 40000)  # the lab's one address, as the server sees it


class Site:
    """The app on one engine, with a clock the test moves, a client per computer, and the
    seconds each answer was held back (recorded, never slept)."""

    def __init__(self, app, clock: Clock):
        self.app, self.clock = app, clock
        self.held_back: list[float] = []

        async def record(seconds: float) -> None:
            self.held_back.append(seconds)

        app.state.sleep = record

    def computer(self, address: tuple[str, int] = LAB) -> TestClient:
        return TestClient(self.app, raise_server_exceptions=False, client=address)

    def later(self, **delta: float) -> None:
        self.clock.now += timedelta(**delta)


@pytest.fixture
def site(engine, tmp_path, monkeypatch) -> Iterator[Site]:  # noqa: F811 (the imported fixture)
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.setenv("REALISMO_INSTRUCTOR_SECRET", SECRET)
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    monkeypatch.delenv("REALISMO_SESSION_KEY", raising=False)
    clock = Clock(NOW)
    app = create_app(database_url=engine.url.render_as_string(hide_password=False), clock=clock)
    yield Site(app, clock)
    app.state.database.dispose()


def csrf_in(page: str) -> str:
    return re.search(r'name="csrf" value="([^"]+)"', page).group(1)


def new_class(site: Site) -> str:
    class_id = classes.create_class(site.app.state.database, "VJ1221 A", "2026-2027")
    with site.app.state.database.connect() as connection:
        return connection.execute(sa.select(classes.classes.c.join_code)
                                  .where(classes.classes.c.id == class_id)).scalar_one()


def join(client: TestClient, code: str, university_id: str = "al100001", pin: str = "", name: str = "Ana"):
    token = csrf_in(client.get("/join").text)
    return client.post("/join", data={"csrf": token, "code": code, "university_id": university_id, "name": name,
                                      "pin": pin})


def joined_pin(response) -> str:
    assert response.status_code == 200, response.text
    return re.search(r'<strong id="join-pin">(\d+)</strong>', response.text).group(1)


def wrong(pin: str, n: int = 1) -> str:
    return f"{(int(pin) + n) % 10 ** 6:06d}"


def sign_in(client: TestClient, secret: str = SECRET):
    token = csrf_in(client.get("/instructor/login").text)
    return client.post("/instructor/login", data={"secret": secret, "csrf": token}, follow_redirects=False)


def instructor_token(client: TestClient) -> str:
    return csrf_in(client.get("/instructor").text)


def student_count(site: Site) -> int:
    with site.app.state.database.connect() as connection:
        return connection.execute(sa.select(sa.func.count()).select_from(students)).scalar_one()


# Guessing PINs and codes.

def test_ten_wrong_pins_lock_the_student_even_with_the_right_pin(site):
    """The measured attack: a classmate's ID, the class code, and PIN after PIN. The tenth
    wrong one locks that student's PIN sign-in, the right PIN too, until the lock ends."""
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    attacker = site.computer()
    answers = []
    for n in range(1, 11):
        answers.append(join(attacker, code, pin=wrong(pin, n)).status_code)
        site.later(seconds=130)  # past each delay: only the count of wrong PINs is left to stop them
    assert answers == [401] * 10
    locked = join(attacker, code, pin=pin)
    assert locked.status_code == 429 and int(locked.headers["retry-after"]) > 3000
    assert "la entrada con PIN está bloqueada hasta el" in locked.text
    assert STUDENT_COOKIE not in locked.headers.get("set-cookie", "")
    owner = site.computer(("10.0.0.1", 1))  # the right PIN, from the student's own computer: locked as well
    assert join(owner, code, pin=pin).status_code == 429
    site.later(hours=1, seconds=1)
    assert join(owner, code, pin=pin).status_code == 200


def test_the_students_own_right_pin_does_not_shorten_the_next_lock(site):
    """An attacker who waits out each lock while the student signs in between would get ten
    guesses an hour again and again: each lock is twice the last until the instructor gives
    a new PIN, a right PIN in between or not (server/records/throttles.py: 245 guesses at most in a
    15-week semester)."""
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    attacker = site.computer()
    for lock_hours in (1, 2, 4):
        for n in range(1, 11):
            assert join(attacker, code, pin=wrong(pin, n)).status_code == 401
            site.later(seconds=130)
        owner = site.computer(("10.0.0.1", 1))  # the student, on another of the lab's computers each time
        locked = join(owner, code, pin=pin)
        assert locked.status_code == 429 and 3600 * lock_hours - 200 < int(locked.headers["retry-after"]) <= 3600 * lock_hours
        site.later(hours=lock_hours, seconds=1)
        assert join(owner, code, pin=pin).status_code == 200
    assert join(attacker, code, pin=wrong(pin, 1)).status_code == 401  # the count starts again, the doubling does not


def test_the_students_own_sign_ins_give_an_attacker_no_new_window(site):
    """Nine wrong PINs, then the student's own right one (the tenth try, and allowed): it
    takes its try back, so the attacker's next wrong PIN is the tenth and locks, for one
    hour (the right PIN made no lock of its own to double)."""
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    attacker = site.computer()
    for n in range(1, 10):
        assert join(attacker, code, pin=wrong(pin, n)).status_code == 401
        site.later(seconds=130)
    assert join(site.computer(("10.0.0.1", 1)), code, pin=pin).status_code == 200
    assert join(attacker, code, pin=wrong(pin, 10)).status_code == 401
    locked = join(site.computer(("10.0.0.1", 1)), code, pin=pin)
    assert locked.status_code == 429 and 3400 < int(locked.headers["retry-after"]) <= 3600


def test_a_student_who_signs_in_often_is_never_locked_nor_kept_waiting(site):
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    assert [join(site.computer(("10.0.0.1", 1)), code, pin=pin).status_code for _ in range(30)] == [200] * 30


def test_locks_doubled_past_any_semester_still_end_on_a_date(site):
    """The count of locks is never forgotten but by the instructor's new PIN: however many
    there are, the next lock (and every delay) is a date, not an overflow and a 500."""
    from server.records.tables import throttles

    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    with site.app.state.database.begin() as connection:
        connection.execute(throttles.insert().values(scope="pin-student", key="1", window_start=NOW, tries=9,
                                                     lockouts=60, blocked_until=None))
    attacker = site.computer()
    assert join(attacker, code, pin=wrong(pin)).status_code == 401
    locked = join(attacker, code, pin=pin)
    assert locked.status_code == 429 and int(locked.headers["retry-after"]) > 3600 * 24 * 365
    from server.records.throttles import CODE_BY_ADDRESS, Throttle
    assert Throttle("t", 60, free=0, first_delay=0.5, longest_delay=10).delay(5000) == 10
    assert CODE_BY_ADDRESS.delay(10 ** 6) == CODE_BY_ADDRESS.longest_delay


def test_each_wrong_pin_after_three_makes_the_next_wait_longer(site):
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    attacker = site.computer()
    for n in range(1, 4):
        assert join(attacker, code, pin=wrong(pin, n)).status_code == 401
    waits = []
    for n in range(4, 8):
        assert join(attacker, code, pin=wrong(pin, n)).status_code == 401
        refused = join(attacker, code, pin=wrong(pin, 20 + n))
        assert refused.status_code == 429 and "antes de probar otro" in refused.text
        waits.append(int(refused.headers["retry-after"]))
        site.later(seconds=waits[-1])
    assert waits == [2, 4, 8, 16]


def test_a_burst_of_wrong_pins_sent_at_once_checks_no_more_than_the_count_allows(site):
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    attackers = [site.computer() for _ in range(20)]
    tokens = [csrf_in(client.get("/join").text) for client in attackers]

    def guess(index: int) -> int:
        return attackers[index].post("/join", data={"csrf": tokens[index], "code": code, "university_id": "al100001",
                                                    "name": "x", "pin": wrong(pin, index + 1)}).status_code

    with ThreadPoolExecutor(8) as pool:
        statuses = list(pool.map(guess, range(20)))
    assert sorted(statuses) == [401] * 4 + [429] * 16  # three free tries and one delayed: the rest wait


def test_a_flood_of_pin_checks_does_not_hold_up_a_submission(site, monkeypatch):
    """Each PIN checked is a scrypt (75 ms of a core): a dozen wrong PINs sent at once, each
    stuck in its hash here, wait on the sign-in threads, not on those every other route's
    work runs on (a submission's). The guard is against the hang that was the bug."""
    import threading

    code = new_class(site)
    for n in range(12):
        joined_pin(join(site.computer((f"10.6.0.{n}", 1)), code, university_id=f"al6{n:02d}"))
    release, stuck = threading.Event(), threading.Semaphore(0)

    def hashing_forever(text: str, salt: bytes) -> bytes:
        stuck.release()
        release.wait(120)
        return b"not the PIN's"

    monkeypatch.setattr(classes, "_scrypt", hashing_forever)
    with site.computer() as client, ThreadPoolExecutor(13) as pool:
        token = csrf_in(client.get("/join").text)
        guesses = [pool.submit(client.post, "/join", data={"csrf": token, "code": code, "university_id": f"al6{n:02d}",
                                                          "name": "x", "pin": "000000"}) for n in range(12)]
        try:
            assert stuck.acquire(timeout=60)  # the sign-ins are hashing
            submitted = pool.submit(client.post, SUBMIT, json={"source": "void main() {}"})
            assert submitted.result(timeout=60).status_code == 202
        finally:
            release.set()
        assert [guess.result().status_code for guess in guesses] == [401] * 12


def test_the_instructors_pin_reset_unlocks_and_the_class_page_shows_who_is_locked(site):
    code = new_class(site)
    first = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    attacker = site.computer()
    for n in range(1, 11):
        join(attacker, code, pin=wrong(first, n))
        site.later(seconds=130)
    instructor = site.computer(("10.0.0.99", 1))
    assert sign_in(instructor).status_code == 303
    page = instructor.get("/instructor/classes/1?lang=en").text
    assert "PIN locked until" in page
    reset = instructor.post("/instructor/classes/1/students/1/pin", data={"csrf": instructor_token(instructor)})
    new_pin = re.search(r'<p class="pin" aria-label="PIN"><code>(\d{6})</code>', reset.text).group(1)
    assert "PIN locked until" not in instructor.get("/instructor/classes/1?lang=en").text
    assert join(site.computer(("10.0.0.1", 1)), code, pin=new_pin).status_code == 200


def test_the_locks_hold_across_a_restart_and_on_another_server(site, engine):  # noqa: F811
    code = new_class(site)
    pin = joined_pin(join(site.computer(("10.0.0.1", 1)), code))
    for n in range(1, 11):
        join(site.computer(), code, pin=wrong(pin, n))
        site.later(seconds=130)
    other = create_app(database_url=engine.url.render_as_string(hide_password=False), clock=site.clock)
    try:
        assert join(TestClient(other, client=LAB), code, pin=pin).status_code == 429
    finally:
        other.state.database.dispose()


def test_wrong_pins_from_one_address_are_answered_ever_later_and_a_right_one_at_once(site):
    """A lab shares one address: past 30 wrong PINs in an hour its wrong answers are held back
    (1 s, doubling to 10 s), but no student there is refused or kept waiting for a right PIN."""
    code = new_class(site)
    pins = [joined_pin(join(site.computer(("10.0.0.1", 1)), code, university_id=f"al2{i:05d}")) for i in range(12)]
    site.held_back.clear()
    attacker = site.computer()
    statuses = [join(attacker, code, university_id=f"al2{i % 12:05d}", pin=wrong(pins[i % 12], 1 + i // 12)).status_code
                for i in range(35)]
    assert statuses == [401] * 35  # three wrong each for 12 students, less one: no student waits yet
    assert site.held_back == [0.0] * 30 + [1.0, 2.0, 4.0, 8.0, 10.0]
    classmate = join(site.computer(), code, university_id="al200011", pin=pins[11])
    assert classmate.status_code == 200 and site.held_back[-1] == 0.0


def test_wrong_class_codes_from_one_address_are_answered_ever_later_and_a_right_one_at_once(site):
    code = new_class(site)
    guesser = site.computer()
    statuses = [join(guesser, f"{i:06d}".replace("0", "A").replace("1", "B")).status_code for i in range(23)]
    assert statuses == [400] * 23 and site.held_back == [0.0] * 20 + [1.0, 2.0, 4.0]
    assert join(guesser, code).status_code == 200 and site.held_back[-1] == 0.0


def test_new_records_from_one_address_past_a_class_are_answered_ever_later(tmp_path, monkeypatch):
    """Records made to fill the queue (each may have three submissions waiting): past 100 an
    hour from one address, each new one is answered later."""
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    site = Site(create_app(database_url=f"sqlite:///{tmp_path / SQLITE_FILE}", clock=Clock(NOW)), Clock(NOW))
    code = new_class(site)
    lab = site.computer()
    for i in range(102):
        lab.cookies.clear()
        assert join(lab, code, university_id=f"al6{i:05d}").status_code == 200
    assert site.held_back == [0.0] * 100 + [1.0, 2.0]


def test_a_short_instructor_secret_stops_the_server_and_says_why(tmp_path, monkeypatch):
    from server.site.settings import SettingsError

    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.setenv("REALISMO_INSTRUCTOR_SECRET", "short-secret")
    with pytest.raises(SettingsError, match="REALISMO_INSTRUCTOR_SECRET.*12 caracteres.*al menos 16"):
        create_app(database_url=f"sqlite:///{tmp_path / SQLITE_FILE}")


def test_python_m_server_refuses_a_short_secret(tmp_path):
    import subprocess
    import sys

    from server.site.paths import ROOT

    environment = {"PATH": "/usr/bin:/bin", DATA_VARIABLE: str(tmp_path), "REALISMO_INSTRUCTOR_SECRET": "1234"}
    done = subprocess.run([sys.executable, "-m", "server", "--port", "1", "--graders", "0"], cwd=ROOT,
                          env=environment, capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert "will not start" in done.stderr and "has 4 characters: it needs at least 16" in done.stderr
    assert "1234" not in done.stderr


# Sessions that can be revoked.

def test_an_instructor_cookie_copied_before_signing_out_is_a_signed_out_visitor(site):
    instructor = site.computer()
    sign_in(instructor)
    copied = instructor.cookies[INSTRUCTOR_COOKIE]
    token = instructor_token(instructor)
    instructor.post("/instructor/logout", data={"csrf": token})
    thief = site.computer(("10.0.0.66", 1))
    thief.cookies.set(INSTRUCTOR_COOKIE, copied)
    assert thief.get("/instructor", follow_redirects=False).status_code == 303
    made = thief.post("/instructor/classes", data={"csrf": token, "name": "x", "course_year": "2026"},
                      follow_redirects=False)
    assert made.status_code == 303 and made.headers["location"].startswith("/instructor/login")
    with site.app.state.database.connect() as connection:
        assert connection.execute(sa.select(sa.func.count()).select_from(classes.classes)).scalar_one() == 0


def test_closing_every_session_signs_the_instructor_out_on_every_computer(site):
    lab, office = site.computer(), site.computer(("10.0.0.99", 1))
    sign_in(lab)
    sign_in(office)
    assert lab.get("/instructor", follow_redirects=False).status_code == 200
    closed = office.post("/instructor/sessions/end", data={"csrf": instructor_token(office)}, follow_redirects=False)
    assert closed.status_code == 303 and closed.headers["location"] == "/instructor/login"
    for computer in (lab, office):
        assert computer.get("/instructor", follow_redirects=False).status_code == 303
    assert sign_in(office).status_code == 303 and office.get("/instructor").status_code == 200


def test_a_new_instructor_secret_ends_the_sessions_signed_in_with_the_old_one(site, engine, monkeypatch):  # noqa: F811
    from server import admin

    monkeypatch.delenv("REALISMO_INSTRUCTOR_SECRET")
    monkeypatch.setenv("REALISMO_DATABASE", engine.url.render_as_string(hide_password=False))
    instructor = site.computer()
    sign_in(instructor)
    assert admin.main(["new-instructor-secret"]) == 0
    assert instructor.get("/instructor", follow_redirects=False).status_code == 303


def test_a_changed_instructor_secret_variable_ends_the_sessions_signed_in_with_the_old_one(site, engine,  # noqa: F811
                                                                                          monkeypatch):
    """A REALISMO_INSTRUCTOR_SECRET changed after a leak: the servers started with the new one
    no longer take the cookies signed in with the old; restarted with the same one, they do."""
    instructor = site.computer()
    sign_in(instructor)
    url = engine.url.render_as_string(hide_password=False)

    def instructor_page(app) -> int:
        client = TestClient(app, raise_server_exceptions=False, client=LAB, cookies=instructor.cookies)
        status = client.get("/instructor", follow_redirects=False).status_code
        app.state.database.dispose()
        return status

    assert instructor_page(create_app(database_url=url, clock=site.clock)) == 200
    monkeypatch.setenv("REALISMO_INSTRUCTOR_SECRET", "another long instructor secret")
    assert instructor_page(create_app(database_url=url, clock=site.clock)) == 303
    assert instructor_page(create_app(database_url=url, clock=site.clock)) == 303


def as_student_submits(client: TestClient, token: str) -> dict:
    return client.post(SUBMIT, json={"source": "void main() {}"}, headers={"x-csrf-token": token}).json()


def student_token(client: TestClient) -> str:
    return csrf_in(re.search(r"<header.*?</header>", client.get("/").text, re.DOTALL).group(0))


def test_a_students_cookie_after_salir_or_a_pin_reset_submits_as_nobody(site):
    code = new_class(site)
    student = site.computer()
    pin = joined_pin(join(student, code))
    token, copied = student_token(student), student.cookies[STUDENT_COOKIE]
    assert as_student_submits(student, token)["kept"] is True
    student.post("/join/leave", data={"csrf": token})
    thief = site.computer()
    thief.cookies.set(STUDENT_COOKIE, copied)
    assert as_student_submits(thief, token)["kept"] is False  # anonymous: no class keeps it
    assert "Has entrado como" not in thief.get("/").text

    attacker = site.computer()  # one who got the PIN in: the instructor's reset ends their session
    join(attacker, code, pin=pin)
    stolen = student_token(attacker)
    assert as_student_submits(attacker, stolen)["kept"] is True
    instructor = site.computer(("10.0.0.99", 1))
    sign_in(instructor)
    instructor.post("/instructor/classes/1/students/1/pin", data={"csrf": instructor_token(instructor)})
    assert as_student_submits(attacker, stolen)["kept"] is False
    with site.app.state.database.connect() as connection:
        kept = connection.execute(sa.select(sa.func.count()).select_from(submissions)
                                  .where(submissions.c.student_id.is_not(None))).scalar_one()
    assert kept == 2


# Identities.

@pytest.mark.parametrize("look_alike", ["VICTIM02", "victim02 ", "ＶＩＣＴＩＭ０２", "Victim\uff102"])
def test_a_look_alike_id_is_the_same_student(site, look_alike):
    code = new_class(site)
    joined_pin(join(site.computer(("10.0.0.1", 1)), code, university_id="victim02"))
    asked = join(site.computer(), code, university_id=look_alike)
    assert asked.status_code == 401 and "Ese identificador ya está en el grupo" in asked.text
    assert student_count(site) == 1


@pytest.mark.parametrize("field, value", [
    ("university_id", "VICTIM02\u200b"), ("university_id", "\u202eVICTIM02"), ("university_id", "al\x001"),
    ("name", "Ana\x1b[2J"), ("name", "Ana\u202e"), ("name", "Ana\x00"), ("university_id", "al\u20601"),
])
def test_invisible_and_control_characters_are_refused_with_a_message(site, field, value):
    code = new_class(site)
    fields = {"university_id": "al100001", "name": "Ana", field: value}
    refused = join(site.computer(), code, **fields)
    assert refused.status_code == 400 and "caracteres invisibles o de control" in refused.text
    assert student_count(site) == 0


def test_the_instructor_sees_the_stored_and_the_typed_id_and_the_csv_holds_no_control_character(site):
    code = new_class(site)
    joined_pin(join(site.computer(), code, university_id="AL１００００1"))
    with site.app.state.database.begin() as connection:  # a record from before such names were refused
        connection.execute(students.insert().values(
            class_id=1, university_id="al9\x1b[31m", typed_university_id="al9\x1b[31m", name="Eve\u202e\x07",
            pin_hash=classes.hash_pin("000000"), joined_at=NOW))
    instructor = site.computer()
    sign_in(instructor)
    page = instructor.get("/instructor/classes/1").text
    assert "al100001" in page and "escrito «AL１００００1»" in page
    csv = instructor.get("/instructor/classes/1/grades.csv").content.decode("utf-8-sig")
    assert "al100001" in csv and "Eve" in csv
    assert not any(unicodedata.category(character) in ("Cc", "Cf") for character in csv.replace("\r\n", ""))


def test_simultaneous_first_joins_with_one_id_get_what_one_after_the_other_would(site):
    code = new_class(site)
    computers = [site.computer((f"10.0.1.{i}", 1)) for i in range(8)]
    tokens = [csrf_in(computer.get("/join").text) for computer in computers]

    def first_join(index: int) -> int:
        return computers[index].post("/join", data={"csrf": tokens[index], "code": code, "university_id": "al3",
                                                    "name": f"Student {index}"}).status_code

    with ThreadPoolExecutor(8) as pool:
        statuses = sorted(pool.map(first_join, range(8)))
    assert statuses == [200] + [401] * 7 and student_count(site) == 1


# Instructor input that used to give 500.

@pytest.mark.parametrize("field, value", [
    ("max_attempts", str(10 ** 30)), ("max_attempts", str(2 ** 63)), ("max_attempts", "1001"), ("max_attempts", "0"),
    ("max_attempts", "-1"), ("max_attempts", "1e3"), ("penalty_percent", str(2 ** 63)),
    ("deadline", "9999-12-31T23:59:59"), ("deadline", "0001-01-01T00:00:00"), ("opens_at", "1999-12-31T23:59:59"),
    ("deadline", "2101-01-01T00:00:00"), ("deadline", "not a date"),
])
def test_settings_out_of_range_are_refused_and_what_was_saved_stays(site, field, value):
    new_class(site)
    instructor = site.computer()
    sign_in(instructor)
    token = instructor_token(instructor)
    form = {"csrf": token, "is_open": "1", "deadline": "2027-03-15T23:59:59", "late_policy": "accept-marked",
            "penalty_percent": "0", "max_attempts": "5"}
    path = "/instructor/classes/1/exercises/transparency-alpha"
    assert instructor.post(path, data=form, follow_redirects=False).status_code == 303
    refused = instructor.post(path, data={**form, field: value}, follow_redirects=False)
    assert refused.status_code == 303 and "error=transparency-alpha" in refused.headers["location"]
    page = instructor.get(refused.headers["location"])
    assert page.status_code == 200 and "No se ha guardado (sigue lo que había)" in page.text
    assert 'name="max_attempts" value="5"' in page.text and 'value="2027-03-15T23:59:59"' in page.text
    assert instructor.get("/instructor?class=1").status_code == 200


# Page data.

def test_a_name_that_opens_a_comment_and_a_script_stays_inside_the_pages_json(site):
    name = "<!--<script>Ana</script>"
    code = new_class(site)
    student = site.computer()
    joined_pin(join(student, code, name=name))
    page = student.get("/exercises/transparency-alpha").text
    block = re.search(r'<script type="application/json" id="page-data">(.*?)</script>', page, re.DOTALL).group(1)
    assert "<" not in block and ">" not in block  # nothing the HTML parser could read as markup
    assert json.loads(block)["student"]["name"] == name


# Hosts, proxies, backups.

def test_a_forged_host_is_refused_and_redirects_never_leave_the_site(tmp_path, monkeypatch):
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    app = create_app(database_url=f"sqlite:///{tmp_path / SQLITE_FILE}")
    client = TestClient(app, raise_server_exceptions=False)
    refused = client.get("/instructor/", headers={"host": "evil.example"}, follow_redirects=False)
    assert refused.status_code == 400 and "evil" not in refused.headers.get("location", "")
    from server.site.settings import load_settings

    anywhere = create_app(database_url=f"sqlite:///{tmp_path / 'other.sqlite3'}",
                          settings=load_settings(allowed_hosts=["*"]))
    redirected = TestClient(anywhere).get("/instructor/", headers={"host": "evil.example"}, follow_redirects=False)
    assert redirected.status_code in (301, 307, 308) and redirected.headers["location"] == "/instructor"


def test_the_default_hosts_are_the_loopbacks(monkeypatch):
    from server.site.settings import LOOPBACK_HOSTS, load_settings

    monkeypatch.delenv("REALISMO_ALLOWED_HOSTS")
    assert load_settings().allowed_hosts == list(LOOPBACK_HOSTS)
    assert load_settings().trusted_proxies == []


def test_x_forwarded_for_counts_only_from_a_trusted_proxy(tmp_path, monkeypatch):
    """The same wrong codes, each claiming another address: one address to the throttle
    (the last ones held back), unless REALISMO_TRUSTED_PROXIES names the sender (a reverse
    proxy), when each is an address of its own."""
    from server.site.settings import load_settings

    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))

    def held_back(settings) -> list[float]:
        site = Site(create_app(database_url=f"sqlite:///{tmp_path / uuid.uuid4().hex}.sqlite3", settings=settings),
                    Clock(NOW))
        client = TestClient(site.app, client=("127.0.0.1", 5000))
        for i in range(22):
            client.headers["x-forwarded-for"] = f"10.9.{i}.1"
            assert join(client, "ZZZZZZ").status_code == 400
        return site.held_back

    assert held_back(load_settings()) == [0.0] * 20 + [1.0, 2.0]
    assert held_back(load_settings(trusted_proxies=["127.0.0.1"])) == [0.0] * 22


def test_every_sender_trusted_as_a_proxy_is_refused_at_start(monkeypatch):
    """`*` would let any client claim any address (uvicorn believes the leftmost one)."""
    from server.site.settings import SettingsError, load_settings

    monkeypatch.setenv("REALISMO_TRUSTED_PROXIES", "127.0.0.1, *")
    with pytest.raises(SettingsError, match="REALISMO_TRUSTED_PROXIES.*no puede ser «\\*».*cannot be «\\*»"):
        load_settings()


def test_a_backup_is_readable_by_its_owner_only(site, tmp_path):
    from server.records.backup import backup

    file = tmp_path / "copy.backup"
    backup(site.app.state.database.url.render_as_string(hide_password=False), file)
    assert stat.S_IMODE(file.stat().st_mode) == 0o600


# Bodies and echoes.

@pytest.fixture(scope="module")
def plain_client(tmp_path_factory) -> Iterator[TestClient]:
    data = tmp_path_factory.mktemp("bodies")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(DATA_VARIABLE, str(data))
        patch.delenv(QUEUE_VARIABLE, raising=False)
        app = create_app(database_url=f"sqlite:///{data / SQLITE_FILE}")
    with TestClient(app, raise_server_exceptions=False) as client:
        yield client


def post_routes(client: TestClient) -> list[str]:
    """A URL of every POST route, its path parameters filled with names that exist."""
    from tests.site.test_http import app_routes, is_mount

    fill = {"lesson": "ssao", "item_id": "1", "exercise_id": "transparency-alpha", "class_id": "1", "student_id": "1",
            "regrade_id": "1"}
    return [re.sub(r"\{(\w+)(?::\w+)?\}", lambda match: fill.get(match[1], "x"), route.path)
            for route in app_routes(client.app) if not is_mount(route) and "POST" in (route.methods or ())]


def test_every_post_route_refuses_a_body_over_a_mebibyte(plain_client):
    routes = post_routes(plain_client)
    assert "/api/quizzes/ssao/items/1/answer" in routes and "/join" in routes and len(routes) >= 12
    for path in routes:
        for content_type in ("application/json", "application/x-www-form-urlencoded"):
            for body in (b"x" * (2 << 20), (b"x" * 65536 for _ in range(32))):  # with a length, and streamed
                refused = plain_client.post(path, content=body, headers={"content-type": content_type})
                # A submission not sent as JSON is refused on its headers (415), its body unread.
                on_headers = path == SUBMIT and content_type != "application/json"
                if isinstance(body, bytes) or (path.startswith("/api/") and not on_headers):
                    assert refused.status_code == 413, (path, content_type, refused.status_code)
                    assert "1024 KB at most" in refused.json()["detail"] or "64 KB" in refused.json()["detail"]
                else:  # a route that refuses on its headers (no session, a form sent JSON) reads no body
                    assert refused.status_code < 500, (path, refused.status_code)


def refused_after(port: int, headers: str, body_chunks) -> tuple[bytes, int]:
    """What a real server (uvicorn) answers to a request whose body is sent chunk by chunk,
    and how many body bytes had gone out when the answer came."""
    import select
    import socket

    with socket.create_connection(("127.0.0.1", port)) as connection:
        connection.sendall(headers.encode())
        sent = 0
        for chunk in body_chunks:
            if select.select([connection], [], [], 0)[0]:
                break
            try:
                connection.sendall(chunk)
            except (BrokenPipeError, ConnectionResetError):
                break
            sent += len(chunk)
        connection.settimeout(30)
        answer = b""
        try:
            while chunk := connection.recv(65536):  # until the server closes: it does not wait for the rest
                answer += chunk
        except ConnectionResetError:  # closed with the body's rest unread: what came before it stays
            pass
        return answer, sent


def test_a_real_server_answers_413_before_taking_the_body(tmp_path, monkeypatch):
    """100 MB to the quiz route, with a Content-Length and chunked without one: the answer
    comes before the body has gone (the measured attack took 100 MB in 1.9 s)."""
    from server.local_site import live_server

    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    path = "/api/quizzes/ssao/items/1/answer"
    with live_server() as url:
        port = int(url.rsplit(":", 1)[1])
        declared = (f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                    f"Content-Length: {100 << 20}\r\n\r\n")
        answer, sent = refused_after(port, declared, [])  # no byte of the body: the answer comes all the same
        assert answer.startswith(b"HTTP/1.1 413"), answer[:40]
        chunked = (f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                   "Transfer-Encoding: chunked\r\n\r\n")
        answer, sent = refused_after(port, chunked, (b"10000\r\n" + b"x" * 65536 + b"\r\n" for _ in range(1600)))
        # Past the cap, only what the two sockets' buffers hold on the loopback (a few MB), not the 100 MB.
        assert answer.startswith(b"HTTP/1.1 413") and sent < (16 << 20), (answer[:40], sent)
        assert b"The request is too large" in answer


MARKER = "Ω" * 5000  # what a request sends; no answer may quote more than 200 characters of it


def quoted(text: str) -> int:
    """The longest run of the marker's character in `text`."""
    return max((len(run) for run in re.findall("Ω+", text)), default=0)


def test_no_refusal_quotes_more_than_200_characters_of_what_was_sent(plain_client):
    client = plain_client
    answers = [
        client.post("/api/quizzes/ssao/items/1/answer", json={"text": MARKER * 2}),
        client.post("/api/quizzes/ssao/items/1/answer", json={MARKER: 1, "choice": MARKER}),
        client.post("/api/quizzes/ssao/items/1/answer", content=f'{{"text": "{MARKER}'.encode(),
                    headers={"content-type": "application/json"}),
        client.get(f"/api/quizzes/ssao?lang={MARKER}"),
        client.get(f"/{MARKER}"),
        client.get(f"/demos/{MARKER}"),
        client.get(f"/exercises/{MARKER}"),
        client.get(f"/quizzes/{MARKER}"),
        client.get(f"/?lang={MARKER}"),
        client.get(f"/join?code={MARKER}"),
        client.post("/join", data={"csrf": "x", "code": MARKER, "name": MARKER}),
        join(client, MARKER, university_id=MARKER, name=MARKER),
        client.post(SUBMIT, json={"source": 12, MARKER: MARKER}),
        client.get(f"/api/submissions/{MARKER}"),
        client.get(f"/api/ssao/reference?radius={MARKER}"),
    ]
    for answer in answers:
        assert answer.status_code < 500 and quoted(answer.text) <= 200, (answer.url, answer.status_code,
                                                                         quoted(answer.text))


# The anonymous share of the grading queue.

def test_fresh_cookies_do_not_lift_an_addresses_cap_and_a_class_student_still_gets_in(site, monkeypatch):
    monkeypatch.setenv("REALISMO_MAX_PENDING_ADDRESS", "30")
    code = new_class(site)
    flood = site.computer()
    accepted = 0
    for _ in range(40):
        flood.cookies.set("realismo_client", uuid.uuid4().hex)
        accepted += flood.post(SUBMIT, json={"source": "void main() {}"}).status_code == 202
    assert accepted == 30
    refused = flood.post(SUBMIT, json={"source": "void main() {}"})
    assert refused.status_code == 429 and refused.json()["message"]["key"] == "grading.busy-address"
    student = site.computer()
    joined_pin(join(student, code))
    answer = student.post(SUBMIT, json={"source": "void main() {}"}, headers={"x-csrf-token": student_token(student)})
    assert answer.status_code == 202 and answer.json()["kept"] is True


def test_anonymous_visitors_fill_at_most_their_share_of_the_queue(site, monkeypatch):
    monkeypatch.setenv("REALISMO_MAX_QUEUE", "10")
    code = new_class(site)
    statuses = [site.computer((f"10.1.0.{i}", 1)).post(SUBMIT, json={"source": "void main() {}"}).status_code
                for i in range(8)]
    assert statuses == [202] * 5 + [503] * 3
    refused = site.computer(("10.1.1.1", 1)).post(SUBMIT, json={"source": "void main() {}"})
    assert refused.json()["message"]["key"] == "grading.busy-anonymous" and int(refused.headers["retry-after"]) > 0
    for i in range(5):  # the rest of the queue is the class's
        student = site.computer((f"10.2.0.{i}", 1))
        joined_pin(join(student, code, university_id=f"al4{i}"))
        answer = student.post(SUBMIT, json={"source": "void main() {}"}, headers={"x-csrf-token": student_token(student)})
        assert answer.status_code == 202, answer.text


def test_another_sites_form_cannot_queue_a_grading(site):
    """A cross-site form can post text/plain that reads as JSON, with no preflight: a
    submission is JSON (as the exercise page sends it) or a 415, and nothing is stored."""
    for content_type in ("text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x"):
        refused = site.computer().post(SUBMIT, content=b'{"source": "void main() {}"}',
                                       headers={"content-type": content_type})
        assert refused.status_code == 415 and "application/json" in refused.json()["detail"]
    assert site.computer().post(SUBMIT, content=b'{"source": "void main() {}"}',
                                headers={"content-type": "Application/JSON; charset=utf-8"}).status_code == 202
    with site.app.state.database.connect() as connection:
        assert connection.execute(sa.select(sa.func.count()).select_from(submissions)).scalar_one() == 1


def test_a_nul_character_is_a_422_in_both_languages_on_either_database(site):
    """PostgreSQL's text cannot hold U+0000 (SQLite's can): a source, a quiz answer or a
    class's name with one is refused with a sentence before it reaches the database, and
    nothing is stored."""
    code = new_class(site)
    student = site.computer()
    joined_pin(join(student, code))
    token = student_token(student)
    source = student.post(SUBMIT, json={"source": "void main() {}\u0000"}, headers={"x-csrf-token": token})
    assert source.status_code == 422 and "U+0000" in source.json()["detail"]
    anonymous = site.computer(("10.5.0.1", 1)).post(SUBMIT, json={"source": "\u0000"})
    assert anonymous.status_code == 422
    answer = student.post("/api/quizzes/ssao/items/flat-floor/answer", json={"text": "a\u0000b"},
                          headers={"x-csrf-token": token})
    assert answer.status_code == 422 and "U+0000" in answer.json()["detail"]
    page = student.get("/quizzes/ssao?lang=en").text
    form = student.post("/quizzes/ssao/flat-floor?lang=en", data={"text": "a\x00b", "csrf": csrf_in(page)})
    assert form.status_code == 422
    with site.app.state.database.connect() as connection:
        assert connection.execute(sa.select(sa.func.count()).select_from(submissions)).scalar_one() == 0
    instructor = site.computer(("10.0.0.99", 1))
    assert sign_in(instructor).status_code == 303
    for name, course_year in (("VJ1221\x00B", "2026-2027"), ("VJ1221 B", "2026\x00")):
        made = instructor.post("/instructor/classes", data={"csrf": instructor_token(instructor), "name": name,
                                                            "course_year": course_year})
        assert made.status_code == 422 and "invisible" in made.text, made.text[-500:]


def test_old_anonymous_submissions_and_their_images_are_deleted_and_the_class_ones_kept(site, tmp_path):
    from server import admin
    from server.records import submission_store as store

    code = new_class(site)
    student = site.computer()
    joined_pin(join(student, code))
    kept = student.post(SUBMIT, json={"source": "void main() {}"}, headers={"x-csrf-token": student_token(student)})
    old = site.computer(("10.3.0.1", 1)).post(SUBMIT, json={"source": "// old"}).json()["id"]
    site.later(days=8)
    recent = site.computer(("10.3.0.2", 1)).post(SUBMIT, json={"source": "// recent"}).json()["id"]
    for submission_id in (old, recent, kept.json()["id"]):
        store.add_grading(site.app.state.database, store.Grading(
            submission_id, submission_id, None, site.clock.now, 0.5, "graded", 90, True, None, [], 1, None))
        (tmp_path / "results" / submission_id).mkdir(parents=True)
        (tmp_path / "results" / submission_id / "image-0.png").write_bytes(b"\x89PNG")
    removed = admin.prune_anonymous(site.app.state.database, tmp_path, 7, site.clock.now)
    assert list(removed) == [old] and removed[old].files == 1
    assert not (tmp_path / "results" / old).exists() and (tmp_path / "results" / recent).is_dir()
    assert store.find_submission(site.app.state.database, old) is None
    assert store.latest_grading(site.app.state.database, old) is None
    assert store.find_submission(site.app.state.database, kept.json()["id"]) is not None


# What a locked student sees, in Chromium.

@pytest.mark.parametrize("size", [(1280, 720), (390, 844)])
def test_a_locked_student_is_told_until_when_in_both_languages_and_the_page_passes_axe(browser, tmp_path,
                                                                                     monkeypatch, size):
    from server.local_site import live_server
    from server.records.database import create_database_engine
    from server.records.throttles import PIN_BY_STUDENT
    from tests.site.test_accessibility import assert_no_blocking, axe_violations

    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    with live_server() as url:
        database = create_database_engine(f"sqlite:///{tmp_path / SQLITE_FILE}")
        classes.create_class(database, "VJ1221 A", "2026-2027")
        with database.connect() as connection:
            code = connection.execute(sa.select(classes.classes.c.join_code)).scalar_one()
        joined = classes.join(database, code, "al500001", "Ana")
        now = datetime.now(timezone.utc)
        for n in range(PIN_BY_STUDENT.lock_after):  # ten wrong PINs, spread over the last minutes
            assert PIN_BY_STUDENT.take(database, str(joined.student_id), now - timedelta(minutes=30 - 2 * n)) is None
        database.dispose()
        context = browser.new_context(viewport={"width": size[0], "height": size[1]}, locale="es-ES")
        page = context.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.on("console", lambda message: message.type == "error" and "status of 429" not in message.text
                and errors.append(message.text))
        try:
            for lang, message in (("es", "la entrada con PIN está bloqueada hasta el"),
                                  ("en", "signing in with a PIN is locked until")):
                page.goto(f"{url}/join?code={code}&lang={lang}")
                page.fill("#join-university_id", "al500001")
                page.fill("#join-name", "Ana")
                page.fill("#join-pin", joined.pin)
                with page.expect_navigation() as navigation:
                    page.click("button[type=submit]")
                assert navigation.value.status == 429
                error = page.inner_text("#join-pin-error")
                assert message in error and re.search(r"\d{2}/\d{2}/\d{4} \d{2}:\d{2}:\d{2} CES?T", error), error
                assert re.search(r"(\d+) min", error) and page.get_attribute("#join-pin", "aria-invalid") == "true"
                page.wait_for_function("() => document.activeElement.id === 'join-pin'")  # autofocus, at a frame
                assert_no_blocking(axe_violations(page))
                assert page.evaluate("() => document.documentElement.scrollWidth") == size[0]
            assert errors == []
        finally:
            context.close()


def test_the_server_itself_deletes_old_anonymous_submissions_when_it_starts(site):
    """As it does once a day after: nobody has to remember `admin prune`."""
    from server.records import submission_store as store

    old = site.computer(("10.4.0.1", 1)).post(SUBMIT, json={"source": "// a week and a day old"}).json()["id"]
    site.later(days=8)
    recent = site.computer(("10.4.0.2", 1)).post(SUBMIT, json={"source": "// today's"}).json()["id"]
    with TestClient(site.app):  # a start: the lifespan runs
        assert store.find_submission(site.app.state.database, old) is None
        assert store.find_submission(site.app.state.database, recent) is not None
