"""A student joins a class (/join) and leaves this computer's session (/join/leave).

The form works without JavaScript: each refusal is the form again, with what the student
typed (never the PIN) and the reason beside the field it is about.

Guessing is throttled (server/records/throttles.py), in the database, whatever server answers.
After PIN_BY_STUDENT.lock_after wrong PINs for one student in a week, that student's PIN
sign-in answers 429, the right PIN too, until the lock ends (each one twice as long as
the last) or the instructor resets the PIN (the class page shows who is locked); before
that, each wrong one past the first three makes the next wait. From one address (a lab's
students share one), wrong PINs, wrong class codes and new records are counted too, and
past their free number the answer to each is held back, later each time; a right one
never is, so that no student can keep the others out.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from datetime import datetime

import sqlalchemy as sa
from fastapi import APIRouter, Form, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from sqlalchemy import Engine

from server.classroom.classes import Joined, JoinRefused, join, on_sign_in_thread
from server.classroom.csrf import anonymous_form_page, check_csrf, page_setting_cookies
from server.classroom.exercise_settings import shown
from server.classroom.identities import compared_id, has_invisible, is_plain_id, shown_text
from server.classroom.sessions import end_sessions, start_student_session, student_session
from server.records.tables import classes
from server.records.throttles import CODE_BY_ADDRESS, NEW_RECORDS_BY_ADDRESS, PIN_BY_ADDRESS, PIN_BY_STUDENT, Wait, address_of
from server.site.http_policy import echoed

router = APIRouter()

MAX_UNIVERSITY_ID = 64  # the columns' lengths (server/records/tables.py)
MAX_NAME = 200
MAX_EMAIL = 254
MAX_CODE = 20
PIN_REFUSALS = {"join.pin-needed", "join.wrong-pin"}


class Throttled(Exception):
    """A PIN refused before it was checked: the form says `key`, and the student waits `wait`."""

    def __init__(self, key: str, wait: Wait, now: datetime):
        super().__init__(key)
        self.key, self.wait, self.now = key, wait, now

    def values(self) -> dict[str, object]:
        seconds = self.wait.seconds(self.now)
        return {"seconds": seconds, "minutes": (seconds + 59) // 60, "until": shown(self.wait.until)}


@dataclass
class ThrottledPins:
    """The PinGuard of one request (server/classroom/classes.py): the student's tries are taken before
    the PIN is checked; a wrong one is counted against the address too, and `held_back` says
    for how long its answer waits."""

    engine: Engine
    address: str
    now: datetime
    held_back: float = 0.0

    def before(self, student_id: int) -> None:
        wait = PIN_BY_STUDENT.take(self.engine, str(student_id), self.now)
        if wait is not None:
            raise Throttled("join.pin-locked" if wait.locked else "join.pin-wait", wait, self.now)

    def after(self, student_id: int, right: bool) -> None:
        if right:
            PIN_BY_STUDENT.refund(self.engine, str(student_id), self.now)
        else:
            self.held_back = PIN_BY_ADDRESS.count(self.engine, self.address, self.now)


def join_form(request: Request, values: dict[str, str], errors: dict[str, str] | None = None,
              status_code: int = 200, error_values: dict[str, dict] | None = None) -> HTMLResponse:
    """`errors`: field name → message key, with its values in `error_values`. What was typed
    comes back at most as long as its field takes."""
    shown_values = {name: echoed(value) for name, value in values.items()}
    return anonymous_form_page(request, "join.html", status_code, values=shown_values, errors=errors or {},
                               error_values=error_values or {})


def field_errors(values: dict[str, str]) -> dict[str, str]:
    errors = {}
    typed = values["university_id"]
    if not (len(typed) <= MAX_UNIVERSITY_ID and 1 <= len(compared_id(typed)) <= MAX_UNIVERSITY_ID):
        errors["university_id"] = "join.invalid-university-id"
    if not 1 <= len(shown_text(values["name"])) <= MAX_NAME:
        errors["name"] = "join.invalid-name"
    if values["email"] and (len(values["email"]) > MAX_EMAIL or "@" not in values["email"]):
        errors["email"] = "join.invalid-email"
    for name in ("university_id", "name", "email", "code"):
        if name not in errors and has_invisible(values[name]):
            errors[name] = "join.invisible-characters"
    if "university_id" not in errors and not is_plain_id(compared_id(typed)):
        errors["university_id"] = "join.plain-university-id"
    return errors


@router.get("/join", response_class=HTMLResponse)
def join_page(request: Request, code: str = "") -> HTMLResponse:
    return join_form(request, {"code": code.strip().upper()[:MAX_CODE], "university_id": "", "name": "", "email": ""})


@dataclass
class Attempt:
    """What one join came to, and how long its answer is held back."""

    joined: Joined | None = None
    refused: JoinRefused | Throttled | None = None
    held_back: float = 0.0


def _attempt(engine: Engine, address: str, now: datetime, values: dict[str, str], pin: str) -> Attempt:
    guard = ThrottledPins(engine, address, now)
    try:
        joined = join(engine, values["code"], values["university_id"], values["name"], pin=pin or None,
                      email=values["email"] or None, guard=guard)
    except Throttled as throttled:
        return Attempt(refused=throttled)
    except JoinRefused as refused:
        held_back = CODE_BY_ADDRESS.count(engine, address, now) if refused.reason == "join.unknown-code" \
            else guard.held_back
        return Attempt(refused=refused, held_back=held_back)
    held_back = NEW_RECORDS_BY_ADDRESS.count(engine, address, now) if joined.pin is not None else 0.0
    return Attempt(joined=joined, held_back=held_back)


@router.post("/join", response_class=HTMLResponse)
async def join_class(request: Request, csrf: str = Form(""), code: str = Form(""), university_id: str = Form(""),
                     name: str = Form(""), email: str = Form(""), pin: str = Form("")) -> HTMLResponse:
    check_csrf(request, csrf, None)
    values = {"code": code.strip().upper(), "university_id": university_id.strip(), "name": name.strip(),
              "email": email.strip()}
    errors = field_errors(values)
    if errors:
        return join_form(request, values, errors, 400)
    engine, now = request.app.state.database, request.app.state.clock()
    attempt = await on_sign_in_thread(_attempt, engine, address_of(request), now, values, pin.strip())
    await request.app.state.sleep(attempt.held_back)  # on the event loop: no thread waits
    if isinstance(attempt.refused, Throttled):
        page = join_form(request, values, {"pin": attempt.refused.key}, 429, {"pin": attempt.refused.values()})
        page.headers["Retry-After"] = str(attempt.refused.wait.seconds(now))
        return page
    if attempt.refused is not None:
        about_pin = attempt.refused.reason in PIN_REFUSALS
        return join_form(request, values, {"pin" if about_pin else "code": attempt.refused.reason},
                         401 if about_pin else 400)
    return await asyncio.to_thread(_joined_page, request, attempt.joined)


def _joined_page(request: Request, joined: Joined) -> HTMLResponse:
    with request.app.state.database.connect() as connection:
        joined_class = connection.execute(
            sa.select(classes.c.name, classes.c.course_year).where(classes.c.id == joined.class_id)).one()
    cookies = Response()
    start_student_session(cookies, request, joined.student_id, joined.class_id)
    page = page_setting_cookies(request, "joined.html", cookies, pin=joined.pin, joined_class=joined_class)
    page.headers["Cache-Control"] = "no-store"  # the PIN is shown once: no copy in the browser's cache
    return page


@router.post("/join/leave")
def leave(request: Request, csrf: str = Form("")) -> RedirectResponse:
    response = RedirectResponse("/", status_code=303)
    session = student_session(request)
    if session is not None:  # without one there is nothing to end
        check_csrf(request, csrf, session.csrf)
        end_sessions(response, request)
    return response
