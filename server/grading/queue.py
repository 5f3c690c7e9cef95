"""The grading queue: submissions on disk, Huey between the server and the graders.

Where things live (`$REALISMO_DATA`, default `<repo>/data/`):

    realismo.sqlite3 (or REALISMO_DATABASE)  the submissions and their gradings (server/records/submission_store.py):
                                a submission's row is committed before the server answers 202
    results/<grading id>/<kind>-<i>.png       the student's image, the reference and the FLIP heat map
    grading.sqlite3             the Huey queue (SqliteHuey), unless REALISMO_QUEUE names a Redis

A submission's first grading has the submission's id; an instructor's re-grading
(`regrade`) one of its own (submission_store.regrading_id), and the lowest priority.

A grader may run on another machine (REALISMO_QUEUE=redis://host:port/db), with no
access to this disk, so everything a grader reads or writes goes through Huey's
storage: the task carries the source, and the grader stores the whole result (summary
and PNGs) as one value, `result:<id>`, which the server moves to disk the first time
it is asked (`collect`), the PNGs first and then the grading's row, whose presence
means «done». The same path serves the embedded SQLite queue. Graders never touch
the database: only the servers do.

Exactly once, nothing lost:
- a grader does nothing for a grading whose result is stored (`result:` or, once
  collected, `done:`), so a duplicated or retried task never grades twice;
- while it grades it holds a lease, `lease:<id>` (its host, pid, progress and expiry),
  renewed at every render; a second copy of the task that finds a live lease leaves the
  submission to its holder;
- the server re-enqueues, at start-up and every SWEEP_SECONDS, every submission with no
  result, not in the queue and with no live lease: one whose grader was killed (a lease
  of this host whose process is gone is dead at once, another host's when it expires),
  or that was written but never enqueued;
- `attempts:<id>` counts gradings started; after MAX_ATTEMPTS failures (a grader that
  crashes on it) the submission gets an «error» result instead of looping forever. A
  grading that ran out of time because the machine was busy (grade.Overloaded: the
  canary was slow too) gives its attempt back and is scheduled again after a backoff.

Bounded, and cheap to ask about:
- a client (a student, or an anonymous visitor's cookie) has at most REALISMO_MAX_PENDING
  submissions queued or grading; the anonymous ones from one address, whatever cookie each
  carries (or none), at most REALISMO_MAX_PENDING_ADDRESS together; the anonymous ones at
  most `anonymous_share` of the whole queue (REALISMO_ANONYMOUS_SHARE), so that a class's
  students always find room; and the whole queue at most REALISMO_MAX_QUEUE. Past any of
  them, `submit` raises QueueFull;
- the queue position is kept in two counters, `sequence` (the submissions acknowledged)
  and `started` (those a grader has begun), so a status costs the same with one pending
  task or a thousand: Huey's pending list is never read on the request path.
"""

from __future__ import annotations

import base64
import json
import logging
import os
import socket
import threading
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from huey import PriorityRedisHuey, SqliteHuey
from huey.api import Huey, Result
from huey.constants import EmptyData
from huey.consumer import Consumer
from sqlalchemy import Connection, Engine

from server.exercises.exercise import Exercise
from server.grading.grade import GradeResult, Overloaded, grade, listed_reference
from server.grading.renderer import Render, Renderer
from server.records import submission_store as store
from server.records.storage import data_dir, write_atomically
from server.records.submission_store import IMAGE_KINDS, Admission, image_urls
from server.site.settings import load_settings

QUEUE_VARIABLE = "REALISMO_QUEUE"
QUEUE_NAME = "realismo-grading"
LEASE_SECONDS = 30.0  # far longer than one render, timeout and browser restart included
SWEEP_SECONDS = 10.0
MAX_ATTEMPTS = 3
MAX_DEFERRALS = 10  # a machine busy for this long is the server's problem: an «error», said as such
BACKOFF_SECONDS = (2.0, 60.0)  # the first deferral's delay, doubled each time up to the second
RETRY_AFTER_SECONDS = {"client": 5, "address": 10, "anonymous": 30, "queue": 30}
REFERENCE_PRIORITY = 10  # a page waiting for a reference image goes before the gradings
REGRADE_PRIORITY = -10  # an instructor's re-grading waits for every student's submission
# An idle SQLite worker polls the queue; Huey's default backoff would let it sleep up to 10 s.
POLL_SECONDS = (0.02, 0.1)
SHUTDOWN_SECONDS = 10.0  # for the embedded consumer: then a grading under way is dropped, and redone at the next start
HOST = socket.gethostname()
logger = logging.getLogger(__name__)


