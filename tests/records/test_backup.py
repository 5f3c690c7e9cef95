"""`python -m server.admin backup FILE` and `restore FILE` on both engines: SQLite always,
and a real PostgreSQL (tests/postgres.py) where Debian's `postgresql` is installed. A
restore brings back exactly what was backed up, through the connections the server
already has; a backup taken while rows go in is one moment of the database; a file that
is not a backup of this site changes nothing."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import threading
from contextlib import closing
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterator

import pytest
import sqlalchemy as sa
from alembic import command
from alembic.config import Config
from alembic.script import ScriptDirectory
from sqlalchemy import Engine, make_url

from server import admin
from server.classroom import classes
from server.local_site import free_port
from server.records import backup, tables
from server.records.database import DATABASE_VARIABLE, MIGRATIONS, SQLITE_FILE, create_database_engine, migrate
from server.records.postgres_binaries import postgres_binary
from server.records.storage import DATA_VARIABLE
from server.site.paths import ROOT
from tests import postgres

NOW = datetime(2026, 10, 5, 9, 30, tzinfo=timezone.utc)
NOT_A_BACKUP = ("no es una copia de la base de datos de este sitio", "is not a backup of this site's database")
STUDENTS_PER_CLASS = 3


@pytest.fixture(scope="module")
def postgres_url() -> Iterator[str]:
    if not (postgres.available() and postgres_binary("pg_dump") and postgres_binary("pg_restore")):
        pytest.skip("PostgreSQL is not installed (scripts/setup.sh --postgres installs Debian's postgresql)")
    with postgres.running_postgres() as url:
        yield url


@pytest.fixture(params=["sqlite", "postgresql"])
def url(request, tmp_path, monkeypatch) -> Iterator[str]:
    """The database's URL, with $REALISMO_DATA (migrate()'s data directory, and SQLite's
    file) in a temporary folder."""
    data = tmp_path / "data"
    data.mkdir()
    monkeypatch.setenv(DATA_VARIABLE, str(data))
    if request.param == "sqlite":
        yield f"sqlite:///{data / SQLITE_FILE}"
        return
    url = request.getfixturevalue("postgres_url")
    yield url
    engine = create_database_engine(url)  # one server for the module: leave it empty
    with engine.begin() as connection:
        connection.execute(sa.text("DROP SCHEMA public CASCADE; CREATE SCHEMA public"))
    engine.dispose()


@pytest.fixture
def engine(url) -> Iterator[Engine]:
    """The running server's engine: its connections stay open across a restore."""
    engine = create_database_engine(url)
    migrate(engine)
    yield engine
    engine.dispose()


def contents(engine: Engine) -> dict[str, list[tuple]]:
    """Every row of every table, in primary-key order."""
    with engine.connect() as connection:
        return {table.name: [tuple(row) for row in connection.execute(sa.select(table).order_by(*table.primary_key))]
                for table in tables.metadata.sorted_tables}


def join_code(engine: Engine, class_id: int) -> str:
    with engine.connect() as connection:
        return connection.execute(sa.select(tables.classes.c.join_code).where(tables.classes.c.id == class_id)).scalar()


def add_class(connection: sa.Connection, number: int) -> None:
    """A class and its students in one transaction: a copy has all of them or none."""
    class_id = connection.execute(tables.classes.insert().values(
        name=f"class {number}", course_year="2026-2027", join_code=f"{number:06d}", join_open=True, created_at=NOW,
    )).inserted_primary_key[0]
    connection.execute(tables.students.insert(), [
        {"class_id": class_id, "university_id": f"al{number}-{k}", "name": f"student {k}", "pin_hash": "…",
         "joined_at": NOW} for k in range(STUDENTS_PER_CLASS)])


