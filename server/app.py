"""The application factory: the one place where the packages are wired together."""

from __future__ import annotations

import asyncio

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from starlette.exceptions import HTTPException
from starlette.middleware.gzip import GZipMiddleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.types import ASGIApp
from uvicorn.middleware.proxy_headers import ProxyHeadersMiddleware

from server.classroom import instructor_routes, join_routes, sign_in_routes
from server.classroom.sessions import ensure_instructor_secret, signed_in_student
from server.exercises import routes as exercise_routes
from server.exercises.exercise import load_exercises
from server.grading import routes as submission_routes
from server.grading.queue import GradingQueue
from server.lessons import routes as lesson_routes
from server.quizzes import routes as quiz_routes
from server.quizzes.quiz import load_quizzes
from server.quizzes.view import lesson_page_part as quiz_on_its_lesson_page
from server.records.database import create_database_engine, migrate
from server.references import routes as reference_routes
from server.references.figures import figure
from server.site import routes as site_routes
from server.site.clock import Clock, system_clock
from server.site.http_policy import BodyCap, HeadAsGet, RelativeRedirects, SecurityHeaders, echoed
from server.site.i18n import both_languages
from server.site.pages import not_found, templates
from server.site.paths import WEB_DIR
from server.site.settings import Settings, load_settings
from server.site.static import IMPORT_MAP, VENDOR_DIRS, RevalidatedStaticFiles, is_public

GZIP_MINIMUM_BYTES = 1024
MAX_ERRORS_SHOWN = 5  # of a request's validation errors: each names where, never what was sent


class Site(FastAPI):
    def build_middleware_stack(self) -> ASGIApp:
        # Around Starlette's own outermost layer, which answers an unhandled error with a 500:
        # that response carries the security headers too, and a redirect is made relative.
        # No body larger than the settings allow gets as far as any route.
        settings = self.state.settings
        detail = " / ".join(text.format(limit=settings.max_body_bytes // 1024)
                            for text in both_languages("request.too-large").values())
        capped = BodyCap(super().build_middleware_stack(), settings.max_body_bytes, detail)
        return SecurityHeaders(RelativeRedirects(capped))


def create_app(graders: int = 0, site_url: str | None = None, database_url: str | None = None,
               clock: Clock = system_clock, settings: Settings | None = None) -> FastAPI:
    """Raises ExerciseError or QuizError, naming the file and the field, if an exercise or a quiz is malformed,
    and SettingsError for a REALISMO_* variable out of its range (server/site/settings.py).
    `graders` grading threads run in the server, rendering from `site_url` (its own address).
    The database (server/records/database.py) is brought to the newest schema here, before any request;
    `clock` is what deadlines are judged by (a test's own, or the system's)."""
    settings = settings or load_settings()
    # The API's documentation is server/site/routes.py's own page: FastAPI's loads Swagger UI from a CDN.
    # A form's field may be as long as the body (BodyCap's limit decides, and says so in both languages).
    app = Site(title="Realismo visual", docs_url=None, redoc_url=None, openapi_url="/api/openapi.json",
               form_limits={"max_part_size": settings.max_body_bytes})
    app.state.settings = settings
    app.state.exercises = load_exercises()
    app.state.quizzes = load_quizzes()
    app.state.database = create_database_engine(database_url)
    migrate(app.state.database)
    app.state.new_instructor_secret = ensure_instructor_secret(app.state.database, settings)  # printed once by __main__
    app.state.clock = clock
    app.state.sleep = asyncio.sleep  # how a wrong secret's answer is held back (a test's records it)
    templates.env.globals["import_map"] = IMPORT_MAP  # the pages' one inline script (server/site/http_policy.py)
    templates.env.globals["signed_in_student"] = signed_in_student  # base.html's header
    templates.env.globals["figure"] = figure  # a lesson figure's numbers, from the code (server/references/figures.py)
    app.state.lesson_page_parts = [quiz_on_its_lesson_page]
    app.include_router(lesson_routes.router)
    app.include_router(exercise_routes.router)
    app.include_router(join_routes.router)
    app.include_router(quiz_routes.router)
    app.include_router(sign_in_routes.create_router())
    app.include_router(instructor_routes.router)
    app.include_router(site_routes.router)
    app.include_router(reference_routes.create_router())
    app.state.queue = GradingQueue(app.state.exercises, app.state.database, anonymous_share=settings.anonymous_share)
    app.include_router(submission_routes.create_router(app.state.queue, graders, site_url))
    # Only what the pages load (server/site/static.py's PUBLIC_FILES): the exercises' solutions and
    # the quizzes' answers stay on the server.
    app.mount("/static", RevalidatedStaticFiles(directory=WEB_DIR, allowed=is_public), name="static")
    for name, directory in VENDOR_DIRS.items():
        app.mount(f"/vendor/{name}", RevalidatedStaticFiles(directory=directory, check_dir=False), name=name)

    # Starlette's gzip leaves alone what is small, already compressed (PNG and the other image
    # and font formats, a Content-Encoding), partial (206) or an event stream; a file streams
    # through it in chunks. Added first, it is the innermost: it sees each response as made.
    app.add_middleware(GZipMiddleware, minimum_size=GZIP_MINIMUM_BYTES)
    app.add_middleware(submission_routes.IdentifyClient)

    # HEAD goes around everything, so that its headers, Content-Length included, are GET's.
    app.add_middleware(HeadAsGet)
    # Only the names the site is reached by (Host): no page or redirect is built on another.
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=settings.allowed_hosts, www_redirect=False)
    if settings.trusted_proxies:  # the client's address from X-Forwarded-For, only when a trusted proxy says it
        app.add_middleware(ProxyHeadersMiddleware, trusted_hosts=settings.trusted_proxies)

    @app.exception_handler(HTTPException)
    async def http_error(request: Request, error: HTTPException) -> Response:
        if error.status_code == 404 and not request.url.path.startswith(("/api/", "/static/", "/vendor/")):
            return not_found(request, "notfound.body", path=request.url.path)
        return JSONResponse({"detail": error.detail}, status_code=error.status_code, headers=error.headers)

    app.add_exception_handler(sign_in_routes.InstructorSignInNeeded, sign_in_routes.sign_in_redirect)

    @app.exception_handler(RequestValidationError)
    async def invalid_request(request: Request, error: RequestValidationError) -> Response:
        """Where the request is wrong and why, never the values sent (a 10 MB field would come back)."""
        errors = [{"type": item["type"], "loc": [echoed(str(part), 40) for part in item["loc"]],
                   "msg": echoed(item["msg"], 120)} for item in error.errors()[:MAX_ERRORS_SHOWN]]
        detail = " / ".join(both_languages("request.invalid").values())
        return JSONResponse({"detail": detail, "errors": errors}, status_code=422)

    return app
