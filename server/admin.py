"""Retention of the data directory (`$REALISMO_DATA`, default `<repo>/data/`) and backups of
the database, for instructors.

    python -m server.admin prune [--older-than DAYS] [--dry-run]
    python -m server.admin usage
    python -m server.admin backup FILE
    python -m server.admin restore FILE
    python -m server.admin new-instructor-secret

A graded submission keeps its row in the database (the student's code, the score, status,
log and per-configuration FLIP) and three PNGs per configuration on disk (its render, the
reference, the FLIP heat map), most of what grows with the class: `prune` removes the PNGs
of gradings made more than DAYS days ago and keeps what a grade rests on, the row. The row
then says so (`images` 0, `pruned_at`), so the status route stops naming images that are
gone and the pages show the scores alone. The layout is the grading queue's
(server/grading/queue.py).

`prune` also deletes every anonymous submission (no student's: nobody's grade) older than
REALISMO_ANONYMOUS_DAYS (7) with its gradings and images, as the server itself does once a
day (`prune_anonymous`, started by server/submissions.py).

Nothing else is pruned: the exercise references and the SSAO cache are keyed by content,
so deleting them costs only rendering again, and the queue is the server's.

`backup` and `restore` are server/backup.py's. `new-instructor-secret` replaces a lost
secret (its hash in the database) with a new one, printed once.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import shutil
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from pathlib import Path, PurePath

import sqlalchemy as sa
from sqlalchemy import Engine, make_url

from server.backup import BackupFailed, backup, restore
from server.clock import utc
from server.database import DATABASE_VARIABLE, SQLITE_FILE, create_database_engine, database_url, migrate
from server.i18n import both_languages
from server.sessions import replace_instructor_secret
from server.settings import SettingsError, load_settings
from server.storage import data_dir
from server.tables import gradings, submissions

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
    """Binary units, as the README counts the source limit (64 KB = 65536 bytes)."""
    if size < 1024:
        return f"{size} B"
    value = float(size)
    for unit in ("KB", "MB", "GB", "TB"):
        value /= 1024
        if value < 1024 or unit == "TB":
            break
    return f"{value:.1f} {unit}"


def _database(data: Path) -> Engine:
    """The site's database: REALISMO_DATABASE's, or the SQLite file in `data`, at the newest schema
    (a data directory from before the database has its files imported)."""
    engine = create_database_engine(os.environ.get(DATABASE_VARIABLE) or f"sqlite:///{data / SQLITE_FILE}")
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
    engine = _database(data)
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


def _days(text: str) -> float:
    """argparse's type for DAYS: a finite number, 0 or more."""
    try:
        days = float(text)
    except ValueError:
        days = math.nan
    if not (math.isfinite(days) and days >= 0):
        raise argparse.ArgumentTypeError(f"DAYS debe ser un número de días, 0 o más / must be a number of days, "
                                         f"0 or more, not {text!r}")
    return days


def _print_prune(data: Path, removed: dict[str, Tally], dry_run: bool) -> None:
    for grading_id, tally in removed.items():
        print(f"{grading_id}: {tally.files} PNG, {human(tally.bytes)} ({tally.bytes} bytes)")
    files = sum(tally.files for tally in removed.values())
    size = sum(tally.bytes for tally in removed.values())
    verb = "Se borrarían / Would remove" if dry_run else "Borrados / Removed"
    print(f"{verb}: {files} PNG, {len(removed)} resultados / results, {human(size)} ({size} bytes) en / in {data}")


def _print_anonymous(data: Path, removed: dict[str, Tally], days: float, dry_run: bool) -> None:
    files = sum(tally.files for tally in removed.values())
    size = sum(tally.bytes for tally in removed.values())
    verb = "Se borrarían / Would remove" if dry_run else "Borradas / Removed"
    print(f"{verb}: {len(removed)} entregas anónimas de hace más de {days:g} días / anonymous submissions older than "
          f"{days:g} days, {files} PNG, {human(size)} ({size} bytes) en / in {data}")


