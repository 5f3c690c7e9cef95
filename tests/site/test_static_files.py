"""/static/ serves what the pages load and nothing else under web/: every file there is
looked at, so that a file added later is private until someone decides otherwise."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from server.app import create_app
from server.site.paths import WEB_DIR
from server.site.static import RevalidatedStaticFiles, is_public

# What the pages load (their folders) and what only the server reads.
PAGE_FOLDERS = ("js", "shaders", "css", "img", "scenes")
SERVER_ONLY = ("exercises/", "quizzes/", "js/editor/")  # solutions, quiz answers, the editor bundle's source
WEB_FILES = sorted(path.relative_to(WEB_DIR) for path in WEB_DIR.rglob("*") if path.is_file())


def meant_public(relative: Path) -> bool:
    spelled = relative.as_posix()
    if spelled.startswith(SERVER_ONLY) or relative.suffix == ".toml":  # a lesson's manifest is the server's
        return False
    assert relative.parts[0] in PAGE_FOLDERS, (
        f"web/{spelled} is in a folder no page loads from: put it on server/site/static.py's PUBLIC_FILES "
        "if a page needs it, else here in SERVER_ONLY")
    return True


@pytest.fixture(scope="module")
def client(tmp_path_factory) -> TestClient:
    data = tmp_path_factory.mktemp("static")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("REALISMO_DATA", str(data))
        return TestClient(create_app(database_url=f"sqlite:///{data}/x.sqlite3"))


def test_every_file_under_web_is_served_exactly_when_a_page_loads_it(client):
    assert len(WEB_FILES) > 100
    wrong = []
    for relative in WEB_FILES:
        status = client.get(f"/static/{relative.as_posix()}").status_code
        if status != (200 if meant_public(relative) else 404) or is_public(relative) != meant_public(relative):
            wrong.append((relative.as_posix(), status))
    assert wrong == []


@pytest.mark.parametrize("path", [
    "/static/quizzes/transparency.toml",
    "/static/exercises/transparency-alpha/solution.frag",
    "/static/exercises/transparency-alpha/exercise.toml",
    "/static/js/lessons/transparency.toml",
    "/static/js/../quizzes/transparency.toml",
    "/static/js/%2e%2e/quizzes/transparency.toml",
    "/static/js/..%2fquizzes/transparency.toml",
    "/static/quizzes%2ftransparency.toml",
    "/static/./quizzes/transparency.toml",
    "/static//quizzes/transparency.toml",
    "/static/QUIZZES/transparency.toml",
    "/static/js/editor/entry.js",
    "/static/js",
    "/static/quizzes/",
])
def test_the_answers_are_not_served_however_the_path_is_spelled(client, path):
    for method in ("GET", "HEAD"):
        response = client.request(method, path)
        assert response.status_code == 404, (method, path)
        assert "correct" not in response.text


def test_a_link_out_of_a_public_folder_is_judged_by_where_it_leads(tmp_path):
    (tmp_path / "js").mkdir()
    (tmp_path / "quizzes").mkdir()
    (tmp_path / "quizzes" / "answers.js").write_text("correct = true")
    (tmp_path / "js" / "lesson.js").write_text("export {};")
    (tmp_path / "js" / "answers.js").symlink_to(tmp_path / "quizzes" / "answers.js")
    (tmp_path / "js" / "outside.js").symlink_to(Path(__file__))
    site = FastAPI()
    site.mount("/static", RevalidatedStaticFiles(directory=tmp_path, allowed=is_public, follow_symlink=True))
    client = TestClient(site)
    assert client.get("/static/js/lesson.js").status_code == 200
    assert client.get("/static/js/answers.js").status_code == 404
    assert client.get("/static/js/outside.js").status_code == 404
