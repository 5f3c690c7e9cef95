"""The hidden draws catch what the listed configurations let through: for 40 seeds per
exercise, every known wrong answer (the five a held-out bank slipped past the grader among
them) graded on the hidden draws alone fails on 39 at least, and every right one passes
all of them and the listed configurations.

Grading 40 seeds' draws with every answer takes minutes per exercise, so the outcomes are
kept in tests/expected/hidden-draws/<exercise>.json, under a key of the exercise's folder
and the grading code that decides them (server/grading/hidden_check.py), and judged here.
One seed of each is graded again at every run, with every answer, by tests/grading/test_grading.py's
test_known_answers: it must meet the recorded draws and verdicts, which catches what an
edited lesson or another browser changes. An exercise edited since its record fails here
(and there) until it is recorded again:

    pytest tests/grading/test_hidden_draws.py -k <exercise> --update-expected
"""

from __future__ import annotations

import json

import pytest

from server.exercises.exercise import load_exercises
from server.grading.hidden_check import SEEDS, check_hidden, problems
from server.grading.renderer import Renderer
from tests.hidden_records import RECORDS, current_record, record_path

EXERCISES = load_exercises()
# The answers a held-out bank of students' answers slipped past the grader with one hidden draw.
SLIPPED_PAST = {
    "transparency-alpha": "wrong-listed-canvas",
    "transparency-premultiplied": "wrong-clamp-unlisted",
    "shadow-poisson": "wrong-unrotated-pcf3",
    "mirror-three-points": "wrong-full-outer",
    "ssao-hemisphere": "wrong-listed-counts",
}


@pytest.mark.parametrize("exercise_id", EXERCISES)
def test_the_hidden_draws_fail_every_wrong_answer_on_39_of_40_seeds(exercise_id, request):
    exercise = EXERCISES[exercise_id]
    if request.config.getoption("--update-expected"):  # every seed, graded: minutes
        renderer = Renderer(request.getfixturevalue("server_url"), playwright=request.getfixturevalue("playwright"))
        try:
            record = check_hidden(renderer, exercise).as_record()
        finally:
            renderer.close()
        RECORDS.mkdir(parents=True, exist_ok=True)
        record_path(exercise_id).write_text(json.dumps(record, indent=1) + "\n")
    record = current_record(exercise)
    assert set(record["passes"]) == set(record["listed"]) == {
        "solution", "starter", *(path.stem for path in (*exercise.right, *exercise.wrong))}
    assert record["spot"] in range(SEEDS)
    assert len(record["draws"]) == SEEDS and all(len(outcomes) == SEEDS for outcomes in record["passes"].values())
    assert problems(record) == [], f"what the hidden draws let through (of {SEEDS} seeds)"
    if exercise_id in SLIPPED_PAST:
        assert SLIPPED_PAST[exercise_id] in record["passes"]


def test_every_recorded_exercise_exists_and_every_exercise_is_recorded():
    assert {path.stem for path in RECORDS.glob("*.json")} == set(EXERCISES)
