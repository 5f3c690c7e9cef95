"""The grader's core: the lesson's warm page renders the student's shader in headless
Chromium, FLIP compares it with the solution's render, the score follows the calibration,
and only the student's shader is timed, against the solution on the same browser."""

from __future__ import annotations

import json
import socket
import time
from dataclasses import dataclass

import numpy as np
import pytest

from server.exercises import load_exercises
from server.grading import grade as grading
from server.grading import renderer as renderer_module
from server.grading.check import MIN_MARGIN, answers, expected, grade_patiently, margin
from server.grading.grade import (
    MAX_SOURCE_BYTES,
    Overloaded,
    config_score,
    grade,
    listed_reference,
    reference_path,
    solution_image,
)
from server.grading.renderer import TIME_LIMIT_FACTOR, TIME_LIMIT_FLOOR, Render, Renderer, route_request
from server.png import decode_png

EXERCISES = load_exercises()
FIRST = EXERCISES["transparency-alpha"]
SEED = "a-submission-id"
# Every fragment loops forever: `x` only grows, so the break never comes (and the
# result is used, so the compiler cannot drop the loop).
ENDLESS = FIRST.solution_source().replace(
    "void main() {", "void main() {\n  float x = 0.0;\n  while (true) { x += material.alpha; if (x < -1.0) break; }"
).replace("material.alpha);\n}", "material.alpha + x * 1e-30);\n}")


@pytest.fixture(scope="module")
def renderer(server_url, playwright):
    renderer = Renderer(server_url, playwright=playwright)
    yield renderer
    renderer.close()


@pytest.mark.parametrize("exercise_id", EXERCISES)
def test_known_answers(renderer, exercise_id):
    """The solution scores 100, every correct rewrite passes, the starter and every wrong
    answer fail, and MIN_MARGIN points at least lie between the lowest right score and the
    highest wrong one."""
    exercise = EXERCISES[exercise_id]
    scores = {}
    for name, path in answers(exercise):
        result = grade_patiently(renderer, exercise, path.read_text(encoding="utf-8"), seed=f"test:{path.name}")
        right = expected(name, result, exercise)
        assert right, f"{exercise_id}/{path.name}: {result.summary()}"
        scores[name] = result.score
    lowest_right, highest_wrong = margin(scores)
    assert lowest_right - highest_wrong >= MIN_MARGIN, scores
    summary = json.loads(json.dumps(result.summary()))
    # The listed configurations' parameters, then the hidden one's score without them.
    assert [config.get("params") for config in summary["configs"]] == [*exercise.configs, None]
    assert summary["configs"][-1]["hidden"] and set(summary["configs"][-1]) == {"hidden", "flip", "score"}
    for config in result.configs:
        width, height = exercise.hidden.size if config.hidden else exercise.size
        for png in (config.image, config.reference, config.heatmap):
            assert decode_png(png).shape == (height, width, 4)


def test_score_mapping():
    assert config_score(0.0) == config_score(grading.F_EQUAL) == 100
    assert config_score(grading.F_WRONG) == config_score(1.0) == 0
    assert config_score((grading.F_EQUAL + grading.F_WRONG) / 2) == pytest.approx(50)


def test_a_shader_that_does_not_compile_scores_zero_with_its_log(renderer):
    broken = FIRST.solution_source().replace("material.alpha);", "material.alpha)")
    result = grade(renderer, FIRST, broken, SEED)
    assert (result.status, result.score, result.passed, result.configs) == ("compile-error", 0, False, [])
    assert "phong.frag" in result.log and "syntax error" in result.log


def test_an_endless_loop_times_out_and_the_browser_is_replaced(renderer):
    launches = renderer.launches
    # The watchdog ends the render at the limit: without it, grade() would never return.
    # The canary (the solution on the new browser) is fast, so the timeout is the shader's.
    result = grade_patiently(renderer, FIRST, ENDLESS, SEED)  # as the queue would, were the machine busy
    assert (result.status, result.score, result.passed) == ("timeout", 0, False)
    assert "Tiempo agotado" in result.log and "Timed out" in result.log
    assert renderer.launches > launches  # once, or once more per retry of a busy machine
    assert grade(renderer, FIRST, FIRST.solution_source(), SEED).score == 100


