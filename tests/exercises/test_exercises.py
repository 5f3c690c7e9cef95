"""Exercises: the folder format checked at start-up, the pages, and the solutions'
secrecy on every route and path trick."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.exercises.exercise import EXERCISES_DIR, ExerciseError, load_exercises
from server.site.paths import ROOT

EXERCISE_IDS = sorted(path.name for path in EXERCISES_DIR.iterdir() if path.is_dir())
BASE = "transparency-alpha"  # the folder the malformed copies start from


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app(), raise_server_exceptions=False)


def test_every_exercise_folder_is_valid():
    exercises = load_exercises()
    assert list(exercises) == EXERCISE_IDS and exercises
    for exercise in exercises.values():
        assert exercise.solution.name.startswith("solution.") and len(exercise.configs) >= 3
        assert exercise.starter_source() != exercise.solution_source()


def broken_copy(tmp_path: Path, edit) -> Path:
    """A copy of the BASE exercise with `edit(folder)` applied, alone in a folder."""
    folder = tmp_path / "exercises" / BASE
    shutil.copytree(EXERCISES_DIR / BASE, folder)
    edit(folder)
    return folder.parent


def replace_in(name: str, old: str, new: str):
    def edit(folder: Path) -> None:
        path = folder / name
        text = path.read_text()
        assert old in text, f"{old!r} is not in {name}"
        path.write_text(text.replace(old, new, 1))

    return edit


def rename_table(old: str, new: str):
    """The table `old`, and every table of tables under it, renamed `new`."""
    def edit(folder: Path) -> None:
        path = folder / "exercise.toml"
        path.write_text(path.read_text().replace(f"[{old}]\n", f"[{new}]\n").replace(f"[[{old}.", f"[[{new}."))

    return edit


BROKEN = {
    "no metadata": (lambda folder: (folder / "exercise.toml").unlink(), None, "has no exercise.toml"),
    "not TOML": (replace_in("exercise.toml", "pass_mark = 80", "pass_mark = = 80"), None, "is not valid TOML"),
    "unknown lesson": (replace_in("exercise.toml", 'lesson = "transparency"', 'lesson = "raytracing"'), "lesson", "built lessons"),
    "shader outside shaders/": (replace_in("exercise.toml", '"shaders/phong.frag"', '"js/page.js"'), "shader", "lesson shader"),
    "missing shader": (replace_in("exercise.toml", '"shaders/phong.frag"', '"shaders/nothing.frag"'), "shader", "not in web/shaders/"),
    "another lesson's shader": (replace_in("exercise.toml", '"shaders/phong.frag"', '"shaders/ssao.frag"'), "shader",
                                "which the lesson «transparency» does not use"),
    "solution misnamed": (replace_in("exercise.toml", 'solution = "solution.frag"', 'solution = "starter.frag"'), "solution", "solution.frag"),
    "missing starter": (lambda folder: (folder / "starter.frag").unlink(), "starter", "not in"),
    "pass mark": (replace_in("exercise.toml", "pass_mark = 80", "pass_mark = 150"), "pass_mark", "from 1 to 99"),
    "no English title": (replace_in("exercise.toml", 'en = "Transparency: the fragment\'s alpha"', ""), "title.en", "missing"),
    "unknown parameter": (replace_in("exercise.toml", "alpha = 0.04\n", "opacity = 0.04\n"), "configs[1].opacity", "not a parameter"),
    "value out of range": (replace_in("exercise.toml", "alpha = 0.04\n", "alpha = 5\n"), "configs[1].alpha", "not a valid value"),
    "grader's size in a config": (replace_in("exercise.toml", "alpha = 0.04\n", "width = 64\n"), "configs[1].width", "grader"),
    "too few wrong answers": (lambda folder: (folder / "exercise.toml").write_text(re.sub(
        r"^wrong = .*$", 'wrong = ["wrong-inverted.frag"]', (folder / "exercise.toml").read_text(), flags=re.M)),
        "wrong", "at least 8"),
    "a wrong answer that does not say why": (replace_in("wrong-constant.frag", "// Wrong:", "// Because:"), "wrong", "// Wrong: …"),
    "a right answer of the other stage": (lambda folder: (folder / "right-clamped.frag").rename(folder / "right-clamped.vert"),
                                          "right[3]", "not in"),
    "an uncounted uniform": (replace_in("exercise.toml", '"checkerTint", "checkerSize"]', '"checkerTint"]'), "lesson_uniforms",
                             "checkerSize, which neither the lesson nor the exercise gives"),
    "a listed uniform the starter lacks": (replace_in("exercise.toml", '"checkerSize"]', '"checkerSize", "shadowMatrix"]'),
                                           "lesson_uniforms.shadowMatrix", "not a uniform that starter.frag declares"),
    "a given uniform's path": (replace_in("exercise.toml", "[hidden]\n", '[uniforms]\nmaterial = "no path!"\n\n[hidden]\n'),
                               "uniforms", "path.in.the.lesson's.info"),
    "no hidden configuration": (rename_table("hidden", "unused"), "hidden", "[hidden] table"),
    "a hidden range off the steps": (replace_in("exercise.toml", "alpha = [0.0, 1.0]", "alpha = [0.0, 0.995]"), "hidden.alpha", "whole number of steps"),
    "a hidden range upside down": (replace_in("exercise.toml", "alpha = [0.0, 1.0]", "alpha = [1.0, 0.0]"), "hidden.alpha", "whole number of steps"),
    "a hidden value out of range": (replace_in("exercise.toml", "alpha = [0.0, 1.0]", "alpha = [0.0, 2.0]"), "hidden.alpha", "valid values"),
    "a hidden choice the lesson lacks": (replace_in("exercise.toml", '"cyan", "yellow"]', '"cyan", "magenta"]'), "hidden.selected", "valid values"),
    "one hidden size": (replace_in("exercise.toml", "sizes = [[384, 288], [320, 256], [288, 320], [352, 224]]",
                                   "sizes = [[384, 288]]"), "hidden.sizes", "two canvas sizes or more"),
    "no hidden size larger than the listed": (replace_in("exercise.toml", "sizes = [[384, 288], [320, 256], [288, 320], "
                                                         "[352, 224]]", "sizes = [[160, 192], [256, 160]]"),
                                              "hidden.sizes", "larger than «size» (256×192) both ways"),
    "no hidden size of another shape": (replace_in("exercise.toml", "sizes = [[384, 288], [320, 256], [288, 320], "
                                                   "[352, 224]]", "sizes = [[384, 288], [512, 384]]"),
                                        "hidden.sizes", "another shape than «size»"),
    "a hidden range short of a listed value": (replace_in("exercise.toml", "yaw = [-180.0, 180.0]", "yaw = [-40.0, 40.0]"),
                                               "hidden.yaw", "configs[2]'s yaw = -50.0"),
    "a listed parameter with no hidden range": (replace_in("exercise.toml", "distance = [6.0, 9.0]\n", ""),
                                                "hidden.distance", "configs[2]'s distance = 9.0"),
    "missing wrong answer": (lambda folder: (folder / "wrong-constant.frag").unlink(), "wrong[2]", "not in"),
    "size": (replace_in("exercise.toml", "size = [256, 192]", "size = [256, 4096]"), "size", "from 64 to 512"),
    "no kind": (replace_in("exercise.toml", 'kind = "guided"', ""), "kind", "must be one of guided, open"),
    "an open exercise whose answer the lesson shows": (replace_in("exercise.toml", 'kind = "guided"', 'kind = "open"'),
                                                      "solution", "an open exercise's answer is on the site: «"),
}


@pytest.mark.parametrize("case", BROKEN)
def test_a_malformed_exercise_is_refused_naming_file_and_field(tmp_path, case):
    edit, field, problem = BROKEN[case]
    directory = broken_copy(tmp_path, edit)
    with pytest.raises(ExerciseError) as raised:
        load_exercises(directory)
    message = str(raised.value)
    assert BASE in message and problem in message, message
    if field:
        assert f"exercise.toml: field «{field}»" in message, message


def test_the_server_does_not_start_with_a_malformed_exercise(tmp_path):
    directory = broken_copy(tmp_path, replace_in("exercise.toml", "pass_mark = 80", "pass_mark = 0"))
    result = subprocess.run(
        [sys.executable, "-m", "server", "--port", "1"], cwd=ROOT, capture_output=True, text=True, timeout=60,
        env={"PATH": "/usr/bin:/bin", "REALISMO_EXERCISES": str(directory)},
    )
    assert result.returncode != 0
    assert "will not start" in result.stderr and "field «pass_mark»" in result.stderr, result.stderr


def test_the_exercise_pages(client):
    listing = client.get("/exercises/")
    assert listing.status_code == 200
    for exercise_id in EXERCISE_IDS:
        assert f'href="/exercises/{exercise_id}?lang=es"' in listing.text
        page = client.get(f"/exercises/{exercise_id}")
        assert page.status_code == 200 and 'id="exercise-editor"' in page.text and 'id="demo-canvas"' in page.text
        assert "TODO" in page.text  # the starter travels with the page
    english = client.get(f"/exercises/{BASE}?lang=en").text
    assert '<html lang="en">' in english and "Lesson:" in english
    missing = client.get("/exercises/no-such-exercise")
    assert missing.status_code == 404 and "«no-such-exercise»" in missing.text


# Every way we could think of to ask for a solution through the static mount, the
# vendor mounts and the pages.
PATH_TRICKS = [
    "/static/exercises/{id}/solution.frag",
    "/static/exercises/{id}/exercise.toml",
    "/static/exercises/{id}/",
    "/static/exercises/{id}",
    "/static/exercises/",
    "/static/exercises",
    "/static/shaders/../exercises/{id}/solution.frag",
    "/static/./exercises/{id}/solution.frag",
    "/static//exercises/{id}/solution.frag",
    "/static/exercises%2F{id}%2Fsolution.frag",
    "/static/%65xercises/{id}/solution.frag",
    "/static/exercises/{id}/%73olution.frag",
    "/static/exercises/{id}/solution.frag.",
    "/static/exercises/{id}/solution.frag%00",
    "/static/exercises/{id}/SOLUTION.FRAG",
    "/static/Exercises/{id}/solution.frag",
    "/static/exercises/{id}/solution.frag/",
    "/static/exercises/{id}/./solution.frag",
    "/static/exercises/{id}/wrong-constant.frag",
    "/static/shaders/%2e%2e/exercises/{id}/solution.frag",
    "/static/shaders/..%2Fexercises/{id}/solution.frag",
    "/vendor/gl-matrix/../../web/exercises/{id}/solution.frag",
    "/vendor/katex/%2e%2e/%2e%2e/%2e%2e/web/exercises/{id}/solution.frag",
    "/exercises/{id}/solution.frag",
    "/exercises/{id}/../{id}/solution.frag",
    "/exercises/../static/exercises/{id}/solution.frag",
    "/demos/../static/exercises/{id}/solution.frag",
    "/api/exercises/{id}/solution",
    "/web/exercises/{id}/solution.frag",
]


@pytest.mark.parametrize("exercise_id", EXERCISE_IDS)
def test_no_route_serves_a_solution(client, exercise_id):
    solution = load_exercises()[exercise_id].solution_source()
    for trick in PATH_TRICKS:
        response = client.get(trick.format(id=exercise_id))
        assert response.status_code == 404, trick
        assert solution not in response.text
    # The pages that exist carry the starter, never the solution.
    for page in ("/exercises/", f"/exercises/{exercise_id}", f"/exercises/{exercise_id}?lang=en", "/api/demos"):
        assert solution not in client.get(page).text, page
