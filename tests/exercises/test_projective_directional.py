"""The projective-shadows lesson's directional light and the projective-directional exercise, in numpy.

A directional light is the light at infinity, the homogeneous point (l, 0) with
l = (lightX, lightY, lightZ) towards it. The lesson lights the scene from l (Phong with
one direction) and draws no shadow of its own: its matrix is the open exercise's. The
exercise's solution, drawn by the real grader's page in the lesson, must put each
caster's shadow where the line through each point parallel to l meets the floor's plane:
the oracle builds those shadows from exact rays along l against the casters and runs the
lesson's draw order through the modelled pipeline (tests/oracle/pipeline.py). Only
pixels away from edges are compared: ±2/255 where the model is exact.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from server.exercises.exercise import load_exercises
from server.grading.renderer import SOLUTION_TIMEOUT
from tests.grading_cases import grading_cases
from tests.oracle.pipeline import Draw, Scene, to_bytes
from tests.oracle.projective_shadows import add_projective_shadows, add_shadow_surfaces, projective_draws, shadow_matrix
from tests.oracle.rays import matrix

SLUG = "projective-shadows"
EXERCISE = load_exercises()["projective-directional"]
TOLERANCE = 2
# Far enough along l to leave every caster behind: the segment is the ray to the light at infinity.
BEYOND_THE_SCENE = 50.0


def project_along(points: np.ndarray, direction, plane) -> np.ndarray:
    """Where the line through each point parallel to `direction` meets the plane N·x + d = 0."""
    normal, d = np.asarray(plane[:3], dtype=np.float64), plane[3]
    direction = np.asarray(direction, dtype=np.float64)
    return points - ((points @ normal + d) / (direction @ normal))[:, None] * direction


def add_directional_shadows(scene: Scene) -> list[str]:
    """One shadow object per caster, flattened onto info()["plane"] along the light's
    direction: the plane points whose ray towards the light crosses the caster. As for a
    point light (tests/oracle/projective_shadows.py), each box covers them twice, and
    seen from the light's side of the plane (N·l > 0 there) the first layer is front-facing."""
    towards = np.asarray(scene.info["light"]["direction"], dtype=np.float64)
    towards /= np.linalg.norm(towards)
    normal = np.asarray(scene.info["plane"][:3])
    return add_shadow_surfaces(scene, lambda points: points + BEYOND_THE_SCENE * towards, np.sign(towards @ normal))


def lit_draws(scene: Scene, params: dict) -> list[Draw]:
    """The lesson's draw() without a shadow object: what it shows for a directional light itself."""
    return [draw for draw in projective_draws(scene, params) if not draw.name.startswith("shadow:")]


def render(scene: Scene, draws: list[Draw]) -> np.ndarray:
    return to_bytes(scene.render(draws, scene.info["background"]))


def off_pixels(expected: np.ndarray, actual: np.ndarray, mask: np.ndarray) -> int:
    return int((np.abs(expected - actual).max(axis=2)[mask] > TOLERANCE).sum())