def test_grading_a_then_b_then_a_gives_a_the_same_images(renderer):
    """The warm page is reset by every swap: the override map, the parameters, the size."""
    other = EXERCISES["shadow-lookup"]  # another lesson's page in between, and another source on this one
    first = grade(renderer, FIRST, FIRST.solution_source(), SEED)
    wrong = grade(renderer, FIRST, FIRST.wrong[0].read_text(), SEED)
    grade(renderer, other, other.solution_source(), SEED)
    again = grade(renderer, FIRST, FIRST.solution_source(), SEED)
    assert wrong.score < FIRST.pass_mark and first.score == again.score == 100
    assert [config.image for config in first.configs] == [config.image for config in again.configs]
    assert [config.image for config in wrong.configs] != [config.image for config in first.configs]


def test_a_browser_is_replaced_between_submissions_once_it_has_built_enough_sources(renderer, monkeypatch):
    """Its GPU process keeps what it compiled: the grading queue calls refresh() between two
    submissions, which replaces a browser past SOURCES_PER_BROWSER sources (and only then)."""
    monkeypatch.setattr(renderer_module, "SOURCES_PER_BROWSER", 0)
    renderer.refresh()  # whatever earlier tests left, from a new browser
    monkeypatch.setattr(renderer_module, "SOURCES_PER_BROWSER", 3)
    launches = renderer.launches
    for index in range(2):
        renderer.render(FIRST, f"{FIRST.solution_source()}// {index}", FIRST.configs[0], TIME_LIMIT_FLOOR)
        renderer.render(FIRST, f"{FIRST.solution_source()}// {index}", FIRST.configs[1], TIME_LIMIT_FLOOR)
    renderer.refresh()
    assert renderer.launches == launches  # two sources (each in two configurations): not yet
    renderer.render(FIRST, FIRST.solution_source(), FIRST.configs[0], TIME_LIMIT_FLOOR)
    renderer.refresh()
    assert renderer.launches == launches + 1
    assert grade(renderer, FIRST, FIRST.solution_source(), SEED).score == 100


def test_a_slow_page_load_is_not_the_students_time(server_url, playwright, monkeypatch):
    """The page's load (here every file of it answered late, as on a busy machine) and the
    browser's start are not timed: the solution still scores 100. Before the limit covered
    the swap only, a load slower than the 8 s limit made the solution itself time out, and
    the queue's retries counted each time as an attempt (four started, then «error»)."""
    delay = TIME_LIMIT_FLOOR / 10  # some 30 files in chains of imports: a load far longer than the floor
    slow = Renderer(server_url, playwright=playwright)
    answer = slow._fulfil_from_cache
    monkeypatch.setattr(slow, "_fulfil_from_cache", lambda route: (time.sleep(delay), answer(route)))
    try:
        start = time.perf_counter()
        slow.page(FIRST)
        assert time.perf_counter() - start > TIME_LIMIT_FLOOR  # what is being shown: a load beyond the limit
        result = grade(slow, FIRST, FIRST.solution_source(), SEED)
        assert (result.status, result.score) == ("graded", 100)
        assert slow.launches == 1
    finally:
        slow.close()


@dataclass
class TimedRenderer:
    """A renderer whose times are set by the test: `student` for the student's source,
    `solution` for the solution's (the calibration and the canary); a render longer than
    its limit times out, as the watchdog would make it."""

    student: float
    solution: float
    calibrated: float  # the solution's time when the limit was set
    calibrations: int = 0
    browser_version = "timed"

    def time_limit(self, exercise, floor=TIME_LIMIT_FLOOR):
        return max(floor, TIME_LIMIT_FACTOR * self.calibrated)

    def calibrate(self, exercise):
        self.calibrations += 1
        return self.solution

    def render(self, exercise, source, config, limit, size=None, role="student"):
        seconds = self.solution if source == exercise.solution_source() else self.student
        if seconds > limit:
            return Render(image=None, log=None, timed_out=True, seconds=limit)
        width, height = size or exercise.size
        image = np.zeros((height, width, 4), np.uint8)
        return Render(image=image, log=None, timed_out=False, seconds=seconds)