def create_huey(data: Path, url: str | None) -> Huey:
    """RedisHuey when `url` (REALISMO_QUEUE) is given, so that graders on other machines share the
    queue; else SqliteHuey in the data directory. strict_fifo: the queue position is a promise."""
    if url:
        return PriorityRedisHuey(QUEUE_NAME, url=url)
    data.mkdir(parents=True, exist_ok=True)
    return SqliteHuey(QUEUE_NAME, filename=str(data / "grading.sqlite3"), strict_fifo=True)


@dataclass(frozen=True)
class Open:
    """An acknowledged submission without a result: whose it is, and its place in the order of arrival."""

    client: str  # "student:<id>", "client:<cookie id>" or "address:<ip>"
    address: str | None  # an anonymous submission's sender (None for a class's student)
    sequence: int
    enqueued: bool  # False while submit() is still storing and enqueuing it: the sweep leaves it alone


class QueueFull(Exception):
    """A submission refused before it is written: `reason` is "client" (too many of one
    client's are pending) or "address" (of one address's anonymous ones): 429; "anonymous"
    (the anonymous share of the queue is full) or "queue" (the whole queue is): 503."""

    def __init__(self, reason: str, pending: int):
        super().__init__(f"{reason}: {pending} pending")
        self.reason = reason
        self.pending = pending
        self.retry_after = RETRY_AFTER_SECONDS[reason]


def _now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def _image_name(kind: str, index: int) -> str:
    return f"{kind}-{index}.png"


def _pid_running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: running all the same
        pass
    return True


class _LeaseRenewingRenderer:
    """The worker's renderer as grade() sees it: every render, the solution's included, renews
    the lease, so that it lapses only LEASE_SECONDS after its grader stopped rendering."""

    def __init__(self, renderer: Renderer, renew: Callable[[], None]):
        self._renderer = renderer
        self._renew = renew

    def render(self, *args: Any, **kwargs: Any) -> Render:
        self._renew()
        result = self._renderer.render(*args, **kwargs)
        self._renew()
        return result

    def __getattr__(self, name: str) -> Any:
        return getattr(self._renderer, name)


