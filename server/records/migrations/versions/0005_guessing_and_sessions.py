"""What a class needs against its curious students: the throttles' counts of wrong guesses,
the students' session versions (a cookie of an older one is refused), the university ID
as typed beside the form it is compared in, and each submission's address.

An ID already stored is put in its compared form unless another student of the class
already has that form (a look-alike: it keeps its old form, which no one can type any more,
and the instructor sees both). An exercise's opening or deadline saved outside the years
2000 to 2100 (which the form now refuses) is brought to the nearer end.

Revision ID: 0005
Revises: 0004
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

from server.classroom.exercise_settings import EARLIEST, LATEST
from server.classroom.identities import compared_id

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "throttles",
        sa.Column("scope", sa.String(40), primary_key=True),
        sa.Column("key", sa.String(200), primary_key=True),
        sa.Column("window_start", sa.DateTime(timezone=True), nullable=False),
        sa.Column("tries", sa.Integer, nullable=False),
        sa.Column("lockouts", sa.Integer, nullable=False),
        sa.Column("blocked_until", sa.DateTime(timezone=True)),
    )
    op.add_column("students", sa.Column("typed_university_id", sa.String(64), nullable=False, server_default=""))
    op.add_column("students", sa.Column("session_version", sa.Integer, nullable=False, server_default="0"))
    op.add_column("submissions", sa.Column("address", sa.String(100)))

    connection = op.get_bind()
    table = sa.table("students", sa.column("id"), sa.column("class_id"), sa.column("university_id"),
                     sa.column("typed_university_id"))
    rows = connection.execute(sa.select(table).order_by(table.c.id)).all()
    taken = {(row.class_id, row.university_id) for row in rows}
    for row in rows:
        compared = compared_id(row.university_id)
        values = {"typed_university_id": row.university_id}
        if compared != row.university_id and (row.class_id, compared) not in taken:
            values["university_id"] = compared
            taken.add((row.class_id, compared))
        connection.execute(table.update().where(table.c.id == row.id).values(**values))

    settings = sa.table("exercise_settings", sa.column("opens_at", sa.DateTime(timezone=True)),
                        sa.column("deadline", sa.DateTime(timezone=True)))
    for column in (settings.c.opens_at, settings.c.deadline):
        connection.execute(settings.update().where(column < EARLIEST).values({column.name: EARLIEST}))
        connection.execute(settings.update().where(column > LATEST).values({column.name: LATEST}))


def downgrade() -> None:
    # ALTER TABLE … DROP COLUMN in place (SQLite 3.35 and newer): a batch operation would make
    # `students` again, and dropping the old one cascades to every submission and answer.
    op.drop_column("submissions", "address")
    op.drop_column("students", "session_version")
    op.drop_column("students", "typed_university_id")
    op.drop_table("throttles")