def test_a_restore_brings_back_exactly_what_was_backed_up(engine, url, tmp_path):
    group_a = classes.create_class(engine, "VJ1221 grupo A", "2026-2027")
    code = join_code(engine, group_a)
    ana = classes.join(engine, code, "al123456", "Ana García", email="ana@example.org")
    classes.join(engine, code, "al654321", "Luis Pérez")
    group_b = classes.create_class(engine, "VJ1221 grupo B", "2026-2027")
    saved = contents(engine)
    backup.backup(url, tmp_path / "realismo.backup")

    classes.reset_pin(engine, ana.student_id)
    classes.regenerate_code(engine, group_a)
    with engine.begin() as connection:
        connection.execute(tables.classes.delete().where(tables.classes.c.id == group_b))
    classes.create_class(engine, "after the backup", "2026-2027")
    assert contents(engine) != saved

    backup.restore(url, tmp_path / "realismo.backup")
    assert contents(engine) == saved  # through the engine that was open all along
    assert classes.join(engine, code, "al123456", "Ana García", pin=ana.pin).student_id == ana.student_id
    assert classes.create_class(engine, "VJ1221 grupo C", "2026-2027") > group_b  # the ids go on after the backup's


def migrate_to(engine: Engine, revision: str) -> None:
    """An older schema, as an older version of the site left it."""
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.attributes["data"] = Path(os.environ[DATA_VARIABLE])
    with engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, revision)


def test_an_older_backup_is_restored_at_the_newest_schema(url, tmp_path):
    engine = create_database_engine(url)
    migrate_to(engine, "0001")
    with engine.begin() as connection:
        connection.execute(sa.text("INSERT INTO classes (name, course_year, join_code, join_open, created_at) "
                                   "VALUES ('VJ1221 grupo A', '2025-2026', 'K7MQ2X', :yes, :now)"),
                           {"yes": True, "now": NOW})
    backup.backup(url, tmp_path / "0001.backup")
    migrate(engine)  # the site moved on, and so did its data
    classes.join(engine, "K7MQ2X", "al123456", "Ana García", email="ana@example.org")

    backup.restore(url, tmp_path / "0001.backup")
    newest = ScriptDirectory(str(MIGRATIONS)).get_current_head()
    with engine.connect() as connection:
        assert connection.execute(sa.text("SELECT version_num FROM alembic_version")).scalar() == newest
    restored = contents(engine)
    assert [row[1:3] for row in restored["classes"]] == [("VJ1221 grupo A", "2025-2026")] and not restored["students"]
    engine.dispose()


def test_a_backup_taken_while_rows_go_in_is_one_moment_of_the_database(engine, url, tmp_path):
    stop, under_way, failures = threading.Event(), threading.Event(), []

    def keep_writing() -> None:
        number = 0
        try:
            while not stop.is_set():
                with engine.begin() as connection:
                    add_class(connection, number)
                number += 1
                if number == 20:
                    under_way.set()
        except Exception as error:  # seen by the assertion below, not lost in the thread
            failures.append(error)
            under_way.set()

    writer = threading.Thread(target=keep_writing)
    writer.start()
    try:
        assert under_way.wait(120) and not failures
        backup.backup(url, tmp_path / "busy.backup")
    finally:
        stop.set()
        writer.join()
    assert not failures
    if engine.dialect.name == "sqlite":
        with closing(sqlite3.connect(tmp_path / "busy.backup")) as copy:
            assert copy.execute("PRAGMA integrity_check").fetchall() == [("ok",)]

    backup.restore(url, tmp_path / "busy.backup")  # what the copy holds, read back
    restored = contents(engine)
    names = [row[1] for row in restored["classes"]]
    assert len(names) >= 20 and names == [f"class {number}" for number in range(len(names))]
    assert len(restored["students"]) == STUDENTS_PER_CLASS * len(names)


def not_a_backup(kind: str, url: str, folder: Path) -> Path:
    """A file that `restore` must refuse."""
    path = folder / f"{kind}.backup"
    if kind == "text":
        path.write_text("id,name\n1,Ana\n")
    elif kind == "empty":
        path.touch()
    elif kind == "other-database":
        other_backup(url, path)
    return path


def other_backup(url: str, path: Path) -> None:
    """A real backup of the same engine, of a database that is not this site's."""
    if url.startswith("sqlite"):
        with closing(sqlite3.connect(path)) as other:
            other.execute("CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)")
        return
    server = create_database_engine(url).execution_options(isolation_level="AUTOCOMMIT")
    with server.connect() as connection:
        connection.execute(sa.text("DROP DATABASE IF EXISTS other"))
        connection.execute(sa.text("CREATE DATABASE other"))
    other_url = make_url(url).set(database="other").render_as_string(hide_password=False)
    other = create_database_engine(other_url)
    with other.begin() as connection:
        connection.execute(sa.text("CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)"))
    other.dispose()
    backup.backup(other_url, path)
    server.dispose()


