"""The SSAO lesson's ray-traced reference (server/references/ambient_occlusion.py) against cases
with a known answer, and its primary visibility against the tests' own oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest

import server.references.ambient_occlusion as ao
from server.references.ambient_occlusion import accessibility
from server.references.ray_scene import (
    DEFAULT_CAMERA,
    Scene,
    SceneObject,
    column_major,
    model_matrix,
    orbit_camera,
    primary_hits,
    stratified_square,
)
from tests.oracle.rays import camera_rays, hit_object, nearest_hit

RADIUS = 0.5
# A plane this large is infinite for rays of length RADIUS from points near its centre.
HUGE = 1e4
POINTS = 2000  # per configuration: the mean's standard error is then about 0.0006
# The estimate of one point (64 stratified rays) has a standard deviation of about
# 0.026 where the answer is not 0 or 1 (measured); averaged over POINTS independent
# points its standard error is 0.026 / √2000 ≈ 0.0006, so 0.004 is over 6σ, while
# uniform instead of cosine-weighted directions would be off by up to 0.055.
TOLERANCE = 0.004


def plane(name: str, rotate=(0, 0, 0), translate=(0, 0, 0)) -> SceneObject:
    return SceneObject(name, "plane", model_matrix(translate, rotate, (HUGE, 1, HUGE)))


FLOOR = plane("floor")  # y = 0, facing +Y
WALL_X = plane("wallX", rotate=(0, 0, -90))  # x = 0, facing +X
WALL_Z = plane("wallZ", rotate=(90, 0, 0))  # z = 0, facing +Z


def floor_points(x: float, z: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """POINTS points on the floor at distance x from the wall x = 0 (and z from z = 0, or
    spread along z), with the floor's normal."""
    zs = np.full(POINTS, z) if z is not None else np.random.default_rng(7).uniform(-5, 5, POINTS)
    return np.c_[np.full(POINTS, x), np.zeros(POINTS), zs], np.tile([0.0, 1.0, 0.0], (POINTS, 1))


def segment(c: float) -> float:
    """Area of the part x < −c of the unit disk (0 <= c <= 1)."""
    return math.acos(c) - c * math.sqrt(1 - c * c)


