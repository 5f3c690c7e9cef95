"""The one database's tables as the code reads and writes them (SQLAlchemy Core).

The schema itself is made by the migrations (server/records/migrations/versions/), which are the
record of how it got here; these definitions are what the queries are written against,
and tests/records/test_database.py checks that the two agree.

Times are UTC (`DateTime(timezone=True)`); the pages show them in Europe/Madrid.
"""

from __future__ import annotations

import sqlalchemy as sa

metadata = sa.MetaData()

classes = sa.Table(
    "classes", metadata,
    sa.Column("id", sa.Integer, primary_key=True),
    sa.Column("name", sa.String(200), nullable=False),
    sa.Column("course_year", sa.String(20), nullable=False),  # e.g. "2026-2027"
    sa.Column("join_code", sa.String(6), nullable=False, unique=True),
    sa.Column("join_open", sa.Boolean, nullable=False),
    sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
)

students = sa.Table(
    "students", metadata,
    sa.Column("id", sa.Integer, primary_key=True),
    sa.Column("class_id", sa.Integer, sa.ForeignKey("classes.id", ondelete="CASCADE"), nullable=False),
    # As compared: NFKC, stripped, case-folded (server/classroom/identities.py), so a look-alike is the same ID.
    sa.Column("university_id", sa.String(64), nullable=False),
    sa.Column("typed_university_id", sa.String(64), nullable=False),  # as the student typed it, for the instructor
    sa.Column("name", sa.String(200), nullable=False),
    sa.Column("email", sa.String(254)),  # what Moodle may match on instead of the ID
    sa.Column("pin_hash", sa.String(200), nullable=False),  # the 6-digit PIN, hashed: never stored as such
    sa.Column("joined_at", sa.DateTime(timezone=True), nullable=False),
    # What the student's session cookies must carry (server/classroom/sessions.py): raised to end them all.
    sa.Column("session_version", sa.Integer, nullable=False, server_default="0"),
    sa.UniqueConstraint("class_id", "university_id", name="one_record_per_student_and_class"),
)

# What a student (or an anonymous visitor: no student) sent, stored before the 202.
submissions = sa.Table(
    "submissions", metadata,
    sa.Column("id", sa.String(32), primary_key=True),  # uuid4 hex: the URL's id
    sa.Column("exercise_id", sa.String(64), nullable=False),
    sa.Column("student_id", sa.Integer, sa.ForeignKey("students.id", ondelete="CASCADE")),
    sa.Column("client", sa.String(100), nullable=False),  # what the queue's per-client limit counts
    sa.Column("address", sa.String(100)),  # the sender's, which an anonymous submission's cap counts
    sa.Column("source", sa.Text, nullable=False),
    sa.Column("submitted_at", sa.DateTime(timezone=True), nullable=False),
    sa.Column("sequence", sa.Integer, nullable=False),  # the queue's order of arrival
    sa.Column("late", sa.Boolean, nullable=False),
    sa.Column("penalty_percent", sa.Integer, nullable=False),  # taken off a late score (0: none)
    sa.Index("submissions_by_student", "student_id", "exercise_id"),
)

# An instructor's «re-grade every submission of this exercise».
regrades = sa.Table(
    "regrades", metadata,
    sa.Column("id", sa.Integer, primary_key=True),
    sa.Column("exercise_id", sa.String(64), nullable=False),
    sa.Column("requested_at", sa.DateTime(timezone=True), nullable=False),
    sa.Column("total", sa.Integer, nullable=False),
)

# Each time a submission was graded: the first grading has the submission's id (so its images
# are where they always were, results/<id>/), a re-grading an id of its own and its regrade.
# The newest is the submission's result; the others are its history.
gradings = sa.Table(
    "gradings", metadata,
    sa.Column("id", sa.String(32), primary_key=True),
    sa.Column("submission_id", sa.String(32), sa.ForeignKey("submissions.id", ondelete="CASCADE"), nullable=False),
    sa.Column("regrade_id", sa.Integer, sa.ForeignKey("regrades.id", ondelete="CASCADE")),
    sa.Column("graded_at", sa.DateTime(timezone=True), nullable=False),
    sa.Column("seconds", sa.Float, nullable=False),
    sa.Column("status", sa.String(20), nullable=False),  # graded | compile-error | timeout | too-large | error
    sa.Column("score", sa.Integer, nullable=False),  # 0..100, before any late penalty
    sa.Column("passed", sa.Boolean, nullable=False),
    sa.Column("log", sa.Text),
    sa.Column("configs", sa.JSON, nullable=False),  # per configuration: FLIP, score, parameters
    sa.Column("images", sa.Integer, nullable=False),  # configurations with PNGs on disk (0 once pruned)
    sa.Column("pruned_at", sa.DateTime(timezone=True)),
    sa.UniqueConstraint("submission_id", "regrade_id", name="one_grading_per_regrade"),
    sa.Index("gradings_by_submission", "submission_id", "graded_at"),
)

# An instructor's settings of one exercise for one class; without a row, it is open with no deadline.
exercise_settings = sa.Table(
    "exercise_settings", metadata,
    sa.Column("class_id", sa.Integer, sa.ForeignKey("classes.id", ondelete="CASCADE"), primary_key=True),
    sa.Column("exercise_id", sa.String(64), primary_key=True),
    sa.Column("is_open", sa.Boolean, nullable=False),
    sa.Column("opens_at", sa.DateTime(timezone=True)),
    sa.Column("deadline", sa.DateTime(timezone=True)),
    sa.Column("late_policy", sa.String(20), nullable=False),  # accept-marked | accept-penalty | refuse
    sa.Column("penalty_percent", sa.Integer, nullable=False),  # accept-penalty's N
    sa.Column("max_attempts", sa.Integer),  # None: no limit
)

# The site's own values: the instructor secret's hash, the key that signs the sessions.
settings = sa.Table(
    "settings", metadata,
    sa.Column("name", sa.String(64), primary_key=True),
    sa.Column("value", sa.Text, nullable=False),
)

# A class's student's answer to a quiz question: one per student and question (answering
# again replaces it). `choice` for a multiple-choice item, `text` for an open one.
quiz_answers = sa.Table(
    "quiz_answers", metadata,
    sa.Column("student_id", sa.Integer, sa.ForeignKey("students.id", ondelete="CASCADE"), primary_key=True),
    sa.Column("lesson", sa.String(64), primary_key=True),
    sa.Column("item_id", sa.String(64), primary_key=True),
    sa.Column("choice", sa.String(20)),
    sa.Column("text", sa.Text),
    sa.Column("correct", sa.Boolean),  # None for an open item: a person reads it
    sa.Column("answered_at", sa.DateTime(timezone=True), nullable=False),
)

# Wrong guesses (PINs, join codes, the instructor secret) per scope and key: server/records/throttles.py.
throttles = sa.Table(
    "throttles", metadata,
    sa.Column("scope", sa.String(40), primary_key=True),  # e.g. "pin-student"
    sa.Column("key", sa.String(200), primary_key=True),  # e.g. a student's id, an address
    sa.Column("window_start", sa.DateTime(timezone=True), nullable=False),
    sa.Column("tries", sa.Integer, nullable=False),  # in the window
    sa.Column("lockouts", sa.Integer, nullable=False),  # since the key was last cleared
    sa.Column("blocked_until", sa.DateTime(timezone=True)),
)
