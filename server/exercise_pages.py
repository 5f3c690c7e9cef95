"""The students' exercise pages: the list, and one page per exercise with the editor.

The page carries the starter (never the solution, which only the grader reads) and
the lesson's schema and messages, so the lesson's own module renders the student's
shader in place of its file.
"""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse

from server.catalog import DEMOS_BY_SLUG
from server.exercises import Exercise
from server.pages import not_found, page_context, page_data, templates

router = APIRouter()


def _exercises(request: Request) -> dict[str, Exercise]:
    return request.app.state.exercises


@router.get("/exercises/", response_class=HTMLResponse)
def exercise_list(request: Request) -> HTMLResponse:
    context = page_context(request, exercises=list(_exercises(request).values()), demos=DEMOS_BY_SLUG)
    return templates.TemplateResponse(request, "exercises.html", context)


@router.get("/exercises/{exercise_id}", response_class=HTMLResponse)
def exercise_page(request: Request, exercise_id: str) -> HTMLResponse:
    exercise = _exercises(request).get(exercise_id)
    if exercise is None:
        return not_found(request, "notfound.exercise", id=exercise_id)
    context = page_context(request, exercise=exercise, demo=DEMOS_BY_SLUG[exercise.lesson])
    public = {"id": exercise.id, "shader": exercise.shader, "starter": exercise.starter_source(),
              "configs": list(exercise.configs), "size": list(exercise.size), "hiddenSize": list(exercise.hidden.size),
              "uniforms": exercise.uniforms(), "passMark": exercise.pass_mark}
    context["page_data"] = page_data(DEMOS_BY_SLUG[exercise.lesson], context["lang"], exercise=public)
    return templates.TemplateResponse(request, "exercise.html", context)
