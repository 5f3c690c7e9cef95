"""The instructor's pages, behind the sign-in (server/classroom/sign_in_routes.py):

    GET  /instructor                      the classes, and one class's students × exercises
                                          (?class=ID&exercise=ID&sort=name|university_id|<exercise>&order=asc|desc)
    POST /instructor/classes              a new class (name, course year)
    GET  /instructor/classes/<id>         its join code, students (PIN reset) and exercise settings
    POST /instructor/classes/<id>/code | joining | students/<sid>/pin | exercises/<exercise>
    GET  /instructor/classes/<id>/grades.csv?identifier=university_id|email&delimiter=comma|semicolon|…
    GET  /instructor/students/<sid>/exercises/<exercise>   one cell: every submission, its images, its log
    POST /instructor/exercises/<exercise>/regrade          → /instructor/regrades/<id> (its progress)
    GET  /api/instructor/regrades/<id>    the same progress as JSON

The dashboard also counts, for the chosen class, how many students chose each option of
every quiz question (server/records/quiz_answers.py).

Every form carries the session's CSRF token; an unknown class, student or exercise is a 404.
"""

from __future__ import annotations

import math
import re
import unicodedata
from datetime import datetime, timezone
from typing import Annotated
from urllib.parse import quote

from fastapi import APIRouter, Depends, Form, HTTPException, Path, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response

from server.classroom import classes, exercise_settings, gradebook, moodle
from server.classroom.exercise_settings import LATE_POLICIES, ExerciseSettings
from server.classroom.identities import has_invisible, without_invisible
from server.classroom.sign_in_routes import require_instructor_api, require_instructor_csrf, require_instructor_page
from server.lessons.catalog import DEMOS_BY_SLUG
from server.records import quiz_answers
from server.records.submission_store import image_urls
from server.records.tables import classes as class_table
from server.records.throttles import PIN_BY_STUDENT
from server.site.clock import COURSE_TIME_ZONE
from server.site.http_policy import echoed
from server.site.pages import not_found, page_context, templates

SORTS = ("name", "university_id")
# A row's id as a URL gives it: in the range both engines' integers hold, else a 422.
RowId = Annotated[int, Path(ge=1, le=2**31 - 1)]
MAX_PENALTY = 100

router = APIRouter()
templates.env.globals["shown"] = exercise_settings.shown  # a time as the class reads it (Europe/Madrid)
Instructor = Annotated[dict, Depends(require_instructor_page)]
# Signed in first (a form sent without a session goes to the sign-in page), then the token.
Changing = [Depends(require_instructor_page), Depends(require_instructor_csrf)]


def _exercises(request: Request) -> dict:
    """The site's exercises, by id (server/exercises/exercise.py's Exercise, loaded by app.py)."""
    return request.app.state.exercises


def _class(request: Request, class_id: int):
    with request.app.state.database.connect() as connection:
        found = connection.execute(class_table.select().where(class_table.c.id == class_id)).first()
    if found is None:
        raise HTTPException(404, detail="no such class")
    return found


def _all_classes(request: Request) -> list:
    with request.app.state.database.connect() as connection:
        return connection.execute(class_table.select().order_by(class_table.c.created_at.desc())).all()


def _page(request: Request, template: str, session: dict, status_code: int = 200, **values) -> HTMLResponse:
    context = page_context(request, csrf=session["csrf"], **values)
    return templates.TemplateResponse(request, template, context, status_code=status_code,
                                      headers={"Cache-Control": "no-store"})


def _back(path: str) -> RedirectResponse:
    return RedirectResponse(path, status_code=303)


def _chosen(value: str | None, options, default):
    return value if value in options else default


@router.get("/instructor", response_class=HTMLResponse)
def dashboard(request: Request, session: Instructor) -> HTMLResponse:
    """Filtered by ?class= and ?exercise=, sorted by ?sort= and ?order=: links and a GET form,
    so that the table works from the keyboard and without JavaScript, and a view can be shared."""
    query = request.query_params
    all_classes = _all_classes(request)
    chosen = next((c for c in all_classes if str(c.id) == query.get("class")), all_classes[0] if all_classes else None)
    exercises = _exercises(request)
    shown = [exercises[query["exercise"]]] if query.get("exercise") in exercises else list(exercises.values())
    rows, charts = [], []
    if chosen is not None:
        rows = gradebook.class_table(request.app.state.database, chosen.id)
        sort_by = _chosen(query.get("sort"), (*SORTS, *exercises), "name")
        descending = query.get("order") == "desc"
        rows.sort(key=lambda row: _sort_key(row, sort_by), reverse=descending)
        settings = exercise_settings.load_class(request.app.state.database, chosen.id, [item.id for item in shown])
        for item in shown:
            deadline = settings[item.id].deadline
            charts.append({"id": item.id, "title": item.title, "deadline": deadline,
                           "score_bins": gradebook.score_distribution(rows, item.id),
                           "hours": gradebook.submissions_per_hour(request.app.state.database, chosen.id, item.id,
                                                                   deadline)})
    quizzes = request.app.state.quizzes.values()
    answers = {quiz.lesson: quiz_answers.class_counts(request.app.state.database, chosen.id, quiz.lesson)
               for quiz in quizzes} if chosen is not None else {}
    return _page(request, "instructor.html", session, classes=all_classes, chosen=chosen, exercises=shown,
                 quizzes=quizzes, quiz_counts=answers,
                 demo_titles={slug: demo.title_key for slug, demo in DEMOS_BY_SLUG.items()},
                 all_exercises=list(exercises.values()), rows=rows, charts=charts,
                 sort=query.get("sort") or "name", order="desc" if query.get("order") == "desc" else "asc",
                 filter_exercise=query.get("exercise") if query.get("exercise") in exercises else "")


