"""The submissions and results that a data directory from before the database kept as
files (`submissions/<id>.json`, `results/<id>.json`) become rows; the PNGs stay where
they are (`results/<id>/`), which is where a first grading's images live. The files are
left in place, read by nothing any more: a copy of what was imported.

Revision ID: 0003
Revises: 0002
"""

from __future__ import annotations

import json
import logging
from datetime import datetime, timezone
from pathlib import Path

import sqlalchemy as sa
from alembic import context, op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None

log = logging.getLogger("alembic.runtime.migration")

# The tables as they were at revision 0002: a migration never follows the code's later changes.
metadata = sa.MetaData()
submissions = sa.Table(
    "submissions", metadata,
    sa.Column("id", sa.String(32), primary_key=True), sa.Column("exercise_id", sa.String(64)),
    sa.Column("student_id", sa.Integer), sa.Column("client", sa.String(100)), sa.Column("source", sa.Text),
    sa.Column("submitted_at", sa.DateTime(timezone=True)), sa.Column("sequence", sa.Integer),
    sa.Column("late", sa.Boolean), sa.Column("penalty_percent", sa.Integer),
)
gradings = sa.Table(
    "gradings", metadata,
    sa.Column("id", sa.String(32), primary_key=True), sa.Column("submission_id", sa.String(32)),
    sa.Column("regrade_id", sa.Integer), sa.Column("graded_at", sa.DateTime(timezone=True)),
    sa.Column("seconds", sa.Float), sa.Column("status", sa.String(20)), sa.Column("score", sa.Integer),
    sa.Column("passed", sa.Boolean), sa.Column("log", sa.Text), sa.Column("configs", sa.JSON),
    sa.Column("images", sa.Integer), sa.Column("pruned_at", sa.DateTime(timezone=True)),
)


def _read(path: Path) -> dict | None:
    try:
        record = json.loads(path.read_bytes())
    except (OSError, ValueError):
        log.warning("%s: unreadable, not imported", path)
        return None
    return record if isinstance(record, dict) else None


def _time(text: str | None, fallback: Path) -> datetime:
    try:
        return datetime.fromisoformat(text).astimezone(timezone.utc)
    except (TypeError, ValueError):
        return datetime.fromtimestamp(fallback.stat().st_mtime, timezone.utc)


def upgrade() -> None:
    data = Path(context.config.attributes.get("data") or "")
    folder = data / "submissions"
    if not folder.is_dir():
        return
    connection = op.get_bind()
    imported = 0
    for path in sorted(folder.glob("*.json")):
        record = _read(path)
        if record is None or not {"exercise", "source"} <= record.keys():
            continue
        connection.execute(submissions.insert().values(
            id=path.stem, exercise_id=record["exercise"], student_id=None,
            client=record.get("client", "address:local"), source=record["source"],
            submitted_at=_time(record.get("submitted"), path), sequence=record.get("sequence", 0),
            late=False, penalty_percent=0,
        ))
        imported += 1
        result_path = data / "results" / path.name
        result = _read(result_path) if result_path.is_file() else None
        if result is None or not isinstance(result.get("result"), dict):
            continue  # not graded yet: the server's recovery puts it back in the queue
        summary = result["result"]
        connection.execute(gradings.insert().values(
            id=path.stem, submission_id=path.stem, regrade_id=None,
            graded_at=_time(result.get("graded"), result_path), seconds=result.get("seconds", 0.0),
            status=summary.get("status", "error"), score=summary.get("score", 0),
            passed=bool(summary.get("passed")), log=summary.get("log"), configs=summary.get("configs", []),
            images=len(result.get("images") or []),
            pruned_at=_time(result["pruned"], result_path) if result.get("pruned") else None,
        ))
    if imported:
        log.info("imported %d submissions from %s", imported, folder)


def downgrade() -> None:
    """The files were never removed: the rows go, and the files are what remains."""
    connection = op.get_bind()
    connection.execute(gradings.delete())
    connection.execute(submissions.delete())
