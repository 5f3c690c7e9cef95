"""The projective-rays exercise in numpy: the shadows a shadow object cannot draw.

The solution's `phong.frag`, drawn by the real grader's page in the projective-shadows
lesson (with shadowAlpha 0, so the lesson's own shadow objects add nothing), gives every
point the light's visibility by a segment to the light against the five casters. The
oracle shades the lesson's scene with the exact shadow ray (`segment_crossings` against
the analytic boxes and sphere) and runs the lesson's draw order through the modelled
pipeline: the images must agree away from edges. On the floor, the same rays are the
lesson's formula (2) shadows; on the ball and the L's base they are what formula (2)
cannot give.
"""

from __future__ import annotations

import numpy as np
import pytest

from server.exercises.exercise import load_exercises
from server.grading.renderer import SOLUTION_TIMEOUT
from tests.grading_cases import grading_cases
from tests.oracle.pipeline import Draw, Scene, to_bytes
from tests.oracle.projective_shadows import add_projective_shadows, casters, projective_draws
from tests.oracle.rays import matrix, nearest_hit, segment_crossings

EXERCISE = load_exercises()["projective-rays"]
TOLERANCE = 2
# The page's ball is 64 × 32 flat quads inside the oracle's round one: a few pixels of the
# cube's shadow edge on it may fall on the other side of a pixel centre (0 to 3 here).
EDGE_PIXELS = 12
# The configurations where the floating cube's shadow falls on the ball: [1] and [4].
ON_THE_BALL = (0, 3)


def ray_traced_draws(scene: Scene, params: dict, visible) -> list[Draw]:
    """The lesson's draw() with no shadow object, each lit surface's light scaled by `visible`."""
    return [Draw(draw.name, stencil=draw.stencil, colour=draw.colour, visibility=None if draw.colour else visible)
            for draw in projective_draws(scene, params) if not draw.name.startswith("shadow:")]


def off_pixels(expected: np.ndarray, actual: np.ndarray, mask: np.ndarray) -> int:
    return int((np.abs(expected - actual).max(axis=2)[mask] > TOLERANCE).sum())


@pytest.mark.parametrize("case", range(len(grading_cases(EXERCISE))))
def test_the_solutions_shadows_are_the_rays_to_the_light(renderer, case):
    config, size = grading_cases(EXERCISE)[case]
    assert config["shadowAlpha"] == 0.0, "the lesson's own shadow objects must add nothing"
    render_ = renderer.render(EXERCISE, EXERCISE.solution_source(), config, SOLUTION_TIMEOUT, size=size)
    assert render_.image is not None, render_.log
    page = renderer.page(EXERCISE)
    info = page.evaluate("() => window.demo.info()")
    params = page.evaluate("() => window.demo.params")
    # The student's program got the light and the casters' models, as info() has them.
    uniforms = page.evaluate("() => demo.shaderUniforms()")
    assert np.allclose(uniforms["lightPosition"], info["light"]["position"])
    models = {obj["name"]: obj["model"] for obj in casters(info)}
    for uniform, name in (("column", "column"), ("post", "l-post"), ("base", "l-base"), ("cube", "cube"), ("ball", "sphere")):
        assert np.allclose(matrix(uniforms[uniform]), matrix(models[name])), uniform

    actual = render_.image[..., :3].astype(np.int32)
    scene = Scene(info)
    light = np.asarray(info["light"]["position"], dtype=np.float64)
    visible = lambda points: (segment_crossings(points, light, casters(info)) == 0).astype(np.float64)  # noqa: E731
    expected = to_bytes(scene.render(ray_traced_draws(scene, params, visible), info["background"]))
    unshadowed = to_bytes(scene.render(ray_traced_draws(scene, params, None), info["background"]))
    inside = scene.interior(margin=1)
    shadowed = inside & (np.abs(expected - unshadowed).max(axis=2) > TOLERANCE)
    assert shadowed.sum() > 300, "the configuration must show shadows"
    bad = off_pixels(expected, actual, inside)
    assert bad <= EDGE_PIXELS, f"{bad} pixels off by more than {TOLERANCE}/255"
    # The test can fail: without shadows, every shadowed pixel is off.
    assert off_pixels(unshadowed, actual, inside) >= shadowed.sum() - EDGE_PIXELS

    names = [obj["name"] for obj in info["objects"]]
    _, nearest, _ = nearest_hit(scene.hits, names)
    seen = lambda name: inside & (nearest == names.index(name)).reshape(inside.shape)  # noqa: E731
    if case in ON_THE_BALL:  # what formula (2) cannot draw: a shadow on the round ball
        assert (shadowed & seen("sphere")).sum() > 50
    # On the floor the rays draw formula (2)'s shadows: the pixels the lesson's shadow
    # objects cover are the floor's shadowed ones.
    projected = Scene(info)
    add_projective_shadows(projected)
    on_floor = seen("floor")
    covered = np.zeros(inside.shape, dtype=bool)
    for name in (name for name in projected.hits if name.startswith("shadow:")):
        covered |= projected.hits[name][0].valid.reshape(inside.shape)
    floor_shadow = on_floor & (np.abs(actual - unshadowed).max(axis=2) > TOLERANCE)
    assert (floor_shadow != (covered & on_floor)).sum() <= EDGE_PIXELS
