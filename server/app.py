"""The application factory."""

from __future__ import annotations

import uuid
from collections.abc import Awaitable, Callable

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from starlette.exceptions import HTTPException

from server import api, exercise_pages, pages, reference_api, submissions
from server.exercises import EXERCISES_DIR, load_exercises
from server.static import VENDOR_DIRS, WEB_DIR, RevalidatedStaticFiles
from server.submissions import CLIENT_COOKIE


def create_app(graders: int = 0, site_url: str | None = None) -> FastAPI:
    """Raises ExerciseError, naming the file and the field, if an exercise is malformed.
    `graders` grading threads run in the server, rendering from `site_url` (its own address)."""
    app = FastAPI(title="Realismo visual", docs_url="/api/docs", redoc_url=None, openapi_url="/api/openapi.json")
    app.state.exercises = load_exercises()
    app.include_router(pages.router)
    app.include_router(exercise_pages.router)
    app.include_router(api.router)
    app.include_router(reference_api.create_router())
    app.include_router(submissions.create_router(app.state.exercises, graders, site_url))
    # The exercises' folders are never served as files: the solutions stay on the server.
    app.mount("/static", RevalidatedStaticFiles(directory=WEB_DIR, hidden=(EXERCISES_DIR,)), name="static")
    for name, directory in VENDOR_DIRS.items():
        app.mount(f"/vendor/{name}", RevalidatedStaticFiles(directory=directory, check_dir=False), name=name)

    @app.middleware("http")
    async def identify_client(request: Request, call_next: Callable[[Request], Awaitable[Response]]) -> Response:
        """A page's first visit gets a random id, what the grading queue's per-client limit counts
        (a lab's students share one address). Pages only: the files they load carry it back."""
        response = await call_next(request)
        if CLIENT_COOKIE not in request.cookies and response.headers.get("content-type", "").startswith("text/html"):
            response.set_cookie(CLIENT_COOKIE, uuid.uuid4().hex, max_age=365 * 24 * 3600, httponly=True,
                                samesite="lax")
        return response

    @app.exception_handler(HTTPException)
    async def http_error(request: Request, error: HTTPException) -> Response:
        if error.status_code == 404 and not request.url.path.startswith(("/api/", "/static/", "/vendor/")):
            return pages.not_found(request, "notfound.body", path=request.url.path)
        return JSONResponse({"detail": error.detail}, status_code=error.status_code, headers=error.headers)

    @app.exception_handler(RequestValidationError)
    async def invalid_request(request: Request, error: RequestValidationError) -> Response:
        return JSONResponse({"detail": "invalid request", "errors": error.errors()}, status_code=422)

    return app
