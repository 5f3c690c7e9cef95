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

from server.exercises.exercise import load_exercises
from server.grading import grade as grading
from server.grading import renderer as renderer_module
from server.grading.caches import RecentImages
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
from server.site.png import decode_png
from tests.hidden_records import current_record, spot_check

EXERCISES = load_exercises()
FIRST = EXERCISES["transparency-alpha"]
SEED = "a-submission-id"
# Every fragment loops forever: `x` only grows, so the break never comes (and the
# result is used, so the compiler cannot drop the loop).
ENDLESS = FIRST.solution_source().replace(
    "void main() {", "void main() {\n  float x = 0.0;\n  while (true) { x += material.alpha; if (x < -1.0) break; }"
).replace("material.alpha);\n}", "material.alpha + x * 1e-30);\n}")


def passes(configs: list, pass_mark: int) -> bool:
    return bool(configs) and round(min(config.score for config in configs)) >= pass_mark


@pytest.mark.slow
@pytest.mark.parametrize("exercise_id", EXERCISES)
def test_known_answers(renderer, exercise_id):
    """The solution scores 100, every correct rewrite passes, the starter and every wrong
    answer fail, and MIN_MARGIN points at least lie between the lowest right score and the
    highest wrong one. Graded with the seed the hidden draws' record spot-checks
    (tests/hidden_records.py), each answer meets the recorded draws and verdicts on the
    hidden draws alone and on the listed configurations alone."""
    exercise = EXERCISES[exercise_id]
    record = current_record(exercise)
    index, seed = spot_check(record)
    drawn = len(exercise.hidden.draws)
    scores = {}
    for name, path in answers(exercise):
        # One seed for the exercise: its hidden references are rendered once, for every answer.
        result = grade_patiently(renderer, exercise, path.read_text(encoding="utf-8"), seed=seed)
        right = expected(name, result, exercise)
        assert right, f"{exercise_id}/{path.name}: {result.summary()}"
        scores[name] = result.score
        listed, hidden = result.configs[:-drawn], result.configs[-drawn:]
        assert (passes(hidden, exercise.pass_mark), passes(listed, exercise.pass_mark)) == (
            record["passes"][name][index] == "1", record["listed"][name]), f"{name}: not as recorded"
        if name == "solution":
            assert [{"config": config.params, "size": list(config.size)} for config in hidden] == record["draws"][index]
    lowest_right, highest_wrong = margin(scores)
    assert lowest_right - highest_wrong >= MIN_MARGIN, scores
    summary = json.loads(json.dumps(result.summary()))
    # The listed configurations' parameters, then the hidden ones' scores and sizes without them.
    assert [config.get("params") for config in summary["configs"]] == [*exercise.configs, *[None] * drawn]
    for shown in summary["configs"][-drawn:]:
        assert shown["hidden"] and set(shown) == {"hidden", "size", "flip", "score"}
        assert tuple(shown["size"]) in exercise.hidden.sizes
    for config in result.configs:
        width, height = config.size if config.hidden else exercise.size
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


def black_image(renderer, exercise, config, size) -> tuple[bytes, None]:
    """The solution's image, as solution_image gives it: black here, at any size."""
    width, height = size
    return grading.encode_png(np.zeros((height, width, 4), np.uint8)), None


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
        # The starter's hidden images take the solution's time: only the student's source is slow.
        seconds = self.solution if source == exercise.solution_source() or role == "starter" else self.student
        if seconds > limit:
            return Render(image=None, log=None, timed_out=True, seconds=limit)
        width, height = size or exercise.size
        # Black, as the solution draws; the starter white, so that every hidden draw tests something.
        image = np.full((height, width, 4), 255 if role == "starter" else 0, np.uint8)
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
    monkeypatch.setattr(grading, "solution_image", black_image)
    if outcome == "overloaded":
        with pytest.raises(Overloaded):
            grade(renderer, FIRST, "// the student's", SEED)
    else:
        result = grade(renderer, FIRST, "// the student's", SEED)
        assert (result.status, result.score) == ("timeout", 0)
    assert renderer.calibrations == 1


def test_grade_reports_its_progress_after_each_configuration(tmp_path, monkeypatch):
    """What the queue shows the student while a submission is graded: the fraction of the
    configurations rendered, rising after each of them, the hidden ones last, up to 1."""
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    renderer = TimedRenderer(student=0.01, solution=0.01, calibrated=0.01)

    monkeypatch.setattr(grading, "solution_image", black_image)
    reported = []
    result = grade(renderer, FIRST, "// the student's", SEED, progress=reported.append)
    steps = len(FIRST.configs) + len(FIRST.hidden.draws)  # the hidden configurations last
    assert (result.status, result.score, len(result.configs)) == ("graded", 100, steps)
    assert reported == pytest.approx([done / steps for done in range(1, steps + 1)])
    assert reported[-1] == 1


