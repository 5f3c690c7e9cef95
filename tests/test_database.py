"""The one database (server/database.py) on its real engines: SQLite always, and a
real PostgreSQL (tests/postgres.py) where Debian's `postgresql` is installed."""

from __future__ import annotations

from datetime import datetime, timezone

import pytest
import sqlalchemy as sa
from sqlalchemy.exc import IntegrityError

from server.database import create_database_engine, database_url, migrate
from tests import postgres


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
        assert connection.execute(sa.text("SELECT version_num FROM alembic_version")).scalar() == "0001"


def test_a_student_has_one_record_per_class_and_goes_with_it(engine):
    migrate(engine)
    now = datetime.now(timezone.utc)
    classes, students = (sa.Table(name, sa.MetaData(), autoload_with=engine) for name in ("classes", "students"))
    with engine.begin() as connection:
        class_id = connection.execute(
            classes.insert().values(name="VJ1221 grupo A", course_year="2026-2027", join_code="K7MQ2X", created_at=now)
        ).inserted_primary_key[0]
        connection.execute(students.insert().values(class_id=class_id, university_id="al123456", name="Ana",
                                                    pin_hash="…", joined_at=now))
    with pytest.raises(IntegrityError), engine.begin() as connection:
        connection.execute(students.insert().values(class_id=class_id, university_id="al123456", name="Otra",
                                                    pin_hash="…", joined_at=now))
    with engine.begin() as connection:
        connection.execute(classes.delete().where(classes.c.id == class_id))
        assert connection.execute(sa.select(sa.func.count()).select_from(students)).scalar() == 0
