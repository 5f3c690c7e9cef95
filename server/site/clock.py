"""What time it is, as the deadlines see it: the system's clock, or one a test sets; and the
course's own clock, on which instructors set deadlines and pages show times."""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime, timezone
from zoneinfo import ZoneInfo

COURSE_TIME_ZONE = ZoneInfo("Europe/Madrid")
Clock = Callable[[], datetime]  # an aware datetime in UTC


def system_clock() -> datetime:
    return datetime.now(timezone.utc)


def utc(moment: datetime) -> datetime:
    """A time read back from the database: SQLite gives back naive datetimes, stored in UTC."""
    return moment if moment.tzinfo else moment.replace(tzinfo=timezone.utc)