class CountingRenderer(TimedRenderer):
    """Renders as TimedRenderer does, and counts them; the student's source draws white
    (wrong) in the listed configurations named in `wrong_in`, and compiles only if `compiles`."""

    def __init__(self, wrong_in: set[int] = frozenset(), compiles: bool = True) -> None:
        super().__init__(student=0.01, solution=0.01, calibrated=0.01)
        self.wrong_in, self.compiles, self.rendered = wrong_in, compiles, []

    def render(self, exercise, source, config, limit, size=None, role="student"):
        self.rendered.append(role)
        render = super().render(exercise, source, config, limit, size, role)
        if role != "student":
            return render
        if not self.compiles:
            return Render(image=None, log="ERROR: 0:1: syntax error", timed_out=False, seconds=0.0)
        wrong = config in [exercise.configs[index] for index in self.wrong_in]
        return Render(image=np.full_like(render.image, 255) if wrong else render.image, log=None,
                      timed_out=False, seconds=render.seconds)


def test_a_source_that_does_not_compile_costs_one_render_and_no_hidden_draw(tmp_path, monkeypatch):
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    monkeypatch.setattr(grading, "solution_image", black_image)
    renderer = CountingRenderer(compiles=False)
    assert grade(renderer, FIRST, "// a typo", SEED).status == "compile-error"
    assert renderer.rendered == ["student"]  # neither the starter's hidden images nor any other


def test_a_verdict_only_grading_stops_at_the_first_configuration_that_fails(tmp_path, monkeypatch):
    """The mutants' test needs only whether a source passes; a student is shown every configuration."""
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    monkeypatch.setattr(grading, "solution_image", black_image)
    whole, verdict = CountingRenderer(wrong_in={1}), CountingRenderer(wrong_in={1})
    shown = grade(whole, FIRST, "// wrong in the second view", SEED)
    stopped = grade(verdict, FIRST, "// wrong in the second view", SEED, verdict_only=True)
    assert len(shown.configs) == len(FIRST.configs) + len(FIRST.hidden.draws) and not shown.passed
    assert (len(stopped.configs), stopped.score, stopped.passed) == (2, 0, False)
    assert verdict.rendered == ["student", "student"]
    passing = CountingRenderer()
    assert grade(passing, FIRST, "// right", SEED, verdict_only=True).configs == grade(
        CountingRenderer(), FIRST, "// right", SEED).configs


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
    monkeypatch.setattr(grading, "HIDDEN_REFERENCES", RecentImages(32))  # earlier gradings drew SEED's too
    png = listed_reference(renderer, FIRST, 1)
    key = grading.reference_key(FIRST, FIRST.configs[1], FIRST.size, renderer.browser_version)
    assert reference_path(FIRST, key).read_bytes() == png
    assert reference_path(FIRST, key).is_relative_to(tmp_path / "exercise-references" / FIRST.id)
    hidden, size = FIRST.hidden_draw(SEED)
    hidden_png, seconds = solution_image(renderer, FIRST, hidden, size)
    assert seconds is not None  # rendered now, not taken from a cache
    assert decode_png(hidden_png).shape == (size[1], size[0], 4)
    assert [path.name for path in reference_path(FIRST, key).parent.iterdir()] == [f"{key}.png"]  # not on disk

    class NoBrowser:  # the second time, nothing is rendered
        browser_version = renderer.browser_version

        def render(self, *args, **kwargs):
            raise AssertionError("rendered again")

    assert listed_reference(NoBrowser(), FIRST, 1) == png
    assert solution_image(NoBrowser(), FIRST, hidden, size) == (hidden_png, None)
    image = decode_png(png)
    assert image.shape == (FIRST.size[1], FIRST.size[0], 4) and len(np.unique(image.reshape(-1, 4), axis=0)) > 16


def test_the_hidden_configurations_are_drawn_from_the_submission_id_within_the_ranges():
    """The same id draws the same configuration (a deferred grading meets it again), other ids
    other ones, each value within the exercise's ranges and valid for the lesson, at each of
    the sizes, every one larger than the listed."""
    for exercise in EXERCISES.values():
        assert len(exercise.hidden.draws) >= 2
        assert all(width > exercise.size[0] and height > exercise.size[1] for width, height in exercise.hidden.sizes)
        for index, ranges in enumerate(exercise.hidden.draws):
            drawn = [exercise.hidden_draw(f"id-{seed}", index) for seed in range(40)]
            assert exercise.hidden_draw("id-0", index) == drawn[0]
            assert len({json.dumps(config, sort_keys=True) for config, _ in drawn}) > 30
            assert {size for _, size in drawn} == set(exercise.hidden.sizes)
            assert all(set(config) == set(ranges) for config, _ in drawn)
            check_within(exercise, ranges, [config for config, _ in drawn])


