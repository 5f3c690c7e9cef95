"""HTTP basics: HEAD for every GET route, the security headers on every response, no inline
script anywhere, gzip where it pays (and nowhere it breaks), and the API's documentation
page from npm under the Content-Security-Policy."""

from __future__ import annotations

import base64
import gzip
import hashlib
import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import urlsplit

import fastapi.routing
import pytest
from fastapi.responses import Response
from fastapi.testclient import TestClient
from starlette.routing import Mount

from server.app import create_app
from server.exercises.exercise import load_exercises
from server.lessons.catalog import DEMOS
from server.site.http_policy import SECURITY_HEADERS
from server.site.paths import BUILD_DIR, WEB_DIR

LESSONS = [demo.slug for demo in DEMOS if demo.built]
EXERCISES = list(load_exercises())
PAGES = [
    "/", "/?lang=en", *[f"{page}{lang}" for demo in DEMOS if demo.built for page in demo.pages for lang in ("", "?lang=en")],
    "/exercises/", *[f"/exercises/{exercise}" for exercise in EXERCISES], "/demos/no-such-lesson", "/no-such-page",
    "/api/docs",
]
# A value for each path parameter that names something that exists; any other parameter gets
# "x". (An exercise's reference PNG would wait for a grader: "x" there is a quick 404.)
SAMPLE_PARAMS = {"slug": LESSONS[0]}
EDITOR_BUNDLE = BUILD_DIR / "editor" / "codemirror.mjs"
PNG = (WEB_DIR / "img" / "thumbs" / f"{LESSONS[0]}.png").read_bytes()


@pytest.fixture(scope="module")
def app():
    site = create_app()

    async def fails() -> None:
        raise RuntimeError("an unhandled error")

    # Routes of this test's own: an unhandled error (Starlette's 500), a PNG made in memory
    # (as an exercise's reference is answered).
    site.add_api_route("/test/fails", fails)
    site.add_api_route("/test/png", lambda: Response(PNG, media_type="image/png"))
    return site


@pytest.fixture(scope="module")
def client(app):
    return TestClient(app, raise_server_exceptions=False)


def app_routes(app) -> list:
    """Every route of the app, into the routers it includes (recent FastAPI keeps each one as a
    node of app.routes: iter_route_contexts gives their routes, with their full paths)."""
    iterate = getattr(fastapi.routing, "iter_route_contexts", None)
    return list(iterate(app.routes)) if iterate else list(app.routes)


def is_mount(route) -> bool:
    return isinstance(getattr(route, "original_route", route), Mount)


def get_route_urls(app) -> list[str]:
    """A URL of each GET route (its parameters filled in), this test's own routes left out."""
    return [
        re.sub(r"\{(\w+)(?::\w+)?\}", lambda match: SAMPLE_PARAMS.get(match[1], "x"), route.path)
        for route in app_routes(app)
        if not is_mount(route) and "GET" in (route.methods or ()) and not route.path.startswith("/test/")
    ]


def mounted_file_urls(app) -> list[str]:
    """A file under each static mount (/static, /vendor/...)."""
    urls = []
    for mount in filter(is_mount, app_routes(app)):
        directory = Path(mount.app.directory)
        first = next(path for path in sorted(directory.rglob("*.*")) if path.is_file()
                     and "exercises" not in path.relative_to(directory).parts)
        urls.append(f"{mount.path}/{first.relative_to(directory).as_posix()}")
    return urls


def policy_directives() -> dict[str, list[str]]:
    policy = SECURITY_HEADERS["Content-Security-Policy"]
    return {name: sources for name, *sources in (part.split() for part in policy.split(";"))}


def test_every_get_route_and_every_mount_answers_head_as_it_answers_get(app, client):
    urls = get_route_urls(app) + mounted_file_urls(app)
    assert {"/", "/demos/transparency", "/api/demos", "/api/docs", "/api/openapi.json"} <= set(urls)
    assert sum(url.startswith("/vendor/") for url in urls) >= 6, urls
    for url in urls:
        got = client.get(url)
        head = client.head(url)
        assert head.status_code != 405, url
        assert head.status_code == got.status_code, url
        assert head.content == b"", url
        for name in ("content-type", "content-length", "content-encoding"):
            assert head.headers.get(name) == got.headers.get(name), (url, name)


def test_the_security_headers_are_on_every_response(app, client):
    urls = PAGES + get_route_urls(app) + mounted_file_urls(app) + ["/static/no-such-file.js", "/api/no-such-route",
                                                                    "/test/fails", "/test/png"]
    statuses = set()
    for url in urls:
        for response in (client.get(url), client.head(url), client.post(url)):
            statuses.add(response.status_code)
            for name, value in SECURITY_HEADERS.items():
                assert response.headers.get(name) == value, (url, response.request.method, name)
    assert {200, 404, 405, 500} <= statuses


def test_the_policy_runs_only_the_sites_own_scripts_and_no_site_may_frame_it():
    directives = policy_directives()
    self, *hashes = directives["script-src"]
    assert self == "'self'" and all(re.fullmatch(r"'sha256-[A-Za-z0-9+/]+={0,2}'", source) for source in hashes)
    assert directives["frame-ancestors"] == ["'none'"] and directives["object-src"] == ["'none'"]
    assert SECURITY_HEADERS["X-Content-Type-Options"] == "nosniff"
    assert SECURITY_HEADERS["Referrer-Policy"] == "same-origin"


