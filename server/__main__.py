"""`python -m server --host H --port P [--graders N]` serves the site and grades the exercises' submissions."""

from __future__ import annotations

import argparse

import uvicorn

from server.lessons.manifest import LessonError
from server.site.i18n import both_languages


def main() -> None:
    parser = argparse.ArgumentParser(description="Serve the Realismo visual site.")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8000)
    parser.add_argument("--graders", type=int, default=1, metavar="N",
                        help="grading threads, each with its own Chromium (0: leave it to `python -m server.grading.grader`)")
    args = parser.parse_args()
    if args.graders < 0:
        parser.error("--graders must be 0 or more")
    # The graders load the pages from this server: through the loopback when it listens everywhere.
    host = "127.0.0.1" if args.host in ("0.0.0.0", "::", "") else args.host
    try:  # the lessons' manifests are read when the app's modules are first imported
        from server.app import create_app
        from server.exercises.exercise import ExerciseError
        from server.quizzes.quiz import QuizError
        from server.site.settings import SettingsError, load_settings
    except LessonError as error:  # a lesson's manifest: say which file and field, do not start
        raise SystemExit(f"Realismo visual will not start: {error}") from None
    try:
        settings = load_settings()
        if "allowed_hosts" not in settings.model_fields_set:  # the address it was told to listen on, too
            settings = settings.model_copy(update={"allowed_hosts": [*settings.allowed_hosts, *listened_names(args.host)]})
        app = create_app(graders=args.graders, site_url=f"http://{host}:{args.port}", settings=settings)
    except (ExerciseError, QuizError, SettingsError) as error:  # say which file and field, or which variable
        raise SystemExit(f"Realismo visual will not start: {error}") from None
    print(f"Realismo visual: http://{args.host}:{args.port}/")
    if not listened_names(args.host) and "allowed_hosts" not in settings.model_fields_set:
        for text in both_languages("settings.every-address").values():
            print(text.format(hosts=", ".join(settings.allowed_hosts)), flush=True)
    if app.state.new_instructor_secret:  # drawn on this first start: only its hash is kept
        for text in both_languages("instructor.login.new-secret").values():
            print(text.format(secret=app.state.new_instructor_secret), flush=True)
    # The app itself reads X-Forwarded-For, from REALISMO_TRUSTED_PROXIES only (uvicorn's own
    # default would believe any process on this machine).
    uvicorn.run(app, host=args.host, port=args.port, log_level="info", proxy_headers=False)


def listened_names(host: str) -> list[str]:
    """The names a browser reaches `--host` by: the address itself, unless it is every address
    (0.0.0.0: then only REALISMO_ALLOWED_HOSTS says which names are the site's)."""
    if host in ("0.0.0.0", "::", ""):
        return []
    return [host, f"[{host}]"] if ":" in host else [host]


if __name__ == "__main__":
    main()
