"""An open exercise's answer is nowhere the site serves: a crawl of every page (both
languages), every file under /static/, every link and script the pages name, and every
API answer, against each open exercise's answer lines (server/exercises/secrecy.py). The crawl is
shown to fail where a line does leak, so that a pass means something."""

from __future__ import annotations

import html
import re
from collections import deque
from typing import Iterator
from urllib.parse import urljoin, urlsplit

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.exercises.exercise import EXERCISES_DIR, load_exercises, secrecy
from server.grading.queue import QUEUE_VARIABLE
from server.lessons.catalog import DEMOS
from server.records.database import SQLITE_FILE
from server.records.storage import DATA_VARIABLE
from server.site.paths import WEB_DIR
from tests import token_runs

LINK = re.compile(r"""(?:href|src)=["']([^"'#]+)""")
# The libraries under /vendor/ are npm's (server/exercises/secrecy.py); the images are not text.
SKIPPED = ("/vendor/", "/api/exercises/", "/api/submissions/")
BINARY = (".png", ".jpg", ".svg", ".woff", ".woff2", ".ico")


@pytest.fixture(scope="module")
def served(tmp_path_factory) -> dict[str, str]:
    """URL → the response's text, whitespace runs as one space."""
    data = tmp_path_factory.mktemp("crawled")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(DATA_VARIABLE, str(data))
        patch.delenv(QUEUE_VARIABLE, raising=False)
        with TestClient(create_app(database_url=f"sqlite:///{data / SQLITE_FILE}")) as client:
            return dict(crawl(client))


def starting_points() -> list[str]:
    pages = ["/", "/exercises/", "/join", "/instructor/login", "/api/docs", "/quizzes/",
             *(f"/demos/{demo.slug}" for demo in DEMOS), *(f"/exercises/{exercise}" for exercise in load_exercises())]
    static = [f"/static/{path.relative_to(WEB_DIR)}" for path in sorted(WEB_DIR.rglob("*"))
              if path.is_file() and not path.is_relative_to(EXERCISES_DIR)]
    api = ["/api/demos", "/api/openapi.json", "/healthz"]
    return [*(f"{page}?lang={lang}" for page in pages for lang in ("es", "en")), *static, *api]


def crawl(client: TestClient) -> Iterator[tuple[str, str]]:
    seen: set[str] = set()
    waiting = deque(starting_points())
    while waiting:
        url = waiting.popleft()
        path = urlsplit(url).path
        if url in seen or path.startswith(SKIPPED) or path.endswith(BINARY):
            continue
        seen.add(url)
        response = client.get(url)
        if response.status_code >= 400 or not response.headers.get("content-type", "").startswith(
                ("text/", "application/json", "application/javascript")):
            continue
        # As a reader sees it: an HTML page's listing has `&lt;` where its code has `<`.
        text = html.unescape(response.text) if "html" in response.headers["content-type"] else response.text
        yield url, secrecy.normalized(text)
        if "html" in response.headers["content-type"]:
            for link in LINK.findall(response.text):
                target = urljoin(url, link.replace("&amp;", "&"))
                if urlsplit(target).netloc in ("", "testserver"):
                    waiting.append(urlsplit(target)._replace(scheme="", netloc="").geturl())


def leaked(served: dict[str, str], solution: str, starter: str) -> list[tuple[str, str]]:
    return [(line, url) for line in secrecy.answer_lines(solution, starter) for url, text in served.items()
            if line in text]


def test_the_crawl_reaches_every_kind_of_response(served):
    assert any(url.startswith("/demos/mirrors?lang=en") for url in served)
    assert any(url.startswith("/exercises/mirror-clip?lang=es") for url in served)
    assert "/static/shaders/phong.frag" in served and "/api/openapi.json" in served
    assert not any(url.startswith(("/static/exercises/", "/vendor/")) for url in served)


def test_every_lesson_has_an_open_exercise_whose_answer_is_not_served(served):
    exercises = load_exercises()
    assert {exercise.lesson for exercise in exercises.values() if exercise.kind == "open"} == {
        demo.slug for demo in DEMOS if demo.built}
    for exercise in exercises.values():
        if exercise.kind == "open":
            assert leaked(served, exercise.solution_source(), exercise.starter_source()) == [], exercise.id


def test_the_crawl_finds_a_line_that_leaks():
    """A copy of an exercise whose starter lacks one line of a served shader: that line is
    its answer, and the crawl finds it in the file and in the lesson's listing."""
    shader = (WEB_DIR / "shaders" / "phong.frag").read_text()
    line = next(line for line in shader.splitlines() if "fragmentColor" in line and "=" in line)
    starter = shader.replace(line, "    // TODO")
    client_served = {"/static/shaders/phong.frag": secrecy.normalized(shader),
                     "/static/shaders/other.frag": secrecy.normalized("void main() {}")}
    assert leaked(client_served, shader, starter) == [(secrecy.normalized(line), "/static/shaders/phong.frag")]


