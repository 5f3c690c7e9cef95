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
day (`prune_anonymous`, started by server/grading/routes.py).

Nothing else is pruned: the exercise references and the SSAO cache are keyed by content,
so deleting them costs only rendering again, and the queue is the server's.

`backup` and `restore` are server/records/backup.py's. `new-instructor-secret` replaces a lost
secret (its hash in the database) with a new one, printed once.
"""

from __future__ import annotations

import argparse
import math
import sys
from datetime import datetime, timezone
from pathlib import Path

from sqlalchemy import make_url

from server.classroom.sessions import replace_instructor_secret
from server.records.backup import BackupFailed, backup, restore
from server.records.database import database_url
from server.records.retention import (
    KINDS,
    Tally,
    human,
    open_database,
    prune,
    prune_anonymous,
    usage,
)
from server.records.storage import data_dir
from server.site.i18n import both_languages
from server.site.settings import SettingsError, load_settings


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
        engine = open_database(data)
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
        engine = open_database(data)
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
