"""The scene model and ray casting that the server's ground truths share, in numpy.

A scene file (web/scenes/*.json, the one its page draws) places the course's shapes:
the unit cube, the unit square y = 0 and the sphere of radius 0.5. Here they are
analytic shapes: `span` says where rays enter and leave each one, `primary_hits` what
every pixel of the page's camera sees. Both references start from these:
server/references/ambient_occlusion.py (SSAO) and server/references/area_light.py (shadow mapping). The
page's default camera is here too (`orbit_camera`, DEFAULT_CAMERA), for the tests and
the benchmark.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import reduce
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

# The page's default view (web/js/core/camera.js and the catalog's yaw, pitch, distance).
DEFAULT_CAMERA = {"yaw": 35.0, "pitch": 28.0, "distance": 9.0}
DEFAULT_TARGET = (0.0, 0.6, 0.0)
FIELD_OF_VIEW = math.pi / 4
NEAR, FAR = 0.1, 100.0

Progress = Callable[[float], None]

# Each shape's extent in its own space: the unit cube, the unit square y = 0, the sphere of radius 0.5.
LOCAL_BOUNDS = {
    "cube": np.array([[-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]]),
    "sphere": np.array([[-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]]),
    "plane": np.array([[-0.5, 0.0, -0.5], [0.5, 0.0, 0.5]]),
}


def apply(matrix: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """matrix · v for every vector along the last axis. einsum, not `@`: for these tall,
    thin products BLAS spends more time spinning up its threads than multiplying."""
    return np.einsum("ij,...j->...i", matrix, vectors)


def rotation(axis: str, degrees: float) -> np.ndarray:
    """The 3×3 rotation about x, y or z (column vectors), as gl-matrix's rotateX/Y/Z."""
    angle = np.radians(degrees)
    c, s = np.cos(angle), np.sin(angle)
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def model_matrix(
    translate: Sequence[float], rotate: Sequence[float], scale: Sequence[float], order: str = "XYZ"
) -> np.ndarray:
    """T · R · S (degrees, column vectors), R the rotations about x, y, z multiplied in
    `order` (the scene file's rotationOrder): "XYZ" is gl-matrix's fromTranslation,
    rotateX, rotateY, rotateZ, scale, as web/js/core/scene.js's placement() builds it."""
    if sorted(order) != ["X", "Y", "Z"]:
        raise ValueError(f"rotationOrder must name X, Y and Z once each, not «{order}»")
    angles = dict(zip("XYZ", rotate))
    model = np.eye(4)
    model[:3, :3] = reduce(np.matmul, [rotation(axis, angles[axis]) for axis in order]) @ np.diag(
        np.asarray(scale, dtype=np.float64)
    )
    model[:3, 3] = translate
    return model


