"""The shadow-mapping lesson's ground truth (server/references/area_light.py) against cases with a
known answer: a square light seen whole, not at all, cut by a straight edge (the
penumbra), hidden in part by the point's own surface, shrunk to a point light, and the
scene file placed as the page places it."""

from __future__ import annotations

import math

import numpy as np
import pytest

import server.references.area_light as al
from server.lessons.catalog import DEMOS_BY_SLUG
from server.references.area_light import LitScene, light_axes, visibility, visibility_image
from server.references.ray_scene import DEFAULT_CAMERA, SceneObject, model_matrix, orbit_camera, primary_hits
from tests.oracle.rays import segment_crossings

# A plane this large is infinite for every ray here.
HUGE = 1e4
POINTS = 200  # per position: the mean's standard error is then below 0.0006
UP = np.array([0.0, 1.0, 0.0])


def huge_plane(name: str, translate=(0, 0, 0)) -> SceneObject:
    return SceneObject(name, "plane", model_matrix(translate, (0, 0, 0), (HUGE, 1, HUGE)))


FLOOR = huge_plane("floor")


def floor_points(x: float, spread: float = 5.0) -> tuple[np.ndarray, np.ndarray]:
    """POINTS points on the floor y = 0 at this x, spread along z, with the floor's normal."""
    zs = np.random.default_rng(3).uniform(-spread, spread, POINTS)
    return np.c_[np.full(POINTS, x), np.zeros(POINTS), zs], np.tile(UP, (POINTS, 1))


def overhead_light(x: float, height: float) -> tuple[tuple[float, float, float], np.ndarray]:
    """A light at (x, height, 0) looking straight down: its square is horizontal, its sides
    along x and z."""
    return (x, height, 0.0), np.array([x, 0.0, 0.0])


def test_a_point_with_nothing_in_the_way_sees_the_whole_light():
    position, target = overhead_light(0.3, 4.0)
    scene = LitScene([FLOOR, SceneObject("ball", "sphere", model_matrix((5, 1, 5), (0, 0, 0), (1, 1, 1)))], target)
    points, normals = floor_points(0.0)
    assert np.all(visibility(scene, points, normals, position, 1.0) == 1.0)


def test_a_point_under_a_wide_box_is_in_its_umbra():
    """A box wider than the light, halfway up, right above the points: every shadow ray meets it."""
    position, target = overhead_light(0.0, 4.0)
    roof = SceneObject("roof", "cube", model_matrix((0, 2, 0), (0, 0, 0), (30, 0.2, 30)))
    points, normals = floor_points(0.0)
    assert np.all(visibility(LitScene([FLOOR, roof], target), points, normals, position, 1.0) == 0.0)


LIGHT_HEIGHT, EDGE_HEIGHT, LIGHT_SIDE = 4.0, 1.0, 1.0


def edge_visibility(p: float) -> float:
    """The floor point (p, 0, z) under the half-plane x < 0 at height h_o, and the square light
    of side s centred at (0, h_L, 0), horizontal. The shadow ray to the light's point
    (l_x, h_L, l_z) is at height h_o when x = p + (l_x − p)·h_o/h_L, so it is blocked when
    that is < 0, i.e. when l_x < −p·(h_L − h_o)/h_o, whatever l_z: the visible part of the
    light is the strip l_x ≥ −p·(h_L − h_o)/h_o of the square [−s/2, s/2]², and

        visibility = clamp((s/2 + p·(h_L − h_o)/h_o) / s, 0, 1),

    linear across the penumbra −s·h_o/(2(h_L − h_o)) < p < s·h_o/(2(h_L − h_o))."""
    scale = (LIGHT_HEIGHT - EDGE_HEIGHT) / EDGE_HEIGHT
    return min(max((LIGHT_SIDE / 2 + p * scale) / LIGHT_SIDE, 0.0), 1.0)


