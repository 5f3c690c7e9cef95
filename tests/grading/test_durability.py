"""Durability at a class's scale: 20 students send 200 submissions at once, and the server is
killed with SIGKILL while they are still sending and its graders are at work, then started
again on the same data directory. Every submission that got its 202 is in the database
exactly once, under the student who sent it and with their source, and graded exactly once
(its first grading, whose id is the submission's); only a grading the kill cut short was
started twice (server/grading/queue.py: leases, `result:`/`done:` keys, the sweep).

Most sources have a typo that keeps them from compiling: still a full grading (the grader's
browser compiles it and the result is stored, a compile error) at a fraction of a real one's
cost. The solution and wrong answers are spread among them, so that the grades are checked too.
"""

from __future__ import annotations

import signal
import subprocess
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import httpx2
import pytest
import sqlalchemy as sa
from itsdangerous import URLSafeTimedSerializer

from server.classroom import classes
from server.classroom.sessions import SESSION_KEY_VARIABLE, STUDENT_COOKIE, STUDENT_SALT
from server.grading.queue import GradingQueue
from server.records.tables import gradings, submissions
from tests.grading.test_grading_queue import EXERCISE, SUBMIT, queue_in
from tools.live_server import server_process

STUDENTS = 20
PER_STUDENT = 10
GRADERS = 2
KILL_AFTER = 120  # 202s: more than half, with the rest still being sent
DEADLINE_SECONDS = 600  # a guard against a hang only: the test takes a fraction of it
SESSION_KEY = "the durability test's session key"
SERVER_ENV = {
    SESSION_KEY_VARIABLE: SESSION_KEY,
    # Exactly what the burst needs: a submission counted twice would be refused.
    "REALISMO_MAX_PENDING": str(PER_STUDENT),
    "REALISMO_MAX_QUEUE": str(STUDENTS * PER_STUDENT),
}
SOLUTION = EXERCISE.solution_source()
TYPO = SOLUTION.replace("material.alpha);", "material.alpha)")  # a missing semicolon: does not compile


@dataclass
class Student:
    """One simulated student: their session, the sources they send in order, and what came of each."""

    id: int
    class_id: int
    name: str
    kinds: dict[str, str] = field(default_factory=dict)  # source → "typo", "solution" or "wrong", in sending order
    tried: int = 0  # how many of them have been sent
    acknowledged: dict[str, str] = field(default_factory=dict)  # submission id → source: the 202s
    unanswered: list[str] = field(default_factory=list)  # sent as the server died: no 202

    def headers(self) -> dict[str, str]:
        """Their session cookie and its CSRF token, as the site signs them (server/classroom/sessions.py)."""
        token = f"csrf-{self.id}"
        cookie = URLSafeTimedSerializer(SESSION_KEY, salt=STUDENT_SALT).dumps(
            {"student": self.id, "class": self.class_id, "csrf": token, "version": 0})  # a new student's
        return {"cookie": f"{STUDENT_COOKIE}={cookie}", "x-csrf-token": token}

    def send(self, url: str, tally: Tally, gate: threading.Event | None = None) -> None:
        """Sends the sources not tried yet, one after another, until the server stops answering.
        With a `gate`, the second half waits for it (the first grades)."""
        with httpx2.Client(base_url=url, headers=self.headers(), timeout=60) as client:
            sources = list(self.kinds)
            while self.tried < len(sources):
                if gate is not None and self.tried == len(sources) // 2:
                    gate.wait(DEADLINE_SECONDS)
                source = sources[self.tried]
                self.tried += 1
                try:
                    response = client.post(SUBMIT, json={"source": source})
                except httpx2.TransportError:  # killed with the request under way, or before it
                    self.unanswered.append(source)
                    return
                assert response.status_code == 202, response.text
                self.acknowledged[response.json()["id"]] = source
                tally.add()


class Tally:
    """The 202s so far, across the students' threads: the test waits for a number of them."""

    def __init__(self) -> None:
        self._count = 0
        self._changed = threading.Condition()

    def add(self) -> None:
        with self._changed:
            self._count += 1
            self._changed.notify_all()

    def wait_for(self, count: int) -> bool:
        with self._changed:
            return self._changed.wait_for(lambda: self._count >= count, DEADLINE_SECONDS)