def _sort_key(row: gradebook.StudentRow, sort_by: str) -> tuple:
    if sort_by == "name":
        return (row.name.casefold(), row.university_id)
    if sort_by == "university_id":
        return (row.university_id,)
    cell = row.cells.get(sort_by)
    best = cell.best if cell is not None and cell.best is not None else -math.inf  # no grade sorts below 0
    return (best, row.name.casefold())


@router.post("/instructor/classes", dependencies=Changing)
def create_class(request: Request, session: Instructor, name: Annotated[str, Form()] = "",
                 course_year: Annotated[str, Form()] = "") -> Response:
    name, course_year = name.strip(), course_year.strip()
    error = "instructor.class.invalid" if not (1 <= len(name) <= 200 and 1 <= len(course_year) <= 20) else \
        "instructor.class.invisible" if has_invisible(name + course_year) else None
    if error is not None:
        return _page(request, "instructor.html", session, status_code=422, classes=_all_classes(request),
                     chosen=None, exercises=[], all_exercises=[], rows=[], charts=[], sort="name", order="asc",
                     filter_exercise="", error=error,
                     values={"name": echoed(without_invisible(name)), "course_year": echoed(without_invisible(course_year))})
    class_id = classes.create_class(request.app.state.database, name, course_year)
    return _back(f"/instructor/classes/{class_id}")


@router.get("/instructor/classes/{class_id}", response_class=HTMLResponse)
def class_page(request: Request, session: Instructor, class_id: RowId, error: str | None = None) -> HTMLResponse:
    found = _class(request, class_id)
    database = request.app.state.database
    rows = gradebook.class_table(database, class_id)
    settings = exercise_settings.load_class(database, class_id, _exercises(request))
    locked = PIN_BY_STUDENT.locked_keys(database, [str(row.id) for row in rows], request.app.state.clock())
    return _page(request, "instructor_class.html", session, the_class=found, students=rows, locked=locked,
                 exercises=list(_exercises(request).values()), settings=settings, late_policies=LATE_POLICIES,
                 identifiers=moodle.IDENTIFIERS, delimiters=list(moodle.DELIMITERS), local_input=_local_input,
                 error=error if error in settings else None)


@router.post("/instructor/classes/{class_id}/code", dependencies=Changing)
def regenerate_code(request: Request, session: Instructor, class_id: RowId) -> Response:
    _class(request, class_id)
    classes.regenerate_code(request.app.state.database, class_id)
    return _back(f"/instructor/classes/{class_id}")


@router.post("/instructor/classes/{class_id}/joining", dependencies=Changing)
def set_joining(request: Request, session: Instructor, class_id: RowId,
                open_: Annotated[str, Form(alias="open")] = "") -> Response:
    _class(request, class_id)
    classes.set_joining(request.app.state.database, class_id, open_ == "1")
    return _back(f"/instructor/classes/{class_id}")


@router.post("/instructor/classes/{class_id}/students/{student_id}/pin", dependencies=Changing)
def reset_pin(request: Request, session: Instructor, class_id: RowId, student_id: RowId) -> HTMLResponse:
    the_class = _class(request, class_id)
    student = gradebook.student_of_class(request.app.state.database, student_id)
    if student is None or student.class_id != class_id:
        raise HTTPException(404, detail="no such student in this class")
    pin = classes.reset_pin(request.app.state.database, student_id)
    PIN_BY_STUDENT.forgive(request.app.state.database, str(student_id))  # a lock ends with the PIN that caused it
    return _page(request, "instructor_pin.html", session, the_class=the_class, student=student, pin=pin)


def _local_input(moment: datetime | None) -> str:
    """A time for an <input type="datetime-local">: the course's wall clock, to the second."""
    return moment.astimezone(COURSE_TIME_ZONE).strftime("%Y-%m-%dT%H:%M:%S") if moment else ""


def _from_local_input(text: str) -> datetime | None:
    """The form's wall-clock time in Europe/Madrid (as the instructor reads it), as an aware time."""
    if not text.strip():
        return None
    moment = datetime.fromisoformat(text.strip()).replace(tzinfo=COURSE_TIME_ZONE)
    moment.astimezone(timezone.utc)  # raises OverflowError at the ends of the calendar (0001-01-01)
    return moment


