"""Throttles on guessing: how many wrong tries a key (a student, an address) has made, and
how long it must wait before the next, in the one database, so that they hold across
restarts and across several servers sharing it.

Two ways to use one. `take` refuses a try while its key waits, and counts the try before
the guess is checked, so that a burst of requests sent at once cannot check more guesses
than the count allows; a right guess then takes its own try back (`refund`, undoing a
lock that try made), and nothing else: the wrong tries stay in their window and the locks
keep counting, so that the owner's sign-ins neither lock them nor give an attacker a new
window, and an attacker who waits out each lock meets a longer one each time. Only
`forgive` (the instructor's new PIN) forgets them. That is for a key only its owner and an
attacker use: a student's PIN.
`count` never refuses: it counts a wrong try once checked, and says how long its answer
is to be held back. That is for a key many honest people share (a lab's one address, the
instructor's secret): nobody's right guess is refused because of somebody else's wrong
ones.

The first `free` tries of a window cost nothing; after them each try makes the next wait
`first_delay` seconds, doubled each time up to `longest_delay`. With `lock_after`, that
many tries in the window lock the key: no try at all, not even the right one, for
`lock_seconds`, doubled with each lock since the key was forgiven (MAX_DOUBLINGS times at
most, as the delays: a number of tries nobody can make still gives a date). A window ends
`window_seconds` after its first try, and the next try starts a new one (a lock outlives
its window, and starts one of its own when it ends).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timedelta

import sqlalchemy as sa
from sqlalchemy import Engine
from sqlalchemy.dialects import postgresql, sqlite
from starlette.requests import Request

from server.records.tables import throttles
from server.site.clock import utc

MAX_KEY = 200  # the column's length: longer keys (none are) are cut, never refused
MAX_DOUBLINGS = 20


@dataclass(frozen=True)
class Wait:
    """A refused try: how long until the next is allowed, and whether the key is locked
    (else it is a delay between two tries)."""

    until: datetime
    locked: bool

    def seconds(self, now: datetime) -> int:
        return max(1, math.ceil((self.until - now).total_seconds()))


@dataclass(frozen=True)
class Throttle:
    scope: str  # what is counted: "pin-student", "pin-address", …
    window_seconds: float
    free: int
    first_delay: float
    longest_delay: float
    lock_after: int | None = None
    lock_seconds: float = 0.0

    def take(self, engine: Engine, key: str, now: datetime) -> Wait | None:
        """Counts one try of `key`, or refuses it (the returned Wait) while the key waits."""
        with engine.begin() as connection:
            row = _locked_row(connection, self.scope, key, now)
            if row.blocked_until is not None and utc(row.blocked_until) > now:
                return Wait(utc(row.blocked_until), self._locked(row))
            self._count(connection, row, now)
        return None

    def count(self, engine: Engine, key: str, now: datetime) -> float:
        """Counts one wrong try of `key` without ever refusing one: the seconds the answer to
        it is to be held back (the instructor's secret: the right one always gets in)."""
        with engine.begin() as connection:
            return self.delay(self._count(connection, _locked_row(connection, self.scope, key, now), now))

    def _count(self, connection: sa.Connection, row: sa.Row, now: datetime) -> int:
        """One more try in the row's window; returns the window's tries."""
        window_start, tries = utc(row.window_start), row.tries
        if now >= window_start + timedelta(seconds=self.window_seconds):
            window_start, tries = now, 0
        tries += 1
        lockouts = row.lockouts
        if self.lock_after is not None and tries >= self.lock_after:
            lockouts += 1
            blocked = now + timedelta(seconds=self.lock_seconds * 2 ** min(lockouts - 1, MAX_DOUBLINGS))
            window_start, tries = blocked, 0  # after the lock, a window of its own
        else:
            blocked = now + timedelta(seconds=self.delay(tries)) if tries > self.free else None
        connection.execute(_where(throttles.update(), self.scope, row.key).values(
            window_start=window_start, tries=tries, lockouts=lockouts, blocked_until=blocked))
        return tries

    def delay(self, tries: int) -> float:
        """What the try after `tries` of a window waits for."""
        if tries <= self.free:
            return 0.0
        return min(self.longest_delay, self.first_delay * 2 ** min(tries - self.free - 1, MAX_DOUBLINGS))

    def refund(self, engine: Engine, key: str, now: datetime) -> None:
        """A right guess: the try `take` counted for it no longer counts, nor the delay it
        set. Where that try made a lock, the lock is undone, and a window starts now with
        the tries before it (its first try's time is gone: the window can only last longer)."""
        with engine.begin() as connection:
            row = _locked_row(connection, self.scope, key, now)
            if self._locked(row) and utc(row.blocked_until) > now:
                values = {"window_start": now, "tries": self.lock_after - 1, "lockouts": row.lockouts - 1}
            else:
                values = {"tries": max(0, row.tries - 1)}
            connection.execute(_where(throttles.update(), self.scope, key).values(**values, blocked_until=None))

    def forgive(self, engine: Engine, key: str) -> None:
        """The key's tries and locks forgotten: the instructor's PIN reset."""
        with engine.begin() as connection:
            connection.execute(_where(throttles.delete(), self.scope, key))

    def locked_keys(self, engine: Engine, keys: list[str], now: datetime) -> dict[str, datetime]:
        """Of `keys`, those locked now, with when their lock ends (a class page's students)."""
        if self.lock_after is None or not keys:
            return {}
        query = sa.select(throttles.c.key, throttles.c.blocked_until, throttles.c.tries, throttles.c.lockouts).where(
            throttles.c.scope == self.scope, throttles.c.key.in_(keys), throttles.c.blocked_until > now)
        with engine.connect() as connection:
            return {row.key: utc(row.blocked_until) for row in connection.execute(query) if self._locked(row)}

    def _locked(self, row: sa.Row) -> bool:
        """A lock, not a delay: a lock starts a window of its own, so its tries are 0 until it ends."""
        return self.lock_after is not None and row.lockouts > 0 and row.tries == 0


def _where(statement, scope: str, key: str):
    return statement.where(throttles.c.scope == scope, throttles.c.key == key[:MAX_KEY])


def _locked_row(connection: sa.Connection, scope: str, key: str, now: datetime) -> sa.Row:
    """The key's row, made if it is not there, and held by this transaction until it ends:
    two tries of one key take turns (SQLite: the write lock; PostgreSQL: the row's)."""
    values = {"scope": scope, "key": key[:MAX_KEY], "window_start": now, "tries": 0, "lockouts": 0}
    if connection.dialect.name == "sqlite":
        connection.exec_driver_sql("BEGIN IMMEDIATE")
        connection.execute(sqlite.insert(throttles).values(**values).on_conflict_do_nothing())
    else:
        connection.execute(postgresql.insert(throttles).values(**values).on_conflict_do_nothing())
    return connection.execute(_where(sa.select(throttles), scope, key).with_for_update()).one()


# The site's throttles. A student's PIN is what locks: the tenth wrong one in a week locks it
# for an hour, and each lock after is twice the last (until the instructor's new PIN). In
# 15 weeks (2520 h) an attacker meets 11 locks at most (1 + 2 + … + 1024 h), each after 10
# wrong PINs, and can add 9 a week in windows that end unlocked: 245 guesses at most against
# each student, a 2 % chance of finding one of a class's 80 PINs (six digits). A lab's
# students share one address: by address, wrong answers are only held back (`count`), never
# refused.
WEEK = 7 * 24 * 3600.0
PIN_BY_STUDENT = Throttle("pin-student", window_seconds=WEEK, free=3, first_delay=2, longest_delay=120,
                          lock_after=10, lock_seconds=3600)
PIN_BY_ADDRESS = Throttle("pin-address", window_seconds=3600, free=30, first_delay=1, longest_delay=10)
CODE_BY_ADDRESS = Throttle("code-address", window_seconds=3600, free=20, first_delay=1, longest_delay=10)
NEW_RECORDS_BY_ADDRESS = Throttle("new-records-address", window_seconds=3600, free=100, first_delay=1,
                                  longest_delay=10)
SECRET_BY_ADDRESS = Throttle("secret-address", window_seconds=3600, free=3, first_delay=1, longest_delay=10)


def address_of(request: Request) -> str:
    """The client's address: the connection's, or a trusted proxy's X-Forwarded-For
    (REALISMO_TRUSTED_PROXIES, server/site/settings.py)."""
    return request.client.host if request.client else "unknown"
