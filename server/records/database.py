"""The one SQL database of the site's class data (classes, students, and what issue by
issue moves in beside them), through SQLAlchemy 2, its schema kept by Alembic.

By default it is SQLite in the data directory (`$REALISMO_DATA/realismo.sqlite3`), in
WAL mode with `synchronous=FULL`, so that a write the server has acknowledged survives
a crash. `REALISMO_DATABASE=postgresql+psycopg://user@host:port/name` points it at
PostgreSQL instead, so that several server processes on several machines share it (the
`postgres` extra installs the driver). `migrate()` brings either to the newest schema
(server/records/migrations/versions/).
"""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from sqlalchemy import Engine, create_engine, event, make_url, text

from server.records.storage import data_dir
from server.site.settings import load_settings

DATABASE_VARIABLE = "REALISMO_DATABASE"
SQLITE_FILE = "realismo.sqlite3"
MIGRATIONS = Path(__file__).with_name("migrations")
MIGRATION_LOCK = 0x5245414C  # "REAL": any constant that no other program on the database uses


def storable(text: str) -> bool:
    """Whether the database can keep `text`: PostgreSQL's text cannot hold U+0000 (SQLite's
    can, so one engine must not accept what the other refuses)."""
    return "\x00" not in text


def database_url() -> str:
    return load_settings().database or f"sqlite:///{data_dir() / SQLITE_FILE}"


def create_database_engine(url: str | None = None) -> Engine:
    url = url or database_url()
    if not url.startswith("sqlite"):
        return create_engine(url, pool_pre_ping=True)
    database = make_url(url).database
    if database and database != ":memory:":  # a first start: the data directory may not exist yet
        Path(database).parent.mkdir(parents=True, exist_ok=True)
    engine = create_engine(url, connect_args={"timeout": 30})

    @event.listens_for(engine, "connect")
    def durable_sqlite(connection, _record) -> None:
        cursor = connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")  # readers never wait for the writer
        cursor.execute("PRAGMA synchronous=FULL")  # an acknowledged write is on disk
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.close()

    return engine


def migrate(engine: Engine, data: Path | None = None) -> None:
    """The newest schema, from whatever revision the database is at (none: empty). Two
    servers starting at once take turns: SQLite's write lock (BEGIN IMMEDIATE), or a
    PostgreSQL advisory lock, is held from reading the revision to the last change.
    `data` is the data directory, whose files a migration may import."""
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.attributes["data"] = data or data_dir()
    with engine.begin() as connection:
        if connection.dialect.name == "sqlite":
            connection.exec_driver_sql("BEGIN IMMEDIATE")
        else:
            connection.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK})
        config.attributes["connection"] = connection
        command.upgrade(config, "head")
