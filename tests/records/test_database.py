"""The one database (server/records/database.py) on its real engines: SQLite always, and a
real PostgreSQL (tests/postgres.py) where Debian's `postgresql` is installed."""

from __future__ import annotations

from datetime import datetime, timezone

import pytest
import sqlalchemy as sa
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy.exc import IntegrityError

from server.classroom import classes
from server.records import tables
from server.records.database import create_database_engine, database_url, migrate
from server.site.i18n import load_catalog
from tests import postgres

HEAD = "0005"


@pytest.fixture(scope="module")
def postgres_url():
    if not postgres.available():
        pytest.skip("PostgreSQL is not installed (scripts/setup.sh --postgres installs Debian's postgresql)")
    with postgres.running_postgres() as url:
        yield url


@pytest.fixture(params=["sqlite", "postgresql"])
def engine(request, tmp_path):
    url = f"sqlite:///{tmp_path / 'realismo.sqlite3'}" if request.param == "sqlite" else None
    if url is None:
        url = request.getfixturevalue("postgres_url")
    engine = create_database_engine(url)
    yield engine
    if engine.dialect.name == "postgresql":  # one server for the module: leave it empty
        with engine.begin() as connection:
            connection.execute(sa.text("DROP SCHEMA public CASCADE; CREATE SCHEMA public"))
    engine.dispose()


def test_the_default_is_sqlite_in_the_data_directory(monkeypatch, tmp_path):
    monkeypatch.delenv("REALISMO_DATABASE", raising=False)
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    assert database_url() == f"sqlite:///{tmp_path / 'realismo.sqlite3'}"
    monkeypatch.setenv("REALISMO_DATABASE", "postgresql+psycopg://someone@db:5432/realismo")
    assert database_url() == "postgresql+psycopg://someone@db:5432/realismo"


def test_sqlite_is_in_wal_mode_and_syncs_every_commit(tmp_path):
    engine = create_database_engine(f"sqlite:///{tmp_path / 'realismo.sqlite3'}")
    with engine.connect() as connection:
        assert connection.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert connection.exec_driver_sql("PRAGMA synchronous").scalar() == 2  # FULL
        assert connection.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1


def test_migrating_builds_the_schema_once(engine):
    migrate(engine)
    migrate(engine)  # at every start-up: nothing to do the second time
    inspector = sa.inspect(engine)
    assert {"classes", "students", "alembic_version"} <= set(inspector.get_table_names())
    with engine.connect() as connection:
        assert connection.execute(sa.text("SELECT version_num FROM alembic_version")).scalar() == HEAD


def test_the_migrations_build_the_schema_the_code_is_written_against(engine):
    """server/records/tables.py against what the migrations made: no table, column, index or
    constraint missing or different (the comparison Alembic's autogenerate makes)."""
    migrate(engine)
    with engine.connect() as connection:
        differences = compare_metadata(MigrationContext.configure(connection), tables.metadata)
    assert differences == []


def test_a_student_has_one_record_per_class_and_goes_with_it(engine):
    migrate(engine)
    now = datetime.now(timezone.utc)
    class_table, student_table = (sa.Table(name, sa.MetaData(), autoload_with=engine) for name in ("classes", "students"))
    with engine.begin() as connection:
        class_id = connection.execute(
            class_table.insert().values(name="VJ1221 grupo A", course_year="2026-2027", join_code="K7MQ2X", created_at=now)
        ).inserted_primary_key[0]
        connection.execute(student_table.insert().values(class_id=class_id, university_id="al123456", name="Ana",
                                                    pin_hash="…", joined_at=now))
    with pytest.raises(IntegrityError), engine.begin() as connection:
        connection.execute(student_table.insert().values(class_id=class_id, university_id="al123456", name="Otra",
                                                    pin_hash="…", joined_at=now))
    with engine.begin() as connection:
        connection.execute(class_table.delete().where(class_table.c.id == class_id))
        assert connection.execute(sa.select(sa.func.count()).select_from(student_table)).scalar() == 0


def test_a_join_code_is_six_characters_nobody_misreads(engine):
    migrate(engine)
    codes = {classes.new_join_code() for _ in range(2000)}
    assert all(len(code) == 6 and not set(code) & set("0O1IL") for code in codes) and len(codes) > 1990
    class_id = classes.create_class(engine, "VJ1221 grupo A", "2026-2027")
    with engine.connect() as connection:
        first = connection.execute(sa.select(classes.classes.c.join_code)).scalar()
    assert classes.regenerate_code(engine, class_id) != first
    with pytest.raises(classes.JoinRefused, match="join.unknown-code"):
        classes.join(engine, first, "al1", "Ana")  # the old code no longer opens the class


def test_joining_again_needs_the_pin_shown_the_first_time(engine):
    migrate(engine)
    class_id = classes.create_class(engine, "VJ1221 grupo B", "2026-2027")
    with engine.connect() as connection:
        code = connection.execute(sa.select(classes.classes.c.join_code)).scalar()
    first = classes.join(engine, code.lower(), " al123456 ", "Ana García")
    assert first.pin and len(first.pin) == 6 and first.pin.isdigit() and first.class_id == class_id
    with pytest.raises(classes.JoinRefused, match="join.pin-needed"):
        classes.join(engine, code, "al123456", "Someone else")  # typing her ID is not enough
    wrong = f"{(int(first.pin) + 1) % 10**6:06d}"
    with pytest.raises(classes.JoinRefused, match="join.wrong-pin"):
        classes.join(engine, code, "al123456", "Someone else", pin=wrong)
    again = classes.join(engine, code, "al123456", "Ana García", pin=first.pin)
    assert again.student_id == first.student_id and again.pin is None
    with engine.connect() as connection:
        stored = connection.execute(sa.select(classes.students.c.pin_hash)).scalar()
    assert first.pin not in stored  # only its salted hash is kept
    new_pin = classes.reset_pin(engine, first.student_id)
    with pytest.raises(classes.JoinRefused, match="join.wrong-pin"):
        classes.join(engine, code, "al123456", "Ana García", pin=first.pin if first.pin != new_pin else wrong)
    assert classes.join(engine, code, "al123456", "Ana García", pin=new_pin).student_id == first.student_id
    classes.set_joining(engine, class_id, False)
    with pytest.raises(classes.JoinRefused, match="join.closed"):
        classes.join(engine, code, "al999999", "Luis")


def test_every_reason_to_refuse_a_join_is_in_the_message_catalog():
    reasons = {"join.unknown-code", "join.closed", "join.pin-needed", "join.wrong-pin"}
    assert reasons <= set(load_catalog())