def test_guided_exercises_whose_answer_the_lesson_shows_word_for_word_are_found(served):
    """Guided means the answer is on the lesson's page. Where the lesson writes it as the
    solution does (the alpha is phong.frag's own line; the PCF loop is shadow-lit.frag's),
    the crawl finds it in the shader and in the lesson's listing. (mirror-clip and
    ssao-term show theirs in other words: a line check cannot see that, which is why an
    open exercise must ask for what the lesson does not do at all.)"""
    exercises = load_exercises()
    for exercise_id in ("transparency-alpha", "shadow-lookup"):
        exercise = exercises[exercise_id]
        where = {url.split("?")[0] for _, url in leaked(served, exercise.solution_source(), exercise.starter_source())}
        assert {f"/demos/{exercise.lesson}", f"/static/{exercise.shader}"} <= where, (exercise_id, where)


# The answer in other words (tests/token_runs.py): no served text may share with an open
# exercise's answer a run that counts more than the starter's own, nor more than an idiom
# does: three counted tokens, `= 1.0 -` or `vec3 n = normalize`, are how GLSL is written.
IDIOM = 3


def beyond_the_starter(own: tuple[str, ...], run: tuple[str, ...]) -> bool:
    return token_runs.counted(run) > max(token_runs.counted(own), IDIOM)


def token_check(served: dict[str, str], exercise) -> tuple[tuple[str, ...], tuple[str, ...], str | None]:
    """The starter's own longest run with the answer (tests/token_runs.py), the served
    texts' longest, and where that one is."""
    answers = token_runs.answer(exercise.solution_source(), exercise.starter_source())
    own = token_runs.longest_shared_run(answers, token_runs.statements(exercise.starter_source()))
    where: dict[tuple[str, ...], str] = {}
    for url, text in served.items():
        for statement in token_runs.statements(text, code=False):
            where.setdefault(statement, url)
    run = token_runs.longest_shared_run(answers, where)
    return own, run, next((url for statement, url in where.items() if " ".join(run) in " ".join(statement)), None)


def test_the_token_check_finds_an_answer_the_lesson_writes_in_its_own_words(served):
    """transparency-premultiplied, as it stands: its answer, the colour times α with α,
    is what oit-peel.frag writes for depth peeling's layers (α times the colour), on the
    lesson's page."""
    own, run, where = token_check(served, load_exercises()["transparency-premultiplied"])
    assert beyond_the_starter(own, run)
    assert " ".join(run) == "= vec4 ( colour * material . alpha , material . alpha" and where.startswith("/demos/transparency")


def test_the_token_check_sees_through_other_names_layout_and_order():
    """mirror-three-points' answer as someone else would write it, names changed, spaces
    moved and a product turned round, is found whole; two of its names made one are not."""
    exercise = load_exercises()["mirror-three-points"]
    answers = token_runs.answer(exercise.solution_source(), exercise.starter_source())
    written = "vec3 n=normalize( cross(b-a , c-a) );\nmat4 M = mat4(mat3(1.0) - outerProduct(q.xyz, q.xyz) * 2.0);"
    found = [token_runs.longest_shared_run(answers, [statement]) for statement in token_runs.statements(written)]
    # Whole but for the closing brackets, which count for nothing.
    assert [" ".join(run) for run in found] == ["vec3 n = normalize ( cross ( b - a , c - a",
                                                "mat4 M = mat4 ( mat3 ( 1.0 ) - 2.0 * outerProduct ( q . xyz , q . xyz"]
    merged = token_runs.longest_shared_run(answers, token_runs.statements("n = normalize(cross(b - a, b - a));"))
    assert token_runs.counted(merged) < token_runs.counted(found[0])


# An open exercise whose answer the site gives in its own words is guided (as
# transparency-premultiplied, shadow-poisson and projective-directional are): the token
# check flags each of those three, and none of the open ones.
GIVEN_IN_OTHER_WORDS = ("transparency-premultiplied", "shadow-poisson", "projective-directional")


@pytest.mark.slow
def test_no_open_exercises_answer_is_served_in_other_words(served):
    exercises = load_exercises()
    for exercise in exercises.values():
        if exercise.kind == "open":
            own, run, where = token_check(served, exercise)
            assert not beyond_the_starter(own, run), (exercise.id, own, run, where)
    for exercise_id in GIVEN_IN_OTHER_WORDS:
        assert exercises[exercise_id].kind == "guided"
        own, run, where = token_check(served, exercises[exercise_id])
        assert beyond_the_starter(own, run), (exercise_id, own, run, where)
