"""The submissions and their gradings in the one database (server/records/tables.py).

A submission's row is committed before the server answers 202; each grading's row when
the server collects the grader's result (server/grading/queue.py), after its PNGs are on
disk in `results/<grading id>/`. A grading is inserted at most once (its primary key is
the grading's id), so a result collected twice, by two servers or after a crash, counts
once. The newest grading of a submission is its result; the older ones are its history.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import datetime, timezone

import sqlalchemy as sa
from sqlalchemy import Connection, Engine
from sqlalchemy.exc import IntegrityError

from server.records.tables import gradings, regrades, submissions
from server.site.clock import utc

# The three images of each graded configuration: the student's, the solution's and FLIP's map.
IMAGE_KINDS = ("image", "reference", "heatmap")


@dataclass(frozen=True)
class Admission:
    """How a class's settings take a new submission (server/classroom/exercise_settings.py judges it)."""
    late: bool
    penalty_percent: int


@dataclass(frozen=True)
class Submission:
    id: str
    exercise_id: str
    student_id: int | None
    client: str
    source: str
    submitted_at: datetime
    sequence: int
    late: bool
    penalty_percent: int
    address: str | None = None  # the sender's: what an anonymous submission's cap counts


@dataclass(frozen=True)
class Grading:
    id: str
    submission_id: str
    regrade_id: int | None
    graded_at: datetime
    seconds: float
    status: str
    score: int
    passed: bool
    log: str | None
    configs: list[dict]
    images: int
    pruned_at: datetime | None

    def summary(self) -> dict:
        """What GradeResult.summary() said when it was graded."""
        return {"status": self.status, "score": self.score, "passed": self.passed, "log": self.log,
                "configs": self.configs}


def regrading_id(submission_id: str, regrade_id: int) -> str:
    """A re-grading's id, the same whoever computes it: the queue's sweep finds the missing
    ones again after a crash without keeping a list of them."""
    return hashlib.blake2b(f"{submission_id}:{regrade_id}".encode(), digest_size=16).hexdigest()


def submission_from_row(row: sa.Row) -> Submission:
    return Submission(row.id, row.exercise_id, row.student_id, row.client, row.source, utc(row.submitted_at),
                      row.sequence, row.late, row.penalty_percent, row.address)


def grading_from_row(row: sa.Row) -> Grading:
    return Grading(row.id, row.submission_id, row.regrade_id, utc(row.graded_at), row.seconds, row.status, row.score,
                   row.passed, row.log, row.configs, row.images, row.pruned_at and utc(row.pruned_at))


def add_submission(engine: Engine, submission: Submission,
                   admit: Callable[[Connection], Admission] | None = None) -> Submission:
    """Stores the submission; `admit`, when given, judges it first in the same transaction
    (server/classroom/exercise_settings.py), which it may refuse by raising, or mark late. On SQLite the
    transaction takes the write lock before it reads (BEGIN IMMEDIATE), so that what `admit`
    counts cannot change before the insert."""
    with engine.begin() as connection:
        if admit is not None:
            if connection.dialect.name == "sqlite":
                connection.exec_driver_sql("BEGIN IMMEDIATE")
            admission = admit(connection)
            submission = replace(submission, late=admission.late, penalty_percent=admission.penalty_percent)
        # In UTC: SQLite keeps a time without its offset.
        submission = replace(submission, submitted_at=submission.submitted_at.astimezone(timezone.utc))
        connection.execute(submissions.insert().values(**submission.__dict__))
    return submission


def find_submission(engine: Engine, submission_id: str) -> Submission | None:
    with engine.connect() as connection:
        row = connection.execute(sa.select(submissions).where(submissions.c.id == submission_id)).first()
    return row and submission_from_row(row)


def ungraded(engine: Engine) -> list[Submission]:
    """The submissions that were never graded, in their order of arrival: what a server
    starting after a crash puts back in the queue."""
    first = sa.select(gradings.c.id).where(gradings.c.submission_id == submissions.c.id,
                                           gradings.c.regrade_id.is_(None))
    query = sa.select(submissions).where(~sa.exists(first)).order_by(submissions.c.sequence)
    with engine.connect() as connection:
        return [submission_from_row(row) for row in connection.execute(query)]


