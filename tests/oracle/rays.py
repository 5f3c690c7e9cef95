"""Camera rays, exact ray–surface hits and shadow rays: the geometry every oracle starts from.

`camera_rays` casts one ray through each pixel centre with the demo's own view and
projection matrices (info()["views"]). `hit_object` intersects rays exactly with the
course's shapes placed by a model matrix: the unit cube (exampleCube's faces), the unit
plane y = 0 and the sphere of radius 0.5; `hit_infinite_plane` with a whole plane
N·x + d = 0, the lecture's notation in «Sombras proyectivas». `segment_crossings` is
the exact shadow ray: a point is lit when the segment to the light crosses no surface,
what «Shadow Mapping» puts as "si la luz no ve la superficie, es que está en sombra".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Shadow rays start on a surface: crossings closer than this to either end do not count.
SEGMENT_EPSILON = 1e-5


def matrix(column_major: list[float]) -> np.ndarray:
    return np.array(column_major, dtype=np.float64).reshape(4, 4).T


@dataclass
class Rays:
    origin: np.ndarray  # (3,) the eye, or (N, 3) one origin per ray
    direction: np.ndarray  # (N, 3), unit length
    shape: tuple[int, ...]  # (height, width) of the image they cover, or (N,)


def camera_rays(view: list[float], projection: list[float], viewport: list[int]) -> Rays:
    """One ray per pixel centre of the viewport; row 0 is the top of the image."""
    _, _, width, height = viewport
    inverse = np.linalg.inv(matrix(projection) @ matrix(view))
    eye = np.linalg.inv(matrix(view))[:3, 3]
    columns = np.arange(width) + 0.5
    rows_from_bottom = (height - 1 - np.arange(height)) + 0.5  # image rows go top to bottom
    ndc_x, ndc_y = np.meshgrid(columns / width * 2 - 1, rows_from_bottom / height * 2 - 1)
    points = np.stack([ndc_x.ravel(), ndc_y.ravel(), -np.ones(ndc_x.size), np.ones(ndc_x.size)], axis=1)
    near = points @ inverse.T
    near = near[:, :3] / near[:, 3:]
    direction = near - eye
    return Rays(eye, direction / np.linalg.norm(direction, axis=1, keepdims=True), (height, width))


@dataclass
class Hit:
    """One surface crossing per ray (NaN t where the ray misses)."""

    t: np.ndarray  # (N,)
    face: np.ndarray  # (N,) index in the mesh's face order; -1 on a miss
    normal: np.ndarray  # (N, 3) world-space outward normal
    front_facing: np.ndarray  # (N,) bool

    @property
    def valid(self) -> np.ndarray:
        return ~np.isnan(self.t)


# exampleCube's face order in web/js/core/geometry.js: +X, −X, +Y, −Y, +Z, −Z.
FACE_NORMALS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)


def _to_object(model: np.ndarray, rays: Rays) -> tuple[np.ndarray, np.ndarray]:
    """The rays in the shape's own space (not normalised: t keeps its world meaning)."""
    inverse = np.linalg.inv(model)
    origin = rays.origin @ inverse[:3, :3].T + inverse[:3, 3]
    return origin, rays.direction @ inverse[:3, :3].T


def _hit(model, rays, t, faces, local_normals) -> Hit:
    normal_matrix = np.linalg.inv(model[:3, :3]).T
    normals = local_normals @ normal_matrix.T
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    front = np.einsum("ij,ij->i", normals, rays.direction) < 0
    return Hit(t, np.where(np.isnan(t), -1, faces), normals, front)


def cube_span(model: np.ndarray, rays: Rays):
    """Where each ray enters and leaves the unit cube [-0.5, 0.5]^3 (slab method), and through which faces."""
    origin, direction = _to_object(model, rays)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-0.5 - origin) / direction
        t2 = (0.5 - origin) / direction
    near, far = np.minimum(t1, t2), np.maximum(t1, t2)
    t_in, t_out = near.max(axis=1), far.min(axis=1)
    axis_in, axis_out = near.argmax(axis=1), far.argmin(axis=1)
    rows = np.arange(len(direction))
    face_in = 2 * axis_in + (direction[rows, axis_in] > 0)  # entering through the −axis face when moving along +axis
    face_out = 2 * axis_out + ~(direction[rows, axis_out] > 0)
    return t_in, t_out, t_out > t_in, face_in, face_out


def sphere_span(model: np.ndarray, rays: Rays):
    """Where each ray enters and leaves the sphere of radius 0.5 at the origin."""
    origin, direction = _to_object(model, rays)
    a = np.einsum("ij,ij->i", direction, direction)
    b = np.einsum("ij,ij->i", np.broadcast_to(origin, direction.shape), direction)
    c = np.einsum("ij,ij->i", *(2 * [np.broadcast_to(origin, direction.shape)])) - 0.25
    discriminant = b * b - a * c
    root = np.sqrt(np.maximum(discriminant, 0))
    zeros = np.zeros(len(a), dtype=np.int64)
    return (-b - root) / a, (-b + root) / a, discriminant > 0, zeros, zeros + 1


def _sphere_normals(model, rays, t) -> np.ndarray:
    origin, direction = _to_object(model, rays)
    return origin + np.nan_to_num(t)[:, None] * direction  # the point itself, radius 0.5


