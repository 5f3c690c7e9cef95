"""Routes of the exercises' grading (see server/grading/queue.py for what happens behind them).

    POST /api/exercises/<id>/submissions  {"source": "<GLSL>"}
        → 202 {id, status: "queued", position, late, penalty_percent, kept}, once the submission
          is in the database and enqueued; `kept` says whether it counts for a class (a signed-in
          student's: server/classroom/sessions.py) or is the anonymous visitor's alone.
          415 for a body not sent as application/json (another site's form),
          413 over 64 KB of source (or a body over REALISMO_MAX_BODY_BYTES), 422 without a string
          `source` (or for a body that is not JSON, however deeply nested), 404 for an unknown
          exercise; 403 for a student without their X-CSRF-Token, or whom the class's settings
          refuse (closed, not yet open, past a refusing deadline, no attempts left:
          server/classroom/exercise_settings.py); 429 with Retry-After when the client already has
          REALISMO_MAX_PENDING submissions waiting (a client: the student, else the CLIENT_COOKIE
          the site sets), or the sender's address REALISMO_MAX_PENDING_ADDRESS anonymous ones
          (whatever their cookies); 503 with Retry-After when the anonymous share of the queue
          (REALISMO_ANONYMOUS_SHARE) or the whole queue is full.
    GET /api/submissions/<id> → {id, status: queued|grading|done, position (queued: how many
        are ahead), progress (grading: configurations done / configurations), result and
        images (done: GradeResult.summary() and the URLs of each configuration's PNGs)}.
    GET /api/submissions/<id>/<image|reference|heatmap>/<i>.png → a graded configuration's PNG.
        A class's submission is answered only to its student and the instructor: to anyone
        else, 404, as though it did not exist.
    GET /api/exercises/<id>/reference/<i>.png → the solution's render in configuration i.

Nothing blocking runs on the event loop: the disk and the queue are reached from the
thread pool, and rendering happens in the graders' threads or processes.
"""

from __future__ import annotations

import asyncio
import json
import re
import threading
import uuid
from contextlib import asynccontextmanager
from functools import partial
from typing import AsyncIterator

from fastapi import APIRouter, FastAPI, HTTPException, Request
from fastapi.responses import FileResponse, JSONResponse, Response
from huey.exceptions import TaskException
from starlette.datastructures import MutableHeaders
from starlette.types import Scope

from server.classroom import exercise_settings
from server.classroom.csrf import CSRF_HEADER, check_csrf
from server.classroom.exercise_settings import SubmissionRefused
from server.classroom.sessions import StudentSession, instructor_session, student_session
from server.exercises.exercise import Exercise
from server.grading.grade import MAX_SOURCE_BYTES
from server.grading.queue import GradingQueue, QueueFull
from server.records import submission_store as store
from server.records.database import storable
from server.records.retention import prune_anonymous_daily
from server.records.submission_store import IMAGE_KINDS
from server.records.throttles import address_of
from server.site.http_policy import HeadersLayer
from server.site.i18n import both_languages

SUBMISSION_ID = re.compile(r"[0-9a-f]{32}")
INDEX = re.compile(r"0|[1-9][0-9]{0,2}")
REFERENCE_WAIT = 60.0  # seconds a page waits for a busy grader to render a reference
REFERENCE_POLL = 0.1
# Set by the site on the first visit (server/app.py): a lab's students share one address.
CLIENT_COOKIE = "realismo_client"
CLIENT_ID = re.compile(r"[0-9a-f]{32}")
# QueueFull's reasons: the message and the status.
REFUSALS = {"client": ("grading.busy-client", 429), "address": ("grading.busy-address", 429),
            "anonymous": ("grading.busy-anonymous", 503), "queue": ("grading.busy-queue", 503)}


class IdentifyClient(HeadersLayer):
    """A page's first visit gets a random id, CLIENT_COOKIE: what the grading queue's
    per-client limit counts (a lab's students share one address). Pages only: the files they
    load carry it back. (A plain ASGI layer: Starlette's BaseHTTPMiddleware would wrap what a
    route raises while it reads the body, a 413 among them, into a group of errors.)"""

    def change(self, headers: MutableHeaders, status: int, scope: Scope) -> None:
        if headers.get("content-type", "").startswith("text/html") and CLIENT_COOKIE not in Request(scope).cookies:
            cookie = Response()
            cookie.set_cookie(CLIENT_COOKIE, uuid.uuid4().hex, max_age=365 * 24 * 3600, httponly=True, samesite="lax")
            headers.append("set-cookie", cookie.headers["set-cookie"])