def visible_shadow(scene: Scene, params: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The oracle's image with the shadows, without them, and the interior pixels where they differ."""
    with_shadows = render(scene, projective_draws(scene, params))
    without = render(scene, lit_draws(scene, params))
    differ = scene.interior(margin=1) & (np.abs(with_shadows - without).max(axis=2) > TOLERANCE)
    return with_shadows, without, differ


def test_the_projection_along_l_is_formula_two_with_w_zero():
    """The oracle's own geometry: the lecture's matrix with the light (l, 0) moves every point
    along l onto the plane, and the point light at l (w = 1) does not."""
    rng = np.random.default_rng(16)
    for _ in range(8):
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        plane = np.array([*normal, rng.uniform(-1, 1)])
        direction = rng.uniform(-4, 4, size=3)
        direction += (1.0 - direction @ normal) * normal  # N·l ≥ 1: the light on N's side
        L = np.append(direction, 0.0)
        M = (plane @ L) * np.eye(4) - np.outer(L, plane)
        points = rng.uniform(-3, 3, size=(20, 3))
        image = np.c_[points, np.ones(20)] @ M.T
        assert (image[:, 3] > 0).all(), "w = N·l, positive"
        image = image[:, :3] / image[:, 3:]
        assert np.allclose(image, project_along(points, direction, plane), atol=1e-9)
        assert np.abs(image @ plane[:3] + plane[3]).max() < 1e-9
        assert np.allclose(np.cross(image - points, direction), 0, atol=1e-9), "moved along l"
        point_light = np.c_[points, np.ones(20)] @ shadow_matrix(direction, plane).T
        assert not np.allclose(point_light[:, :3] / point_light[:, 3:], image, atol=1e-2)


def test_a_directional_light_lights_from_its_direction_and_the_lesson_draws_no_shadow(demo_page):
    params = {"lightType": "directional", "lightX": 0.5, "lightY": 2.6, "lightZ": -4.5, "floorTiltZ": 8.0, "floorHeight": -0.3}
    demo_page.open(SLUG, params)
    info = demo_page.info()
    assert info["light"]["direction"] == info["light"]["position"] == [0.5, 2.6, -4.5]
    assert info["shadowMatrix"] == [0] * 16, "the lesson has no directional matrix: it draws with zeros"
    actual = demo_page.snapshot()[..., :3].astype(np.int32)
    scene = Scene(info)
    inside = scene.interior(margin=1)
    assert off_pixels(render(scene, lit_draws(scene, demo_page.params())), actual, inside) == 0
    # Lit from the direction, not from a point at the marker: that oracle rejects the image.
    point_lit = Scene({**info, "light": {key: value for key, value in info["light"].items() if key != "direction"}})
    assert off_pixels(render(point_lit, lit_draws(point_lit, demo_page.params())), actual, inside) > 2000
    # The shadow it does not draw would be there: the parallel projection covers the floor.
    add_directional_shadows(scene)
    assert visible_shadow(scene, demo_page.params())[2].sum() > 1000
    # What the page shows of M is question marks, and the status says why.
    page = demo_page.page
    shown = page.locator("#formula-live").get_attribute("data-shown")
    assert shown.count("?") == 16 and not re.search(r"\d\.\d\d", shown)
    assert page.locator("#demo-status").inner_text().strip()
    demo_page.set(lightType="point")
    assert "direction" not in demo_page.info()["light"] and page.locator("#demo-status").inner_text().strip() == ""


@pytest.mark.parametrize("case", range(len(grading_cases(EXERCISE))))
def test_the_solutions_shadows_are_the_projection_along_the_direction(renderer, case):
    config, size = grading_cases(EXERCISE)[case]
    render_ = renderer.render(EXERCISE, EXERCISE.solution_source(), config, SOLUTION_TIMEOUT, size=size)
    assert render_.image is not None, render_.log
    page = renderer.page(EXERCISE)
    info = page.evaluate("() => window.demo.info()")
    params = page.evaluate("() => window.demo.params")
    light = info["light"]
    assert light["direction"] == [config["lightX"], config["lightY"], config["lightZ"]]
    # The student's program got l and the plane, and no matrix that is the answer.
    uniforms = page.evaluate("() => demo.shaderUniforms()")
    assert np.allclose(uniforms["lightDirection"], light["direction"]) and np.allclose(uniforms["plane"], info["plane"])
    L = np.append(light["direction"], 0.0)
    M = (np.asarray(info["plane"]) @ L) * np.eye(4) - np.outer(L, info["plane"])
    for name, value in uniforms.items():
        if isinstance(value, list) and len(value) == 16:
            given = matrix(value)
            assert not any(np.allclose(given, k * M, atol=1e-4) for k in (1, 1 / (L[:3] @ info["plane"][:3]))), name

    actual = render_.image[..., :3].astype(np.int32)
    scene = Scene(info)
    add_directional_shadows(scene)
    inside = scene.interior(margin=1)
    expected, unshadowed, shadowed = visible_shadow(scene, params)
    assert shadowed.sum() > 150, "the configuration must show a shadow on the floor"
    # A handful of single pixels on the edges of the slanted projections may fall on the
    # other side of a pixel centre than the oracle's exact ones.
    bad = off_pixels(expected, actual, inside)
    assert bad <= 8, f"{bad} pixels off by more than {TOLERANCE}/255"
    # The test can fail: no shadow at all, or the point light at l (w = 1), are other images.
    assert off_pixels(unshadowed, actual, inside) >= shadowed.sum() - 8
    as_point = Scene(info)
    add_projective_shadows(as_point)  # from light.position, which is l
    assert off_pixels(render(as_point, projective_draws(as_point, params)), actual, inside) > 100
