"""The quizzes' routes (server/quizzes/quiz.py):

    GET  /quizzes/                          the list
    GET  /quizzes/<lesson>                  the questions, without their answers (a signed-in
                                            student's earlier answers with their verdicts)
    POST /quizzes/<lesson>/<item>           a form's answer (choice= or text=): the page again, with the verdict
    GET  /api/quizzes/<lesson>              the questions as JSON, without their answers
    POST /api/quizzes/<lesson>/items/<item>/answer  {"choice": "b"} or {"text": "…"} → the verdict

A verdict (right or not, the right option and its explanation, or the model answer) is
sent only in answer to an answer. A class's student's answer is stored, once per question
(their X-CSRF-Token, or the form's token, required); an anonymous one is checked and
forgotten. A choice the item does not have is a 422.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Form, HTTPException, Request
from fastapi.responses import HTMLResponse, JSONResponse
from pydantic import BaseModel, Field

from server.classroom.csrf import CSRF_HEADER, check_csrf
from server.classroom.sessions import signed_in_student, student_session
from server.lessons.catalog import DEMOS_BY_SLUG
from server.quizzes.quiz import MAX_OPEN_ANSWER, Item, Quiz
from server.quizzes.view import earlier_answers, quiz_context
from server.records import quiz_answers
from server.records.database import storable
from server.site.i18n import both_languages
from server.site.pages import not_found, page_context, templates

router = APIRouter()


def _quiz(request: Request, lesson: str) -> Quiz | None:
    return request.app.state.quizzes.get(lesson)


def _answer(item: Item, choice: object, text: object) -> tuple[str | None, str | None]:
    """The answer, checked against the item: 422 with a sentence for anything else."""
    if item.kind == "choice":
        options = [option.id for option in item.options]
        if not isinstance(choice, str) or choice not in options:
            raise HTTPException(422, detail=f"«choice» must be one of this question's options: {', '.join(options)}")
        return choice, None
    if not isinstance(text, str) or not text.strip() or len(text) > MAX_OPEN_ANSWER:
        raise HTTPException(422, detail=f"«text» must be your answer, 1 to {MAX_OPEN_ANSWER} characters")
    if not storable(text):
        raise HTTPException(422, detail=" / ".join(both_languages("request.nul-character").values()))
    return None, text.strip()


def _answered(request: Request, quiz: Quiz, item: Item, choice: str | None, text: str | None, lang: str) -> dict:
    """The verdict; stored too when a class's student answered (`kept`)."""
    verdict = item.verdict(lang, choice)
    student = student_session(request) if signed_in_student(request) else None
    if student is not None:
        quiz_answers.record(request.app.state.database, student.student_id, quiz.lesson, item.id, choice, text,
                            verdict["correct"], request.app.state.clock())
    return {**verdict, "choice": choice, "kept": student is not None}


@router.get("/quizzes/", response_class=HTMLResponse)
def quiz_list(request: Request) -> HTMLResponse:
    context = page_context(request, quizzes=list(request.app.state.quizzes.values()), demos=DEMOS_BY_SLUG)
    return templates.TemplateResponse(request, "quizzes.html", context)


def _quiz_page(request: Request, quiz: Quiz, shown: dict[str, dict] | None = None,
               status_code: int = 200) -> HTMLResponse:
    context = page_context(request, title_key=DEMOS_BY_SLUG[quiz.lesson].title_key)
    context.update(quiz_context(request, quiz, context["lang"], shown))
    return templates.TemplateResponse(request, "quiz.html", context, status_code=status_code,
                                      headers={"Cache-Control": "no-store"})


@router.get("/quizzes/{lesson}", response_class=HTMLResponse)
def quiz_page(request: Request, lesson: str) -> HTMLResponse:
    quiz = _quiz(request, lesson)
    if quiz is None:
        return not_found(request, "notfound.quiz", lesson=lesson)
    return _quiz_page(request, quiz)


@router.post("/quizzes/{lesson}/{item_id}", response_class=HTMLResponse)
def answer_form(request: Request, lesson: str, item_id: str, choice: Annotated[str | None, Form()] = None,
                text: Annotated[str | None, Form()] = None, csrf: Annotated[str | None, Form()] = None) -> HTMLResponse:
    """Without JavaScript: the form's answer, then the page with its verdict beside the question."""
    quiz = _quiz(request, lesson)
    item = quiz.item(item_id) if quiz else None
    if item is None:
        return not_found(request, "notfound.quiz", lesson=lesson)
    student = signed_in_student(request)
    if student is not None:
        check_csrf(request, csrf, student.csrf)
    lang = page_context(request)["lang"]
    try:
        answer = _answer(item, choice, text)
    except HTTPException:
        return _quiz_page(request, quiz, {item.id: {"invalid": True}}, status_code=422)
    return _quiz_page(request, quiz, {item.id: {**_answered(request, quiz, item, *answer, lang), "text": answer[1]}})


@router.get("/api/quizzes/{lesson}")
def quiz_questions(request: Request, lesson: str, lang: str = "es") -> JSONResponse:
    quiz = _quiz(request, lesson)
    if quiz is None:
        raise HTTPException(404, detail="no quiz for that lesson")
    lang = lang if lang in ("es", "en") else "es"
    return JSONResponse({"lesson": quiz.lesson, "items": [item.public(lang) for item in quiz.items],
                         "answered": earlier_answers(request, quiz, lang)}, headers={"Cache-Control": "no-store"})


class Answer(BaseModel):
    """{"choice": "<option id>"} for a multiple-choice question, {"text": "<answer>"} for an open one."""

    choice: str | None = Field(default=None, max_length=20)
    text: str | None = Field(default=None, max_length=MAX_OPEN_ANSWER)


@router.post("/api/quizzes/{lesson}/items/{item_id}/answer")
def answer(request: Request, lesson: str, item_id: str, body: Answer, lang: str = "es") -> JSONResponse:
    quiz = _quiz(request, lesson)
    item = quiz.item(item_id) if quiz else None
    if item is None:
        raise HTTPException(404, detail="no such question")
    student = signed_in_student(request)
    if student is not None:
        check_csrf(request, request.headers.get(CSRF_HEADER), student.csrf)
    choice, text = _answer(item, body.choice, body.text)
    lang = lang if lang in ("es", "en") else "es"
    return JSONResponse(_answered(request, quiz, item, choice, text, lang), headers={"Cache-Control": "no-store"})
