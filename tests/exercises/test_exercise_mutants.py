"""No wrong answer earns an exercise's grade: every mutant of the solution fails.

tests/mutants.py derives them (each term dropped, each sign flipped, each constant
perturbed, each uniform the answer reads replaced by its value in the first
configuration), and each is graded by the real grader, hidden configurations included
(up to the first configuration it fails: its verdict).
A mutant no configuration of the lesson can tell from the solution is a correct rewrite:
it is listed in EQUIVALENT with the reason, and must pass. The bank of wrong answers
written as students write them is tests/grading/test_grading.py's test_known_answers.
"""

from __future__ import annotations

import pytest

from server.exercises.exercise import load_exercises
from server.grading.check import grade_patiently
from server.grading.renderer import SOLUTION_TIMEOUT, Renderer
from tests.mutants import mutants

EXERCISES = load_exercises()
# (exercise, mutant) → why it is right: no configuration the lesson allows shows a difference.
EQUIVALENT: dict[tuple[str, str], str] = {
    ("shadow-lookup", "«+» → «-» (line 34)"):
        "reference − offset walks the same square kernel, mirrored: the same lookups in another order, "
        "each 0 or 1 with the nearest filter the configurations use, so the sum is exact",
    ("shadow-tent", "«+» → «-» (line 38)"):
        "coord − offset walks the same square kernel, mirrored, and the tent's weights are the same at (x, y) "
        "and (−x, −y): the same weighted lookups in another order",
    ("projective-rays", "1e-4 → 0.000125 (line 27)"):
        "the start only has to clear the point's own surface: every caster the segment meets is entered "
        "centimetres past the point or more, far beyond 1e-4 or 1.25e-4 of the segment",
    ("projective-rays", "1.0 → 1.25 (line 44)"):
        "past the light (t > 1) the segment would go on upwards, and every light is above every caster",
    ("projective-rays", "1.0 → 1.25 (line 63)"):
        "past the light (t > 1) the segment would go on upwards, and every light is above every caster",
    ("projective-rays", "drop «- sqrt(halfChordSquared)» (line 62)"):
        "the line's closest point to the centre lies inside the ball, after the entry and before the exit: "
        "from a point outside the ball it is on the segment whenever the entry is (the light is outside too)",
    **{("projective-rays", f"uniform {name} → {value}"):
       "the lesson's casters never move: their model matrices written out are the ones the uniforms hold"
       for name, value in (
           ("ball", "mat4(1.1, 0.0, 0.0, 0.0, 0.0, 1.1, 0.0, 0.0, 0.0, 0.0, 1.1, 0.0, 1.8, 0.55, 0.5, 1.0)"),
           ("base", "mat4(1.35, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.6, 0.0, 0.325, 0.25, 1.2, 1.0)"),
           ("column", "mat4(0.45, 0.0, 0.0, 0.0, 0.0, 2.2, 0.0, 0.0, 0.0, 0.0, 0.45, 0.0, 0.9, 1.1, -1.4, 1.0)"),
           ("cube", "mat4(0.5, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.3, 2.2, 0.55, 1.0)"),
           ("post", "mat4(0.5, 0.0, 0.0, 0.0, 0.0, 1.9, 0.0, 0.0, 0.0, 0.0, 0.6, 0.0, -0.6, 0.95, 1.2, 1.0)"))},
    ("ssao-term", "1e-4 → 0.000125 (line 46)"):
        "the guard only acts where d < 1.25e-4, and the only such neighbour is the pixel itself "
        "(d = 0), where v is the zero vector either way",
}
# Almost every mutant must compile: one that does not tests nothing.
MIN_COMPILING = 0.8

def first_configuration_uniforms(renderer: Renderer, exercise) -> dict:
    """What the solution's program holds after drawing the first configuration."""
    render = renderer.render(exercise, exercise.solution_source(), exercise.configs[0], SOLUTION_TIMEOUT)
    assert render.image is not None, render.log
    return renderer.page(exercise).evaluate("() => demo.shaderUniforms()")


@pytest.mark.slow
@pytest.mark.parametrize("exercise_id", EXERCISES)
def test_every_mutant_of_the_solution_fails(renderer, exercise_id):
    exercise = EXERCISES[exercise_id]
    found = mutants(exercise, first_configuration_uniforms(renderer, exercise))
    assert len(found) >= 5, "too few mutants: the answer must be found in the solution"
    passing, equivalent, compiling = {}, {}, 0
    for mutant in found:
        # One seed for the exercise: its hidden references are rendered once, for every mutant.
        # Only the verdict counts: the grading stops at the first configuration a mutant fails.
        result = grade_patiently(renderer, exercise, mutant.source, seed=f"mutant:{exercise_id}", verdict_only=True)
        compiling += result.status == "graded"
        if (exercise_id, mutant.name) in EQUIVALENT:
            equivalent[mutant.name] = result.score
        elif result.score >= exercise.pass_mark:
            passing[mutant.name] = result.score
    print(f"{exercise_id}: {len(found)} mutants, {compiling} compile, {len(equivalent)} equivalent")
    assert not passing, f"mutants that pass: {passing}"
    assert all(score >= exercise.pass_mark for score in equivalent.values()), f"not equivalent after all: {equivalent}"
    listed = {name for exercise_name, name in EQUIVALENT if exercise_name == exercise_id}
    assert listed <= {mutant.name for mutant in found}, "an equivalent mutant listed that is no longer made"
    assert compiling >= MIN_COMPILING * len(found), f"only {compiling} of {len(found)} mutants compile"
