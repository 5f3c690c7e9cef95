"""The submission API and the grading queue: refusals and limits, a real grading end to end,
20 at once while the server keeps answering, a busy machine that defers instead of failing,
and a SIGKILL that loses nothing and grades nothing twice.

The end-to-end tests run `python -m server` as a subprocess with its own REALISMO_DATA: the
server, its embedded Huey consumer and its graders' Chromium, exactly as deployed (and, after
the SIGKILL, `python -m server.grading.grader` beside it).
"""

from __future__ import annotations

import signal
import time
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterator

import httpx2
import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient

from server.app import create_app
from server.exercises.exercise import load_exercises
from server.grading import queue as grading_queue
from server.grading.grade import MAX_SOURCE_BYTES, GradeResult, Overloaded
from server.grading.queue import QUEUE_VARIABLE, GradingQueue
from server.grading.routes import CLIENT_COOKIE
from server.records.database import SQLITE_FILE, create_database_engine, migrate
from server.records.storage import DATA_VARIABLE
from server.records.tables import gradings, submissions
from server.site.png import decode_png
from tests.grading.test_grading import ENDLESS
from tools.live_server import grader_process, server_process

EXERCISES = load_exercises()
EXERCISE = EXERCISES["transparency-alpha"]  # the first exercise written, 3 configurations at 256×192
SUBMIT = f"/api/exercises/{EXERCISE.id}/submissions"
GRADE_SECONDS = 600  # a guard against a grader that hangs, never a speed test (tools/bench_grading.py measures)


def queue_in(data: Path) -> GradingQueue:
    """The queue of a server whose data directory is `data`: its database, migrated, and its SQLite queue."""
    database = create_database_engine(f"sqlite:///{data / SQLITE_FILE}")
    migrate(database, data)
    return GradingQueue(EXERCISES, database, data=data, url="")


def stored_ids(data: Path) -> list[str]:
    with create_database_engine(f"sqlite:///{data / SQLITE_FILE}").connect() as connection:
        return list(connection.execute(sa.select(submissions.c.id)).scalars())


@pytest.fixture
def client(tmp_path, monkeypatch) -> Iterator[TestClient]:
    """The app in this process with no grader: what the routes answer, not what grading does."""
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    monkeypatch.delenv(QUEUE_VARIABLE, raising=False)
    with TestClient(create_app(), raise_server_exceptions=False) as test_client:
        yield test_client


