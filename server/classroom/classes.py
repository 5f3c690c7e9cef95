"""Classes and their students, in the one database (server/records/database.py).

An instructor's class has a join code of six characters nobody misreads (no 0/O, 1/I/L);
a student joins with it, their university ID and their name, and is shown a 6-digit PIN
once. Joining again with the same ID (another machine, another day) asks for that PIN,
so that nobody takes over another student's record by typing their ID; the ID is compared
in one form (server/classroom/identities.py), so that a look-alike is the same ID. The PIN is kept
only as a salted scrypt hash; the instructor can reset it, which also ends the student's
sessions and forgets their wrong PINs. How many PINs may be tried is the caller's
(`PinGuard`: server/classroom/join_routes.py throttles them).
"""

from __future__ import annotations

import asyncio
import hashlib
import hmac
import secrets
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from datetime import datetime, timezone
from functools import partial
from typing import Protocol, TypeVar

import sqlalchemy as sa
from sqlalchemy import Engine
from sqlalchemy.exc import IntegrityError

from server.classroom.identities import compared_id, shown_text
from server.records.tables import classes, students

CODE_ALPHABET = "ABCDEFGHJKMNPQRSTUVWXYZ23456789"
CODE_LENGTH = 6
PIN_DIGITS = 6
SCRYPT = {"n": 2**14, "r": 8, "p": 1}
SCRYPT_AT_ONCE = threading.BoundedSemaphore(1)
# Sign-ins (a PIN or the instructor's secret checked, a new PIN hashed) run on threads of
# their own: a flood of them queues there, never on the threads every other route's work
# runs on (asyncio's default ones: a submission's among them).
SIGN_IN_THREADS = ThreadPoolExecutor(2, thread_name_prefix="sign-in")
Result = TypeVar("Result")

class JoinRefused(ValueError):
    """Why a student could not join: `reason` is a message key (server/messages.toml)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class PinGuard(Protocol):
    """Around each PIN check of a returning student: `before` may refuse it (by raising),
    `after` is told whether it was right."""

    def before(self, student_id: int) -> None: ...

    def after(self, student_id: int, right: bool) -> None: ...


@dataclass(frozen=True)
class Joined:
    student_id: int
    class_id: int
    pin: str | None  # shown once, on the first join; None when the student came back


def new_join_code() -> str:
    return "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))


def _scrypt(text: str, salt: bytes) -> bytes:
    """One scrypt at a time in the process: each takes 16 MiB and a core for 75 ms, so a flood
    of sign-ins waits its turn instead of taking every core from the graders."""
    with SCRYPT_AT_ONCE:
        return hashlib.scrypt(text.encode(), salt=salt, **SCRYPT)


async def on_sign_in_thread(function: Callable[..., Result], *args: object) -> Result:
    return await asyncio.get_running_loop().run_in_executor(SIGN_IN_THREADS, partial(function, *args))


def hash_pin(pin: str) -> str:
    salt = secrets.token_bytes(16)
    return f"scrypt${salt.hex()}${_scrypt(pin, salt).hex()}"


def pin_matches(pin: str, stored: str) -> bool:
    _, salt, digest = stored.split("$")
    return hmac.compare_digest(_scrypt(pin, bytes.fromhex(salt)).hex(), digest)


def create_class(engine: Engine, name: str, course_year: str) -> int:
    with engine.begin() as connection:
        return connection.execute(classes.insert().values(
            name=name, course_year=course_year, join_code=_unused_code(connection), join_open=True,
            created_at=datetime.now(timezone.utc),
        )).inserted_primary_key[0]


def regenerate_code(engine: Engine, class_id: int) -> str:
    with engine.begin() as connection:
        code = _unused_code(connection)
        connection.execute(classes.update().where(classes.c.id == class_id).values(join_code=code))
        return code


def set_joining(engine: Engine, class_id: int, open_: bool) -> None:
    with engine.begin() as connection:
        connection.execute(classes.update().where(classes.c.id == class_id).values(join_open=open_))


def join(engine: Engine, code: str, university_id: str, name: str, pin: str | None = None,
         email: str | None = None, guard: PinGuard | None = None) -> Joined:
    """The student's record in the class of `code`, made on the first join (with a new
    PIN, returned once); later joins must give that PIN. Two first joins of one ID at once
    get what they would one after the other: the record for one, a request for the PIN
    for the other."""
    code, typed_id = code.strip().upper(), university_id.strip()
    university_id = compared_id(typed_id)
    with engine.connect() as connection:
        found = connection.execute(sa.select(classes.c.id, classes.c.join_open).where(classes.c.join_code == code)).first()
    if found is None:
        raise JoinRefused("join.unknown-code")
    if not found.join_open:
        raise JoinRefused("join.closed")
    for _ in range(2):  # a second time only when a join of the same ID got in first
        student = _student(engine, found.id, university_id)
        if student is not None:
            return _returning(student, found.id, pin, guard)
        new_pin = f"{secrets.randbelow(10 ** PIN_DIGITS):0{PIN_DIGITS}d}"
        try:
            with engine.begin() as connection:  # a write only: SQLite waits for the lock instead of failing
                student_id = connection.execute(students.insert().values(
                    class_id=found.id, university_id=university_id, typed_university_id=typed_id,
                    name=shown_text(name), email=(email or "").strip() or None, pin_hash=hash_pin(new_pin),
                    joined_at=datetime.now(timezone.utc),
                )).inserted_primary_key[0]
        except IntegrityError:
            continue
        return Joined(student_id, found.id, new_pin)
    raise RuntimeError("a student's record was inserted and is not there")  # a broken unique constraint


def _student(engine: Engine, class_id: int, university_id: str) -> sa.Row | None:
    with engine.connect() as connection:
        return connection.execute(sa.select(students.c.id, students.c.pin_hash).where(
            students.c.class_id == class_id, students.c.university_id == university_id)).first()


def _returning(student: sa.Row, class_id: int, pin: str | None, guard: PinGuard | None) -> Joined:
    if pin is None:
        raise JoinRefused("join.pin-needed")
    if guard is not None:
        guard.before(student.id)
    right = len(pin) <= PIN_DIGITS * 4 and pin_matches(pin, student.pin_hash)  # a long «PIN» is not worth hashing
    if guard is not None:
        guard.after(student.id, right)
    if not right:
        raise JoinRefused("join.wrong-pin")
    return Joined(student.id, class_id, None)


def reset_pin(engine: Engine, student_id: int) -> str:
    """A new PIN for a student who lost theirs (the instructor tells it to them): every
    session of the student ends, whoever holds it."""
    pin = f"{secrets.randbelow(10 ** PIN_DIGITS):0{PIN_DIGITS}d}"
    with engine.begin() as connection:
        connection.execute(students.update().where(students.c.id == student_id).values(
            pin_hash=hash_pin(pin), session_version=students.c.session_version + 1))
    return pin


def _unused_code(connection: sa.Connection) -> str:
    while True:  # 31⁶ ≈ 887 million codes: a clash is rare, and then another is drawn
        code = new_join_code()
        if connection.execute(sa.select(classes.c.id).where(classes.c.join_code == code)).first() is None:
            return code