def test_the_walls_are_where_the_scene_file_says():
    """model = T · Rx · Ry · Rz · S, as gl-matrix builds it: the scene's walls stand on the
    floor, face into the room, and meet at the back-left corner."""
    objects = {obj.name: obj for obj in ao.load_scene().objects}
    np.testing.assert_allclose(objects["backWall"].bounds, [[-2.5, 0, -2.5], [3.5, 2.5, -2.5]], atol=1e-12)
    np.testing.assert_allclose(objects["leftWall"].bounds, [[-2.5, 0, -2.5], [-2.5, 2.5, 3.5]], atol=1e-12)
    np.testing.assert_allclose(objects["floor"].bounds, [[-2.5, 0, -2.5], [3.5, 0, 3.5]], atol=1e-12)
    np.testing.assert_allclose(objects["backWall"].model[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(objects["leftWall"].model[:3, :3] @ [0, 1, 0], [1, 0, 0], atol=1e-12)
    # A rotation about Y before the one about Z: the crease's tilt is about the world Z axis.
    crease = objects["creaseRight"].model[:3, :3]
    np.testing.assert_allclose(crease @ [1, 0, 0] / 1.1, [math.cos(math.radians(35)), math.sin(math.radians(35)), 0])


@pytest.mark.parametrize("rotate", [(0, 0, 0), (30, 0, 50), (180, 0, 0), (-70, 20, 10)])
def test_a_point_on_an_infinite_open_plane_is_not_occluded(rotate):
    """Nothing but the plane itself, on either of its sides, in any orientation: A = 1 exactly."""
    model = model_matrix((0.3, -1, 2), rotate, (HUGE, 1, HUGE))
    scene = Scene([SceneObject("plane", "plane", model)])
    rng = np.random.default_rng(1)
    local = np.c_[rng.uniform(-5, 5, 500), np.zeros(500), rng.uniform(-5, 5, 500)] / [HUGE, 1, HUGE]
    points = local @ model[:3, :3].T + model[:3, 3]
    normal = model[:3, :3] @ [0, 1, 0] / np.linalg.norm(model[:3, :3] @ [0, 1, 0])
    for side in (1, -1):
        assert np.all(accessibility(scene, points, np.tile(side * normal, (500, 1)), RADIUS) == 1.0)


@pytest.mark.parametrize("c", [0.02, 0.25, 0.5, 0.75, 0.95, 1.0, 1.3])
def test_floor_beside_a_wall_matches_the_disk_segment(c):
    """A point on the floor y = 0 at distance h from the wall x = 0 (the inside corner of two
    perpendicular planes), radius r, c = h / r.

    Cosine-weighted directions by Malley's method: a point (ω_x, ω_z) uniform on the unit
    disk, lifted to ω_y = √(1 − ω_x² − ω_z²). The ray p + t·ω meets the wall where
    h + t·ω_x = 0, that is at t = h / (−ω_x) when ω_x < 0; it is blocked when t < r, i.e.
    when ω_x < −h / r = −c. The blocked fraction is the share of the disk with x < −c: the
    circular segment of area arccos c − c·√(1 − c²), over the disk's π. So

        A = 1 − (arccos c − c·√(1 − c²)) / π,

    1/2 at the corner line (c → 0) and exactly 1 for h >= r (the wall is out of reach).
    Tolerance: TOLERANCE, above."""
    points, normals = floor_points(c * RADIUS)
    values = accessibility(Scene([FLOOR, WALL_X]), points, normals, RADIUS)
    expected = 1 - segment(min(c, 1.0)) / math.pi
    assert abs(values.mean() - expected) < TOLERANCE, (values.mean(), expected)
    if c >= 1:
        assert np.all(values == 1.0)


def corner_quadrant(a: float, b: float) -> float:
    """Area of {x > a, z > b} inside the unit disk, from ∫ (√(1 − x²) − b) dx over
    a <= x <= √(1 − b²), with ∫ √(1 − x²) dx = (x·√(1 − x²) + arcsin x) / 2."""
    if a * a + b * b >= 1:
        return 0.0
    end = math.sqrt(1 - b * b)
    primitive = lambda x: (x * math.sqrt(1 - x * x) + math.asin(x)) / 2  # noqa: E731
    return primitive(end) - primitive(a) - b * (end - a)


@pytest.mark.parametrize("a, b", [(0.02, 0.02), (0.2, 0.6), (0.5, 0.5), (0.3, 0.9), (0.8, 0.7)])
def test_floor_in_the_corner_of_two_walls_matches_the_disk(a, b):
    """The inside corner of three perpendicular planes: the floor y = 0 and the walls x = 0
    and z = 0, a floor point at x = a·r, z = b·r. As in the one-wall case, a ray is blocked
    by the first wall when ω_x < −a and by the second when ω_z < −b (the walls are
    unbounded). The blocked share of the disk is the union of the two segments:
    (S(a) + S(b) − Q) / π, where S(c) = arccos c − c·√(1 − c²) and Q is the area of
    {x < −a, z < −b} inside the disk, by symmetry that of {x > a, z > b} (corner_quadrant).
    At the very corner (a = b = 0): S = π/2 each and Q = π/4, so A = 1 − 3/4 = 1/4."""
    points, normals = floor_points(a * RADIUS, b * RADIUS)
    values = accessibility(Scene([FLOOR, WALL_X, WALL_Z]), points, normals, RADIUS)
    expected = 1 - (segment(a) + segment(b) - corner_quadrant(a, b)) / math.pi
    assert abs(values.mean() - expected) < TOLERANCE, (values.mean(), expected)
    assert abs(1 - (2 * segment(0) - corner_quadrant(0, 0)) / math.pi - 0.25) < 1e-12


def default_view(width: int, height: int) -> tuple[list[float], list[float]]:
    return orbit_camera(**DEFAULT_CAMERA, aspect=width / height)


def test_primary_hits_agree_with_the_oracle_on_the_default_view():
    """Which object every pixel sees, against tests/oracle/rays.py's own rays and intersections;
    each point projects back to its pixel centre and lies on its object's surface."""
    width, height = 96, 64
    view, projection = default_view(width, height)
    scene = ao.load_scene()
    surface = primary_hits(scene, view, projection, width, height)

    rays = camera_rays(view, projection, [0, 0, width, height])
    hits = {obj.name: hit_object(obj.shape, obj.model, rays) for obj in scene.objects}
    _, which, _ = nearest_hit(hits)
    assert np.array_equal(surface.objects, which)

    names = [obj.name for obj in scene.objects]
    centre = (height // 2) * width + width // 2
    assert names[surface.objects[centre]] == "block"  # the view's target line runs into the block
    seen = surface.objects >= 0
    clip = np.c_[surface.points[seen], np.ones(seen.sum())] @ (column_major(projection) @ column_major(view)).T
    pixel_x = (clip[:, 0] / clip[:, 3] + 1) / 2 * width
    pixel_y = (1 - clip[:, 1] / clip[:, 3]) / 2 * height
    rows, columns = np.divmod(np.flatnonzero(seen), width)
    np.testing.assert_allclose(pixel_x, columns + 0.5, atol=1e-6)
    np.testing.assert_allclose(pixel_y, rows + 0.5, atol=1e-6)
    for index, obj in enumerate(scene.objects):
        mine = surface.objects[seen] == index
        local = np.c_[surface.points[seen][mine], np.ones(mine.sum())] @ obj.inverse.T
        if obj.shape == "cube":
            np.testing.assert_allclose(np.abs(local[:, :3]).max(axis=1), 0.5, atol=1e-9)
        elif obj.shape == "sphere":
            np.testing.assert_allclose(np.linalg.norm(local[:, :3], axis=1), 0.5, atol=1e-9)
        else:
            np.testing.assert_allclose(local[:, 1], 0, atol=1e-9)
    towards_eye = np.linalg.inv(column_major(view))[:3, 3] - surface.points[seen]
    assert np.all((surface.normals[seen] * towards_eye).sum(axis=1) > 0)
    np.testing.assert_allclose(np.linalg.norm(surface.normals[seen], axis=1), 1)


def test_culling_and_chunking_change_nothing(monkeypatch):
    """Testing every object for every point, in other chunks, gives the same values: the
    culling by bounding box and the skipped own surface only save time."""
    width, height = 48, 32
    scene = ao.load_scene()
    surface = primary_hits(scene, *default_view(width, height), width, height)
    seen = surface.objects >= 0
    points, normals = surface.points[seen], surface.normals[seen]
    culled = accessibility(scene, points, normals, RADIUS, own=surface.objects[seen])
    monkeypatch.setattr(ao, "CHUNK", 100)
    monkeypatch.setattr(SceneObject, "distance_to_bounds", lambda self, points: np.zeros(len(points)))
    assert np.array_equal(accessibility(scene, points, normals, RADIUS), culled)
    assert culled.min() < 0.5 and np.median(culled) > 0.9  # both corners and open floor are in view


def test_ray_traced_image_of_the_default_view():
    """Grey round(255·A) with alpha 255 on surfaces, transparent black on the background;
    the open floor in front is unoccluded, and the floor at the foot of the back wall has
    the one-wall value for its distance h to the wall (one point: its 64 rays have a
    standard deviation of about 0.026, hence ±0.1)."""
    width, height = 96, 64
    view, projection = default_view(width, height)
    scene = ao.load_scene()
    image = ao.ray_traced_image(scene, view, projection, width, height, RADIUS)
    surface = primary_hits(scene, view, projection, width, height)
    assert image.shape == (height, width, 4) and image.dtype == np.uint8
    background = (surface.objects < 0).reshape(height, width)
    assert np.array_equal(image[..., 3] == 0, background) and np.all(image[background] == 0)
    assert np.array_equal(image[..., 0], image[..., 1]) and np.array_equal(image[..., 0], image[..., 2])

    def pixel_at(point) -> tuple[int, int]:
        clip = (column_major(projection) @ column_major(view)) @ [*point, 1]
        return int((1 - clip[1] / clip[3]) / 2 * height), int((clip[0] / clip[3] + 1) / 2 * width)

    names = [obj.name for obj in scene.objects]
    open_floor, by_the_wall = pixel_at((2.0, 0.0, 2.5)), pixel_at((0.5, 0.0, -2.45))
    assert image[open_floor][0] == 255
    index = by_the_wall[0] * width + by_the_wall[1]
    assert names[surface.objects[index]] == "floor"
    h = surface.points[index][2] + 2.5
    assert h < RADIUS and abs(image[by_the_wall][0] / 255 - (1 - segment(h / RADIUS) / math.pi)) < 0.1


def test_hemisphere_directions_are_unit_and_cosine_weighted():
    """For any normal: unit directions on its side, with E[cos θ] = ∫ cos θ · (cos θ / π) dω
    = 2/3 under the cosine weighting (1/2 under a uniform one)."""
    rng = np.random.default_rng(5)
    normals = rng.normal(size=(3000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals[:2] = [[0, 0, -1], [0, 0, 1]]  # where a tangent frame is most easily lost
    square = (stratified_square(ao.RAYS, 3)[None] + rng.random((3000, 1, 2))) % 1.0
    directions = ao.hemisphere_directions(normals, square)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=2), 1, atol=1e-12)
    cosines = (directions * normals[:, None]).sum(axis=2)
    assert cosines.min() >= 0 and abs(cosines.mean() - 2 / 3) < 0.002