@pytest.mark.parametrize("p", [-0.5, -0.2, -0.15, -0.1, -0.05, 0.0, 0.04, 0.1, 0.15, 0.2, 0.5])
def test_the_penumbra_of_a_straight_edge_is_linear(p):
    """Tolerances: the light's 16 × 16 strata are 16 columns along l_x (shifted per point),
    of which the edge cuts one: the others are wholly seen or wholly hidden, so one point
    is off by less than that column's 16 samples, 1/16. Over POINTS points the mean's
    standard error is below √(16 · 1/4) / 256 / √200 ≈ 0.0006: 0.004 is over 6σ. Outside
    the penumbra the answer is exact."""
    position, target = overhead_light(0.0, LIGHT_HEIGHT)
    edge = huge_plane("edge", translate=(-HUGE / 2, EDGE_HEIGHT, 0))  # x from −HUGE to 0
    points, normals = floor_points(p)
    values = visibility(LitScene([FLOOR, edge], target), points, normals, position, LIGHT_SIDE)
    expected = edge_visibility(p)
    assert np.all(np.abs(values - expected) < 1 / 16), (values.min(), values.max(), expected)
    assert abs(values.mean() - expected) < 0.004, (values.mean(), expected)
    if expected in (0.0, 1.0):
        assert np.all(values == expected)


def test_the_penumbra_is_symmetric():
    """A ball on the axis of a horizontal light, points mirrored across the plane x = 0 (the
    light's square is symmetric in it): the same visibility on average, within the
    standard error of two means of POINTS points (0.004 is over 5σ)."""
    position, target = overhead_light(0.0, 4.0)
    scene = LitScene([FLOOR, SceneObject("ball", "sphere", model_matrix((0, 1.5, 0), (0, 0, 0), (1.2, 1.2, 1.2)))],
                     target)
    for x in (0.7, 0.95, 1.2):
        left, right = (visibility(scene, *floor_points(side * x, spread=0.3), position, 1.5) for side in (-1, 1))
        assert 0.05 < right.mean() < 0.95  # in the penumbra
        assert abs(left.mean() - right.mean()) < 0.004, (x, left.mean(), right.mean())


def test_the_points_own_surface_hides_the_light_below_its_tangent_plane():
    """A vertical square light whose centre is a quarter of its side above the floor's level:
    the floor (the points' own plane) hides the quarter of it below y = 0, from every
    floor point (the rows of strata are horizontal: one is cut, so ±1/16 per point)."""
    side = 2.0
    position, target = (6.0, side / 4, 0.0), np.array([0.0, side / 4, 0.0])
    points, normals = floor_points(0.0, spread=1.0)
    values = visibility(LitScene([FLOOR], target), points, normals, position, side)
    assert np.all(np.abs(values - 0.75) < 1 / 16) and abs(values.mean() - 0.75) < 0.004, values.mean()


def test_a_surface_facing_away_from_the_light_sees_none_of_it():
    """N·L ≤ 0 is 0, though nothing is in the way: the floor's underside, and a wall edge-on."""
    position, target = overhead_light(0.0, 4.0)
    points, normals = floor_points(0.0)
    scene = LitScene([], target)
    assert np.all(visibility(scene, points, -normals, position, 1.0) == 0.0)
    assert np.all(visibility(scene, points + [0, 4, 0], np.tile([1.0, 0, 0], (POINTS, 1)), position, 1.0) == 0.0)


def test_the_light_faces_its_target_as_the_light_camera_does():
    """Its sides are lookAt's right and up: horizontal right for a light off the vertical,
    and −Z as up straight above the target (shadow-mapping.js's lightCamera)."""
    position, target = np.array(al.DEFAULT_LIGHT), al.load_scene().target
    right, up = light_axes(position, target)
    towards = (target - position) / np.linalg.norm(target - position)
    np.testing.assert_allclose([right @ right, up @ up, right @ up, right @ towards, up @ towards], [1, 1, 0, 0, 0],
                               atol=1e-12)
    assert abs(right[1]) < 1e-12 and up[1] > 0
    np.testing.assert_allclose(np.cross(right, up), -towards, atol=1e-12)  # a right-handed camera looking at it
    right, up = light_axes((0.0, 5.0, 0.0), (0.0, 0.5, 0.0))
    np.testing.assert_allclose([right, up], [[1, 0, 0], [0, 0, -1]], atol=1e-12)


def default_view(width: int, height: int) -> tuple[list[float], list[float]]:
    return orbit_camera(**DEFAULT_CAMERA, aspect=width / height)