class GradingQueue:
    """The queue of one process, server or grader: the Huey instance, its two tasks and the
    keys both sides read. The server side writes submissions and reads results; the worker
    side (`consumer`) grades, each worker thread with one warm Renderer of its own."""

    def __init__(self, exercises: dict[str, Exercise], database: Engine | None = None, data: Path | None = None,
                 url: str | None = None, anonymous_share: float = 0.5):
        """`database` is the server's (a grader has none: it reaches only the queue)."""
        self.exercises = exercises
        self.database = database
        self.anonymous_share = anonymous_share
        self.data = data or data_dir()
        # Other students' sources and the solution's images: nobody's business but the server's
        # (the grader's browser runs as another user, server/grading/browser.py).
        self.data.mkdir(parents=True, exist_ok=True)
        self.data.chmod(0o700)
        self.huey = create_huey(self.data, url if url is not None else load_settings().queue)
        self.storage = self.huey.storage
        self.site_url: str | None = None
        self._local = threading.local()
        self._open: dict[str, Open] = {}  # acknowledged, not yet done, by id: what the sweep looks at
        self._open_lock = threading.RLock()  # collect() takes it too, also from submit()
        self._grade_task = self.huey.task(name="grade_submission", retries=MAX_ATTEMPTS, retry_delay=1)(
            self._grade_submission
        )
        self._reference_task = self.huey.task(name="reference_image", priority=REFERENCE_PRIORITY)(
            self._reference_image
        )
        self.huey.on_startup("renderer")(self._renderer)
        self.huey.on_shutdown("renderer")(self._close_renderer)

    def image_path(self, grading_id: str, kind: str, index: int) -> Path:
        return self.data / "results" / grading_id / _image_name(kind, index)

    # The server's side.

    def submit(self, exercise: Exercise, source: str, client: str = "address:local", student_id: int | None = None,
               submitted_at: datetime | None = None, admit: Callable[[Connection], Admission] | None = None,
               address: str = "local") -> dict:
        """Committed to the database, then enqueued: once this returns, the submission cannot be
        lost. `client` is "client:<cookie id>", "student:<id>" or "address:<ip>", `address` the
        sender's; raises QueueFull past the limits, and what `admit` raises (a class's rules:
        server/classroom/exercise_settings.py)."""
        anonymous = None if student_id is not None else address
        with self._open_lock:  # counted at once: two requests of one client cannot both pass
            self._refuse_past_limits(client, anonymous)
            submission_id = uuid.uuid4().hex
            sequence = self.storage.incr("sequence")
            self._open[submission_id] = Open(client, anonymous, sequence, enqueued=False)
        submission = store.Submission(submission_id, exercise.id, student_id, client, source,
                                      submitted_at or datetime.now(timezone.utc), sequence, False, 0, address)
        try:
            submission = store.add_submission(self.database, submission, admit)
            self._enqueue(submission_id, exercise.id, source)
        except BaseException:
            with self._open_lock:
                self._open.pop(submission_id, None)
            raise
        with self._open_lock:
            if submission_id in self._open:  # not collected already
                self._open[submission_id] = Open(client, anonymous, sequence, enqueued=True)
        return {"id": submission_id, "status": "queued", "position": self._position(sequence), "late": submission.late,
                "penalty_percent": submission.penalty_percent}

    def _refuse_past_limits(self, client: str, anonymous: str | None) -> None:
        """Under the lock; `anonymous` is an anonymous submission's address. The submissions a
        cap counts are collected first, so that a visitor who does not poll gets their slots
        back as soon as the grades exist."""
        settings = load_settings()  # the caps as the environment says now
        whole = settings.max_queue
        if len(self._open) >= whole:
            raise QueueFull("queue", len(self._open))
        if anonymous is not None:
            anonymous_open = self._pending(lambda pending: pending.address is not None)
            if anonymous_open >= self.anonymous_share * whole:
                raise QueueFull("anonymous", anonymous_open)
            from_address = self._pending(lambda pending: pending.address == anonymous)
            if from_address >= settings.max_pending_address:
                raise QueueFull("address", from_address)
        if not client.startswith("address:"):  # a cookie's or a student's own cap
            mine = self._pending(lambda pending: pending.client == client)
            if mine >= settings.max_pending:
                raise QueueFull("client", mine)

    def _pending(self, counted: Callable[[Open], bool]) -> int:
        """How many of the open submissions that `counted` picks have no result yet."""
        return sum(1 for sid in [sid for sid, pending in self._open.items() if counted(pending)]
                   if not self.collect(sid))

    def _enqueue(self, submission_id: str, exercise_id: str, source: str, delay: float = 0.0,
                 regrade_id: int | None = None) -> None:
        """A first grading (its id is the submission's), or one of a re-grade's, at the lowest priority."""
        task_id = _grading_id(submission_id, regrade_id)
        priority = REGRADE_PRIORITY if regrade_id else None
        arguments = (submission_id, exercise_id, source, regrade_id)
        if delay:
            self._grade_task.schedule(arguments, delay=delay, id=task_id, priority=priority)
        else:
            self.huey.enqueue(self._grade_task.s(*arguments, id=task_id, priority=priority))

    def status(self, submission_id: str) -> dict | None:
        """None for an id that was never acknowledged."""
        submission = store.find_submission(self.database, submission_id)
        if submission is None:
            return None
        grading = self.result(submission_id)
        if grading is not None:
            return {"id": submission_id, "status": "done", "result": grading.summary(), "late": submission.late,
                    "penalty_percent": submission.penalty_percent, "images": image_urls(submission_id, grading)}
        lease = self._lease(submission_id)
        if lease is not None and self._alive(lease):
            return {"id": submission_id, "status": "grading", "progress": lease["progress"]}
        with self._open_lock:
            pending = self._open.get(submission_id)
        return {"id": submission_id, "status": "queued", "position": self._position(pending.sequence if pending else 0)}

    def _position(self, sequence: int) -> int:
        """How many submissions are ahead in the queue: those acknowledged before this one that no
        grader has begun (exact while the queue is FIFO; a retried or deferred one may be late)."""
        ahead = sequence - 1 - self.storage.incr("started", 0)
        with self._open_lock:
            return max(0, min(ahead, len(self._open) - 1))

    def result(self, submission_id: str) -> store.Grading | None:
        """The submission's newest grading, once there is one (a grader's result is collected first)."""
        self.collect(submission_id)
        return store.latest_grading(self.database, submission_id)

    def collect(self, grading_id: str) -> bool:
        """Moves a grader's stored result into the server's keeping: the PNGs to disk, then the
        grading's row, which says «done». True when the grading is (now) stored."""
        blob = self.storage.peek_data(f"result:{grading_id}")
        if blob is EmptyData:
            return False
        stored = json.loads(blob)
        for name, png in stored["pngs"].items():
            write_atomically(self.data / "results" / grading_id / name, base64.b64decode(png))
        summary = stored["result"]
        store.add_grading(self.database, store.Grading(
            grading_id, stored["submission"], stored["regrade"], datetime.fromisoformat(stored["graded"]),
            stored["seconds"], summary["status"], summary["score"], summary["passed"], summary["log"],
            summary["configs"], stored["images"], None,
        ))
        self.storage.put_data(f"done:{grading_id}", b"1")
        self.storage.delete_data(f"result:{grading_id}")
        with self._open_lock:
            self._open.pop(grading_id, None)
        return True

    def recover(self) -> int:
        """At start-up: every submission never graded joins the sweep's set; then one sweep."""
        for submission in store.ungraded(self.database):
            anonymous = None if submission.student_id is not None else submission.address or "unknown"
            with self._open_lock:
                self._open[submission.id] = Open(submission.client, anonymous, submission.sequence, enqueued=True)
        return self.sweep()

    def sweep(self) -> int:
        """Re-enqueues the open submissions, and the unfinished re-gradings, that no grader has or
        will pick up; returns how many."""
        with self._open_lock:
            candidates = sorted((sid for sid, open_ in self._open.items() if open_.enqueued),
                                key=lambda sid: self._open[sid].sequence)
        pending = {task.id for task in [*self.huey.pending(), *self.huey.scheduled()]}  # scheduled: a retry
        enqueued = 0
        for submission_id in candidates:
            if self.collect(submission_id) or submission_id in pending:
                continue
            lease = self._lease(submission_id)
            if lease is not None and self._alive(lease):
                continue
            submission = store.find_submission(self.database, submission_id)
            self._enqueue(submission_id, submission.exercise_id, submission.source)
            enqueued += 1
        return enqueued + self._sweep_regrades(pending)

    def regrade(self, exercise_id: str, now: datetime) -> int:
        """Every submission of the exercise sent until `now` graded again, after everything the
        students send (REGRADE_PRIORITY); each keeps its earlier gradings as its history."""
        regrade_id, members = store.start_regrade(self.database, exercise_id, now)
        for submission in members:
            self._enqueue(submission.id, exercise_id, submission.source, regrade_id=regrade_id)
        return regrade_id

    def regrade_progress(self, regrade_id: int) -> store.RegradeProgress | None:
        """How far a re-grade has got, its graders' results collected first."""
        progress = store.regrade_progress(self.database, regrade_id)
        if progress is not None and not progress.finished:
            collected = [self.collect(store.regrading_id(submission.id, regrade_id))
                         for submission in store.regrade_members(self.database, regrade_id)]
            if any(collected):
                progress = store.regrade_progress(self.database, regrade_id)
        return progress

    def _sweep_regrades(self, pending: set[str]) -> int:
        """The re-gradings that no grader has or will pick up (their server was killed): enqueued again."""
        enqueued = 0
        for regrade_id in store.unfinished_regrades(self.database):
            for submission in store.regrade_members(self.database, regrade_id):
                grading_id = store.regrading_id(submission.id, regrade_id)
                if grading_id in pending or self.collect(grading_id) or store.grading_exists(self.database, grading_id):
                    continue
                lease = self._lease(grading_id)
                if lease is None or not self._alive(lease):
                    self._enqueue(submission.id, submission.exercise_id, submission.source, regrade_id=regrade_id)
                    enqueued += 1
        return enqueued

    def run_sweeper(self, stop: threading.Event) -> threading.Thread:
        def sweep_until_stopped() -> None:
            while not stop.wait(SWEEP_SECONDS):
                try:
                    self.sweep()
                except Exception:  # a queue unreachable for a moment (Redis restarting): the next sweep retries
                    logger.exception("the grading sweep failed")

        thread = threading.Thread(target=sweep_until_stopped, name="grading-sweep", daemon=True)
        thread.start()
        return thread

    def attempts(self, submission_id: str) -> int:
        """How many gradings of the submission have started (incr by 0 reads the counter)."""
        return self.storage.incr(f"attempts:{submission_id}", 0)

    def reference_job(self, exercise: Exercise, index: int) -> Result:
        """Asks a grader for the solution's PNG in one configuration: `get()` is None until it is there."""
        return self._reference_task(exercise.id, index)

    # The leases.

    def _lease(self, submission_id: str) -> dict | None:
        value = self.storage.peek_data(f"lease:{submission_id}")
        return None if value is EmptyData else json.loads(value)

    def _alive(self, lease: dict) -> bool:
        if lease["host"] == HOST and not _pid_running(lease["pid"]):
            return False
        return lease["until"] > time.time()

    def _lease_value(self, progress: float, holder: str) -> bytes:
        until = time.time() + LEASE_SECONDS
        return json.dumps({"host": HOST, "pid": os.getpid(), "holder": holder, "until": until,
                           "progress": progress}).encode()

    def _take_lease(self, grading_id: str) -> str | None:
        """The lease's holder token (one per grading task: the graders of a process share its
        pid), or None while another grader holds it."""
        key, holder = f"lease:{grading_id}", uuid.uuid4().hex
        if self.storage.put_if_empty(key, self._lease_value(0.0, holder)):
            return holder
        lease = self._lease(grading_id)
        if lease is not None and self._alive(lease):
            return None
        # Its holder died: take it over. Two graders doing so at once would grade twice, but
        # `result:` is written with put_if_empty, so the first result is the one that stays.
        self.storage.put_data(key, self._lease_value(0.0, holder))
        return holder

    def _release_lease(self, grading_id: str, holder: str) -> None:
        """Only its own: a lease another grader took over (this one was too slow) stays theirs."""
        lease = self._lease(grading_id)
        if lease is not None and lease.get("holder") == holder:
            self.storage.delete_data(f"lease:{grading_id}")

    # The worker's side.

    def consumer(self, site_url: str, workers: int, embedded: bool) -> Consumer:
        """Huey's consumer with `workers` threads. Embedded in the server, it leaves the signals to
        uvicorn; the caller starts it (`start()`) and stops it (`stop(graceful=True)`)."""
        self.site_url = site_url
        consumer_class = _EmbeddedConsumer if embedded else Consumer
        initial, longest = POLL_SECONDS
        return consumer_class(self.huey, workers=workers, worker_type="thread", initial_delay=initial,
                              max_delay=longest, backoff=1.5, periodic=False,
                              shutdown_timeout=SHUTDOWN_SECONDS if embedded else None)

    def _renderer(self) -> Renderer:
        renderer = getattr(self._local, "renderer", None)
        if renderer is None:
            renderer = self._local.renderer = Renderer(self.site_url)
        return renderer

    def _close_renderer(self) -> None:
        renderer = getattr(self._local, "renderer", None)
        self._local.renderer = None
        if renderer is not None:
            renderer.close()

    def _finished(self, grading_id: str) -> bool:
        return any(self.storage.has_data_for_key(f"{kind}:{grading_id}") for kind in ("result", "done"))

    def _grade_submission(self, submission_id: str, exercise_id: str, source: str,
                          regrade_id: int | None = None) -> None:
        """One grading of a submission: its first (the hidden configuration is seeded by the
        submission's id, so a re-grading draws the same one) or one of a re-grade's."""
        key = _grading_id(submission_id, regrade_id)
        holder = None if self._finished(key) else self._take_lease(key)
        if holder is None:
            return
        try:
            if self._finished(key):  # another copy of the task stored it between the check and the lease
                return
            if regrade_id is None and self.storage.put_if_empty(f"started:{key}", b"1"):
                self.storage.incr("started")  # what the queue positions count: one per submission
            attempt = self.storage.incr(f"attempts:{key}")
            started = time.perf_counter()
            if attempt > MAX_ATTEMPTS:
                failure = _failure(f"the grader failed {MAX_ATTEMPTS} times on this submission")
                self._store(submission_id, regrade_id, failure, 0.0)
                return
            exercise = self.exercises[exercise_id]
            done = 0.0  # what grade() last reported: the lease carries it

            def renew() -> None:
                self.storage.put_data(f"lease:{key}", self._lease_value(done, holder))

            def report(fraction: float) -> None:
                nonlocal done
                done = fraction
                renew()

            self._renderer().refresh()
            renderer = _LeaseRenewingRenderer(self._renderer(), renew)
            try:
                result = grade(renderer, exercise, source, seed=submission_id, progress=report)
            except Overloaded as overload:
                self._defer(submission_id, exercise_id, source, regrade_id, str(overload))
                return
            except Exception:
                self._close_renderer()  # whatever broke, the next task starts from a new browser
                raise  # Huey retries the task
            self._store(submission_id, regrade_id, result, time.perf_counter() - started)
        finally:
            self._release_lease(key, holder)

    def _defer(self, submission_id: str, exercise_id: str, source: str, regrade_id: int | None, reason: str) -> None:
        """The machine was too busy to judge the shader's time: the attempt is given back and the
        submission graded again after a backoff (the new browser's calibration gives the next
        attempt a longer limit if the machine stays slow)."""
        key = _grading_id(submission_id, regrade_id)
        self.storage.incr(f"attempts:{key}", -1)
        deferrals = self.storage.incr(f"deferrals:{key}")
        if deferrals > MAX_DEFERRALS:
            self._store(submission_id, regrade_id, _failure(f"the grading machine stayed overloaded ({reason})"), 0.0)
            return
        first, longest = BACKOFF_SECONDS
        delay = min(longest, first * 2 ** (deferrals - 1))
        logger.warning("grading %s deferred by %.0f s (%d): %s", key, delay, deferrals, reason)
        self._enqueue(submission_id, exercise_id, source, delay, regrade_id)

    def deferrals(self, grading_id: str) -> int:
        """How many times the grading went back to the queue because the machine was busy."""
        return self.storage.incr(f"deferrals:{grading_id}", 0)

    def _store(self, submission_id: str, regrade_id: int | None, result: GradeResult | dict, seconds: float) -> None:
        summary = result.summary() if isinstance(result, GradeResult) else result
        configs = result.configs if isinstance(result, GradeResult) else []
        pngs = {
            _image_name(kind, index): base64.b64encode(getattr(config, kind)).decode()
            for index, config in enumerate(configs)
            for kind in IMAGE_KINDS
        }
        stored = {"submission": submission_id, "regrade": regrade_id, "graded": _now_iso(),
                  "seconds": round(seconds, 3), "result": summary, "images": len(configs), "pngs": pngs}
        self.storage.put_if_empty(f"result:{_grading_id(submission_id, regrade_id)}", json.dumps(stored).encode())

    def _reference_image(self, exercise_id: str, index: int) -> bytes:
        return listed_reference(self._renderer(), self.exercises[exercise_id], index)


def _grading_id(submission_id: str, regrade_id: int | None) -> str:
    return submission_id if regrade_id is None else store.regrading_id(submission_id, regrade_id)


def _failure(log: str) -> dict:
    """A result the student is not to blame for, shaped like GradeResult.summary()."""
    return {"status": "error", "score": 0, "passed": False, "log": log, "configs": []}


class _EmbeddedConsumer(Consumer):
    def _set_signal_handlers(self) -> None:
        """In the server, SIGINT and SIGTERM belong to uvicorn, which stops the consumer at shutdown."""