class _ScriptsAndHandlers(HTMLParser):
    """Every <script> (its attributes and text), inline event handler and javascript: URL."""

    def __init__(self):
        super().__init__()
        self.scripts: list[tuple[dict, str]] = []
        self.handlers: list[str] = []
        self._script: dict | None = None

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        self.handlers += [f"<{tag} {name}>" for name, value in attrs if name.startswith("on")
                          or (value or "").strip().lower().startswith("javascript:")]
        if tag == "script":
            self._script = attributes
            self.scripts.append((attributes, ""))

    def handle_data(self, data):
        if self._script is not None:
            self.scripts[-1] = (self._script, self.scripts[-1][1] + data)

    def handle_endtag(self, tag):
        if tag == "script":
            self._script = None


@pytest.mark.parametrize("path", PAGES)
def test_no_page_has_an_inline_script_or_handler_but_its_data_and_the_allowed_import_map(client, path):
    response = client.get(path)
    assert response.headers["content-type"].startswith("text/html")
    parser = _ScriptsAndHandlers()
    parser.feed(response.text)
    assert parser.handlers == []
    allowed = policy_directives()["script-src"]
    for attributes, text in parser.scripts:
        if "src" in attributes:
            assert urlsplit(attributes["src"]).netloc == "" and not text.strip(), attributes
        elif attributes.get("type") == "importmap":
            digest = base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode("ascii")
            assert f"'sha256-{digest}'" in allowed
        else:
            assert attributes.get("type") == "application/json", attributes  # data, which no browser runs


def test_text_over_a_kilobyte_is_gzipped_and_streams_whole(client):
    """The editor's bundle (464 KB) goes as about 150 KB, in chunks (FileResponse), and comes
    out byte for byte; a range of it and a 304 are left alone."""
    bundle = EDITOR_BUNDLE.read_bytes()
    with client.stream("GET", "/vendor/editor/codemirror.mjs", headers={"Accept-Encoding": "gzip"}) as response:
        raw = b"".join(response.iter_raw())
    assert response.headers["content-encoding"] == "gzip" and "accept-encoding" in response.headers["vary"].lower()
    assert gzip.decompress(raw) == bundle and len(raw) < len(bundle) / 2
    assert client.get("/", headers={"Accept-Encoding": "gzip"}).headers["content-encoding"] == "gzip"
    assert client.get("/api/demos", headers={"Accept-Encoding": "gzip"}).headers["content-encoding"] == "gzip"

    part = client.get("/vendor/editor/codemirror.mjs", headers={"Accept-Encoding": "gzip", "Range": "bytes=0-99"})
    assert part.status_code == 206 and "content-encoding" not in part.headers and part.content == bundle[:100]
    etag = response.headers["etag"]
    again = client.get("/vendor/editor/codemirror.mjs", headers={"Accept-Encoding": "gzip", "If-None-Match": etag})
    assert again.status_code == 304 and again.content == b""

    plain = client.get("/vendor/editor/codemirror.mjs", headers={"Accept-Encoding": "identity"})
    assert "content-encoding" not in plain.headers and plain.content == bundle


def test_small_answers_and_images_are_not_compressed(client, tmp_path, monkeypatch):
    small = client.get("/healthz", headers={"Accept-Encoding": "gzip"})
    assert len(small.content) < 1024 and "content-encoding" not in small.headers
    key = "0" * 64
    (tmp_path / "ssao-reference").mkdir()
    (tmp_path / "ssao-reference" / f"{key}.png").write_bytes(PNG)
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    assert len(PNG) > 1024
    for url in (f"/static/img/thumbs/{LESSONS[0]}.png", f"/api/ssao/reference/{key}.png", "/test/png"):
        response = client.get(url, headers={"Accept-Encoding": "gzip"})
        assert response.status_code == 200 and response.headers["content-type"] == "image/png", url
        assert "content-encoding" not in response.headers, url
        assert response.content == PNG and response.headers["content-length"] == str(len(PNG)), url


class _Assets(HTMLParser):
    def __init__(self):
        super().__init__()
        self.urls: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.urls += [value for name, value in attrs if name in ("src", "href") and value]


def test_the_api_docs_use_only_files_of_the_site(client):
    response = client.get("/api/docs")
    assert response.status_code == 200
    parser = _Assets()
    parser.feed(response.text)
    assert any("swagger-ui-bundle.js" in url for url in parser.urls)
    for url in parser.urls:
        assert url.startswith("/") and not url.startswith("//"), url
        assert client.get(url).status_code == 200, url


def test_the_api_docs_show_the_operations_under_the_policy(browser_context, server_url):
    """In Chromium: no console error (a refused script or style is one), no request to another
    origin, and one block per documented operation."""
    page = browser_context.new_page()
    paths = page.request.get(f"{server_url}/api/openapi.json").json()["paths"]
    operations = sum(len(methods) for methods in paths.values())
    problems: list[str] = []
    page.on("console", lambda message: message.type == "error" and problems.append(message.text))
    page.on("pageerror", lambda error: problems.append(f"page error: {error}"))
    page.on("request", lambda request: urlsplit(request.url).netloc != urlsplit(server_url).netloc
            and not request.url.startswith("data:") and problems.append(f"request to {request.url}"))
    try:
        page.goto(f"{server_url}/api/docs")
        page.locator(".opblock").first.wait_for()
        page.wait_for_function("(count) => document.querySelectorAll('.opblock').length === count", arg=operations)
        assert "/api/demos" in page.locator("#swagger-ui").inner_text()
        assert problems == []
    finally:
        page.close()
