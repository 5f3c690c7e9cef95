"""What a page shows of a lesson's quiz for this request: the questions without their
answers, and a signed-in student's earlier answers with their verdicts (the quiz's own
page and its lesson's page both show it: server/quizzes/routes.py, server/lessons/routes.py)."""

from __future__ import annotations

from fastapi import Request

from server.classroom.sessions import signed_in_student, student_session
from server.lessons.catalog import Demo
from server.quizzes.quiz import Quiz
from server.records import quiz_answers
from server.site.http_policy import json_in_html


def earlier_answers(request: Request, quiz: Quiz, lang: str) -> dict[str, dict]:
    """A signed-in student's stored answers, with what they were told."""
    student = student_session(request) if signed_in_student(request) else None
    if student is None:
        return {}
    stored = quiz_answers.answers_of(request.app.state.database, student.student_id, quiz.lesson)
    return {item.id: {**item.verdict(lang, stored[item.id].choice), "choice": stored[item.id].choice,
                      "text": stored[item.id].text, "kept": True}
            for item in quiz.items if item.id in stored}


def quiz_context(request: Request, quiz: Quiz, lang: str, shown: dict[str, dict] | None = None) -> dict:
    """What partials/quiz.html needs, on the quiz's page and on its lesson's."""
    student = signed_in_student(request)
    verdicts = {**earlier_answers(request, quiz, lang), **(shown or {})}
    public = [item.public(lang) for item in quiz.items]
    return {"quiz": quiz, "quiz_items": public, "quiz_verdicts": verdicts, "quiz_csrf": student and student.csrf,
            "quiz_data": json_in_html({"lesson": quiz.lesson, "csrf": student and student.csrf})}


def lesson_page_part(request: Request, demo: Demo, lang: str) -> dict | None:
    """The lesson's quiz on the lesson's own page (a LessonPagePart: server/lessons/routes.py)."""
    quiz = request.app.state.quizzes.get(demo.slug)
    return None if quiz is None else quiz_context(request, quiz, lang)