@dataclass
class SceneObject:
    name: str
    shape: str  # "cube", "plane" or "sphere"
    model: np.ndarray  # 4×4, column vectors
    inverse: np.ndarray = field(init=False)
    bounds: np.ndarray = field(init=False)  # world axis-aligned box, [min, max]

    def __post_init__(self) -> None:
        if self.shape not in LOCAL_BOUNDS:
            raise ValueError(f"object «{self.name}»: unknown shape «{self.shape}»")
        self.inverse = np.linalg.inv(self.model)
        low, high = LOCAL_BOUNDS[self.shape]
        corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1]) for z in (low[2], high[2])])
        world = apply(self.model[:3, :3], corners) + self.model[:3, 3]
        self.bounds = np.array([world.min(axis=0), world.max(axis=0)])

    def to_local(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rays in the shape's own space; directions are not renormalised, so t keeps its world meaning."""
        linear = self.inverse[:3, :3]
        return apply(linear, origins) + self.inverse[:3, 3], apply(linear, directions)

    def distance_to_bounds(self, points: np.ndarray) -> np.ndarray:
        gap = np.maximum(np.maximum(self.bounds[0] - points, points - self.bounds[1]), 0)
        return np.linalg.norm(gap, axis=-1)


@dataclass
class Scene:
    objects: list[SceneObject]


def objects_from(description: dict) -> list[SceneObject]:
    """The objects of a scene file's description, placed as the page places them."""
    return [
        SceneObject(item["name"], item["shape"], model_matrix(
            item["translate"], item["rotate"], item["scale"], item.get("rotationOrder", "XYZ")))
        for item in description["objects"]
    ]


def scene_from_json(data: bytes | str) -> Scene:
    return Scene(objects_from(json.loads(data)))


def load_scene(path: Path) -> Scene:
    return scene_from_json(path.read_bytes())


def span(shape: str, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where each ray (object space, broadcast over the leading axes) enters and leaves
    the shape: t_in <= t_out, or t_in = +inf and t_out = −inf where it misses. The plane
    has no thickness: t_in = t_out. Rays may start inside a solid (then t_in < 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if shape == "cube":  # slab method
            t1 = (-0.5 - origins) / directions
            t2 = (0.5 - origins) / directions
            t_in = np.minimum(t1, t2).max(axis=-1)
            t_out = np.maximum(t1, t2).min(axis=-1)
            hit = t_in <= t_out  # False where a NaN (a ray along a face) got in
        elif shape == "sphere":
            a = (directions * directions).sum(axis=-1)
            b = (origins * directions).sum(axis=-1)
            c = (origins * origins).sum(axis=-1) - 0.25
            discriminant = b * b - a * c
            root = np.sqrt(np.maximum(discriminant, 0))
            t_in, t_out = (-b - root) / a, (-b + root) / a
            hit = discriminant > 0
        else:
            t_in = -origins[..., 1] / directions[..., 1]
            crossing = origins + t_in[..., None] * directions
            hit = np.isfinite(t_in) & (np.abs(crossing[..., 0]) <= 0.5) & (np.abs(crossing[..., 2]) <= 0.5)
            t_out = t_in
    return np.where(hit, t_in, np.inf), np.where(hit, t_out, -np.inf)


def local_normals(shape: str, points: np.ndarray) -> np.ndarray:
    """The outward normal at points on the shape's surface, in its own space (unnormalised)."""
    if shape == "sphere":
        return points
    if shape == "plane":
        return np.broadcast_to([0.0, 1.0, 0.0], points.shape)
    axis = np.abs(points).argmax(axis=-1)  # the face the point lies on
    normals = np.zeros_like(points)
    normals[np.arange(len(points)), axis] = np.sign(points[np.arange(len(points)), axis])
    return normals


def column_major(values: Sequence[float]) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).reshape(4, 4).T


@dataclass
class Surface:
    """What each pixel sees, rows top to bottom, flattened (index = row · width + column)."""

    points: np.ndarray  # (N, 3) world
    normals: np.ndarray  # (N, 3) world, unit, turned towards the camera
    objects: np.ndarray  # (N,) index in scene.objects, −1 for the background
    width: int
    height: int


def primary_hits(scene: Scene, view: Sequence[float], projection: Sequence[float], width: int, height: int) -> Surface:
    """The nearest surface through every pixel centre, for the page's own matrices."""
    inverse = np.linalg.inv(column_major(projection) @ column_major(view))
    ndc_x, ndc_y = np.meshgrid((np.arange(width) + 0.5) / width * 2 - 1, 1 - (np.arange(height) + 0.5) / height * 2)

    def unproject(depth: float) -> np.ndarray:
        clip = np.stack([ndc_x.ravel(), ndc_y.ravel(), np.full(ndc_x.size, depth), np.ones(ndc_x.size)], axis=1)
        world = apply(inverse, clip)
        return world[:, :3] / world[:, 3:]

    # From the near plane to the far one: what the rasteriser keeps, for any projection.
    origins, far = unproject(-1.0), unproject(1.0)
    directions = (far - origins) / np.linalg.norm(far - origins, axis=1, keepdims=True)
    nearest = np.full(len(origins), np.inf)
    which = np.full(len(origins), -1)
    for index, obj in enumerate(scene.objects):
        t_in, t_out = span(obj.shape, *obj.to_local(origins, directions))
        t = np.where(t_in > 0, t_in, np.where(t_out > 0, t_out, np.inf))
        closer = t < nearest
        nearest[closer], which[closer] = t[closer], index
    seen = which >= 0
    points = origins + np.where(seen, nearest, 0)[:, None] * directions
    normals = np.zeros_like(points)
    for index, obj in enumerate(scene.objects):
        mine = which == index
        local, _ = obj.to_local(points[mine], directions[mine])
        normals[mine] = apply(obj.inverse[:3, :3].T, local_normals(obj.shape, local))  # the inverse transpose
    normals[seen] /= np.linalg.norm(normals[seen], axis=1, keepdims=True)
    # Planes are two-sided: seen from behind, the hemisphere to sample is on the camera's side.
    normals *= np.where((normals * directions).sum(axis=1) > 0, -1.0, 1.0)[:, None]
    return Surface(points, normals, which, width, height)


def grey_image(values: np.ndarray, seen: np.ndarray, width: int, height: int) -> np.ndarray:
    """H×W×4 uint8 from one value in [0, 1] per pixel (rows top to bottom, flattened):
    grey round(255·value) with alpha 255 where the pixel sees a surface, transparent
    black on the background (what the reference cache stores as PNG)."""
    grey = np.round(255 * np.where(seen, values, 0)).astype(np.uint8)
    alpha = np.where(seen, 255, 0).astype(np.uint8)
    return np.stack([grey, grey, grey, alpha], axis=1).reshape(height, width, 4)


def stratified_square(rays: int, seed: int) -> np.ndarray:
    """`rays` points in [0, 1)², one jittered point per cell of a √rays × √rays grid."""
    side = math.isqrt(rays)
    if side * side != rays:
        raise ValueError(f"rays must be a square number, not {rays}")
    cells = np.stack(np.meshgrid(np.arange(side), np.arange(side)), axis=-1).reshape(-1, 2)
    return (cells + np.random.default_rng(seed).random((rays, 2))) / side


def look_at(eye: Sequence[float], target: Sequence[float], up: Sequence[float] = (0, 1, 0)) -> list[float]:
    """gl-matrix's mat4.lookAt, column-major."""
    eye = np.asarray(eye, dtype=np.float64)
    back = eye - np.asarray(target, dtype=np.float64)
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    view = np.eye(4)
    view[:3, :3] = [right, true_up, back]
    view[:3, 3] = -view[:3, :3] @ eye
    return view.T.ravel().tolist()


def perspective(fovy: float, aspect: float, near: float, far: float) -> list[float]:
    """gl-matrix's mat4.perspective (OpenGL clip space, z in [−1, 1]), column-major."""
    f = 1 / math.tan(fovy / 2)
    projection = np.zeros((4, 4))
    projection[0, 0], projection[1, 1] = f / aspect, f
    projection[2, 2], projection[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    projection[3, 2] = -1
    return projection.T.ravel().tolist()


def orbit_camera(
    yaw: float, pitch: float, distance: float, aspect: float, target: Sequence[float] = DEFAULT_TARGET
) -> tuple[list[float], list[float]]:
    """(view, projection) of web/js/core/camera.js's orbitCamera."""
    y, p = math.radians(yaw), math.radians(pitch)
    eye = [
        target[0] + distance * math.cos(p) * math.sin(y),
        target[1] + distance * math.sin(p),
        target[2] + distance * math.cos(p) * math.cos(y),
    ]
    return look_at(eye, target), perspective(FIELD_OF_VIEW, aspect, NEAR, FAR)

