"""Backups of the one database (server/records/database.py), taken while the site runs.

`backup` writes a consistent copy to FILE: SQLite's backup API, or `pg_dump
--format=custom` for PostgreSQL (Debian's `postgresql-client`). FILE is readable by its
owner only (0600): it holds the key that signs every session, the instructor secret's hash
and the students' PIN hashes. `restore` refuses a FILE
that is not a backup of this site's database, and otherwise brings the database back to
it (the running server sees it) and migrates it to the newest schema.
`python -m server.admin backup|restore FILE` runs them.
"""

from __future__ import annotations

import os
import re
import sqlite3
import subprocess
import uuid
from contextlib import closing, contextmanager
from pathlib import Path
from typing import Iterator

import sqlalchemy as sa
from sqlalchemy import URL, Engine, make_url

from server.records import tables
from server.records.database import create_database_engine, migrate
from server.records.postgres_binaries import postgres_binary


class BackupFailed(Exception):
    """Why `backup` or `restore` did nothing; its text is the message, Spanish / English."""


def backup(url: str, file: Path) -> None:
    """A consistent copy of the database at `url` in `file`, taken while the site goes on
    writing: SQLite's backup API, or `pg_dump`'s custom format."""
    database = make_url(url)
    copy = _copy_sqlite if database.get_backend_name() == "sqlite" else _dump_postgres
    with _replacing(file) as temporary:
        copy(database, temporary)


def restore(url: str, file: Path) -> None:
    """The database at `url` as the backup `file` holds it, then at the newest schema (the
    backup may be older than the code). A file that is no backup of this site changes nothing."""
    if not file.is_file():
        raise BackupFailed(f"{file}: no existe / does not exist")
    database = make_url(url)
    engine = create_database_engine(url)
    try:
        if database.get_backend_name() == "sqlite":
            _load_sqlite(engine, file)
        else:
            _load_postgres(engine, database, file)
        migrate(engine)
    finally:
        engine.dispose()


def _not_a_backup(file: Path, why: str = "") -> BackupFailed:
    detail = f"\n{why}" if why else ""
    return BackupFailed(f"{file}: no es una copia de la base de datos de este sitio (sin tabla alembic_version); "
                        f"no se ha cambiado nada / is not a backup of this site's database (no alembic_version "
                        f"table); nothing was changed{detail}")


@contextmanager
def _replacing(file: Path) -> Iterator[Path]:
    """A temporary file beside `file` that becomes `file` only once written whole and on disk:
    a backup that fails leaves whatever was under that name before."""
    file.parent.mkdir(parents=True, exist_ok=True)
    temporary = file.with_name(f"{file.name}.{uuid.uuid4().hex}.tmp")
    os.close(os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))  # the copy writes into it, as it is
    try:
        yield temporary
        with temporary.open("rb") as written:
            os.fsync(written.fileno())
        os.replace(temporary, file)
    finally:
        temporary.unlink(missing_ok=True)


def _copy_sqlite(database: URL, temporary: Path) -> None:
    live = Path(database.database or "")
    if not live.is_file():
        raise BackupFailed(f"{live}: no hay base de datos / there is no database")
    with closing(sqlite3.connect(live)) as source, closing(sqlite3.connect(temporary)) as copy:
        source.backup(copy)  # all pages in one step: one read transaction, one moment of the database
        copy.execute("PRAGMA journal_mode=DELETE")  # the live file's WAL flag off: one self-contained file


def _load_sqlite(engine: Engine, file: Path) -> None:
    """Into the live database through SQLite, not over its file: the server's open connections
    (and their -wal and -shm files) see the restored pages as one more transaction."""
    Path(engine.url.database or "").parent.mkdir(parents=True, exist_ok=True)  # a new machine's first restore
    with closing(sqlite3.connect(f"{file.resolve().as_uri()}?mode=ro", uri=True)) as source:
        try:
            site = source.execute("SELECT 1 FROM sqlite_master WHERE name = 'alembic_version'").fetchone()
        except sqlite3.DatabaseError as error:  # not SQLite at all
            raise _not_a_backup(file, str(error)) from None
        if site is None:
            raise _not_a_backup(file)
        live = engine.raw_connection()  # with the engine's WAL and synchronous=FULL
        try:
            source.backup(live.driver_connection)
        finally:
            live.close()


def _dump_postgres(database: URL, temporary: Path) -> None:
    _run_postgres("pg_dump", ["--format=custom", f"--file={temporary}"], database)


def _load_postgres(engine: Engine, database: URL, file: Path) -> None:
    listed = _run_postgres("pg_restore", ["--list", str(file)], check=False)  # reads the file, not the database
    if listed.returncode != 0:
        raise _not_a_backup(file, listed.stderr.strip())
    dumped = set(re.findall(r"^\d+; \d+ \d+ TABLE (?!DATA )\S+ (\S+) ", listed.stdout, re.MULTILINE))
    if "alembic_version" not in dumped:
        raise _not_a_backup(file)
    _drop_tables_newer_than(engine, dumped)
    _run_postgres("pg_restore", ["--clean", "--if-exists", "--no-owner", "--single-transaction", str(file)], database)


def _drop_tables_newer_than(engine: Engine, dumped: set[str]) -> None:
    """The site's tables that a migration after the backup made: pg_restore --clean, which
    drops only what the backup has, would stop at their foreign keys, and migrate() makes
    them again. They hold only rows newer than the backup, which the restore discards; but
    pg_restore's transaction is its own, so one that fails after this leaves them dropped
    (run the restore again)."""
    newer = sorted(set(sa.inspect(engine).get_table_names()) & set(tables.metadata.tables) - dumped)
    with engine.begin() as connection:
        for name in newer:
            connection.execute(sa.text(f"DROP TABLE {connection.dialect.identifier_preparer.quote(name)} CASCADE"))


def _run_postgres(program: str, arguments: list[str], database: URL | None = None,
                  check: bool = True) -> subprocess.CompletedProcess[str]:
    """`program` run on `database`, given as libpq's URL (no `+psycopg`) with its password in
    the environment rather than on a command line that `ps` shows everyone."""
    binary = postgres_binary(program)
    if binary is None:
        raise BackupFailed(f"no se encuentra {program}: lo instala el paquete postgresql-client de Debian / "
                           f"{program} not found: Debian's postgresql-client package installs it")
    environment = dict(os.environ)
    if database is not None:
        arguments = [f"--dbname={database.set(drivername='postgresql', password=None).render_as_string()}",
                     *arguments]
        if database.password is not None:
            environment["PGPASSWORD"] = str(database.password)
    done = subprocess.run([binary, *arguments], capture_output=True, text=True, env=environment)
    if check and done.returncode != 0:
        raise BackupFailed(f"{program} falló / failed:\n{done.stderr.strip()}")
    return done