def check_within(exercise, ranges: dict, drawn: list[dict]) -> None:
    for config in drawn:
        for name, value in config.items():
            bounds = ranges[name]
            param = exercise.hidden.params[name]
            if param.type in ("number", "int"):
                assert bounds[0] <= value <= bounds[1]
                assert abs(value / param.step - round(value / param.step)) < 1e-6  # on the slider's steps
            else:
                assert value in bounds


def test_a_shader_fitted_to_the_listed_configurations_fails_the_hidden_ones(renderer):
    """A cheat that knows every alpha the listed configurations show (theirs and the other
    cubes') draws those right and any other one wrong: only the hidden configurations,
    whose alphas are drawn at random, catch it (a hidden draw may land on a shown alpha;
    the others fail it)."""
    shown = sorted({0.3, 0.5, 0.7, *(config["alpha"] for config in FIRST.configs)})
    known = " || ".join(f"abs(material.alpha - {alpha:.2f}) < 0.001" for alpha in shown)
    fitted = FIRST.solution_source().replace("material.alpha);", f"({known}) ? material.alpha : 1.0 - material.alpha);")
    result = grade(renderer, FIRST, fitted, SEED)
    drawn = len(FIRST.hidden.draws)
    listed, hidden = result.configs[:-drawn], result.configs[-drawn:]
    assert [config.score for config in listed] == [100] * len(FIRST.configs)
    unseen = [config for config in hidden if round(config.params["alpha"], 2) not in shown]
    assert all(config.hidden for config in hidden) and unseen
    assert min(config.score for config in unseen) < FIRST.pass_mark and not result.passed


def is_tested_alpha(alpha: float) -> bool:
    return round(alpha * 100) % 3 == 0


class DrawnByRole:
    """A renderer whose solution and starter draw the same image unless alpha is a multiple
    of 0.03 (elsewhere the draw tests nothing), and different ones there."""

    browser_version = "test"

    def __init__(self) -> None:
        self.drawn: list[tuple[str, float]] = []

    def render(self, exercise, source, config, limit, size, role="student") -> Render:
        self.drawn.append((role, config["alpha"]))
        value = 200 if role == "solution" and is_tested_alpha(config["alpha"]) else 40
        return Render(np.full((size[1], size[0], 4), value, np.uint8), None, False, 0.001)


def test_a_draw_that_tests_nothing_is_drawn_again_from_the_seed(monkeypatch):
    monkeypatch.setattr(grading, "HIDDEN_REFERENCES", RecentImages(64))
    renderer = DrawnByRole()
    kept = grading.hidden_draws(renderer, FIRST, SEED)
    assert len(kept) == len(FIRST.hidden.draws) and all(is_tested_alpha(image.config["alpha"]) for image, _, _ in kept)
    # Each draw's tries, in the seed's own order, up to the first that tests something: nothing random.
    expected = []
    for draw in range(len(FIRST.hidden.draws)):
        for attempt in range(grading.MAX_REDRAWS):
            expected.append(alpha := FIRST.hidden_draw(f"{SEED}:{draw}:{attempt}", draw)[0]["alpha"])
            if is_tested_alpha(alpha):
                break
    assert [alpha for role, alpha in renderer.drawn if role == "starter"] == expected
    assert len(expected) > len(FIRST.hidden.draws)  # some were drawn again
    monkeypatch.setattr(grading, "HIDDEN_REFERENCES", RecentImages(64))
    assert [image for image, _, _ in grading.hidden_draws(DrawnByRole(), FIRST, SEED)] == [image for image, _, _ in kept]


def test_an_exercise_whose_draws_never_test_anything_is_an_error_not_a_pass(monkeypatch):
    class SameForAll(DrawnByRole):
        def render(self, exercise, source, config, limit, size, role="student") -> Render:
            return Render(np.zeros((size[1], size[0], 4), np.uint8), None, False, 0.001)

    monkeypatch.setattr(grading, "HIDDEN_REFERENCES", RecentImages(64))
    with pytest.raises(RuntimeError, match="show no difference between the solution and the starter"):
        grading.hidden_draws(SameForAll(), FIRST, SEED)