def add_grading(engine: Engine, grading: Grading) -> bool:
    """False when that grading was already stored (collected before): nothing changes."""
    try:
        with engine.begin() as connection:
            connection.execute(gradings.insert().values(**{**grading.__dict__,
                                                           "graded_at": grading.graded_at.astimezone(timezone.utc)}))
    except IntegrityError:
        return False
    return True


def latest_grading(engine: Engine, submission_id: str) -> Grading | None:
    query = (sa.select(gradings).where(gradings.c.submission_id == submission_id)
             .order_by(gradings.c.graded_at.desc(), gradings.c.id).limit(1))
    with engine.connect() as connection:
        row = connection.execute(query).first()
    return row and grading_from_row(row)


def history(engine: Engine, submission_id: str) -> list[Grading]:
    """Every grading of the submission, oldest first."""
    query = sa.select(gradings).where(gradings.c.submission_id == submission_id).order_by(gradings.c.graded_at)
    with engine.connect() as connection:
        return [grading_from_row(row) for row in connection.execute(query)]


def grading_exists(engine: Engine, grading_id: str) -> bool:
    with engine.connect() as connection:
        return connection.execute(sa.select(gradings.c.id).where(gradings.c.id == grading_id)).first() is not None


@dataclass(frozen=True)
class RegradeProgress:
    id: int
    exercise_id: str
    requested_at: datetime
    total: int
    done: int
    changed: int  # of those done, how many scores differ from the submission's grading before

    @property
    def finished(self) -> bool:
        return self.done >= self.total


def _members(exercise_id: str, requested_at: datetime) -> sa.Select:
    """A re-grade's submissions: the exercise's, sent up to the moment it was asked for."""
    return sa.select(submissions).where(submissions.c.exercise_id == exercise_id,
                                        submissions.c.submitted_at <= requested_at).order_by(submissions.c.sequence)


def start_regrade(engine: Engine, exercise_id: str, now: datetime) -> tuple[int, list[Submission]]:
    with engine.begin() as connection:
        members = [submission_from_row(row) for row in connection.execute(_members(exercise_id, now))]
        regrade_id = connection.execute(regrades.insert().values(
            exercise_id=exercise_id, requested_at=now, total=len(members))).inserted_primary_key[0]
    return regrade_id, members


def regrade_members(engine: Engine, regrade_id: int) -> list[Submission]:
    with engine.connect() as connection:
        regrade = connection.execute(sa.select(regrades).where(regrades.c.id == regrade_id)).one()
        return [submission_from_row(row) for row in connection.execute(_members(regrade.exercise_id, utc(regrade.requested_at)))]


def regrade_progress(engine: Engine, regrade_id: int) -> RegradeProgress | None:
    with engine.connect() as connection:
        regrade = connection.execute(sa.select(regrades).where(regrades.c.id == regrade_id)).first()
        if regrade is None:
            return None
        members = sa.select(submissions.c.id).where(submissions.c.exercise_id == regrade.exercise_id,
                                                    submissions.c.submitted_at <= regrade.requested_at)
        rows = connection.execute(sa.select(gradings.c.submission_id, gradings.c.regrade_id, gradings.c.score)
                                  .where(gradings.c.submission_id.in_(members))
                                  .order_by(gradings.c.submission_id, gradings.c.graded_at)).all()
    done = changed = 0
    before: dict[str, int] = {}  # each submission's score before this re-grade's grading
    for row in rows:
        if row.regrade_id == regrade_id:
            done += 1
            changed += row.submission_id in before and before[row.submission_id] != row.score
        elif row.regrade_id is None or row.regrade_id < regrade_id:
            before[row.submission_id] = row.score
    return RegradeProgress(regrade.id, regrade.exercise_id, utc(regrade.requested_at), regrade.total, done, changed)


def unfinished_regrades(engine: Engine) -> list[int]:
    done = (sa.select(sa.func.count()).select_from(gradings).where(gradings.c.regrade_id == regrades.c.id)
            .scalar_subquery())
    with engine.connect() as connection:
        return list(connection.execute(sa.select(regrades.c.id).where(done < regrades.c.total)).scalars())


def image_urls(submission_id: str, grading: Grading) -> list[dict[str, str]]:
    """Where the page finds the images of the submission's newest grading (none once pruned)."""
    return [{kind: f"/api/submissions/{submission_id}/{kind}/{index}.png" for kind in IMAGE_KINDS}
            for index in range(grading.images)]
