"""Who is asking: the instructor and the student, each by a signed session cookie.

A cookie holds a small JSON payload signed with the site's key (itsdangerous): an altered
cookie, or one signed with another key, fails the signature, and the signature's timestamp
bounds its age whatever the browser keeps. Each kind has its own salt, so a student's
cookie is never accepted as the instructor's. The key is REALISMO_SESSION_KEY, or one
drawn once and kept in the database's `settings`, which all the servers sharing the
database read.

Every cookie also carries its session's version, and the database holds the current one:
the student's in their row (`session_version`), the instructor's in `settings`. A cookie
of another version is a signed-out visitor's. Signing out, «Salir», a PIN reset, a new
instructor secret (drawn by `server.admin new-instructor-secret`, or another
REALISMO_INSTRUCTOR_SECRET at a start) and the instructor's «Cerrar todas las sesiones»
change the version, so that a copied or forgotten cookie stops working everywhere at once.

The instructor signs in with one secret: REALISMO_INSTRUCTOR_SECRET (server/site/settings.py:
16 characters at least), or one the server draws on its first start, prints once and keeps
only as a salted scrypt hash.
"""

from __future__ import annotations

import hmac
import secrets
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import sqlalchemy as sa
from fastapi import Request, Response
from itsdangerous import BadSignature, URLSafeTimedSerializer
from sqlalchemy import Engine
from sqlalchemy.exc import IntegrityError

from server.classroom.classes import hash_pin, pin_matches
from server.records.tables import settings, students
from server.site.settings import load_settings

if TYPE_CHECKING:
    from server.site.settings import Settings

SESSION_KEY_VARIABLE = "REALISMO_SESSION_KEY"
SESSION_KEY_SETTING = "session-key"
INSTRUCTOR_SECRET_SETTING = "instructor-secret-hash"
# REALISMO_INSTRUCTOR_SECRET as the servers last started with it, as an HMAC under the
# signing key: a new one (changed after a leak) ends the sessions signed in with the old.
CONFIGURED_SECRET_SETTING = "instructor-secret-configured"
INSTRUCTOR_VERSION_SETTING = "instructor-session-version"

INSTRUCTOR_COOKIE = "realismo_instructor"
INSTRUCTOR_SESSION_SECONDS = 8 * 3600  # a working day: a lab machine left signed in does not stay so
INSTRUCTOR_SALT = "realismo.instructor-session"
STUDENT_COOKIE = "realismo_student"
STUDENT_SESSION_SECONDS = 180 * 24 * 3600  # a semester: the student signs in again only on another machine
STUDENT_SALT = "realismo.student-session"

_keys: weakref.WeakKeyDictionary[Engine, bytes] = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class StudentSession:
    student_id: int
    class_id: int
    csrf: str
    name: str


@dataclass(frozen=True)
class SignedInStudent:
    """What the header shows: the student's name and the token of their «Salir» form."""
    name: str
    csrf: str


def signing_key(engine: Engine) -> bytes:
    key = load_settings().session_key
    if key is not None:
        return key.get_secret_value().encode()
    if engine not in _keys:
        _keys[engine] = _setting_once(engine, SESSION_KEY_SETTING, secrets.token_urlsafe(32)).encode()
    return _keys[engine]


def _setting_once(engine: Engine, name: str, value: str) -> str:
    """The setting `name`, stored as `value` if it was not there: when two servers start
    at once, one insert wins and both read back the same value."""
    query = sa.select(settings.c.value).where(settings.c.name == name)
    with engine.connect() as connection:
        stored = connection.execute(query).scalar()
    if stored is not None:
        return stored
    try:
        with engine.begin() as connection:
            connection.execute(settings.insert().values(name=name, value=value))
    except IntegrityError:
        pass  # stored meanwhile by another request or another server
    with engine.connect() as connection:
        return connection.execute(query).scalar_one()


