"""The students' exercise pages: the list, and one page per exercise with the editor.

The page carries the starter (never the solution, which only the grader reads) and
the lesson's schema and messages, so the lesson's own module renders the student's
shader in place of its file. For a signed-in student (server/classroom/sessions.py) both pages
also show their class's settings of each exercise (server/classroom/exercise_settings.py), and
the exercise page carries the token its «Entregar» sends: those pages are never cached.
"""

from __future__ import annotations

import sqlalchemy as sa
from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse

from server.classroom import exercise_settings
from server.classroom.exercise_settings import ExerciseSettings, shown
from server.classroom.sessions import signed_in_student, student_session
from server.exercises.exercise import Exercise
from server.lessons.catalog import DEMOS_BY_SLUG
from server.lessons.routes import page_data
from server.records.tables import submissions
from server.site.pages import not_found, page_context, templates

router = APIRouter()
# What the submission routes' refusals name (`message.key`, server/grading/routes.py): the page says them.
SERVER_MESSAGES = ("grading.", "submission.")


def _exercises(request: Request) -> dict[str, Exercise]:
    return request.app.state.exercises


def _settings_shown(request: Request, settings: ExerciseSettings) -> dict:
    """The settings as the student reads them: times in Europe/Madrid, and the opening
    time only while it is still ahead (once it has passed, only `open` matters)."""
    ahead = settings.opens_at is not None and request.app.state.clock() < settings.opens_at
    return {"open": settings.is_open, "opens": shown(settings.opens_at) if ahead else None,
            "deadline": settings.deadline and shown(settings.deadline), "latePolicy": settings.late_policy,
            "penaltyPercent": settings.penalty_percent, "maxAttempts": settings.max_attempts}


def _no_store(response: HTMLResponse) -> HTMLResponse:
    """A page holding a student's settings and token: no copy of it stays in any cache."""
    response.headers["Cache-Control"] = "no-store"
    return response


@router.get("/exercises/", response_class=HTMLResponse)
def exercise_list(request: Request) -> HTMLResponse:
    exercises = list(_exercises(request).values())
    student = signed_in_student(request)
    settings = None
    if student is not None:
        class_id = student_session(request).class_id
        settings = {exercise.id: _settings_shown(request, exercise_settings.load(
            request.app.state.database, class_id, exercise.id)) for exercise in exercises}
    context = page_context(request, exercises=exercises, demos=DEMOS_BY_SLUG, settings=settings)
    page = templates.TemplateResponse(request, "exercises.html", context)
    return page if student is None else _no_store(page)


def _student_data(request: Request, exercise: Exercise) -> dict | None:
    """Who submits, for the page: None for an anonymous visitor, whose grade no class keeps."""
    student = signed_in_student(request)
    if student is None:
        return None
    session = student_session(request)
    engine = request.app.state.database
    with engine.connect() as connection:
        attempts = connection.execute(sa.select(sa.func.count()).select_from(submissions).where(
            submissions.c.student_id == session.student_id, submissions.c.exercise_id == exercise.id)).scalar_one()
    settings = _settings_shown(request, exercise_settings.load(engine, session.class_id, exercise.id))
    return {"name": student.name, "csrf": student.csrf, "settings": {**settings, "attemptsUsed": attempts}}


@router.get("/exercises/{exercise_id}", response_class=HTMLResponse)
def exercise_page(request: Request, exercise_id: str) -> HTMLResponse:
    exercise = _exercises(request).get(exercise_id)
    if exercise is None:
        return not_found(request, "notfound.exercise", id=exercise_id)
    context = page_context(request, exercise=exercise, demo=DEMOS_BY_SLUG[exercise.lesson])
    public = {"id": exercise.id, "shader": exercise.shader, "starter": exercise.starter_source(),
              "configs": list(exercise.configs), "size": list(exercise.size),
              "uniforms": exercise.uniforms(), "passMark": exercise.pass_mark}
    student = _student_data(request, exercise)
    context["page_data"] = page_data(DEMOS_BY_SLUG[exercise.lesson], context["lang"], SERVER_MESSAGES,
                                     exercise=public, student=student)
    page = templates.TemplateResponse(request, "exercise.html", context)
    return page if student is None else _no_store(page)