def _too_large(what: str) -> HTTPException:
    """The student reads this one (the page shows the detail): in both languages, then the numbers."""
    texts = both_languages("grading.too-large").values()
    limit = " / ".join(text.format(limit=MAX_SOURCE_BYTES // 1024) for text in texts)
    return HTTPException(status_code=413, detail=f"{limit} ({what}; at most {MAX_SOURCE_BYTES} bytes of UTF-8)")


def _invalid(message: str) -> HTTPException:
    return HTTPException(status_code=422, detail=message)


def _source(body: bytes) -> str:
    try:
        data = json.loads(body)
    except (ValueError, RecursionError):  # RecursionError: thousands of nested brackets
        raise _invalid('the body must be JSON: {"source": "<GLSL>"}') from None
    source = data.get("source") if isinstance(data, dict) else None
    if not isinstance(source, str):
        raise _invalid('the body must be JSON with a string field "source": {"source": "<GLSL>"}')
    try:
        size = len(source.encode("utf-8"))
    except UnicodeEncodeError:
        raise _invalid("the source is not valid Unicode text") from None
    if size > MAX_SOURCE_BYTES:
        raise _too_large(f"the source has {size} bytes")
    if not storable(source):
        raise _invalid(" / ".join(both_languages("request.nul-character").values()))
    return source


def client_of(request: Request, student: StudentSession | None) -> str:
    """Who a submission counts against: the student, else the site's cookie, else the address
    (an anonymous one counts against its address too: server/grading/queue.py)."""
    if student is not None:
        return f"student:{student.student_id}"
    cookie = request.cookies.get(CLIENT_COOKIE, "")
    if CLIENT_ID.fullmatch(cookie):
        return f"client:{cookie}"
    return f"address:{address_of(request)}"


def _refused(full: QueueFull) -> JSONResponse:
    """429 for one client's limit, 503 for the whole queue's, each with Retry-After, a message in
    both languages, and its key and values, which the page shows in its own language."""
    key, status = REFUSALS[full.reason]
    values = {"pending": full.pending, "seconds": full.retry_after}
    detail = " / ".join(text.format(**values) for text in both_languages(key).values())
    return JSONResponse({"detail": detail, "message": {"key": key, "values": values}}, status_code=status,
                        headers={"Retry-After": str(full.retry_after), "Cache-Control": "no-store"})


def _refused_by_class(refused: SubmissionRefused) -> JSONResponse:
    """403: the class's rules (closed, not yet open, past a refusing deadline, no attempts left)."""
    detail = " / ".join(text.format(**refused.values) for text in both_languages(refused.key).values())
    return JSONResponse({"detail": detail, "message": {"key": refused.key, "values": refused.values}},
                        status_code=403, headers={"Cache-Control": "no-store"})


def visible_to(request: Request, submission: store.Submission) -> bool:
    """A class's submission is its student's and the instructor's; an anonymous one is
    whoever's holds its id (unguessable: 128 random bits), as it always was."""
    if submission.student_id is None or instructor_session(request) is not None:
        return True
    student = student_session(request)
    return student is not None and student.student_id == submission.student_id


def _exercise(exercises: dict[str, Exercise], exercise_id: str) -> Exercise:
    exercise = exercises.get(exercise_id)
    if exercise is None:
        raise HTTPException(status_code=404, detail="no such exercise")
    return exercise


def _config_index(exercise: Exercise, text: str) -> int:
    if not INDEX.fullmatch(text) or int(text) >= len(exercise.configs):
        raise HTTPException(status_code=404, detail=f"the exercise has configurations 0 to {len(exercise.configs) - 1}")
    return int(text)


def create_router(queue: GradingQueue, graders: int = 0, site_url: str | None = None) -> APIRouter:
    """`graders` worker threads in this process, each rendering from `site_url` (this server):
    `python -m server` grades by itself; with 0, other processes (`python -m server.grading.grader`) do."""
    exercises, database = queue.exercises, queue.database

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        await asyncio.to_thread(queue.recover)  # what a crash left: graded now, not lost
        stop = threading.Event()
        queue.run_sweeper(stop)
        await asyncio.to_thread(prune_anonymous_daily, database, queue.data, app.state.settings.anonymous_days,
                                app.state.clock, stop)
        consumer = queue.consumer(site_url, graders, embedded=True) if graders else None
        if consumer is not None:
            consumer.start()
        yield
        stop.set()
        if consumer is not None:
            await asyncio.to_thread(consumer.stop, graceful=True)

    router = APIRouter(lifespan=lifespan)

    def _visible(request: Request, submission_id: str) -> bool:
        """Another student's submission is answered as one that does not exist (404, not 403):
        nobody learns which ids are real."""
        if not SUBMISSION_ID.fullmatch(submission_id):
            return False
        submission = store.find_submission(database, submission_id)
        return submission is not None and visible_to(request, submission)

    @router.post("/api/exercises/{exercise_id}/submissions", status_code=202)
    async def submit(request: Request, exercise_id: str) -> JSONResponse:
        exercise = _exercise(exercises, exercise_id)
        if request.headers.get("content-type", "").partition(";")[0].strip().lower() != "application/json":
            # Another site's form can post text/plain without a preflight, never JSON.
            raise HTTPException(status_code=415, detail=" / ".join(both_languages("grading.json-only").values()))
        source = _source(await request.body())  # at most REALISMO_MAX_BODY_BYTES (BodyCap)
        student = student_session(request)  # None for a session whose record is gone, or ended
        admit = None
        if student is not None:  # a class's submission: the student's token, then the class's rules
            check_csrf(request, request.headers.get(CSRF_HEADER), student.csrf)
            admit = partial(exercise_settings.admit, student_id=student.student_id, class_id=student.class_id,
                            exercise_id=exercise.id, now=request.app.state.clock())
        try:
            answer = await asyncio.to_thread(queue.submit, exercise, source, client_of(request, student),
                                             student and student.student_id, request.app.state.clock(), admit,
                                             address_of(request))
        except QueueFull as full:
            return _refused(full)
        except SubmissionRefused as refused:
            return _refused_by_class(refused)
        answer["kept"] = student is not None  # for a class; an anonymous grade is the visitor's alone
        return JSONResponse(answer, status_code=202, headers={"Cache-Control": "no-store"})

    @router.get("/api/submissions/{submission_id}")
    def submission(request: Request, submission_id: str) -> JSONResponse:
        answer = queue.status(submission_id) if _visible(request, submission_id) else None
        if answer is None:
            raise HTTPException(status_code=404, detail="no such submission")
        return JSONResponse(answer, headers={"Cache-Control": "no-store"})

    @router.get("/api/submissions/{submission_id}/{kind}/{index}.png")
    def submission_image(request: Request, submission_id: str, kind: str, index: str) -> FileResponse:
        valid = _visible(request, submission_id) and kind in IMAGE_KINDS and INDEX.fullmatch(index)
        grading = queue.result(submission_id) if valid else None
        path = queue.image_path(grading.id, kind, int(index)) if grading and int(index) < grading.images else None
        if path is None or not path.is_file():
            raise HTTPException(status_code=404, detail="no such image")
        return FileResponse(path, media_type="image/png", headers={"Cache-Control": "private, max-age=31536000"})

    @router.get("/api/exercises/{exercise_id}/reference/{index}.png")
    async def reference(exercise_id: str, index: str) -> Response:
        exercise = _exercise(exercises, exercise_id)
        job = await asyncio.to_thread(queue.reference_job, exercise, _config_index(exercise, index))
        loop = asyncio.get_running_loop()
        deadline = loop.time() + REFERENCE_WAIT
        try:
            while (png := await asyncio.to_thread(job.get)) is None:
                if loop.time() > deadline:
                    await asyncio.to_thread(job.revoke)
                    raise HTTPException(status_code=503, detail="no grader is free to render the reference: try again")
                await asyncio.sleep(REFERENCE_POLL)
        except TaskException as error:
            raise HTTPException(status_code=503, detail=f"the grader could not render the reference: {error}") from None
        return Response(png, media_type="image/png", headers={"Cache-Control": "no-cache"})

    return router
