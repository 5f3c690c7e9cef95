"""The class's students' quiz answers in the one database (server/records/tables.py): stored once
per student and question, answering again replaces the answer; and what the dashboard
counts of them."""

from __future__ import annotations

from collections import Counter
from datetime import datetime, timezone

import sqlalchemy as sa
from sqlalchemy import Engine

from server.records.tables import quiz_answers, students


def record(engine: Engine, student_id: int, lesson: str, item_id: str, choice: str | None, text: str | None,
           correct: bool | None, now: datetime) -> None:
    key = {"student_id": student_id, "lesson": lesson, "item_id": item_id}
    values = {"choice": choice, "text": text, "correct": correct, "answered_at": now.astimezone(timezone.utc)}
    with engine.begin() as connection:
        # The student's row first: two answers sent at once take turns, and the second replaces the first.
        connection.execute(sa.select(students.c.id).where(students.c.id == student_id).with_for_update())
        changed = connection.execute(quiz_answers.update().filter_by(**key).values(**values)).rowcount
        if not changed:
            connection.execute(quiz_answers.insert().values(**key, **values))


def answers_of(engine: Engine, student_id: int, lesson: str) -> dict[str, sa.Row]:
    query = sa.select(quiz_answers).where(quiz_answers.c.student_id == student_id, quiz_answers.c.lesson == lesson)
    with engine.connect() as connection:
        return {row.item_id: row for row in connection.execute(query)}


def class_counts(engine: Engine, class_id: int, lesson: str) -> dict[str, Counter]:
    """Per question, how many of the class's students chose each option (an open item's
    answers count under None)."""
    query = (sa.select(quiz_answers.c.item_id, quiz_answers.c.choice, sa.func.count())
             .join(students).where(students.c.class_id == class_id, quiz_answers.c.lesson == lesson)
             .group_by(quiz_answers.c.item_id, quiz_answers.c.choice))
    counts: dict[str, Counter] = {}
    with engine.connect() as connection:
        for item_id, choice, count in connection.execute(query):
            counts.setdefault(item_id, Counter())[choice] = count
    return counts
