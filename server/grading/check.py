"""An exercise checked end to end: its known answers graded by the real grader.

The solution must score 100, every correct rewrite at least the pass mark, the starter
and every wrong answer below it, and the margin (the lowest right score less the highest
wrong one) must be MIN_MARGIN at least: `python -m server.grading check` prints it, and
tests/grading/test_grading.py asserts it.
"""

from __future__ import annotations

import time
from pathlib import Path

from server.exercises.exercise import Exercise, verdict
from server.grading.grade import GradeResult, Overloaded, grade
from server.grading.renderer import Renderer

MIN_MARGIN = 30  # points between the lowest right score and the highest wrong one


def answers(exercise: Exercise) -> list[tuple[str, Path]]:
    """Every known answer of the exercise: the solution, the correct rewrites, the starter, the wrong ones."""
    return [("solution", exercise.solution), *((path.stem, path) for path in exercise.right),
            ("starter", exercise.starter), *((path.stem, path) for path in exercise.wrong)]


def is_right(name: str) -> bool:
    return name == "solution" or name.startswith("right-")


def expected(name: str, result: GradeResult, exercise: Exercise) -> bool:
    """A known answer that does not compile or draw calibrates nothing: each one must be graded."""
    if result.status != "graded":
        return False
    if name == "solution":
        return result.score == 100
    return result.score >= exercise.pass_mark if is_right(name) else result.score < exercise.pass_mark


def margin(scores: dict[str, int]) -> tuple[int, int]:
    """The lowest score of a right answer and the highest of a wrong one."""
    return (min(score for name, score in scores.items() if is_right(name)),
            max(score for name, score in scores.items() if not is_right(name)))


def grade_patiently(renderer: Renderer, exercise: Exercise, source: str, seed: str, tries: int = 3,
                    verdict_only: bool = False) -> GradeResult:
    """As the queue does with a busy machine: graded again after a pause, the limit recalibrated."""
    for attempt in range(1, tries):
        try:
            return grade(renderer, exercise, source, seed, verdict_only=verdict_only)
        except Overloaded:
            time.sleep(2 * attempt)
    return grade(renderer, exercise, source, seed, verdict_only=verdict_only)  # the last Overloaded goes on


def check(renderer: Renderer, exercise: Exercise) -> bool:
    width, height = exercise.size
    sizes = ", ".join(f"{hidden_width}×{hidden_height}" for hidden_width, hidden_height in exercise.hidden.sizes)
    print(f"{exercise.id}: {exercise.lesson}, {len(exercise.configs)} configurations at {width}×{height} and [h] "
          f"{len(exercise.hidden.draws)} drawn at random at one of {sizes}, pass mark {exercise.pass_mark}")
    good = True
    scores = {}
    for name, path in answers(exercise):
        start = time.perf_counter()
        result = grade_patiently(renderer, exercise, path.read_text(encoding="utf-8"), seed=f"check:{name}")
        seconds = time.perf_counter() - start
        right = expected(name, result, exercise)
        scores[name] = result.score
        good &= right
        configs = "  ".join(f"[{'h' if c.hidden else i}] FLIP {c.flip:.4f} → {c.score:5.1f}"
                            for i, c in enumerate(result.configs, 1))
        judged = "ok" if right else "WRONG: the solution must score 100, right answers pass, others fail"
        shown = configs or result.log
        print(f"  {name:<22} {result.status:<13} {result.score:>3}  {shown}  ({seconds:.2f} s)  {judged}")
        if path not in (exercise.solution, exercise.starter):
            print(f"  {'':<22} {verdict(path)}")
    lowest_right, highest_wrong = margin(scores)
    good &= lowest_right - highest_wrong >= MIN_MARGIN
    print(f"  lowest right {lowest_right}, highest wrong {highest_wrong}: margin {lowest_right - highest_wrong} "
          f"(at least {MIN_MARGIN})")
    return good