def _serializer(request: Request, salt: str) -> URLSafeTimedSerializer:
    return URLSafeTimedSerializer(signing_key(request.app.state.database), salt=salt)


def _payload(request: Request, cookie: str, salt: str, max_age: int) -> dict | None:
    value = request.cookies.get(cookie)
    if not value:
        return None
    try:
        payload = _serializer(request, salt).loads(value, max_age=max_age)
    except BadSignature:  # altered, another key, another kind of session, or expired
        return None
    return payload if isinstance(payload, dict) and isinstance(payload.get("csrf"), str) else None


def instructor_version(engine: Engine) -> str:
    """The instructor's current session version (drawn on first use)."""
    return _setting_once(engine, INSTRUCTOR_VERSION_SETTING, secrets.token_urlsafe(12))


def end_instructor_sessions(engine: Engine) -> None:
    """Every instructor cookie, on every computer, stops working."""
    instructor_version(engine)  # the row exists: changing it is one statement, whoever else does it too
    with engine.begin() as connection:
        connection.execute(settings.update().where(settings.c.name == INSTRUCTOR_VERSION_SETTING)
                           .values(value=secrets.token_urlsafe(12)))


def end_student_sessions(connection: sa.Connection, student_id: int) -> None:
    """Every cookie of the student stops working (in the caller's transaction)."""
    connection.execute(students.update().where(students.c.id == student_id)
                       .values(session_version=students.c.session_version + 1))


def instructor_session(request: Request) -> dict | None:
    """The instructor's session of the request's cookie, if it is of the current version.
    Asked once per request (kept in request.state)."""
    if not hasattr(request.state, "instructor_session"):
        payload = _payload(request, INSTRUCTOR_COOKIE, INSTRUCTOR_SALT, INSTRUCTOR_SESSION_SECONDS)
        current = payload is not None and payload.get("version") == instructor_version(request.app.state.database)
        request.state.instructor_session = payload if current else None
    return request.state.instructor_session


def student_session(request: Request) -> StudentSession | None:
    """The session of the request's cookie, if its student is still in their class and the
    cookie is of their current version; or the session this request has just started.
    Asked once per request (kept in request.state), and only when there is such a cookie."""
    if hasattr(request.state, "started_student_session"):
        return request.state.started_student_session
    if not hasattr(request.state, "student_session"):
        request.state.student_session = _current_student(request)
    return request.state.student_session


def _current_student(request: Request) -> StudentSession | None:
    payload = _payload(request, STUDENT_COOKIE, STUDENT_SALT, STUDENT_SESSION_SECONDS)
    if payload is None or not all(type(payload.get(name)) is int for name in ("student", "class", "version")):
        return None
    with request.app.state.database.connect() as connection:
        name = connection.execute(sa.select(students.c.name).where(
            students.c.id == payload["student"], students.c.class_id == payload["class"],
            students.c.session_version == payload["version"])).scalar()
    return None if name is None else StudentSession(payload["student"], payload["class"], payload["csrf"], name)


def signed_in_student(request: Request) -> SignedInStudent | None:
    """The student of the session cookie, for the header."""
    session = student_session(request)
    return None if session is None else SignedInStudent(session.name, session.csrf)


def _set_cookie(response: Response, request: Request, cookie: str, salt: str, max_age: int,
                payload: dict) -> None:
    response.set_cookie(cookie, _serializer(request, salt).dumps(payload), max_age=max_age, path="/",
                        httponly=True, samesite="lax", secure=request.url.scheme == "https")


def start_instructor_session(response: Response, request: Request) -> None:
    _set_cookie(response, request, INSTRUCTOR_COOKIE, INSTRUCTOR_SALT, INSTRUCTOR_SESSION_SECONDS,
                {"csrf": secrets.token_urlsafe(32), "version": instructor_version(request.app.state.database)})