def test_a_small_light_casts_the_point_lights_hard_shadow():
    """A light of side 10⁻⁴ in the lesson's scene: every pixel sees all of it or none, and which,
    is the exact shadow ray to its centre (tests/oracle/rays.py) on the surfaces facing it.
    Only pixels whose point lies within a hair of a shadow's edge may differ."""
    width, height = 96, 64
    view, projection = default_view(width, height)
    scene = al.load_scene()
    values = visibility_image(scene, view, projection, width, height, al.DEFAULT_LIGHT, 1e-4).ravel()
    surface = primary_hits(scene, view, projection, width, height)
    seen = surface.objects >= 0
    objects = [{"shape": obj.shape, "model": obj.model.T.ravel().tolist()} for obj in scene.objects]
    points, normals = surface.points[seen], surface.normals[seen]
    unblocked = segment_crossings(points + al.EPSILON * normals, np.array(al.DEFAULT_LIGHT), objects) == 0
    facing = (normals * (np.array(al.DEFAULT_LIGHT) - points)).sum(axis=1) > 0
    hard = (unblocked & facing).astype(float)
    assert np.isin(values[seen], (0.0, 1.0)).mean() > 0.998
    assert (values[seen] != hard).sum() <= 3 and 0.1 < hard.mean() < 0.95  # both light and shadow in view


def test_the_background_is_nan_and_the_surfaces_in_range():
    width, height = 48, 32
    view, projection = default_view(width, height)
    scene = al.load_scene()
    values = visibility_image(scene, view, projection, width, height, al.DEFAULT_LIGHT, al.DEFAULT_LIGHT_SIZE)
    background = (primary_hits(scene, view, projection, width, height).objects < 0).reshape(height, width)
    assert values.shape == (height, width) and background.any() and not background.all()
    assert np.array_equal(np.isnan(values), background)
    assert values[~background].min() >= 0 and values[~background].max() <= 1
    assert ((values > 0) & (values < 1)).any()  # penumbrae


def test_culling_and_chunking_change_nothing(monkeypatch):
    """Every shape tested for every point, in other chunks, gives the same values: the
    culling by bounding boxes only saves time."""
    width, height = 48, 32
    view, projection = default_view(width, height)
    scene = al.load_scene()
    culled = visibility_image(scene, view, projection, width, height, al.DEFAULT_LIGHT, 1.0)
    monkeypatch.setattr(al, "CHUNK", 100)
    for obj in scene.objects:
        obj.bounds = np.array([[-np.inf] * 3, [np.inf] * 3])
    assert np.array_equal(visibility_image(scene, view, projection, width, height, al.DEFAULT_LIGHT, 1.0), culled,
                          equal_nan=True)


def test_the_scene_file_places_the_objects_as_the_page_does():
    """shadow-mapping.js's placed(): T · Ry(yaw) · Rx(pitch) · S, which the file writes as
    rotationOrder "YXZ" where both angles are used (the board: yaw −30°, pitch 90°, a plane
    standing upright, its normal horizontal)."""
    objects = {obj.name: obj for obj in al.load_scene().objects}
    assert list(objects) == ["floor", "column", "block", "ball", "board"]
    yaw, pitch = math.radians(-30), math.radians(90)
    ry = np.array([[math.cos(yaw), 0, math.sin(yaw)], [0, 1, 0], [-math.sin(yaw), 0, math.cos(yaw)]])
    rx = np.array([[1, 0, 0], [0, math.cos(pitch), -math.sin(pitch)], [0, math.sin(pitch), math.cos(pitch)]])
    np.testing.assert_allclose(objects["board"].model[:3, :3], ry @ rx, atol=1e-15)
    np.testing.assert_allclose(objects["board"].model[:3, 3], [1.5, 0.5, 0.5])
    normal = objects["board"].model[:3, :3] @ [0, 1, 0]
    np.testing.assert_allclose(normal, [math.sin(yaw), 0, math.cos(yaw)], atol=1e-15)
    np.testing.assert_allclose(objects["floor"].bounds, [[-3, 0, -3], [3, 0, 3]])
    np.testing.assert_allclose(objects["column"].model[:3, 3], [-1.6, 1.0, -1.0])


def test_the_default_light_is_the_lessons():
    """The benchmark times DEFAULT_LIGHT and DEFAULT_LIGHT_SIZE: the lesson's defaults."""
    params = {param.name: param.default for param in DEMOS_BY_SLUG["shadow-mapping"].params}
    assert al.DEFAULT_LIGHT == (params["lightX"], params["lightY"], params["lightZ"])
    assert al.DEFAULT_LIGHT_SIZE == params["lightSize"]
