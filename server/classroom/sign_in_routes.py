"""The instructor's sign-in (/instructor/login, /instructor/logout, /instructor/sessions/end)
and the dependencies that the instructor's routes declare: `require_instructor_page` (an
HTML page: without a session, to the sign-in form and back), `require_instructor_api`
(JSON: 401) and `require_instructor_csrf` (a route that changes something: the session's
token, from the form's `csrf` field or the `X-CSRF-Token` header).

A wrong secret is answered late, later with each wrong one from the address
(SECRET_BY_ADDRESS, in the database), but the right secret is never refused nor held back:
no student can lock the instructor out. The secret itself is too long to guess
(REALISMO_INSTRUCTOR_SECRET has 16 characters at least; a drawn one, 24).
"""

from __future__ import annotations

import asyncio
from urllib.parse import urlencode

from fastapi import APIRouter, Depends, Form, HTTPException, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response

from server.classroom.classes import on_sign_in_thread
from server.classroom.csrf import CSRF_FIELD, CSRF_HEADER, anonymous_form_page, check_csrf, csrf_refused
from server.classroom.sessions import (
    INSTRUCTOR_COOKIE,
    end_instructor_sessions,
    end_sessions,
    instructor_secret_matches,
    instructor_session,
    start_instructor_session,
)
from server.records.throttles import SECRET_BY_ADDRESS, address_of
from server.site.i18n import both_languages

LOGIN_PATH = "/instructor/login"
HOME_PATH = "/instructor"
MAX_SECRET_LENGTH = 200  # longer is wrong anyway: not worth hashing
MAX_NEXT_LENGTH = 2000


class InstructorSignInNeeded(Exception):
    """Raised by require_instructor_page; create_app answers it with sign_in_redirect."""

    def __init__(self, next_path: str):
        super().__init__(next_path)
        self.next_path = next_path


def sign_in_redirect(request: Request, error: InstructorSignInNeeded) -> RedirectResponse:
    query = {"next": error.next_path}
    if "lang" in request.query_params:
        query["lang"] = request.query_params["lang"]
    return RedirectResponse(f"{LOGIN_PATH}?{urlencode(query)}", status_code=303)


def require_instructor_page(request: Request) -> dict:
    session = instructor_session(request)
    if session is None:
        raise InstructorSignInNeeded(request.url.path + (f"?{request.url.query}" if request.url.query else ""))
    return session


def require_instructor_api(request: Request) -> dict:
    session = instructor_session(request)
    if session is None:
        message = both_languages("instructor.login.needed")
        raise HTTPException(401, detail=f"{message['es']} / {message['en']}")
    return session


async def require_instructor_csrf(request: Request) -> None:
    session = instructor_session(request)
    if session is None:
        raise csrf_refused()
    token = request.headers.get(CSRF_HEADER)
    if token is None and request.headers.get("content-type", "").startswith(
            ("application/x-www-form-urlencoded", "multipart/form-data")):
        field = (await request.form()).get(CSRF_FIELD)  # read once: the route's own Form fields reuse it
        token = field if isinstance(field, str) else None
    check_csrf(request, token, session["csrf"])


def local_next(value: str | None) -> str:
    """Where to go after signing in: only one of the instructor's own pages, so that a link
    to the form cannot send the instructor to another site."""
    if (value and len(value) <= MAX_NEXT_LENGTH and value.isprintable() and "\\" not in value
            and (value == HOME_PATH or value.startswith((f"{HOME_PATH}/", f"{HOME_PATH}?")))):
        return value
    return HOME_PATH


def create_router() -> APIRouter:
    router = APIRouter()

    def login_form(request: Request, next_path: str, status_code: int = 200, message_key: str | None = None,
                   **message_values) -> HTMLResponse:
        return anonymous_form_page(request, "instructor_login.html", status_code, next_path=next_path,
                                   message_key=message_key, message_values=message_values)

    @router.get(LOGIN_PATH, response_class=HTMLResponse)
    def login_page(request: Request, next: str = HOME_PATH) -> Response:
        if instructor_session(request) is not None:
            return RedirectResponse(local_next(next), status_code=303)
        return login_form(request, local_next(next))

    @router.post(LOGIN_PATH, response_class=HTMLResponse)
    async def login(request: Request, secret: str = Form(""), csrf: str = Form(""),
                    next: str = Form(HOME_PATH)) -> Response:
        check_csrf(request, csrf, None)
        next_path = local_next(next)
        engine, settings = request.app.state.database, request.app.state.settings
        right = len(secret) <= MAX_SECRET_LENGTH and await on_sign_in_thread(
            instructor_secret_matches, engine, settings, secret)
        if not right:
            delay = await asyncio.to_thread(SECRET_BY_ADDRESS.count, engine, address_of(request),
                                            request.app.state.clock())
            await request.app.state.sleep(delay)  # held back, on the event loop: no thread waits
            return login_form(request, next_path, 401, "instructor.login.wrong")
        response = RedirectResponse(next_path, status_code=303)
        start_instructor_session(response, request)
        return response

    @router.post("/instructor/logout")
    def logout(request: Request, csrf: str = Form("")) -> RedirectResponse:
        response = RedirectResponse("/", status_code=303)
        session = instructor_session(request)
        if session is not None:  # without one there is nothing to end (and no student is signed out)
            check_csrf(request, csrf, session["csrf"])
            end_sessions(response, request)
        return response

    @router.post("/instructor/sessions/end", dependencies=[Depends(require_instructor_page),
                                                           Depends(require_instructor_csrf)])
    def end_every_session(request: Request) -> RedirectResponse:
        """«Cerrar todas las sesiones»: every instructor session, on every computer, this one too."""
        end_instructor_sessions(request.app.state.database)
        response = RedirectResponse(LOGIN_PATH, status_code=303)
        response.delete_cookie(INSTRUCTOR_COOKIE, path="/", httponly=True, samesite="lax")
        return response

    return router
