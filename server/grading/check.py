"""An exercise checked end to end: its known answers graded by the real grader.

The solution must score 100, and the starter and every wrong answer below the pass mark:
`python -m server.grading check` prints it, and tests/test_grading.py asserts it.
"""

from __future__ import annotations

import time
from pathlib import Path

from server.exercises import Exercise
from server.grading.grade import GradeResult, Overloaded, grade
from server.grading.renderer import Renderer


def answers(exercise: Exercise) -> list[tuple[str, Path]]:
    """Every known answer of the exercise, the solution first."""
    wrong = [(path.stem, path) for path in exercise.wrong]
    return [("solution", exercise.solution), ("starter", exercise.starter), *wrong]


def expected(name: str, result: GradeResult, exercise: Exercise) -> bool:
    """A known answer that does not compile or draw calibrates nothing: each one must be graded."""
    if result.status != "graded":
        return False
    return result.score == 100 if name == "solution" else result.score < exercise.pass_mark


def grade_patiently(renderer: Renderer, exercise: Exercise, source: str, tries: int = 3) -> GradeResult:
    """As the queue does with a busy machine: graded again after a pause, the limit recalibrated."""
    for attempt in range(1, tries):
        try:
            return grade(renderer, exercise, source)
        except Overloaded:
            time.sleep(2 * attempt)
    return grade(renderer, exercise, source)  # the last try's Overloaded goes on to the caller


def check(renderer: Renderer, exercise: Exercise) -> bool:
    width, height = exercise.size
    print(f"{exercise.id}: {exercise.lesson}, {len(exercise.configs)} configurations at {width}×{height}, "
          f"pass mark {exercise.pass_mark}")
    good = True
    for name, path in answers(exercise):
        start = time.perf_counter()
        result = grade_patiently(renderer, exercise, path.read_text(encoding="utf-8"))
        seconds = time.perf_counter() - start
        right = expected(name, result, exercise)
        good &= right
        configs = "  ".join(f"[{i}] FLIP {c.flip:.4f} → {c.score:5.1f}" for i, c in enumerate(result.configs, 1))
        verdict = "ok" if right else "WRONG: the solution must score 100, other answers be graded under the pass mark"
        shown = configs or result.log
        print(f"  {name:<22} {result.status:<13} {result.score:>3}  {shown}  ({seconds:.2f} s)  {verdict}")
    return good
