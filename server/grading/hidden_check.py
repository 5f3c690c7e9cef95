"""The hidden draws checked offline: do they catch what the listed configurations let through?

The listed configurations are the same for every submission, so an answer fitted to them
passes them all; the hidden draws, new for each submission, are what must catch it. For
SEEDS seeds of an exercise, the hidden configurations each one draws (as a submission with
that id would meet them, redraws included) are graded alone, for every known answer: the
solution and every correct rewrite must pass all of them (and the listed ones), and each
wrong answer and the starter fail on all but at most ALLOWED_PASSES seeds, whether or not
the listed configurations catch it too. A range that lets a wrong answer through more
often is too wide, or aimed where its mistake does not show. The listed configurations'
verdicts are kept beside: they say which wrong answers only the hidden draws catch.

    python -m server.grading check --hidden <id>… | --all

prints each answer's passes; tests/grading/test_hidden_draws.py keeps the outcomes in
tests/expected/hidden-draws/<id>.json, keyed by the exercise's folder and the grading
code that decides them, and tests/grading/test_grading.py's test_known_answers grades one seed of
each exercise again at every run, which catches what the lessons' files or another
browser change.
"""

from __future__ import annotations

import hashlib
import inspect
import json
from dataclasses import dataclass

from server.exercises import exercise as exercise_module
from server.exercises.exercise import Exercise
from server.grading import grade
from server.grading.check import answers, is_right
from server.grading.grade import comparer, hidden_draws, listed_images, listed_reference, scored
from server.grading.renderer import Renderer

SEEDS = 40
ALLOWED_PASSES = 1  # of SEEDS: each wrong answer fails on 39 of 40 at least
GRADING_CONSTANTS = {"F_EQUAL": grade.F_EQUAL, "F_WRONG": grade.F_WRONG, "MAX_REDRAWS": grade.MAX_REDRAWS}


def deciding_code() -> tuple:
    """What decides the draws and their verdicts besides the exercise's folder: how an
    exercise's configurations and ranges are read and drawn from, which answers are right,
    this check, and grade.py's redraw rule and scoring (not the order in which grade() works
    through a submission, which the check does not run, nor where any of it is imported from)."""
    return (exercise_module.Hidden, exercise_module.Exercise.hidden_draw, exercise_module._configs, exercise_module._hidden, exercise_module._ranges,
            exercise_module._size, answers, is_right, seed, check_hidden, _passed, problems,
            grade.hidden_draws, grade.mean_flip, grade.compare, grade.config_score, grade.scored)


@dataclass
class HiddenCheck:
    exercise_id: str
    key: str  # hidden_check_key(): the outcomes hold while it does
    draws: list[list[dict]]  # per seed, each draw's {"config", "size"}
    passes: dict[str, list[bool]]  # answer → per seed, whether it passed that seed's draws alone
    listed: dict[str, bool]  # answer → whether it passes the listed configurations

    def as_record(self) -> dict:
        # `spot`: the seed tests/grading/test_grading.py grades again at every run, another for each recording.
        return {"key": self.key, "spot": int(self.key, 16) % SEEDS, "draws": self.draws, "listed": self.listed,
                "passes": {name: "".join("1" if passed else "0" for passed in outcomes)
                           for name, outcomes in self.passes.items()}}

    def problems(self) -> list[str]:
        """What the ranges let through: a right answer failing, or a wrong one passing too often."""
        return problems(self.as_record())


def problems(record: dict) -> list[str]:
    found = []
    for name, outcomes in record["passes"].items():
        passed, seeds = outcomes.count("1"), len(outcomes)
        if is_right(name) and not (passed == seeds and record["listed"][name]):
            found.append(f"{name} (right) fails the listed configurations or {seeds - passed} of {seeds} seeds")
        elif not is_right(name) and passed > ALLOWED_PASSES:
            found.append(f"{name} passes on {passed} of {seeds} seeds (at most {ALLOWED_PASSES})")
    return found


def seed(index: int) -> str:
    return f"hidden-check:{index}"


def hidden_check_key(exercise: Exercise, seeds: int = SEEDS) -> str:
    """A hash of what the recorded outcomes are about: the exercise's folder (its ranges,
    answers and solution), the code that decides them and the number of seeds."""
    digest = hashlib.sha256()
    for path in sorted(exercise.folder.iterdir()):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    for code in deciding_code():
        digest.update(inspect.getsource(code).encode() + b"\0")
    digest.update(json.dumps({**GRADING_CONSTANTS, "seeds": seeds}, sort_keys=True).encode())
    return digest.hexdigest()[:32]


def check_hidden(renderer: Renderer, exercise: Exercise) -> HiddenCheck:
    """Every known answer graded on the hidden draws alone of each of the SEEDS seeds, and on
    the listed configurations. Each answer is compiled once and drawn in every
    configuration, each compared in another process while the browser draws the next."""
    drawn = [hidden_draws(renderer, exercise, seed(index)) for index in range(SEEDS)]
    drawn.append([(image, listed_reference(renderer, exercise, index), None)  # graded as one seed more, the last
                  for index, image in enumerate(listed_images(exercise))])
    limit = renderer.time_limit(exercise)
    passes = {}
    for name, path in answers(exercise):
        source = path.read_text(encoding="utf-8")
        graded = []  # per seed, each draw's comparison under way (None: it did not draw)
        for draws in drawn:
            graded.append([None if (render := renderer.render(exercise, source, image.config, limit, image.size)).image
                           is None else comparer().submit(scored, image, reference, render.image)
                           for image, reference, _ in draws])
        passes[name] = [_passed(comparisons, exercise.pass_mark) for comparisons in graded]
    listed_passes = {name: outcomes.pop() for name, outcomes in passes.items()}
    records = [[{"config": image.config, "size": list(image.size)} for image, _, _ in draws] for draws in drawn[:-1]]
    return HiddenCheck(exercise.id, hidden_check_key(exercise), records, passes, listed_passes)


def _passed(comparisons: list, pass_mark: int) -> bool:
    """As grade() scores: the lowest configuration's score, rounded, against the pass mark."""
    if any(comparison is None for comparison in comparisons):
        return False
    return round(min(comparison.result().score for comparison in comparisons)) >= pass_mark


def print_check(result: HiddenCheck) -> bool:
    print(f"{result.exercise_id}: the hidden draws of {len(result.draws)} seeds, graded alone")
    for name, outcomes in result.passes.items():
        verdict = "must pass every seed" if is_right(name) else f"may pass {ALLOWED_PASSES} at most"
        listed = "passes" if result.listed[name] else "fails"
        print(f"  {name:<26} passes {sum(outcomes):>2} of {len(outcomes)}  ({verdict}; {listed} the listed ones)")
    for problem in result.problems():
        print(f"  TOO WIDE: {problem}")
    return not result.problems()
