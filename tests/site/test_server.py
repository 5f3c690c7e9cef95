"""Every route of the server, the catalog, the message catalog and bad URLs."""

from __future__ import annotations

import dataclasses
import json
import re
import tomllib

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.lessons import routes as lesson_routes
from server.lessons.catalog import DEMOS
from server.lessons.listings import region
from server.site.i18n import CATALOG_PATH, load_catalog
from server.site.paths import ROOT

SLUGS = ["transparency", "projective-shadows", "shadow-mapping", "mirrors", "ssao"]
BUILT = [demo.slug for demo in DEMOS if demo.built]
COMING = [slug for slug in SLUGS if slug not in BUILT]


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app(), raise_server_exceptions=False)


def page_data(html: str) -> dict:
    match = re.search(r'<script type="application/json" id="page-data">(.*?)</script>', html, re.DOTALL)
    return json.loads(match.group(1))


def test_index_lists_the_lessons_in_the_lectures_order(client):
    response = client.get("/")
    assert response.status_code == 200
    html = response.text
    assert '<html lang="es">' in html
    titles = ["Introducción", "Transparencia", "Sombras", "Espejos", "Ambient occlusion"]
    positions = [html.index(f". {title}</h2>") for title in titles]
    assert positions == sorted(positions)
    assert [match for match in re.findall(r'data-slug="([^"]+)"', html)] == SLUGS
    for built in BUILT:
        assert f'href="/demos/{built}?lang=es"' in html
    for coming in COMING:  # not linked to a page that does not exist
        assert f'href="/demos/{coming}' not in html
    assert html.count("Próximamente") == len(COMING)


def test_index_thumbnails_exist(client):
    html = client.get("/").text
    for source in re.findall(r'<img src="([^"]+)"', html):
        response = client.get(source)
        assert response.status_code == 200, source
        assert response.headers["content-type"].startswith(("image/png", "image/svg+xml"))


def test_language_from_query_and_from_the_browser(client):
    assert '<html lang="en">' in client.get("/?lang=en").text
    assert "Transparency" in client.get("/?lang=en").text
    assert '<html lang="en">' in client.get("/", headers={"Accept-Language": "en-GB,en;q=0.9"}).text
    assert '<html lang="es">' in client.get("/", headers={"Accept-Language": "fr, es;q=0.5"}).text
    assert '<html lang="es">' in client.get("/", headers={"Accept-Language": "en;q=bad, ;;;"}).text
    response = client.get("/?lang=klingon")
    assert response.status_code == 200 and "«klingon» no está disponible" in response.text


def test_lesson_page_embeds_its_schema_and_messages(client):
    response = client.get("/demos/transparency")
    assert response.status_code == 200
    data = page_data(response.text)
    assert data["slug"] == "transparency" and data["lang"] == "es"
    names = [param["name"] for param in data["demo"]["params"]]
    for name in ("alpha", "faces", "sort", "depthWrite", "order", "blend", "yaw", "pitch", "distance", "width", "height", "timing"):
        assert name in names
    assert data["messages"]["warn.unknown"].startswith("El parámetro")
    assert page_data(client.get("/demos/transparency?lang=en").text)["messages"]["warn.unknown"].startswith("This")


def test_lesson_page_shows_the_real_code(client):
    html = client.get("/demos/transparency").text
    listing = region("js/lessons/transparency.js", "drawTransparent").code
    escaped = listing.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&#34;").replace("'", "&#39;")
    assert escaped in html
    assert "gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA)" in listing
    assert "#version 300 es" in html  # the shaders, whole


def test_unknown_lesson_is_a_spanish_404(client):
    response = client.get("/demos/teapot")
    assert response.status_code == 404
    assert "Página no encontrada" in response.text and "«teapot»" in response.text


def test_lessons_not_built_yet_are_404_pages_that_say_so(client, monkeypatch):
    # Every lesson of the lecture is built now; a catalog entry marked unbuilt still
    # answers with a page that says so (the next lesson starts that way).
    for slug in SLUGS:
        monkeypatch.setitem(lesson_routes.DEMOS_BY_SLUG, slug, dataclasses.replace(lesson_routes.DEMOS_BY_SLUG[slug], built=False))
        response = client.get(f"/demos/{slug}")
        assert response.status_code == 404
        assert "todavía no está disponible" in response.text


def test_api_catalog_schema(client):
    demos = client.get("/api/demos").json()["demos"]
    assert [demo["slug"] for demo in demos] == SLUGS
    assert [demo["status"] for demo in demos] == ["built" if slug in BUILT else "coming" for slug in SLUGS]
    assert "transparency" in BUILT
    for demo in demos:
        assert demo["title"]["es"] and demo["title"]["en"]
        for param in demo["params"]:
            assert set(param) >= {"name", "type", "default", "label", "group"}
            assert param["label"]["es"] and param["label"]["en"]
            if param["type"] == "choice":
                values = [choice["value"] for choice in param["choices"]]
                assert param["default"] in values
                assert all(choice["label"]["es"] and choice["label"]["en"] for choice in param["choices"])
            elif param["type"] in ("number", "int"):
                low, high = param["range"]["min"], param["range"]["max"]
                assert low < high
                assert param["default"] is None and param["nullable"] or low <= param["default"] <= high
            else:
                assert param["type"] == "bool" and isinstance(param["default"], bool)
    transparency = demos[0]
    faces = next(param for param in transparency["params"] if param["name"] == "faces")
    assert [choice["value"] for choice in faces["choices"]] == ["none", "cull-back", "two-pass"]