@router.post("/instructor/classes/{class_id}/exercises/{exercise_id}", dependencies=Changing)
def save_settings(request: Request, session: Instructor, class_id: RowId, exercise_id: str,
                  is_open: Annotated[str, Form()] = "", opens_at: Annotated[str, Form()] = "",
                  deadline: Annotated[str, Form()] = "", late_policy: Annotated[str, Form()] = "accept-marked",
                  penalty_percent: Annotated[str, Form()] = "0",
                  max_attempts: Annotated[str, Form()] = "") -> Response:
    _class(request, class_id)
    if exercise_id not in _exercises(request):
        raise HTTPException(404, detail="no such exercise")
    try:
        settings = ExerciseSettings(
            is_open=is_open == "1", opens_at=_from_local_input(opens_at), deadline=_from_local_input(deadline),
            late_policy=late_policy, penalty_percent=int(penalty_percent or 0),
            max_attempts=int(max_attempts) if max_attempts.strip() else None)
    except (ValueError, OverflowError):  # out of range, or not a number or a date at all: nothing is saved
        return _back(f"/instructor/classes/{class_id}?error={exercise_id}#settings-{exercise_id}")
    exercise_settings.save(request.app.state.database, class_id, exercise_id, settings)
    return _back(f"/instructor/classes/{class_id}#settings-{exercise_id}")


@router.get("/instructor/classes/{class_id}/grades.csv")
def grades_csv(request: Request, session: Instructor, class_id: RowId, identifier: str = "university_id",
               delimiter: str = "comma") -> Response:
    the_class = _class(request, class_id)
    if identifier not in moodle.IDENTIFIERS or delimiter not in moodle.DELIMITERS:
        raise HTTPException(422, detail=f"identifier must be one of {', '.join(moodle.IDENTIFIERS)} and delimiter "
                                        f"one of {', '.join(moodle.DELIMITERS)}")
    lang = page_context(request)["lang"]
    exercises = list(_exercises(request).values())
    columns = [moodle.GradeColumn(item.id, item.title[lang], item.points) for item in exercises]
    rows = gradebook.class_table(request.app.state.database, class_id)
    grades = [moodle.StudentGrades(row.university_id, row.email, row.name,
                                   {item.id: row.cells[item.id].best if item.id in row.cells else None
                                    for item in exercises}) for row in rows]
    body, left_out = moodle.grades_csv(grades, columns, identifier, moodle.DELIMITERS[delimiter])
    name = f"notas-{the_class.name}-{the_class.course_year}.csv"
    # A header is Latin-1: the class's own name (any script) goes percent-encoded (RFC 6266),
    # with a plain ASCII name for a browser that reads only that.
    ascii_name = re.sub(r"[^A-Za-z0-9._]+", "-", unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode())
    disposition = f"attachment; filename=\"{ascii_name}\"; filename*=UTF-8''{quote(name, safe='')}"
    headers = {"Content-Disposition": disposition, "Cache-Control": "no-store",
               "X-Left-Out": str(len(left_out))}
    return Response(body, media_type="text/csv; charset=utf-8", headers=headers)


@router.get("/instructor/students/{student_id}/exercises/{exercise_id}", response_class=HTMLResponse)
def cell_page(request: Request, session: Instructor, student_id: RowId, exercise_id: str) -> HTMLResponse:
    student = gradebook.student_of_class(request.app.state.database, student_id)
    exercise = _exercises(request).get(exercise_id)
    if student is None or exercise is None:
        return not_found(request, "notfound.body", path=request.url.path)
    sent = gradebook.cell_submissions(request.app.state.database, student_id, exercise_id)
    return _page(request, "instructor_cell.html", session, student=student, the_class=_class(request, student.class_id),
                 exercise=exercise, sent=sent, image_urls=image_urls, after_penalty=gradebook.after_penalty)


@router.post("/instructor/exercises/{exercise_id}/regrade", dependencies=Changing)
def regrade(request: Request, session: Instructor, exercise_id: str) -> Response:
    if exercise_id not in _exercises(request):
        raise HTTPException(404, detail="no such exercise")
    regrade_id = request.app.state.queue.regrade(exercise_id, request.app.state.clock())
    return _back(f"/instructor/regrades/{regrade_id}")


def _progress(request: Request, regrade_id: int):
    progress = request.app.state.queue.regrade_progress(regrade_id)
    if progress is None:
        raise HTTPException(404, detail="no such re-grade")
    return progress


@router.get("/instructor/regrades/{regrade_id}", response_class=HTMLResponse)
def regrade_page(request: Request, session: Instructor, regrade_id: RowId) -> HTMLResponse:
    progress = _progress(request, regrade_id)
    return _page(request, "instructor_regrade.html", session, progress=progress,
                 exercise=_exercises(request).get(progress.exercise_id))


@router.get("/api/instructor/regrades/{regrade_id}", dependencies=[Depends(require_instructor_api)])
def regrade_status(request: Request, regrade_id: RowId) -> dict:
    progress = _progress(request, regrade_id)
    return {"id": progress.id, "exercise": progress.exercise_id, "total": progress.total, "done": progress.done,
            "changed": progress.changed, "finished": progress.finished}