def start_student_session(response: Response, request: Request, student_id: int, class_id: int) -> None:
    engine = request.app.state.database
    with engine.connect() as connection:
        row = connection.execute(sa.select(students.c.name, students.c.session_version)
                                 .where(students.c.id == student_id)).one()
    session = StudentSession(student_id, class_id, secrets.token_urlsafe(32), row.name)
    _set_cookie(response, request, STUDENT_COOKIE, STUDENT_SALT, STUDENT_SESSION_SECONDS,
                {"student": student_id, "class": class_id, "csrf": session.csrf, "version": row.session_version})
    request.state.started_student_session = session  # the page that answers already shows it


def end_sessions(response: Response, request: Request) -> None:
    """Signs the browser out of both sessions, and ends them wherever else their cookies are:
    a lab computer left signed in is left with neither."""
    engine = request.app.state.database
    if instructor_session(request) is not None:
        end_instructor_sessions(engine)
    student = student_session(request)
    if student is not None:
        with engine.begin() as connection:
            end_student_sessions(connection, student.student_id)
    for cookie in (INSTRUCTOR_COOKIE, STUDENT_COOKIE):
        response.delete_cookie(cookie, path="/", httponly=True, samesite="lax")


def ensure_instructor_secret(engine: Engine, configured: Settings) -> str | None:
    """A new instructor secret, to be printed once, when there is none yet (neither the
    variable nor a stored hash); otherwise None."""
    if configured.instructor_secret is not None:
        _follow_configured_secret(engine, configured.instructor_secret.get_secret_value())
        return None
    with engine.connect() as connection:
        if connection.execute(sa.select(settings.c.name).where(settings.c.name == INSTRUCTOR_SECRET_SETTING)).first():
            return None
    secret = secrets.token_urlsafe(18)
    try:
        with engine.begin() as connection:
            connection.execute(settings.insert().values(name=INSTRUCTOR_SECRET_SETTING, value=hash_pin(secret)))
    except IntegrityError:
        return None  # another server starting at the same time stored (and printed) its own
    return secret


def _follow_configured_secret(engine: Engine, secret: str) -> None:
    """Every instructor session ends when REALISMO_INSTRUCTOR_SECRET is not the one the
    servers last started with."""
    fingerprint = hmac.new(signing_key(engine), secret.encode(), "sha256").hexdigest()
    query = sa.select(settings.c.value).where(settings.c.name == CONFIGURED_SECRET_SETTING)
    with engine.connect() as connection:
        if connection.execute(query).scalar() == fingerprint:
            return
    try:
        with engine.begin() as connection:
            connection.execute(settings.delete().where(settings.c.name == CONFIGURED_SECRET_SETTING))
            connection.execute(settings.insert().values(name=CONFIGURED_SECRET_SETTING, value=fingerprint))
    except IntegrityError:
        pass  # another server starting with it at the same time stored it
    end_instructor_sessions(engine)


def replace_instructor_secret(engine: Engine) -> str:
    """A new stored secret for an instructor who lost theirs (`python -m server.admin
    new-instructor-secret`): the old one stops working at once, and so does every instructor
    session signed in with it. REALISMO_INSTRUCTOR_SECRET, when set, still wins over it."""
    secret = secrets.token_urlsafe(18)
    with engine.begin() as connection:
        connection.execute(settings.delete().where(settings.c.name == INSTRUCTOR_SECRET_SETTING))
        connection.execute(settings.insert().values(name=INSTRUCTOR_SECRET_SETTING, value=hash_pin(secret)))
    end_instructor_sessions(engine)
    return secret


def instructor_secret_matches(engine: Engine, configured: Settings, given: str) -> bool:
    if configured.instructor_secret is not None:
        return hmac.compare_digest(given.encode(), configured.instructor_secret.get_secret_value().encode())
    with engine.connect() as connection:
        stored = connection.execute(
            sa.select(settings.c.value).where(settings.c.name == INSTRUCTOR_SECRET_SETTING)).scalar()
    return stored is not None and pin_matches(given, stored)