def _print_usage(data: Path, tallies: dict[str, Tally]) -> None:
    missing = "" if data.is_dir() else " (no existe / does not exist)"
    print(f"{data}{missing}")
    width = max(map(len, KINDS.values()))
    total = Tally(sum(tally.files for tally in tallies.values()), sum(tally.bytes for tally in tallies.values()))
    print(f"  {'tipo / kind':<{width}}  {'ficheros / files':>16}  {'tamaño / size':>13}  {'bytes':>12}")
    for label, tally in [*((KINDS[kind], tally) for kind, tally in tallies.items()), ("total", total)]:
        print(f"  {label:<{width}}  {tally.files:>16}  {human(tally.bytes):>13}  {tally.bytes:>12}")


def _backup_command(command: str, file: Path) -> int:
    url = database_url()
    where = make_url(url).render_as_string(hide_password=True)
    try:
        (backup if command == "backup" else restore)(url, file)
    except BackupFailed as failure:
        print(failure, file=sys.stderr)
        return 1
    if command == "backup":
        print(f"Copia de / Backup of {where}: {file} ({human(file.stat().st_size)})")
    else:
        print(f"Restaurada / Restored {where} desde / from {file}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m server.admin", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    pruning = commands.add_parser("prune", help="borra las imágenes de los resultados antiguos, conserva las notas / "
                                                "removes old results' images, keeps their scores")
    pruning.add_argument("--older-than", type=_days, metavar="DAYS",
                         help="las imágenes de los resultados corregidos hace más de DAYS días / the images of "
                              "results graded more than DAYS days ago (sin él, solo las entregas anónimas / without "
                              "it, only the anonymous submissions)")
    pruning.add_argument("--dry-run", action="store_true", help="solo lo dice, no borra nada / only says, deletes nothing")
    commands.add_parser("usage", help="tamaño del directorio de datos por tipo / the data directory's size by kind")
    saving = commands.add_parser("backup", help="copia coherente de la base de datos, con el sitio en marcha / "
                                                "a consistent copy of the database, while the site runs")
    saving.add_argument("file", type=Path, metavar="FILE", help="el fichero de la copia / the backup's file")
    loading = commands.add_parser("restore", help="devuelve la base de datos a una copia y la migra / "
                                                  "brings the database back to a backup and migrates it")
    loading.add_argument("file", type=Path, metavar="FILE", help="una copia que escribió backup / a file backup wrote")
    commands.add_parser("new-instructor-secret", help="una clave de profesor nueva, que se muestra una vez / "
                                                      "a new instructor secret, shown once")
    args = parser.parse_args(argv)
    if args.command in ("backup", "restore"):
        return _backup_command(args.command, args.file)
    data = data_dir()
    if args.command == "new-instructor-secret":
        engine = _database(data)
        secret = replace_instructor_secret(engine)
        engine.dispose()
        for text in both_languages("instructor.login.new-secret").values():
            print(text.format(secret=secret))
        try:
            configured = load_settings().instructor_secret is not None
        except SettingsError as invalid:
            print(invalid, file=sys.stderr)
            configured = True
        if configured:
            print("REALISMO_INSTRUCTOR_SECRET está definida y manda sobre esta / is set, and wins over this one")
        return 0
    if args.command == "prune":
        try:
            days = load_settings().anonymous_days
        except SettingsError as invalid:
            print(invalid, file=sys.stderr)
            return 2
        engine = _database(data)
        anonymous = prune_anonymous(engine, data, days, datetime.now(timezone.utc), args.dry_run)
        engine.dispose()
        _print_anonymous(data, anonymous, days, args.dry_run)
        if args.older_than is not None:
            _print_prune(data, prune(data, args.older_than, args.dry_run), args.dry_run)
    else:
        _print_usage(data, usage(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
