"""What the instructor's dashboard reads: per class, each student's standing in each
exercise (best score, attempts, last submission, late), the submissions behind a cell,
and the two charts' data. A score counts after its late penalty; the grading that
counts is each submission's newest (a re-grade's, once there is one)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from datetime import datetime, timedelta

import sqlalchemy as sa
from sqlalchemy import Engine

from server.records.submission_store import Grading, Submission, grading_from_row, submission_from_row
from server.records.tables import gradings, students, submissions
from server.site.clock import utc

SCORE_BINS = 10  # the distribution's bars: 0–9, 10–19, …, 90–100


def after_penalty(score: float, penalty_percent: int) -> float:
    return round(score * (100 - penalty_percent) / 100, 2)


@dataclass(frozen=True)
class Cell:
    best: float | None  # the best score after penalties; None while nothing is graded
    attempts: int
    last_at: datetime
    last_late: bool


@dataclass(frozen=True)
class StudentRow:
    id: int
    university_id: str  # as compared (server/classroom/identities.py)
    typed_university_id: str  # as the student typed it
    name: str
    email: str | None
    cells: dict[str, Cell]


def _latest_gradings(connection: sa.Connection, submission_ids: sa.Select) -> dict[str, Grading]:
    query = sa.select(gradings).where(gradings.c.submission_id.in_(submission_ids)).order_by(gradings.c.graded_at)
    return {row.submission_id: grading_from_row(row) for row in connection.execute(query)}  # the newest wins


def class_table(engine: Engine, class_id: int) -> list[StudentRow]:
    """Every student of the class, by name, with a cell for each exercise they submitted to."""
    class_submissions = sa.select(submissions).join(students).where(students.c.class_id == class_id)
    with engine.connect() as connection:
        roster = connection.execute(sa.select(students).where(students.c.class_id == class_id)
                                    .order_by(students.c.name, students.c.university_id)).all()
        sent = [submission_from_row(row) for row in connection.execute(class_submissions.order_by(submissions.c.sequence))]
        latest = _latest_gradings(connection, sa.select(class_submissions.subquery().c.id))
    by_cell: dict[tuple[int, str], list[Submission]] = {}
    for submission in sent:
        by_cell.setdefault((submission.student_id, submission.exercise_id), []).append(submission)
    rows = []
    for student in roster:
        cells = {}
        for (student_id, exercise_id), attempts in by_cell.items():
            if student_id != student.id:
                continue
            scores = [after_penalty(latest[s.id].score, s.penalty_percent) for s in attempts if s.id in latest]
            last = max(attempts, key=lambda s: s.submitted_at)
            cells[exercise_id] = Cell(max(scores, default=None), len(attempts), last.submitted_at, last.late)
        rows.append(StudentRow(student.id, student.university_id, student.typed_university_id, student.name,
                               student.email, cells))
    return rows


def student_of_class(engine: Engine, student_id: int) -> sa.Row | None:
    with engine.connect() as connection:
        return connection.execute(sa.select(students).where(students.c.id == student_id)).first()


def cell_submissions(engine: Engine, student_id: int, exercise_id: str) -> list[tuple[Submission, list[Grading]]]:
    """The student's submissions to the exercise, newest first, each with its gradings, oldest first."""
    mine = sa.select(submissions).where(submissions.c.student_id == student_id,
                                        submissions.c.exercise_id == exercise_id)
    with engine.connect() as connection:
        sent = [submission_from_row(row) for row in connection.execute(mine.order_by(submissions.c.sequence.desc()))]
        query = (sa.select(gradings).where(gradings.c.submission_id.in_(sa.select(mine.subquery().c.id)))
                 .order_by(gradings.c.graded_at))
        found: dict[str, list[Grading]] = {}
        for row in connection.execute(query):
            found.setdefault(row.submission_id, []).append(grading_from_row(row))
    return [(submission, found.get(submission.id, [])) for submission in sent]


def score_distribution(rows: list[StudentRow], exercise_id: str) -> list[int]:
    """How many students' best scores fall in each tenth (100 in the last)."""
    counts = [0] * SCORE_BINS
    for row in rows:
        cell = row.cells.get(exercise_id)
        if cell is not None and cell.best is not None:
            counts[min(int(cell.best // (100 / SCORE_BINS)), SCORE_BINS - 1)] += 1
    return counts


def submissions_per_hour(engine: Engine, class_id: int, exercise_id: str,
                         deadline: datetime | None) -> list[tuple[datetime, int]]:
    """Each hour (UTC, on the hour) from the first submission to the last, with how many
    arrived in it; around the deadline the two days before it and the day after, so that
    the rush before the deadline and the late ones after it are both in view."""
    query = (sa.select(submissions.c.submitted_at).join(students)
             .where(students.c.class_id == class_id, submissions.c.exercise_id == exercise_id))
    with engine.connect() as connection:
        times = [utc(moment) for moment in connection.execute(query).scalars()]
    hours = Counter(moment.replace(minute=0, second=0, microsecond=0) for moment in times)
    if deadline is not None:
        hour = deadline.replace(minute=0, second=0, microsecond=0)
        start, end = hour - timedelta(hours=48), hour + timedelta(hours=24)
    elif hours:
        start, end = min(hours), max(hours)
    else:
        return []
    span = int((end - start) / timedelta(hours=1))
    return [(start + timedelta(hours=step), hours.get(start + timedelta(hours=step), 0)) for step in range(span + 1)]