def hit_cube(model: np.ndarray, rays: Rays) -> tuple[Hit, Hit]:
    """Entry and exit of the unit cube placed by `model`, for rays that start outside it."""
    t_in, t_out, crosses, face_in, face_out = cube_span(model, rays)
    hit = crosses & (t_in > 0)
    return (
        _hit(model, rays, np.where(hit, t_in, np.nan), face_in, FACE_NORMALS[face_in]),
        _hit(model, rays, np.where(hit, t_out, np.nan), face_out, FACE_NORMALS[face_out]),
    )


def hit_sphere(model: np.ndarray, rays: Rays) -> tuple[Hit, Hit]:
    """Entry and exit of the sphere (radius 0.5) placed by `model`, for rays that start outside it."""
    t_in, t_out, crosses, face_in, face_out = sphere_span(model, rays)
    hit = crosses & (t_in > 0)
    t_in, t_out = np.where(hit, t_in, np.nan), np.where(hit, t_out, np.nan)
    return (
        _hit(model, rays, t_in, face_in, _sphere_normals(model, rays, t_in)),
        _hit(model, rays, t_out, face_out, _sphere_normals(model, rays, t_out)),
    )


def hit_plane(model: np.ndarray, rays: Rays) -> Hit:
    """The unit square y = 0, |x|, |z| <= 0.5 placed by `model`; its only face faces +Y."""
    origin, direction = _to_object(model, rays)
    origin = np.broadcast_to(origin, direction.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -origin[:, 1] / direction[:, 1]
    local = origin + t[:, None] * direction
    inside = (t > 0) & (np.abs(local[:, 0]) <= 0.5) & (np.abs(local[:, 2]) <= 0.5)
    faces = np.full(len(t), 2)
    return _hit(model, rays, np.where(inside, t, np.nan), faces, FACE_NORMALS[faces])


def hit_infinite_plane(plane, rays: Rays) -> Hit:
    """The whole plane N·x + d = 0 (plane = [Nx, Ny, Nz, d]), unbounded; its face is the
    side N points to (front_facing where the ray comes from that side)."""
    normal = np.asarray(plane[:3], dtype=np.float64)
    origin = np.broadcast_to(rays.origin, rays.direction.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -(origin @ normal + plane[3]) / (rays.direction @ normal)
    t = np.where(t > 0, t, np.nan)
    normals = np.tile(normal / np.linalg.norm(normal), (len(t), 1))
    front = rays.direction @ normal < 0
    return Hit(t, np.where(np.isnan(t), -1, 0), normals, front)


def hit_object(shape: str, model: np.ndarray, rays: Rays) -> list[Hit]:
    """Every surface crossing of one of the course's shapes (info()["objects"][i]["shape"])."""
    if shape == "cube":
        return list(hit_cube(model, rays))
    if shape == "sphere":
        return list(hit_sphere(model, rays))
    if shape == "plane":
        return [hit_plane(model, rays)]
    raise ValueError(f"the oracle has no shape «{shape}»")


def segment_crossings(points: np.ndarray, target: np.ndarray, objects: list[dict], only_away: bool = False) -> np.ndarray:
    """How many times the segment from each point to `target` (a light; one point, or
    one per point) crosses the surfaces of `objects` (info() entries with shape and
    model), ends excluded. Zero means the target is visible from the point: the exact
    shadow ray. `only_away` counts only the surfaces that face away from the target
    (what a view from the target keeps with gl.cullFace(gl.FRONT))."""
    to_target = np.asarray(target, dtype=np.float64) - points
    length = np.linalg.norm(to_target, axis=1)
    rays = Rays(points, to_target / length[:, None], (len(points),))
    inside = lambda t: (t > SEGMENT_EPSILON) & (t < length - SEGMENT_EPSILON)  # noqa: E731
    count = np.zeros(len(points), dtype=np.int64)
    for obj in objects:
        model = matrix(obj["model"])
        if obj["shape"] == "plane":
            hit = hit_plane(model, rays)  # front_facing: it faces the point, away from the target
            count += inside(np.nan_to_num(hit.t)) & (hit.front_facing | (not only_away))
            continue
        span = cube_span if obj["shape"] == "cube" else sphere_span
        t_in, t_out, crosses, _, _ = span(model, rays)
        count += crosses & inside(t_in)  # entering from the point's side: faces away from the target
        if not only_away:
            count += crosses & inside(t_out)
    return count


def nearest_hit(hits: dict[str, list[Hit]], names: list[str] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per ray, the nearest surface among `names` (all by default): its t (inf on a
    miss), its object's index in `names` (-1 on a miss) and its world normal."""
    names = list(hits) if names is None else names
    first = hits[names[0]][0]
    t = np.full(len(first.t), np.inf)
    which = np.full(len(first.t), -1)
    normal = np.zeros((len(first.t), 3))
    for index, name in enumerate(names):
        for hit in hits[name]:
            closer = hit.valid & (hit.t < t)
            t = np.where(closer, hit.t, t)
            which = np.where(closer, index, which)
            normal = np.where(closer[:, None], hit.normal, normal)
    return t, which, normal