def kind_of(student: int, number: int) -> str:
    """One submission a round is graded for real, each round another student's: the solution
    and a wrong answer in turn. The rest have the typo."""
    if student != number * 7 % STUDENTS:
        return "typo"
    return "solution" if number % 2 == 0 else "wrong"


def source_text(kind: str, student: Student, number: int) -> str:
    """Distinct for every student and submission: a comment names both."""
    wrong = EXERCISE.wrong[number // 2 % len(EXERCISE.wrong)].read_text()
    body = {"typo": TYPO, "solution": SOLUTION, "wrong": wrong}[kind]
    return f"{body}\n// {student.name}, submission {number + 1}\n"


def enrol(queue: GradingQueue) -> list[Student]:
    """A class of STUDENTS in the server's database, before the server starts, with their sources."""
    class_id = classes.create_class(queue.database, "VJ1221 durability", "2026-2027")
    with queue.database.connect() as connection:
        code = connection.execute(sa.select(classes.classes.c.join_code)
                                  .where(classes.classes.c.id == class_id)).scalar_one()
    students = []
    for index in range(STUDENTS):
        name = f"al{index + 1:03d}"
        students.append(Student(classes.join(queue.database, code, name, name).student_id, class_id, name))
    for number in range(PER_STUDENT):
        for index, student in enumerate(students):
            kind = kind_of(index, number)
            student.kinds[source_text(kind, student, number)] = kind
    return students


def stored(queue: GradingQueue) -> dict[str, sa.Row]:
    with queue.database.connect() as connection:
        return {row.id: row for row in connection.execute(sa.select(submissions))}


def finished(queue: GradingQueue) -> set[str]:
    """The stored submissions whose result a grader has stored (`result:`), collected or not (`done:`)."""
    has = queue.storage.has_data_for_key
    return {sid for sid in stored(queue) if has(f"result:{sid}") or has(f"done:{sid}")}


def holding_a_lease(queue: GradingQueue) -> set[str]:
    """The submissions a grader has taken and not finished."""
    return {sid for sid in stored(queue) if queue.storage.has_data_for_key(f"lease:{sid}")} - finished(queue)


def wait_for_a_grade(queue: GradingQueue) -> None:
    deadline = time.monotonic() + DEADLINE_SECONDS
    while not finished(queue):
        assert time.monotonic() < deadline, "no submission was ever graded"
        time.sleep(0.05)


def kill_while_grading(process: subprocess.Popen, queue: GradingQueue) -> set[str]:
    """SIGKILL at a moment when a grader holds a submission: the server is stopped (SIGSTOP)
    to look, so that what is seen is what the kill leaves. Returns the submissions under way."""
    deadline = time.monotonic() + DEADLINE_SECONDS
    while True:
        process.send_signal(signal.SIGSTOP)
        under_way = holding_a_lease(queue)
        if under_way:
            break
        process.send_signal(signal.SIGCONT)  # between two submissions: look again in a moment
        assert time.monotonic() < deadline, "no grading was ever under way"
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    return under_way


def wait_until_graded(url: str, queue: GradingQueue, students: list[Student]) -> None:
    """Every stored submission asked for by its own student until it is done (asking is also
    what moves a grader's result into the database). The guard is against a hang: each
    submission has DEADLINE_SECONDS from the moment the one before it was done."""
    by_id = {student.id: student.headers() for student in students}
    for row in sorted(stored(queue).values(), key=lambda row: row.sequence):
        deadline = time.monotonic() + DEADLINE_SECONDS
        while httpx2.get(f"{url}/api/submissions/{row.id}", headers=by_id[row.student_id],
                         timeout=60).json()["status"] != "done":
            assert time.monotonic() < deadline, f"submission {row.id} was never graded"
            time.sleep(0.1)


@pytest.mark.slow
def test_a_sigkill_amid_a_classs_burst_loses_no_acknowledged_submission_and_grades_each_once(tmp_path: Path):
    queue = queue_in(tmp_path)  # the server's database and SQLite queue, read from here
    students = enrol(queue)
    tally = Tally()
    graded_some = threading.Event()
    with server_process(tmp_path, GRADERS, env=SERVER_ENV) as (url, process), \
            ThreadPoolExecutor(max_workers=STUDENTS) as pool:
        try:
            sending = [pool.submit(student.send, url, tally, graded_some) for student in students]
            wait_for_a_grade(queue)
            graded_some.set()
            assert tally.wait_for(KILL_AFTER), "the students' submissions were not acknowledged"
            under_way = kill_while_grading(process, queue)
            graded_before = finished(queue)
        finally:
            graded_some.set()  # a student waiting at the gate goes on whatever happened
        for sent in sending:
            sent.result()
    before_the_kill = sum(len(student.acknowledged) for student in students)
    assert before_the_kill < STUDENTS * PER_STUDENT, "the kill came after the last submission"
    assert len(under_way) <= GRADERS and graded_before
    cut_short = {(student.id, text) for student in students for text in student.unanswered}
    # Back on the same data directory; the students send what they had not sent yet.
    with server_process(tmp_path, GRADERS, env=SERVER_ENV) as (url, _):
        with ThreadPoolExecutor(max_workers=STUDENTS) as pool:
            for sent in [pool.submit(student.send, url, tally) for student in students]:
                sent.result()
        wait_until_graded(url, queue, students)

    rows = stored(queue)
    acknowledged = {sid: (student.id, f"student:{student.id}", text)
                    for student in students for sid, text in student.acknowledged.items()}
    assert len(acknowledged) == sum(len(student.acknowledged) for student in students)  # no id answered twice
    assert all(student.tried == PER_STUDENT for student in students)
    assert sum(len(student.unanswered) for student in students) == len(cut_short)  # the second server answered all
    for sid, sent in acknowledged.items():  # each under its student (and counted against them), with their source
        assert sid in rows, f"an acknowledged submission was lost: {sid}"
        assert (rows[sid].student_id, rows[sid].client, rows[sid].source) == sent, sid
    assert len({row.source for row in rows.values()}) == len(rows), "a submission was stored twice"
    # What no 202 acknowledged can only be a request the kill cut short, stored before it died.
    kept_unanswered = [sid for sid in rows if sid not in acknowledged]
    assert all((rows[sid].student_id, rows[sid].source) in cut_short for sid in kept_unanswered)
    with queue.database.connect() as connection:
        graded = connection.execute(sa.select(gradings.c.id, gradings.c.submission_id, gradings.c.regrade_id,
                                              gradings.c.status, gradings.c.score)).all()
    # One grading per stored submission, its first (no regrade), under the submission's own id.
    assert sorted((row.id, row.submission_id, row.regrade_id) for row in graded) == \
        sorted((sid, sid, None) for sid in rows)
    kinds = {text: kind for student in students for text, kind in student.kinds.items()}
    for row in graded:
        kind = kinds[rows[row.id].source]
        if kind == "typo":
            assert row.status == "compile-error", (row, rows[row.id].source)
        elif kind == "solution":
            assert (row.status, row.score) == ("graded", 100), row
        else:
            assert row.status == "graded" and row.score < EXERCISE.pass_mark, row
    # Started twice: at most the gradings the kill cut short (once, if it came before a
    # grader counted its start); every other submission exactly once.
    attempts = {sid: queue.attempts(sid) for sid in rows}
    assert {sid: count for sid, count in attempts.items() if count != 1 and sid not in under_way} == {}
    assert all(attempts[sid] in (1, 2) for sid in under_way), {sid: attempts[sid] for sid in under_way}
    print(f"\n{before_the_kill} acknowledged before the kill, {len(acknowledged)} in all, "
          f"{len(graded_before)} graded before it; "
          f"{len(cut_short)} requests unanswered, {len(kept_unanswered)} of them stored (and graded); "
          f"{len(under_way)} gradings under way at the kill, "
          f"{sum(attempts[sid] == 2 for sid in under_way)} of them started again")