@pytest.mark.parametrize(
    ("solution_now", "outcome"),
    [(0.1, "timeout"), (TIME_LIMIT_FLOOR / TIME_LIMIT_FACTOR, "timeout"), (TIME_LIMIT_FLOOR / 4, "overloaded"),
     (TIME_LIMIT_FLOOR, "overloaded")],
)
def test_a_timeout_is_the_students_only_when_the_canary_is_fast(tmp_path, monkeypatch, solution_now, outcome):
    """Calibrated when the machine was quiet (the solution in 0.1 s: the floor's limit), the
    student's shader runs out of time. The canary, the solution again, decides: as fast as
    the limit assumed, the timeout is recorded; much slower, the machine is to blame."""
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    renderer = TimedRenderer(student=100.0, solution=solution_now, calibrated=0.1)
    black = grading.encode_png(np.zeros((FIRST.size[1], FIRST.size[0], 4), np.uint8))
    monkeypatch.setattr(grading, "solution_image", lambda renderer, exercise, config, size: (black, None))
    if outcome == "overloaded":
        with pytest.raises(Overloaded):
            grade(renderer, FIRST, "// the student's", SEED)
    else:
        result = grade(renderer, FIRST, "// the student's", SEED)
        assert (result.status, result.score) == ("timeout", 0)
    assert renderer.calibrations == 1


def test_grade_reports_its_progress_after_each_configuration(tmp_path, monkeypatch):
    """What the queue shows the student while a submission is graded: the fraction of the
    configurations rendered, rising after each of them, the hidden one last, up to 1."""
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    renderer = TimedRenderer(student=0.01, solution=0.01, calibrated=0.01)

    def black(renderer, exercise, config, size):
        width, height = size
        return grading.encode_png(np.zeros((height, width, 4), np.uint8)), None

    monkeypatch.setattr(grading, "solution_image", black)
    reported = []
    result = grade(renderer, FIRST, "// the student's", SEED, progress=reported.append)
    steps = len(FIRST.configs) + 1  # the hidden configuration last
    assert (result.status, result.score, len(result.configs)) == ("graded", 100, steps)
    assert reported == pytest.approx([done / steps for done in range(1, steps + 1)])
    assert reported[-1] == 1


def test_source_over_64_kb_is_refused_unrendered():
    too_large = "x" * (MAX_SOURCE_BYTES + 1)
    result = grade(None, FIRST, too_large, SEED)  # never rendered: no renderer needed
    assert (result.status, result.score, result.configs) == ("too-large", 0, [])


@pytest.mark.parametrize(
    ("url", "method", "verdict"),
    [
        ("http://127.0.0.1:5000/demos/transparency?alpha=0.5", "GET", "allow"),
        ("http://127.0.0.1:5000/static/js/core/demo.js", "GET", "allow"),
        ("http://127.0.0.1:5000/vendor/gl-matrix/index.js", "GET", "allow"),
        ("http://127.0.0.1:5000/static/shaders/phong.frag", "GET", "allow"),
        ("http://127.0.0.1:5000/static/shaders/phong.frag", "POST", "refuse"),
        ("http://127.0.0.1:5000/demos/mirrors", "GET", "refuse"),
        ("http://127.0.0.1:5000/api/demos", "GET", "refuse"),
        ("http://127.0.0.1:5000/api/exercises/transparency-alpha/submissions", "POST", "refuse"),
        ("http://127.0.0.1:5000/exercises/transparency-alpha", "GET", "refuse"),
        ("http://127.0.0.1:5001/static/js/core/demo.js", "GET", "refuse"),
        ("http://localhost:5000/static/js/core/demo.js", "GET", "refuse"),
        ("https://example.com/static/js/core/demo.js", "GET", "refuse"),
        ("data:text/javascript,alert(1)", "GET", "refuse"),
        ("ws://127.0.0.1:5000/static/", "GET", "refuse"),
    ],
)
def test_route_policy(url, method, verdict):
    assert route_request(url, method, "http://127.0.0.1:5000", "transparency") == verdict


def test_the_grader_page_refuses_outside_requests(renderer, server_url):
    """In a real grader page, with its real routes: whatever script ran there (none of
    the student's can) reaches only the lesson's files. Each refused address is one the
    page could reach without the routes: the site's own server under another name, its
    API, another page, a listening socket."""
    source = FIRST.starter_source() + "\n// the student's\n"
    other_name = server_url.replace("127.0.0.1", "localhost")
    assert renderer.render(FIRST, source, FIRST.configs[0], TIME_LIMIT_FLOOR).image is not None
    page = renderer.page(FIRST)
    with socket.create_server(("127.0.0.1", 0)) as listener:
        try:
            # no-cors: without the routes, another origin's answer would arrive (opaque), not fail
            reached = page.evaluate(
                """async (urls) => {
                    const outcomes = {};
                    for (const url of urls) {
                        outcomes[url] = await fetch(url, { mode: "no-cors" }).then(() => "reached", () => "refused");
                    }
                    return outcomes;
                }""",
                ["/static/js/page.js", f"{other_name}/static/js/page.js", f"{other_name}/api/demos", "/api/demos",
                 "/exercises/transparency-alpha", "/demos/mirrors", "http://example.com/"],
            )
            assert reached.pop("/static/js/page.js") == "reached"
            assert set(reached.values()) == {"refused"}, reached
            closed = page.evaluate(
                """(url) => new Promise((resolve) => { new WebSocket(url).onclose = () => resolve(true); })""",
                f"ws://127.0.0.1:{listener.getsockname()[1]}/",
            )
            listener.settimeout(0.2)
            with pytest.raises(TimeoutError):
                listener.accept()  # the WebSocket never reached the socket
            assert closed
        finally:
            page.close()  # the renderer opens another for the next test


