"""How long records are kept, and what the data directory holds: `prune` removes the PNGs of
old gradings and keeps their rows (what a grade rests on), `prune_anonymous` deletes old
anonymous submissions outright, daily in the server (`prune_anonymous_daily`), and `usage`
adds up the data directory by kind. `python -m server.admin` runs them (server/admin.py)."""

from __future__ import annotations

import logging
import os
import shutil
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from pathlib import Path, PurePath

import sqlalchemy as sa
from sqlalchemy import Engine

from server.records.database import SQLITE_FILE, create_database_engine, migrate
from server.records.tables import gradings, submissions
from server.site.clock import utc
from server.site.settings import load_settings

SECONDS_PER_DAY = 86400.0
DELETED_AT_ONCE = 500  # submissions per statement: a long IN list stays within both engines' limits
logger = logging.getLogger(__name__)
# The kinds `usage` reports, in its order: key → label (Spanish / English).
KINDS = {
    "database": "base de datos / database (realismo.sqlite3*)",
    "submissions": "entregas importadas (JSON) / imported submissions (JSON)",
    "results": "resultados importados (JSON) / imported results (JSON)",
    "result-images": "imágenes de resultados / result images",
    "exercise-references": "referencias de ejercicios / exercise references",
    "ssao-reference": "caché de referencias SSAO / SSAO reference cache",
    "queue": "cola de corrección / grading queue (grading.sqlite3*)",
    "other": "otros / other",
}


@dataclass
class Tally:
    """Files and their bytes: what `usage` reports per kind and `prune` per result."""

    files: int = 0
    bytes: int = 0

    def add(self, size: int) -> None:
        self.files += 1
        self.bytes += size


def human(size: int) -> str:
    """Binary units, as the documentation counts the source limit (64 KB = 65536 bytes)."""
    if size < 1024:
        return f"{size} B"
    value = float(size)
    for unit in ("KB", "MB", "GB", "TB"):
        value /= 1024
        if value < 1024 or unit == "TB":
            break
    return f"{value:.1f} {unit}"


def open_database(data: Path) -> Engine:
    """The site's database: REALISMO_DATABASE's, or the SQLite file in `data`, at the newest schema
    (a data directory from before the database has its files imported)."""
    engine = create_database_engine(load_settings().database or f"sqlite:///{data / SQLITE_FILE}")
    migrate(engine, data)
    return engine


def prune(data: Path, older_than_days: float, dry_run: bool = False, now: float | None = None) -> dict[str, Tally]:
    """Removes the PNGs of every grading made more than `older_than_days` days before `now`;
    returns, per grading id, what was (or, with `dry_run`, would be) removed.

    The row is changed first, so that from then on no answer names an image; a prune
    interrupted after it leaves PNGs that the next prune removes."""
    now = time.time() if now is None else now
    pruned_at = datetime.fromtimestamp(now, timezone.utc)
    cutoff = datetime.fromtimestamp(now - older_than_days * SECONDS_PER_DAY, timezone.utc)
    engine = open_database(data)
    with engine.connect() as connection:
        old = connection.execute(sa.select(gradings.c.id, gradings.c.images, gradings.c.graded_at)
                                 .order_by(gradings.c.id)).all()
    removed: dict[str, Tally] = {}
    for grading in old:
        folder = data / "results" / grading.id
        pngs = sorted(folder.glob("*.png")) if folder.is_dir() else []
        if not (pngs or grading.images) or utc(grading.graded_at) >= cutoff:
            continue
        tally = removed[grading.id] = Tally()
        for png in pngs:
            tally.add(png.stat().st_size)
        if dry_run:
            continue
        if grading.images:
            with engine.begin() as connection:
                connection.execute(gradings.update().where(gradings.c.id == grading.id)
                                   .values(images=0, pruned_at=pruned_at))
        for png in pngs:
            png.unlink()
        if folder.is_dir() and not any(folder.iterdir()):  # anything but PNGs stays, and so does its folder
            folder.rmdir()
    engine.dispose()
    return removed


def prune_anonymous(engine: Engine, data: Path, older_than_days: float, now: datetime,
                    dry_run: bool = False) -> dict[str, Tally]:
    """Deletes every anonymous submission sent more than `older_than_days` days before `now`,
    its gradings (the database's cascade) and their images; returns, per submission, the
    images removed (or, with `dry_run`, that would be)."""
    cutoff = now - timedelta(days=older_than_days)
    old = sa.select(submissions.c.id).where(submissions.c.student_id.is_(None), submissions.c.submitted_at < cutoff)
    with engine.connect() as connection:
        found = connection.execute(sa.select(gradings.c.submission_id, gradings.c.id)
                                   .where(gradings.c.submission_id.in_(old))).all()
        removed = {submission_id: Tally() for submission_id in connection.execute(old).scalars()}
    folders = [(submission_id, data / "results" / grading_id) for submission_id, grading_id in found]
    for submission_id, folder in folders:
        for png in folder.glob("*.png") if folder.is_dir() else []:
            removed[submission_id].add(png.stat().st_size)
    if dry_run:
        return removed
    ids = list(removed)
    for start in range(0, len(ids), DELETED_AT_ONCE):  # the rows first: no answer names an image that is gone
        with engine.begin() as connection:
            connection.execute(submissions.delete().where(submissions.c.id.in_(ids[start:start + DELETED_AT_ONCE])))
    for _, folder in folders:
        shutil.rmtree(folder, ignore_errors=True)
    return removed


def prune_anonymous_daily(engine: Engine, data: Path, older_than_days: float, clock: Callable[[], datetime],
                          stop: threading.Event) -> threading.Thread:
    """prune_anonymous now (before this returns: a server starting after a week away starts
    clean) and then once a day, in a thread of the server's, until `stop` is set."""
    def prune_once() -> None:
        try:
            removed = prune_anonymous(engine, data, older_than_days, clock())
            if removed:
                logger.info("pruned %d anonymous submissions older than %g days", len(removed), older_than_days)
        except Exception:  # a database unreachable for a moment: tomorrow's run tries again
            logger.exception("pruning the anonymous submissions failed")

    def prune_until_stopped() -> None:
        while not stop.wait(SECONDS_PER_DAY):
            prune_once()

    prune_once()
    thread = threading.Thread(target=prune_until_stopped, name="anonymous-prune", daemon=True)
    thread.start()
    return thread


def kind_of(relative: PurePath) -> str:
    """Which of KINDS a file is, from its path inside the data directory."""
    top = relative.parts[0]
    if top == "results":
        return "results" if len(relative.parts) == 2 else "result-images"
    if top in ("submissions", "exercise-references", "ssao-reference"):
        return top
    if len(relative.parts) == 1 and top.startswith("grading.sqlite3"):  # with its -wal and -shm
        return "queue"
    if len(relative.parts) == 1 and top.startswith(SQLITE_FILE):
        return "database"
    return "other"


def usage(data: Path) -> dict[str, Tally]:
    """Every file under `data` counted in its kind (all of KINDS, zeros included; a missing
    directory is all zeros). Symbolic links are never followed."""
    tallies = {kind: Tally() for kind in KINDS}
    for folder, _, names in os.walk(data):
        for name in names:
            path = Path(folder, name)
            try:
                size = path.lstat().st_size
            except FileNotFoundError:  # a running server's temporary file, already renamed
                continue
            tallies[kind_of(path.relative_to(data))].add(size)
    return tallies