@pytest.mark.parametrize("kind", ["text", "empty", "other-database", "missing"])
def test_restoring_a_file_that_is_no_backup_of_the_site_changes_nothing(engine, url, tmp_path, kind):
    classes.join(engine, join_code(engine, classes.create_class(engine, "VJ1221 grupo A", "2026-2027")), "al1", "Ana")
    before = contents(engine)
    path = not_a_backup(kind, url, tmp_path)
    with pytest.raises(backup.BackupFailed) as refused:
        backup.restore(url, path)
    expected = ("no existe", "does not exist") if kind == "missing" else NOT_A_BACKUP
    assert all(text in str(refused.value) for text in expected) and str(path) in str(refused.value)
    assert contents(engine) == before


def run_admin(url: str, *arguments: str) -> subprocess.CompletedProcess[str]:
    """The command as an instructor types it, with the site's environment variables."""
    environment = {key: value for key, value in os.environ.items() if key != DATABASE_VARIABLE}
    if not url.startswith("sqlite"):  # SQLite: the default, in $REALISMO_DATA
        environment[DATABASE_VARIABLE] = url
    return subprocess.run([sys.executable, "-m", "server.admin", *arguments], cwd=ROOT, env=environment,
                          capture_output=True, text=True, timeout=300)


def test_the_command_line_backs_up_refuses_and_restores(engine, url, tmp_path):
    classes.join(engine, join_code(engine, classes.create_class(engine, "VJ1221 grupo A", "2026-2027")), "al1", "Ana")
    saved = contents(engine)
    copy = tmp_path / "backups" / "monday.backup"

    done = run_admin(url, "backup", str(copy))
    assert done.returncode == 0, done.stderr
    assert "Copia de / Backup of" in done.stdout and str(copy) in done.stdout
    assert [path.name for path in copy.parent.iterdir()] == ["monday.backup"]  # no temporary file left
    with engine.begin() as connection:
        connection.execute(tables.classes.delete())

    refused = run_admin(url, "restore", str(not_a_backup("text", url, tmp_path)))
    assert refused.returncode == 1 and all(text in refused.stderr for text in NOT_A_BACKUP), refused.stderr
    assert contents(engine) == {name: [] for name in saved}

    done = run_admin(url, "restore", str(copy))
    assert done.returncode == 0, done.stderr
    assert "Restaurada / Restored" in done.stdout and str(copy) in done.stdout
    assert contents(engine) == saved


def test_without_the_postgresql_programs_it_says_what_to_install(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(backup, "postgres_binary", lambda name: None)
    monkeypatch.setenv(DATABASE_VARIABLE, f"postgresql+psycopg://realismo@127.0.0.1:{free_port()}/postgres")
    (tmp_path / "old.backup").write_bytes(b"an earlier backup")
    for command_name, program in (("backup", "pg_dump"), ("restore", "pg_restore")):
        assert admin.main([command_name, str(tmp_path / "old.backup")]) == 1
        message = capsys.readouterr().err
        assert f"no se encuentra {program}" in message and f"{program} not found" in message
        assert "postgresql-client" in message
    assert [path.name for path in tmp_path.iterdir()] == ["old.backup"]
    assert (tmp_path / "old.backup").read_bytes() == b"an earlier backup"


def test_a_failed_backup_leaves_the_earlier_file_as_it_was(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path / "data"))
    (tmp_path / "old.backup").write_bytes(b"an earlier backup")
    monkeypatch.delenv(DATABASE_VARIABLE, raising=False)
    assert admin.main(["backup", str(tmp_path / "old.backup")]) == 1  # SQLite, and no database yet
    assert "no hay base de datos / there is no database" in capsys.readouterr().err
    if postgres_binary("pg_dump"):  # PostgreSQL, and nobody listening: pg_dump fails
        monkeypatch.setenv(DATABASE_VARIABLE, f"postgresql+psycopg://realismo@127.0.0.1:{free_port()}/postgres")
        assert admin.main(["backup", str(tmp_path / "old.backup")]) == 1
        assert "pg_dump falló / failed" in capsys.readouterr().err
    assert [path.name for path in tmp_path.iterdir()] == ["old.backup"]
    assert (tmp_path / "old.backup").read_bytes() == b"an earlier backup"
