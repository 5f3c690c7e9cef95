"""Nothing the lesson hands the student's shader gives the answer away.

The student's shader receives the lesson's uniforms the exercise lists (lesson_uniforms)
and the exercise's own ([uniforms], from the lesson's info()); a uniform of any other
name that the student declares stays unset, whatever the lesson uploads for its own
shader. Checked with the lesson's own file as the student's source, since it declares
every uniform the lesson sets for it: for the projective-shadows lesson, that includes
the ready-made shadow matrix, which the exercise asks the student to build.
"""

from __future__ import annotations

import numpy as np
import pytest

from server.exercises.exercise import declared_uniforms, load_exercises
from server.grading.renderer import SOLUTION_TIMEOUT, Renderer
from server.site.paths import WEB_DIR
from tests.oracle.projective_shadows import shadow_matrix
from tests.oracle.rays import matrix

EXERCISES = load_exercises()


def uniforms_after(renderer: Renderer, exercise, source: str, config: dict) -> tuple[dict, dict]:
    """The student program's uniforms after a frame of `config`, and the lesson's info()."""
    render = renderer.render(exercise, source, config, SOLUTION_TIMEOUT)
    assert render.image is not None, render.log
    page = renderer.page(exercise)
    return page.evaluate("() => demo.shaderUniforms()"), page.evaluate("() => window.demo.info()")


def is_set(value) -> bool:
    values = value if isinstance(value, list) else [value]
    return any(bool(v) for v in values)


@pytest.mark.parametrize("exercise_id", EXERCISES)
def test_the_student_gets_only_the_uniforms_the_exercise_lists(renderer, exercise_id):
    exercise = EXERCISES[exercise_id]
    lesson_file = WEB_DIR / exercise.shader
    declared = declared_uniforms(lesson_file.read_text(encoding="utf-8"), lesson_file.parent)
    allowed = set(exercise.lesson_uniforms) | set(exercise.given_uniforms)
    for config in exercise.configs:
        values, _ = uniforms_after(renderer, exercise, lesson_file.read_text(encoding="utf-8"), config)
        received = {name.split(".")[0].removesuffix("[0]") for name, value in values.items() if is_set(value)}
        leaked = (received & declared) - allowed
        assert not leaked, f"the lesson sets {leaked} in the student's {exercise.shader}, which the exercise does not list"


def test_no_uniform_holds_the_shadow_matrix_the_student_builds(renderer):
    """The lesson's shadow-object.vert reads `uniform mat4 shadowMatrix`: as the student's
    source it gets zeros, so nothing is drawn. The solution's program holds the light and the
    floor's plane, from the exercise, and no matrix equal to M (or its transpose)."""
    exercise = EXERCISES["projective-matrix"]
    lesson_source = (WEB_DIR / exercise.shader).read_text(encoding="utf-8")
    for config in exercise.configs:
        for source in (lesson_source, exercise.solution_source()):
            values, info = uniforms_after(renderer, exercise, source, config)
            M = shadow_matrix(info["light"]["position"], info["plane"])
            assert np.allclose(matrix(info["shadowMatrix"]), M, atol=1e-5)  # the lesson's own, in info() only
            for name, value in values.items():
                if isinstance(value, list) and len(value) == 16:
                    given = matrix(value)
                    assert not (np.allclose(given, M, atol=1e-4) or np.allclose(given.T, M, atol=1e-4)), name
            if source == lesson_source:
                assert values["shadowMatrix"] == [0.0] * 16
            else:
                assert np.allclose(values["lightPosition"], info["light"]["position"])
                assert np.allclose(values["plane"], info["plane"])
