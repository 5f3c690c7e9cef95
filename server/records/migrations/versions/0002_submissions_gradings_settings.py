"""Submissions and their gradings (with re-gradings), the per-class exercise settings,
the site's own settings, and the students' optional email.

Revision ID: 0002
Revises: 0001
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("students") as students:
        students.add_column(sa.Column("email", sa.String(254)))
    op.create_table(
        "submissions",
        sa.Column("id", sa.String(32), primary_key=True),
        sa.Column("exercise_id", sa.String(64), nullable=False),
        sa.Column("student_id", sa.Integer, sa.ForeignKey("students.id", ondelete="CASCADE")),
        sa.Column("client", sa.String(100), nullable=False),
        sa.Column("source", sa.Text, nullable=False),
        sa.Column("submitted_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("sequence", sa.Integer, nullable=False),
        sa.Column("late", sa.Boolean, nullable=False, server_default=sa.false()),
        sa.Column("penalty_percent", sa.Integer, nullable=False, server_default="0"),
    )
    op.create_index("submissions_by_student", "submissions", ["student_id", "exercise_id"])
    op.create_table(
        "regrades",
        sa.Column("id", sa.Integer, primary_key=True),
        sa.Column("exercise_id", sa.String(64), nullable=False),
        sa.Column("requested_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("total", sa.Integer, nullable=False),
    )
    op.create_table(
        "gradings",
        sa.Column("id", sa.String(32), primary_key=True),
        sa.Column("submission_id", sa.String(32), sa.ForeignKey("submissions.id", ondelete="CASCADE"),
                  nullable=False),
        sa.Column("regrade_id", sa.Integer, sa.ForeignKey("regrades.id", ondelete="CASCADE")),
        sa.Column("graded_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("seconds", sa.Float, nullable=False),
        sa.Column("status", sa.String(20), nullable=False),
        sa.Column("score", sa.Integer, nullable=False),
        sa.Column("passed", sa.Boolean, nullable=False),
        sa.Column("log", sa.Text),
        sa.Column("configs", sa.JSON, nullable=False),
        sa.Column("images", sa.Integer, nullable=False),
        sa.Column("pruned_at", sa.DateTime(timezone=True)),
        sa.UniqueConstraint("submission_id", "regrade_id", name="one_grading_per_regrade"),
    )
    op.create_index("gradings_by_submission", "gradings", ["submission_id", "graded_at"])
    op.create_table(
        "exercise_settings",
        sa.Column("class_id", sa.Integer, sa.ForeignKey("classes.id", ondelete="CASCADE"), primary_key=True),
        sa.Column("exercise_id", sa.String(64), primary_key=True),
        sa.Column("is_open", sa.Boolean, nullable=False),
        sa.Column("opens_at", sa.DateTime(timezone=True)),
        sa.Column("deadline", sa.DateTime(timezone=True)),
        sa.Column("late_policy", sa.String(20), nullable=False),
        sa.Column("penalty_percent", sa.Integer, nullable=False, server_default="0"),
        sa.Column("max_attempts", sa.Integer),
    )
    op.create_table(
        "settings",
        sa.Column("name", sa.String(64), primary_key=True),
        sa.Column("value", sa.Text, nullable=False),
    )


def downgrade() -> None:
    for table in ("settings", "exercise_settings", "gradings", "regrades", "submissions"):
        op.drop_table(table)
    with op.batch_alter_table("students") as students:
        students.drop_column("email")
