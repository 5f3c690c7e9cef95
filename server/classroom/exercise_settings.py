"""An instructor's settings of one exercise for one class, and what they say of a submission.

For each class and exercise: open or closed; when it opens and its deadline (stored in
UTC, shown in Europe/Madrid); what happens after the deadline (`accept-marked`: kept and
marked late; `accept-penalty`: kept, marked, and `penalty_percent` taken off its score;
`refuse`); and a maximum number of attempts (None: no limit). An exercise a class has no
settings for is open, with no deadline and no limit.

`admit` is judged inside the transaction that stores the submission, with the student's
row locked, so that two submissions sent at once cannot both take the last attempt.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from datetime import datetime, timezone

import sqlalchemy as sa
from sqlalchemy import Connection, Engine

from server.records.submission_store import Admission
from server.records.tables import exercise_settings, students, submissions
from server.site.clock import COURSE_TIME_ZONE, utc

LATE_POLICIES = ("accept-marked", "accept-penalty", "refuse")
MAX_ATTEMPTS = 1000
# Every time an instructor may set, on the course's clock: far from the ends of what a
# datetime (and a database) holds.
EARLIEST = datetime(2000, 1, 1, tzinfo=COURSE_TIME_ZONE)
LATEST = datetime(2100, 12, 31, 23, 59, 59, tzinfo=COURSE_TIME_ZONE)


@dataclass(frozen=True)
class ExerciseSettings:
    is_open: bool = True
    opens_at: datetime | None = None
    deadline: datetime | None = None
    late_policy: str = "accept-marked"
    penalty_percent: int = 0
    max_attempts: int | None = None

    def __post_init__(self) -> None:
        if self.late_policy not in LATE_POLICIES:
            raise ValueError(f"late_policy must be one of {', '.join(LATE_POLICIES)}, not {self.late_policy!r}")
        if not 0 <= self.penalty_percent <= 100:
            raise ValueError(f"penalty_percent must be 0 to 100, not {self.penalty_percent}")
        if self.max_attempts is not None and not 1 <= self.max_attempts <= MAX_ATTEMPTS:
            raise ValueError(f"max_attempts must be 1 to {MAX_ATTEMPTS} (or none), not {self.max_attempts}")
        for moment in (self.opens_at, self.deadline):
            if moment is not None and moment.tzinfo is None:
                raise ValueError("opening and deadline times must carry their time zone")
            if moment is not None and not EARLIEST <= moment <= LATEST:
                raise ValueError(f"times must fall between {EARLIEST:%Y} and {LATEST:%Y}, not {moment:%Y-%m-%d}")


class SubmissionRefused(Exception):
    """Why a class's student cannot submit now: a message key (server/messages.toml) and its values."""

    def __init__(self, key: str, **values):
        super().__init__(key)
        self.key = key
        self.values = values


def load(engine: Engine | Connection, class_id: int, exercise_id: str) -> ExerciseSettings:
    query = sa.select(exercise_settings).where(exercise_settings.c.class_id == class_id,
                                               exercise_settings.c.exercise_id == exercise_id)
    if isinstance(engine, Connection):
        row = engine.execute(query).first()
    else:
        with engine.connect() as connection:
            row = connection.execute(query).first()
    return ExerciseSettings() if row is None else _settings(row)


def load_class(engine: Engine, class_id: int, exercise_ids: Iterable[str]) -> dict[str, ExerciseSettings]:
    """The settings of each of the class's exercises in `exercise_ids`, in one query (the dashboard's)."""
    with engine.connect() as connection:
        saved = {row.exercise_id: _settings(row) for row in connection.execute(
            sa.select(exercise_settings).where(exercise_settings.c.class_id == class_id))}
    return {exercise_id: saved.get(exercise_id, ExerciseSettings()) for exercise_id in exercise_ids}


def _settings(row: sa.Row) -> ExerciseSettings:
    return ExerciseSettings(row.is_open, row.opens_at and utc(row.opens_at), row.deadline and utc(row.deadline),
                            row.late_policy, row.penalty_percent, row.max_attempts)


def save(engine: Engine, class_id: int, exercise_id: str, settings: ExerciseSettings) -> None:
    key = {"class_id": class_id, "exercise_id": exercise_id}
    with engine.begin() as connection:
        connection.execute(exercise_settings.delete().filter_by(**key))
        # In UTC: SQLite keeps a time without its offset, so any other zone would come back wrong.
        times = {name: moment and moment.astimezone(timezone.utc)
                 for name, moment in (("opens_at", settings.opens_at), ("deadline", settings.deadline))}
        connection.execute(exercise_settings.insert().values(**key, **{**settings.__dict__, **times}))


def judge(settings: ExerciseSettings, now: datetime, attempts: int) -> Admission:
    """Raises SubmissionRefused; else whether the submission is late, and its penalty."""
    if not settings.is_open:
        raise SubmissionRefused("submission.closed")
    if settings.opens_at is not None and now < settings.opens_at:
        raise SubmissionRefused("submission.not-yet", opens=shown(settings.opens_at))
    if settings.max_attempts is not None and attempts >= settings.max_attempts:
        raise SubmissionRefused("submission.no-attempts-left", attempts=settings.max_attempts)
    late = settings.deadline is not None and now > settings.deadline  # at the deadline itself: on time
    if late and settings.late_policy == "refuse":
        raise SubmissionRefused("submission.too-late", deadline=shown(settings.deadline))
    return Admission(late, settings.penalty_percent if late and settings.late_policy == "accept-penalty" else 0)


def admit(connection: Connection, student_id: int, class_id: int, exercise_id: str, now: datetime) -> Admission:
    """In the transaction that stores the submission: the student's row is locked first
    (SQLite's whole database already is, by BEGIN IMMEDIATE in submission_store)."""
    locked = sa.select(students.c.id).where(students.c.id == student_id, students.c.class_id == class_id)
    if connection.execute(locked.with_for_update()).first() is None:
        raise SubmissionRefused("submission.no-student")  # a session whose record the class no longer has
    attempts = connection.execute(sa.select(sa.func.count()).select_from(submissions).where(
        submissions.c.student_id == student_id, submissions.c.exercise_id == exercise_id)).scalar_one()
    return judge(load(connection, class_id, exercise_id), now, attempts)


def shown(moment: datetime) -> str:
    """A time as the class reads it: Europe/Madrid, with its offset (CET or CEST)."""
    return moment.astimezone(COURSE_TIME_ZONE).strftime("%d/%m/%Y %H:%M:%S %Z")