def test_healthz(client):
    body = client.get("/healthz").json()
    assert body == {"status": "ok", "vendor": {"gl-matrix": True, "katex": True, "highlight": True, "highlight-styles": True, "editor": True, "swagger-ui": True, "chartjs": True}}


@pytest.mark.parametrize(
    "path, mime",
    [
        ("/static/shaders/phong.frag", "text/plain"),
        ("/static/shaders/phong.vert", "text/plain"),
        ("/static/js/core/demo.js", "text/javascript"),
        ("/static/css/site.css", "text/css"),
        ("/vendor/gl-matrix/index.js", "text/javascript"),
        ("/vendor/katex/katex.mjs", "text/javascript"),
        ("/vendor/highlight/core.min.js", "text/javascript"),
        ("/vendor/editor/codemirror.mjs", "text/javascript"),
    ],
)
def test_static_files_have_types_and_etags(client, path, mime):
    response = client.get(path)
    assert response.status_code == 200
    assert response.headers["content-type"].startswith(mime)
    assert response.headers["cache-control"] == "no-cache"
    etag = response.headers["etag"]
    assert client.get(path, headers={"If-None-Match": etag}).status_code == 304


def test_only_the_needed_npm_files_are_served(client):
    assert client.get("/vendor/gl-matrix/index.js").status_code == 200
    for path in ("/vendor/gl-matrix/../package.json", "/node_modules/gl-matrix/package.json", "/vendor/left-pad/index.js"):
        assert client.get(path).status_code == 404, path


@pytest.mark.parametrize(
    "url",
    [
        "/demos/transparency?%%%",
        "/demos/transparency?alpha=%ZZ&&&=",
        "/demos/transparency?alpha=1e309&yaw=NaN",
        "/demos/transparency?" + "x" * 6000,
        "/demos/transparency?lang[]=es&lang=es&lang=en",
        "/demos/%ff%fe",
        "/demos/",
        "/demos",
        "/demos/transparency/extra",
        "/demos/..%2F..%2Fetc%2Fpasswd",
        "/static/..%2F..%2Fserver%2Fapp.py",
        "/static/",
        "/static/nothing-here.js",
        "/api/demos?%00",
        "/api/nothing",
        "/%00",
        "/?lang=%00",
        "/healthz?lang=xx",
    ],
)
def test_malformed_urls_never_produce_a_server_error(client, url):
    response = client.get(url)
    assert response.status_code < 500, (url, response.status_code)
    if response.status_code == 404 and "text/html" in response.headers.get("content-type", ""):
        assert "Página no encontrada" in response.text


def test_message_catalog_is_complete_and_every_key_used_exists():
    catalog = load_catalog()
    for key, message in catalog.items():
        assert message.get("es"), f"{key} has no Spanish text"
        assert message.get("en"), f"{key} has no English text"
    with CATALOG_PATH.open("rb") as handle:
        tomllib.load(handle)
    used = set()
    for path in list((ROOT / "server" / "templates").rglob("*.html")) + list((ROOT / "web" / "js").rglob("*.js")):
        used |= set(re.findall(r'\bt\(\s*"([a-z][\w.-]+)"\s*[,)]', path.read_text()))  # literal keys only
    for demo in DEMOS:
        used |= {demo.title_key, demo.summary_key} | ({demo.canvas_key} if demo.built else set())
        for param in demo.params:
            used.add(param.label_key)
            used |= {param.choice_key(choice) for choice in param.choices}
    missing = sorted(key for key in used if key not in catalog)
    assert not missing, missing


def test_python_m_server_help_runs():
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "server", "--help"], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0 and "--port" in result.stdout


def test_language_link_keeps_the_demo_state(client):
    html = client.get("/demos/transparency?alpha=0.3&faces=none").text
    link = re.search(r'class="lang-switch" href="([^"]+)"', html).group(1).replace("&amp;", "&")
    assert link == "?alpha=0.3&faces=none&lang=en"


def test_random_urls_never_produce_a_server_error(client):
    """A seeded stream of hostile paths and queries: percent signs, controls, unicode."""
    import random

    rng = random.Random(1221)
    alphabet = "abc/?&=%#;.:~+-_[]{}|\\\"'<> \t\x00\x7f" + "ñé€𝛼" + "0123456789ABCDEFabcdef"
    prefixes = ["/", "/demos/", "/demos/transparency?", "/api/demos?", "/static/", "/vendor/katex/", "/?lang="]
    for _ in range(300):
        tail = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 40)))
        url = rng.choice(prefixes) + tail.replace("#", "%23").replace("\t", "%09").replace(" ", "%20")
        url = url.replace("\x00", "%00").replace("\x7f", "%7F").replace('"', "%22").replace("\\", "%5C")
        response = client.get(url)
        assert response.status_code < 500, (url, response.status_code)


def test_messages_built_from_parameter_values_exist():
    """Keys the transparency page composes at run time (t(`object.${name}`) and the like)."""
    catalog = load_catalog()
    params = {param.name: param for param in DEMOS[0].params}
    needed = [f"object.{name}" for name in params["selected"].choices]
    needed += [f"diagram.order.{value}" for value in params["order"].choices]
    needed += [f"diagram.sort.{value}" for value in params["sort"].choices]
    needed += [f"transparency.compare.{value}" for value in params["faces"].choices]
    assert [key for key in needed if key not in catalog] == []