def test_sources_over_64_kb_are_refused(client, tmp_path):
    at_limit = "é" * (MAX_SOURCE_BYTES // 2)  # two bytes each in UTF-8: the limit is in bytes
    accepted = client.post(SUBMIT, json={"source": at_limit})
    assert accepted.status_code == 202, accepted.text
    refused = client.post(SUBMIT, json={"source": at_limit + "x"})
    assert refused.status_code == 413
    detail = refused.json()["detail"]
    assert detail.startswith("El código pasa de 64 KB / The code is over 64 KB") and "65537 bytes" in detail
    # A body far larger than any submission is refused on its length, or while it streams in.
    json_type = {"content-type": "application/json"}
    assert client.post(SUBMIT, content=b"x" * (2 << 20), headers=json_type).status_code == 413
    assert client.post(SUBMIT, content=(b"x" * 65536 for _ in range(32)), headers=json_type).status_code == 413
    assert stored_ids(tmp_path) == [accepted.json()["id"]]  # nothing refused was kept


@pytest.mark.parametrize(
    "body",
    [b"", b"{", b"[]", b'"void main() {}"', b"{}", b'{"source": null}', b'{"source": 12}',
     b'{"source": ["x"]}', b'{"code": "void main() {}"}', b'{"source": "\\ud800"}',
     b"[" * 100_000, b'{"source": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"],
    ids=lambda body: body[:24].decode(errors="replace"),
)
def test_malformed_submissions_are_422(client, body):
    response = client.post(SUBMIT, content=body, headers={"content-type": "application/json"})
    assert response.status_code == 422 and "source" in response.json()["detail"]


def test_unknown_exercises_submissions_and_images_are_404(client):
    accepted = client.post(SUBMIT, json={"source": "void main() {}"}).json()
    assert accepted["status"] == "queued" and accepted["position"] == 0
    submission = accepted["id"]
    assert client.get(f"/api/submissions/{submission}").json() == {"id": submission, "status": "queued", "position": 0}
    assert client.post("/api/exercises/no-such-exercise/submissions", json={"source": "x"}).status_code == 404
    for path in [
        "/api/submissions/" + "0" * 32,  # well formed, never acknowledged
        "/api/submissions/" + submission.upper(),
        "/api/submissions/" + submission[:-1],
        "/api/submissions/" + submission + "0",
        "/api/submissions/..%2F..%2Fsubmissions%2F" + submission,
        "/api/submissions/%2E%2E",
        f"/api/submissions/{submission}/image/0.png",  # not graded yet
        f"/api/submissions/{submission}/solution/0.png",
        f"/api/submissions/{submission}/image/-1.png",
        f"/api/submissions/{submission}/image/00.png",
        f"/api/submissions/{submission}/..%2F..%2F..%2Fsubmissions%2F{submission}.json/0.png",
        f"/api/exercises/{EXERCISE.id}/reference/{len(EXERCISE.configs)}.png",
        f"/api/exercises/{EXERCISE.id}/reference/x.png",
        "/api/exercises/no-such-exercise/reference/0.png",
    ]:
        assert client.get(path).status_code == 404, path


def as_student(client: TestClient, cookie: str) -> None:
    """The client's cookie replaced (set alone, it would sit beside the site's under another domain)."""
    client.cookies.clear()
    client.cookies.set(CLIENT_COOKIE, cookie)


def test_a_client_has_at_most_max_pending_and_is_told_when_to_retry(client, monkeypatch):
    """Three by default per cookie; the next is a 429 with Retry-After and a message in both
    languages. Another cookie (another student in the same lab, same address) is not affected."""
    monkeypatch.delenv("REALISMO_MAX_PENDING", raising=False)
    page = client.get("/exercises/")
    cookie = page.cookies.get(CLIENT_COOKIE)
    assert cookie and len(cookie) == 32, "the site sets its client cookie on the first visit"
    for _ in range(3):
        assert client.post(SUBMIT, json={"source": "void main() {}"}).status_code == 202
    refused = client.post(SUBMIT, json={"source": "void main() {}"})
    assert refused.status_code == 429
    assert int(refused.headers["retry-after"]) > 0
    detail = refused.json()["detail"]
    assert detail.startswith("Ya tienes 3 entregas esperando nota") and "You already have 3" in detail
    assert refused.json()["message"] == {"key": "grading.busy-client", "values": {"pending": 3, "seconds": 5}}
    as_student(client, "b" * 32)
    assert client.post(SUBMIT, json={"source": "void main() {}"}).status_code == 202


def test_without_a_cookie_the_address_has_a_higher_cap(client, monkeypatch):
    monkeypatch.setenv("REALISMO_MAX_PENDING_ADDRESS", "5")
    client.cookies.clear()
    for _ in range(5):
        assert client.post(SUBMIT, json={"source": "void main() {}"}).status_code == 202
    assert client.post(SUBMIT, json={"source": "void main() {}"}).status_code == 429
    # A malformed cookie is no cookie: it counts against the address.
    as_student(client, "not-an-id")
    assert client.post(SUBMIT, json={"source": "void main() {}"}).status_code == 429


def test_a_full_queue_answers_503_and_keeps_nothing(client, tmp_path, monkeypatch):
    monkeypatch.setenv("REALISMO_MAX_QUEUE", "4")
    client.app.state.queue.anonymous_share = 1.0  # the whole queue's own cap (the share's: test_class_safety.py)
    for student in range(4):
        as_student(client, f"{student:032x}")
        assert client.post(SUBMIT, json={"source": "void main() {}"}).status_code == 202
    as_student(client, "f" * 32)
    refused = client.post(SUBMIT, json={"source": "void main() {}"})
    assert refused.status_code == 503 and int(refused.headers["retry-after"]) > 0
    assert "no se ha perdido nada" in refused.json()["detail"] and "nothing was lost" in refused.json()["detail"]
    assert len(stored_ids(tmp_path)) == 4


def test_the_status_never_reads_hueys_pending_list(tmp_path, monkeypatch):
    """The position comes from two counters: its cost does not grow with the queue (the
    benchmark, tools/bench_grading.py, measures it at 10, 100 and 1000 pending)."""
    queue = queue_in(tmp_path)
    ids = [queue.submit(EXERCISE, f"// {i}", client=f"client:{i:032x}")["id"] for i in range(6)]
    monkeypatch.setattr(queue.huey, "pending", lambda *args: pytest.fail("read the pending list"))
    assert [queue.status(sid)["position"] for sid in ids] == [0, 1, 2, 3, 4, 5]
    queue.storage.incr("started", 2)  # two taken by graders (in queue order)
    assert [queue.status(sid)["position"] for sid in ids[2:]] == [0, 1, 2, 3]


class _QuietRenderer:
    """Stands for a grader's browser in the queue's own thread: grade() is replaced here."""

    def refresh(self) -> None:
        """A browser that never needs replacing."""


def test_an_overloaded_machine_defers_the_submission_without_spending_an_attempt(tmp_path, monkeypatch):
    """grade() raising Overloaded (its canary was slow too) puts the submission back in the
    queue, scheduled after a backoff, with its attempt given back; graded later, it gets its
    real grade, and only one attempt is counted."""
    queue = queue_in(tmp_path)
    queue._local.renderer = _QuietRenderer()
    submission = queue.submit(EXERCISE, EXERCISE.solution_source())["id"]
    outcomes = [Overloaded("the solution took 1.0 s against a limit of 3.0 s"),
                GradeResult(status="graded", score=100, passed=True, log=None, configs=[])]

    def fake_grade(renderer, exercise, source, seed, progress):
        outcome = outcomes.pop(0)
        if isinstance(outcome, Exception):
            raise outcome
        return outcome

    monkeypatch.setattr(grading_queue, "grade", fake_grade)
    queue._grade_submission(submission, EXERCISE.id, EXERCISE.solution_source())
    assert (queue.attempts(submission), queue.deferrals(submission)) == (0, 1)
    # Beside the task that submit() enqueued (run by hand here), the deferred one, with an eta:
    # Huey's consumer moves it to its schedule.
    [deferred] = [task for task in queue.huey.pending() if task.eta is not None]
    assert deferred.id == submission and deferred.eta > datetime.now(timezone.utc).replace(tzinfo=None)
    assert queue.status(submission)["status"] == "queued"
    assert queue.sweep() == 0  # scheduled: not enqueued a second time
    queue._grade_submission(submission, EXERCISE.id, EXERCISE.solution_source())
    assert (queue.attempts(submission), queue.deferrals(submission)) == (1, 1)
    answer = queue.status(submission)
    assert answer["status"] == "done" and answer["result"]["score"] == 100


class _LeaseWatchingRenderer(_QuietRenderer):
    """At each render, notes what a status finds, then drops the lease: only a renewal brings it back."""

    def __init__(self, queue: GradingQueue, submission: str):
        self.queue = queue
        self.submission = submission
        self.seen: list[dict] = []

    def render(self, *args, **kwargs) -> None:
        self.seen.append(self.queue.status(self.submission))
        self.queue.storage.delete_data(f"lease:{self.submission}")


def test_the_lease_is_renewed_at_every_render_and_carries_the_progress_grade_reports(tmp_path, monkeypatch):
    """Every render, the solution's too, renews the grader's lease before and after it (so a
    long grading keeps it while its grader lives), and the status shows the fraction that
    grade() last reported."""
    queue = queue_in(tmp_path)
    submission = queue.submit(EXERCISE, "// the student's")["id"]
    renderer = queue._local.renderer = _LeaseWatchingRenderer(queue, submission)

    def fake_grade(renderer, exercise, source, seed, progress):
        renderer.render(exercise, exercise.solution_source(), {})  # a reference
        for done in (0.5, 1.0):
            renderer.render(exercise, source, {})
            assert queue.status(submission)["status"] == "grading"  # renewed after the render
            progress(done)
        return GradeResult(status="graded", score=100, passed=True, log=None, configs=[])

    monkeypatch.setattr(grading_queue, "grade", fake_grade)
    queue._grade_submission(submission, EXERCISE.id, "// the student's")
    grading = {"id": submission, "status": "grading"}
    assert renderer.seen == [{**grading, "progress": 0.0}, {**grading, "progress": 0.0}, {**grading, "progress": 0.5}]
    assert queue.status(submission)["status"] == "done"


def submit(url: str, source: str) -> dict:
    response = httpx2.post(f"{url}{SUBMIT}", json={"source": source}, timeout=10)
    assert response.status_code == 202, response.text
    answer = response.json()
    assert answer["status"] == "queued" and answer["position"] >= 0
    return answer


def wait_until_done(url: str, ids: list[str], seen: set[str] | None = None) -> dict[str, dict]:
    """Polls every submission until all are done; `seen` collects the states passed through."""
    done: dict[str, dict] = {}
    deadline = time.monotonic() + GRADE_SECONDS
    while len(done) < len(ids):
        for submission in ids:
            if submission in done:
                continue
            answer = httpx2.get(f"{url}/api/submissions/{submission}", timeout=10).json()
            if seen is not None:
                seen.add(answer["status"])
            if answer["status"] == "grading":
                assert 0 <= answer["progress"] <= 1
            elif answer["status"] == "queued":
                assert answer["position"] >= 0
            else:
                assert answer["status"] == "done", answer
                done[submission] = answer
        assert time.monotonic() < deadline, f"{len(ids) - len(done)} submissions not graded in time"
        time.sleep(0.05)
    return done


@pytest.mark.slow
def test_submissions_are_graded_one_and_twenty_at_once(tmp_path):
    """One server for both parts (under pytest-xdist a module fixture would start one per worker)."""
    with server_process(tmp_path, graders=2) as (url, _):
        the_solution_goes_queued_grading_done_with_100(url)
        twenty_at_once_are_all_graded_while_the_server_answers(url)


def the_solution_goes_queued_grading_done_with_100(url: str) -> None:
    submission = submit(url, EXERCISE.solution_source())["id"]
    seen: set[str] = set()
    answer = wait_until_done(url, [submission], seen)[submission]
    assert seen >= {"grading", "done"}
    result = answer["result"]
    assert result["status"] == "graded" and result["score"] == 100 and result["passed"] is True
    drawn = len(EXERCISE.hidden.draws)
    assert len(answer["images"]) == len(EXERCISE.configs) + drawn  # and the hidden ones
    assert all("params" not in config and config["hidden"] for config in result["configs"][-drawn:])
    for index, images in enumerate(answer["images"]):
        hidden = index >= len(EXERCISE.configs)
        width, height = result["configs"][index]["size"] if hidden else EXERCISE.size
        pngs = {kind: httpx2.get(url + path, timeout=10) for kind, path in images.items()}
        assert all(response.status_code == 200 for response in pngs.values())
        assert all(decode_png(response.content).shape == (height, width, 4) for response in pngs.values())
        if not hidden:  # the listed configurations' references are the page's too; the hidden one's is not served
            reference = httpx2.get(f"{url}/api/exercises/{EXERCISE.id}/reference/{index}.png", timeout=60)
            assert reference.status_code == 200 and reference.content == pngs["reference"].content


def twenty_at_once_are_all_graded_while_the_server_answers(url: str) -> None:
    """One loops forever (a grader is stuck for the time limit, then replaces its browser), one
    does not compile; then the solution and a wrong answer in turn, twice each, so that each
    grader keeps both pages warm, and fourteen more that do not compile, each its own source
    (a grading each, at a fraction of a full one's cost): what is tested is the queue, not
    the speed of a grading."""
    answers = [EXERCISE.solution_source(), EXERCISE.wrong[0].read_text()]
    broken = EXERCISE.solution_source().replace("material.alpha);", "material.alpha)")
    typos = [f"{broken}\n// typo {number}\n" for number in range(14)]
    sources = [ENDLESS, broken, *(answers[i % len(answers)] for i in range(4)), *typos]
    with ThreadPoolExecutor(max_workers=20) as pool:
        acknowledged = list(pool.map(lambda source: submit(url, source), sources))
    ids = [answer["id"] for answer in acknowledged]
    assert len(set(ids)) == 20
    # While the graders work (one of them hung by the endless loop), other requests are
    # answered (how fast is the benchmark's business: tools/bench_grading.py).
    for _ in range(5):
        assert httpx2.get(f"{url}/api/demos", timeout=10).status_code == 200
    states = httpx2.get(f"{url}/api/submissions/{ids[-1]}", timeout=10).json()
    assert states["status"] in ("queued", "grading")  # the requests above were made during the grading
    done = wait_until_done(url, ids)
    endless, does_not_compile = (done[submission]["result"] for submission in ids[:2])
    assert (endless["status"], endless["score"], endless["passed"]) == ("timeout", 0, False)
    assert "Tiempo agotado" in endless["log"]
    assert (does_not_compile["status"], does_not_compile["score"]) == ("compile-error", 0)
    assert "syntax error" in does_not_compile["log"]
    for source, submission in zip(sources[2:], ids[2:]):
        result = done[submission]["result"]
        if source in typos:
            assert (result["status"], result["score"]) == ("compile-error", 0)
        elif source == answers[0]:
            assert (result["status"], result["score"]) == ("graded", 100)
        else:
            assert result["status"] == "graded" and result["score"] < EXERCISE.pass_mark, (submission, result)


@pytest.mark.slow
def test_a_sigkill_loses_no_acknowledged_submission_and_grades_none_twice(tmp_path):
    sources = [EXERCISE.solution_source(), EXERCISE.wrong[0].read_text(), EXERCISE.solution_source()]
    with server_process(tmp_path, graders=1) as (url, process):
        ids = [submit(url, source)["id"] for source in sources]
        deadline = time.monotonic() + GRADE_SECONDS
        while httpx2.get(f"{url}/api/submissions/{ids[0]}", timeout=10).json()["status"] == "queued":
            assert time.monotonic() < deadline, "the first submission was never graded"
            time.sleep(0.05)
        process.send_signal(signal.SIGKILL)  # mid-grading, with the others queued
        process.wait()
    queue = queue_in(tmp_path)  # the same SQLite file, read from here
    never_started = [sid for sid in ids if queue.attempts(sid) == 0]
    assert len(never_started) >= 2, "the kill came too late: nothing was left in the queue"
    # Back with its own grader and one more (`python -m server.grading.grader`): two consumers, one queue.
    with server_process(tmp_path, graders=1) as (url, _), grader_process(url, tmp_path, workers=1):
        done = wait_until_done(url, ids)
    attempts = sorted(queue.attempts(sid) for sid in ids)
    # Started twice at most the one submission that the single grader had under way when it was killed.
    assert attempts in ([1] * len(ids), [1] * (len(ids) - 1) + [2]), attempts
    assert all(done[sid]["result"]["status"] == "graded" for sid in ids)
    assert done[ids[0]]["result"]["score"] == 100
    with queue.database.connect() as connection:  # each graded once, under its own id
        graded = connection.execute(sa.select(gradings.c.submission_id, gradings.c.id)).all()
    assert sorted(graded) == sorted((sid, sid) for sid in ids)