def test_references_are_cached_on_disk_and_the_hidden_ones_in_memory(renderer, tmp_path, monkeypatch):
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    monkeypatch.setattr(grading, "_hidden_references", grading.OrderedDict())  # earlier gradings drew SEED's too
    png = listed_reference(renderer, FIRST, 1)
    key = grading.reference_key(FIRST, FIRST.configs[1], FIRST.size, renderer.browser_version)
    assert reference_path(FIRST, key).read_bytes() == png
    assert reference_path(FIRST, key).is_relative_to(tmp_path / "exercise-references" / FIRST.id)
    hidden = FIRST.hidden_config(SEED)
    hidden_png, seconds = solution_image(renderer, FIRST, hidden, FIRST.hidden.size)
    assert seconds is not None  # rendered now, not taken from a cache
    assert decode_png(hidden_png).shape == (FIRST.hidden.size[1], FIRST.hidden.size[0], 4)
    assert [path.name for path in reference_path(FIRST, key).parent.iterdir()] == [f"{key}.png"]  # not on disk

    class NoBrowser:  # the second time, nothing is rendered
        browser_version = renderer.browser_version

        def render(self, *args, **kwargs):
            raise AssertionError("rendered again")

    assert listed_reference(NoBrowser(), FIRST, 1) == png
    assert solution_image(NoBrowser(), FIRST, hidden, FIRST.hidden.size) == (hidden_png, None)
    image = decode_png(png)
    assert image.shape == (FIRST.size[1], FIRST.size[0], 4) and len(np.unique(image.reshape(-1, 4), axis=0)) > 16


def test_the_hidden_configuration_is_drawn_from_the_submission_id_within_the_ranges():
    """The same id draws the same configuration (a deferred grading meets it again), other ids
    other ones, each value within the exercise's ranges and valid for the lesson."""
    for exercise in EXERCISES.values():
        drawn = [exercise.hidden_config(f"id-{index}") for index in range(40)]
        assert exercise.hidden_config("id-0") == drawn[0]
        assert len({json.dumps(config, sort_keys=True) for config in drawn}) > 30
        for config in drawn:
            assert set(config) == set(exercise.hidden.ranges)
            for name, value in config.items():
                bounds = exercise.hidden.ranges[name]
                param = exercise.hidden.params[name]
                if param.type in ("number", "int"):
                    assert bounds[0] <= value <= bounds[1]
                    assert abs(value / param.step - round(value / param.step)) < 1e-6  # on the slider's steps
                else:
                    assert value in bounds
        assert exercise.hidden.size != exercise.size


def test_a_shader_fitted_to_the_listed_configurations_fails_the_hidden_one(renderer):
    """A cheat that knows every alpha the listed configurations show (theirs and the other
    cubes') draws those right and any other one wrong: only the hidden configuration,
    whose alpha is drawn at random, catches it."""
    shown = sorted({0.3, 0.5, 0.7, *(config["alpha"] for config in FIRST.configs)})
    known = " || ".join(f"abs(material.alpha - {alpha:.2f}) < 0.001" for alpha in shown)
    fitted = FIRST.solution_source().replace("material.alpha);", f"({known}) ? material.alpha : 1.0 - material.alpha);")
    assert round(FIRST.hidden_config(SEED)["alpha"], 2) not in shown
    result = grade(renderer, FIRST, fitted, SEED)
    listed, hidden = result.configs[:-1], result.configs[-1]
    assert [config.score for config in listed] == [100] * len(FIRST.configs)
    assert hidden.hidden and hidden.score < FIRST.pass_mark and not result.passed
