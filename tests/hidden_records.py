"""The hidden draws' records (tests/expected/hidden-draws/<exercise>.json): what
`python -m server.grading check --hidden` found for 40 seeds of an exercise, under the key
of what it depends on (server/grading/hidden_check.py). tests/grading/test_hidden_draws.py makes
and judges them; tests/grading/test_grading.py's test_known_answers grades one seed of each again
with every answer and must meet what they say."""

from __future__ import annotations

import json
from pathlib import Path

from server.exercises.exercise import Exercise
from server.grading.hidden_check import hidden_check_key, seed

RECORDS = Path(__file__).with_name("expected") / "hidden-draws"


def record_path(exercise_id: str) -> Path:
    return RECORDS / f"{exercise_id}.json"


def current_record(exercise: Exercise) -> dict:
    """The exercise's record, which must be of its current key."""
    path = record_path(exercise.id)
    record = json.loads(path.read_text()) if path.is_file() else None
    assert record is not None and record["key"] == hidden_check_key(exercise), (
        f"{exercise.id} changed since its hidden draws were recorded: "
        f"pytest tests/grading/test_hidden_draws.py -k {exercise.id} --update-expected")
    return record


def spot_check(record: dict) -> tuple[int, str]:
    """The one seed of the record graded again at every run (its index, and the seed a
    submission would have): drawn from the key it was recorded under, so another for each
    recording, and the same while a record is only re-keyed (code moved, outcomes unchanged)."""
    index = record["spot"]
    return index, seed(index)
