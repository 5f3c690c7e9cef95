"""Analytic oracle: what every pixel must be, computed in numpy from the lecture.

Shared pieces that every lesson's oracle uses:

- rays through pixel centres with the demo's own camera matrices (`camera_rays`), and
  rays between points (`segment_crossings`, for shadow rays to a light);
- exact intersection with the course's shapes, all placed by a model matrix: the
  unit cube, the unit plane and the sphere of radius 0.5 (`hit_object`);
- the Phong model of web/shaders/phong.frag, with an optional light visibility
  (`phong`);
- a model of the per-fragment pipeline (`Scene.render`): face culling, stencil
  test and operations, depth test with LESS (and polygon offset), depth mask,
  colour mask, blending with the lecture's formula (1) and an 8-bit framebuffer.

Each lesson builds its draw sequence from the parameters here in Python,
independently of the JavaScript.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

# Lecture, "Ejemplo de transparencia": alpha 0.3, 0.5 and 0.7.
LECTURE_ALPHAS = {"red": 0.3, "green": 0.5, "blue": 0.7}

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


def window_depth(view: list[float], projection: list[float], points: np.ndarray) -> np.ndarray:
    """The depth-buffer value (0 near .. 1 far) that `points` get through view and projection."""
    clip = np.c_[points, np.ones(len(points))] @ (matrix(projection) @ matrix(view)).T
    return clip[:, 2] / clip[:, 3] * 0.5 + 0.5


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


def _cube_span(model: np.ndarray, rays: Rays):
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


def _sphere_span(model: np.ndarray, rays: Rays):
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
    t_in, t_out, crosses, face_in, face_out = _cube_span(model, rays)
    hit = crosses & (t_in > 0)
    return (
        _hit(model, rays, np.where(hit, t_in, np.nan), face_in, FACE_NORMALS[face_in]),
        _hit(model, rays, np.where(hit, t_out, np.nan), face_out, FACE_NORMALS[face_out]),
    )


def hit_sphere(model: np.ndarray, rays: Rays) -> tuple[Hit, Hit]:
    """Entry and exit of the sphere (radius 0.5) placed by `model`, for rays that start outside it."""
    t_in, t_out, crosses, face_in, face_out = _sphere_span(model, rays)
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


def reflection_matrix(plane) -> np.ndarray:
    """The symmetry about the plane N·x + d = 0 (|N| = 1): x' = x − 2 (N·x + d) N, a 4×4
    acting on column vectors."""
    normal, d = np.asarray(plane[:3], dtype=np.float64), float(plane[3])
    R = np.eye(4)
    R[:3, :3] -= 2 * np.outer(normal, normal)
    R[:3, 3] = -2 * d * normal
    return R


def clip_to_plane(hit: Hit, rays: Rays, plane) -> Hit:
    """The crossings of `hit` on the side N points to (N·x + d >= 0): a clip plane."""
    points = rays.origin + np.nan_to_num(hit.t)[:, None] * rays.direction
    keep = hit.valid & (points @ np.asarray(plane[:3], dtype=np.float64) + plane[3] >= 0)
    return Hit(np.where(keep, hit.t, np.nan), np.where(keep, hit.face, -1), hit.normal, hit.front_facing)


def reflected_view(info: dict, reflection: np.ndarray, view_index: int = 0) -> dict:
    """info() seen by the reflected camera: view V · R, same projection and viewport (a
    pixel's ray is then the camera ray bounced off the mirror's plane)."""
    view = info["views"][view_index]
    reflected = matrix(view["view"]) @ reflection
    return {**info, "views": [{**view, "view": list(reflected.T.ravel())}]}


def project_onto_plane(points: np.ndarray, light, plane) -> np.ndarray:
    """Where the line from `light` through each point meets the plane (central projection)."""
    light = np.asarray(light, dtype=np.float64)
    normal, d = np.asarray(plane[:3], dtype=np.float64), plane[3]
    direction = points - light
    s = -(light @ normal + d) / (direction @ normal)
    return light + s[:, None] * direction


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
        span = _cube_span if obj["shape"] == "cube" else _sphere_span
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


def phong(points, normals, eye, light: dict, material: dict, visibility=None, accessibility=None) -> np.ndarray:
    """web/shaders/phong.frag in world space (the same vectors, another frame).
    `visibility` (per point, 0..1) scales the diffuse and specular terms: the light's
    attenuation by a shadow; the ambient term is never shadowed. `accessibility` (per
    point, 0..1) scales the ambient term only: ambient occlusion."""
    tint = np.ones_like(points)
    if "checkerTint" in material:
        cells = np.floor(points[:, [0, 2]] / material["checkerSize"])
        odd = (cells.sum(axis=1) % 2) == 1
        tint[odd] = material["checkerTint"]
    if light.get("direction") is None:
        to_light = np.asarray(light["position"]) - points
    else:  # a directional light (direction: towards it) reaches every point from one direction
        to_light = np.tile(light["direction"], (len(points), 1))
    L = to_light / np.linalg.norm(to_light, axis=1, keepdims=True)
    V = eye - points
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    n_dot_l = np.einsum("ij,ij->i", normals, L)
    lit = np.maximum(n_dot_l, 0)
    R = 2 * n_dot_l[:, None] * normals - L
    r_dot_v = np.maximum(np.einsum("ij,ij->i", R, V), 0)
    specular = np.where(n_dot_l > 0, r_dot_v ** material["shininess"], 0)
    if visibility is not None:
        lit = lit * visibility
        specular = specular * visibility
    ambient = 1.0 if accessibility is None else np.asarray(accessibility)[:, None]
    colour = (
        ambient * np.asarray(material["ambient"]) * tint * light["ambient"]
        + np.asarray(material["diffuse"]) * tint * light["diffuse"] * lit[:, None]
        + np.asarray(material["specular"]) * light["specular"] * specular[:, None]
    )
    return np.clip(colour, 0, 1)


def over(source, alpha, destination) -> np.ndarray:
    """Lecture formula (1): C_final = alpha · C_fragment + (1 − alpha) · C_framebuffer."""
    return alpha * source + (1 - alpha) * destination


STENCIL_FUNCS = {
    "never": lambda ref, value: np.zeros_like(value, dtype=bool),
    "less": lambda ref, value: ref < value,
    "lequal": lambda ref, value: ref <= value,
    "greater": lambda ref, value: ref > value,
    "gequal": lambda ref, value: ref >= value,
    "equal": lambda ref, value: ref == value,
    "notequal": lambda ref, value: ref != value,
    "always": lambda ref, value: np.ones_like(value, dtype=bool),
}


@dataclass(frozen=True)
class Stencil:
    """gl.stencilFunc(func, ref, mask), gl.stencilOp(fail, zfail, zpass) and gl.stencilMask(write_mask)."""

    func: str = "always"
    ref: int = 0
    mask: int = 0xFF
    fail: str = "keep"
    zfail: str = "keep"
    zpass: str = "keep"
    write_mask: int = 0xFF

    def passes(self, stencil: np.ndarray) -> np.ndarray:
        return STENCIL_FUNCS[self.func](self.ref & self.mask, stencil & self.mask)

    def apply(self, op: str, stencil: np.ndarray) -> np.ndarray:
        value = {
            "keep": stencil,
            "zero": np.zeros_like(stencil),
            "replace": np.full_like(stencil, self.ref),
            "incr": np.minimum(stencil + 1, 255),
            "decr": np.maximum(stencil - 1, 0),
            "invert": ~stencil & 0xFF,
            "incr_wrap": (stencil + 1) & 0xFF,
            "decr_wrap": (stencil - 1) & 0xFF,
        }[op]
        return (stencil & ~self.write_mask & 0xFF) | (value & self.write_mask)


@dataclass(frozen=True, eq=False)
class Draw:
    """One drawSolid() call and the GL state it runs with."""

    name: str
    cull: str | None = None  # None, "front" or "back"
    blend: str | None = None  # None, "over" or "swapped"
    depth_write: bool = True
    depth_test: bool = True  # gl.depthFunc(gl.LESS) when enabled
    polygon_offset: bool = False  # pulled towards the camera: passes LESS against its own plane
    stencil: Stencil | None = None  # None: the stencil test is disabled
    colour_write: bool = True  # gl.colorMask
    colour: tuple[float, float, float] | None = None  # an unlit colour instead of Phong
    alpha: float | None = None  # instead of the material's alpha
    visibility: Callable[[np.ndarray], np.ndarray] | None = None  # light visibility at world points


def quantize(colour: np.ndarray) -> np.ndarray:
    """What an 8-bit framebuffer keeps of a colour."""
    return np.round(np.clip(colour, 0, 1) * 255) / 255


@dataclass
class Buffers:
    """What the framebuffer holds after a sequence of draws, one entry per pixel."""

    colour: np.ndarray  # (N, 3) in [0, 1], 8-bit steps
    depth: np.ndarray  # (N,) ray t, inf where nothing was written
    stencil: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # (N,) 0..255


class Scene:
    """The demo's objects (from info()) intersected with every ray of one view."""

    def __init__(self, info: dict, view_index: int = 0):
        view = info["views"][view_index]
        self.info = info
        self.rays = camera_rays(view["view"], view["projection"], view["viewport"])
        self.viewport = view["viewport"]
        self.view = matrix(view["view"])
        self.objects = {obj["name"]: obj for obj in info["objects"]}
        self.hits: dict[str, list[Hit]] = {
            obj["name"]: hit_object(obj["shape"], matrix(obj["model"]), self.rays) for obj in info["objects"]
        }

    def add_surface(self, name: str, hits: list[Hit], material: dict | None = None) -> None:
        """A surface that is not one of info()'s objects (a projected shadow object): its
        fragments are `hits`, drawn in list order within one draw call."""
        self.objects[name] = {"name": name, "shape": "surface", "transparent": False, "material": material or {}}
        self.hits[name] = hits

    def points(self, t: np.ndarray) -> np.ndarray:
        """The world points at distance t along every ray."""
        return self.rays.origin + np.nan_to_num(t, posinf=0.0)[:, None] * self.rays.direction

    def view_depth(self, name: str) -> float:
        centre = self.view @ matrix(self.objects[name]["model"])[:, 3]
        return -centre[2]

    def render(self, draws: list[Draw], background) -> np.ndarray:
        """Runs the draws through the per-fragment pipeline; returns an (H, W, 3) image in [0, 1]."""
        return self.run(draws, background).colour.reshape(*self.rays.shape, 3)

    def eye_depth(self, draws: list[Draw]) -> np.ndarray:
        """The depth buffer the draws leave, as eye-space depth (inf where nothing was written)."""
        t = self.run(draws, (0, 0, 0)).depth
        forward = -self.view[2, :3]  # the camera looks down −z of view space
        return (t * (self.rays.direction @ forward)).reshape(self.rays.shape)

    def stencil_buffer(self, draws: list[Draw]) -> np.ndarray:
        """The stencil buffer the draws leave (cleared to 0), as an (H, W) image of values."""
        return self.run(draws, (0, 0, 0)).stencil.reshape(self.rays.shape)

    def run(self, draws: list[Draw], background, start: Buffers | None = None) -> Buffers:
        """`start`: what the framebuffer already holds (another pass drew it); cleared otherwise."""
        count = len(self.rays.direction)
        colour = np.tile(quantize(np.asarray(background, dtype=np.float64)), (count, 1))
        depth = np.full(count, np.inf)
        stencil = np.zeros(count, dtype=np.int64)
        if start is not None:
            colour, depth, stencil = start.colour.copy(), start.depth.copy(), start.stencil.copy()
        for draw in draws:
            material = self.objects[draw.name]["material"]
            # Within one draw call fragments arrive in triangle (face) order.
            for t, normal, front, valid in self._face_ordered(self.hits[draw.name]):
                keep = valid & ~np.isnan(t)
                if draw.cull == "front":
                    keep &= ~front
                elif draw.cull == "back":
                    keep &= front
                if draw.stencil is not None:
                    passes = draw.stencil.passes(stencil)
                    stencil = np.where(keep & ~passes, draw.stencil.apply(draw.stencil.fail, stencil), stencil)
                    keep &= passes
                test_t = np.nan_to_num(t * (1 - 1e-6) if draw.polygon_offset else t, nan=np.inf)
                depth_passes = (test_t < depth) if draw.depth_test else np.ones(count, dtype=bool)
                if draw.stencil is not None:
                    stencil = np.where(keep & ~depth_passes, draw.stencil.apply(draw.stencil.zfail, stencil), stencil)
                    stencil = np.where(keep & depth_passes, draw.stencil.apply(draw.stencil.zpass, stencil), stencil)
                keep &= depth_passes
                if not keep.any():
                    continue
                if draw.colour_write:
                    colour[keep] = quantize(self._shade(draw, material, keep, t, normal, colour[keep]))
                if draw.depth_write and draw.depth_test:  # no depth test, no depth writes either
                    depth[keep] = test_t[keep]
        return Buffers(colour, depth, stencil)

    def _shade(self, draw: Draw, material: dict, keep, t, normal, destination) -> np.ndarray:
        """The fragment's colour (Phong, or the draw's unlit colour) blended with `destination`."""
        points = self.rays.origin + t[keep, None] * self.rays.direction[keep]
        if draw.colour is not None:
            source = np.tile(np.asarray(draw.colour, dtype=np.float64), (len(points), 1))
        else:
            visibility = draw.visibility(points) if draw.visibility is not None else None
            source = phong(points, normal[keep], self.rays.origin, self.info["light"], material, visibility)
        alpha = draw.alpha if draw.alpha is not None else material.get("alpha", 1.0)
        if draw.blend == "over":
            return over(source, alpha, destination)
        if draw.blend == "swapped":
            return over(source, 1 - alpha, destination)
        return source

    def render_depth_sorted(self, opaque: list[str], transparent: list[str], background) -> np.ndarray:
        """The image sorting could never give for crossing objects: opaque first, then
        every transparent fragment of each pixel blended strictly back to front."""
        colour = self.render([Draw(name) for name in opaque], background).reshape(-1, 3)
        depth = np.full(len(colour), np.inf)
        for name in opaque:
            for hit in self.hits[name]:
                depth = np.where(hit.valid & (hit.t < depth), hit.t, depth)
        layers = [(name, hit) for name in transparent for hit in self.hits[name]]
        t = np.stack([np.where(hit.valid & (hit.t < depth), hit.t, -np.inf) for _, hit in layers], axis=1)
        for rank in range(len(layers)):
            farthest = np.argsort(-t, axis=1)[:, rank]
            for index, (name, hit) in enumerate(layers):
                keep = (farthest == index) & np.isfinite(t[:, index])
                if not keep.any():
                    continue
                material = self.objects[name]["material"]
                points = self.rays.origin + hit.t[keep, None] * self.rays.direction[keep]
                source = phong(points, hit.normal[keep], self.rays.origin, self.info["light"], material)
                colour[keep] = quantize(over(source, material["alpha"], colour[keep]))
        return colour.reshape(*self.rays.shape, 3)

    @staticmethod
    def _face_ordered(hits: list[Hit]):
        """The object's fragments of each pixel, lower face index first (mesh order) for a
        shape's two crossings; other surfaces in the order they were given."""
        if len(hits) != 2:
            for hit in hits:
                yield hit.t, hit.normal, hit.front_facing, hit.valid
            return
        a, b = hits
        a_first = (a.face <= b.face)[:, None]
        for first in (True, False):
            pick_a = a_first if first else ~a_first
            yield (
                np.where(pick_a[:, 0], a.t, b.t),
                np.where(pick_a, a.normal, b.normal),
                np.where(pick_a[:, 0], a.front_facing, b.front_facing),
                np.where(pick_a[:, 0], a.valid, b.valid),
            )

    def signature(self) -> np.ndarray:
        """Per pixel, a hash of which faces it sees, in which depth order, and which floor
        cell: equal signatures in a neighbourhood mean no edge, silhouette, checker line
        or intersection of two surfaces runs through it. Surfaces hidden behind the
        nearest opaque one do not count."""
        nearest_opaque = np.full(len(self.rays.direction), np.inf)
        for name, hits in self.hits.items():
            if not self.objects[name]["transparent"]:
                for hit in hits:
                    nearest_opaque = np.where(hit.valid & (hit.t < nearest_opaque), hit.t, nearest_opaque)
        features = []
        depths = []
        for name, hits in self.hits.items():
            for hit in hits:
                seen = hit.valid & (hit.t <= nearest_opaque)
                features.append(np.where(seen, hit.face + 1, 0))
                depths.append(np.where(seen, hit.t, np.inf))
            material = self.objects[name]["material"]
            if "checkerTint" in material:
                points = self.rays.origin + np.nan_to_num(hits[0].t)[:, None] * self.rays.direction
                cells = np.floor(points[:, [0, 2]] / material["checkerSize"]).astype(np.int64)
                features.append(np.where(features[-1] > 0, (cells[:, 0] + 16) * 32 + cells[:, 1] + 16, 0))
        features.extend(np.argsort(np.argsort(np.stack(depths, axis=1), axis=1), axis=1).T)  # depth ranks
        code = np.zeros(len(self.rays.direction), dtype=np.uint64)
        with np.errstate(over="ignore"):
            for feature in features:
                code = code * np.uint64(1_000_003) + feature.astype(np.uint64)
        return code.reshape(self.rays.shape)

    def interior(self, margin: int = 1) -> np.ndarray:
        """Pixels whose neighbours up to `margin` pixels away see the same surfaces: no
        edge, silhouette or checker line runs through them. (The oracle samples pixel
        centres as the rasterizer does, so one pixel of margin is enough.)"""
        signature = self.signature()
        height, width = signature.shape
        padded = np.pad(signature, margin, mode="edge")
        same = np.ones_like(signature, dtype=bool)
        for dy in range(-margin, margin + 1):
            for dx in range(-margin, margin + 1):
                same &= padded[margin + dy : margin + dy + height, margin + dx : margin + dx + width] == signature
        same[:margin], same[-margin:], same[:, :margin], same[:, -margin:] = False, False, False, False
        return same

    def covered_by(self, name: str) -> np.ndarray:
        return self.hits[name][0].valid.reshape(self.rays.shape)


def transparency_draws(scene: Scene, params: dict) -> list[Draw]:
    """Listado 1 of the lecture, with the demo's mistake switches."""
    objects = scene.info["objects"]
    opaque = [obj["name"] for obj in objects if not obj["transparent"]]
    transparent = [obj["name"] for obj in objects if obj["transparent"]]
    if params["sort"] != "none":
        transparent.sort(key=scene.view_depth, reverse=params["sort"] == "back-to-front")
    passes = {"two-pass": ["front", "back"], "cull-back": ["back"], "none": [None]}[params["faces"]]
    glass = [
        Draw(name, cull, blend=params["blend"], depth_write=params["depthWrite"] == "on")
        for name in transparent
        for cull in passes
    ]
    solid = [Draw(name) for name in opaque]
    return solid + glass if params["order"] == "opaque-first" else glass + solid


def crop(snapshot: np.ndarray, viewport: list[int]) -> np.ndarray:
    """The part of a snapshot (rows top to bottom) that a GL viewport covers, as RGB."""
    x0, y0, width, height = viewport
    top = snapshot.shape[0] - y0 - height
    return snapshot[top : top + height, x0 : x0 + width, :3].astype(np.int32)


def to_bytes(image: np.ndarray) -> np.ndarray:
    return np.round(image * 255).astype(np.int32)


# ---- Projective shadows (web/js/lessons/projective-shadows.js) ----


def shadow_matrix(light, plane) -> np.ndarray:
    """Lecture formula (2), as (N·L_P + d)·I − (L_P, 1)ᵀ(N, d): a 4×4 acting on column vectors."""
    light_h = np.append(np.asarray(light, dtype=np.float64), 1.0)
    plane = np.asarray(plane, dtype=np.float64)
    return (plane[:3] @ light_h[:3] + plane[3]) * np.eye(4) - np.outer(light_h, plane)


def casters(info: dict) -> list[dict]:
    return [obj for obj in info["objects"] if obj.get("caster")]


def add_projective_shadows(scene: Scene) -> list[str]:
    """One shadow object per caster: the caster flattened onto info()["plane"] from the
    light. Each box (convex) covers the plane points whose segment to the light crosses
    it, twice: once with its light-facing triangles and once with the others, which
    project with the opposite winding. Seen from the light's side of the plane the first
    layer is front-facing, from the other side the second one is."""
    info = scene.info
    plane_hit = hit_infinite_plane(info["plane"], scene.rays)
    points = scene.points(plane_hit.t)
    light = np.asarray(info["light"]["position"], dtype=np.float64)
    normal, d = np.asarray(info["plane"][:3]), info["plane"][3]
    same_side = np.sign(scene.rays.origin @ normal + d) == np.sign(light @ normal + d)
    names = []
    for obj in casters(info):
        covered = plane_hit.valid & (segment_crossings(points, light, [obj]) > 0)
        t = np.where(covered, plane_hit.t, np.nan)
        layers = [
            Hit(t, np.where(covered, 0, -1), plane_hit.normal, np.full(len(t), same_side)),
            Hit(t, np.where(covered, 1, -1), plane_hit.normal, np.full(len(t), not same_side)),
        ]
        name = f"shadow:{obj['name']}"
        scene.add_surface(name, layers)
        names.append(name)
    return names


def projective_shadow_layers(scene: Scene) -> np.ndarray:
    """Per pixel, how many shadow objects (one layer each after culling) cover it on the plane."""
    names = [name for name in scene.hits if name.startswith("shadow:")] or add_projective_shadows(scene)
    return sum(scene.hits[name][0].valid.astype(np.int64) for name in names).reshape(scene.rays.shape)


def projective_draws(scene: Scene, params: dict) -> list[Draw]:
    """The lesson's draw(): the floor marking the stencil, the rest of the scene lit, the
    light marker unlit, then every caster's shadow object (cullFace(BACK), over at
    shadowAlpha, no depth writes, polygon offset, stencil EQUAL and INCR)."""
    info = scene.info
    names = [name for name in scene.hits if name.startswith("shadow:")] or add_projective_shadows(scene)
    clip = params["stencil"] == "on"
    untouched = Stencil("always", 1)
    draws = [Draw("floor", stencil=Stencil("always", 1, zpass="replace" if clip else "keep"))]
    for obj in info["objects"]:
        if obj["name"] == "floor":
            continue
        colour = tuple(obj["colour"]) if "colour" in obj else None
        draws.append(Draw(obj["name"], stencil=untouched, colour=colour))
    shadow_stencil = Stencil("equal", 1 if clip else 0, zpass="incr" if params["doubleBlend"] == "off" else "keep")
    draws += [
        Draw(name, cull="back", blend="over", depth_write=False, polygon_offset=params["polygonOffset"] == "on",
             stencil=shadow_stencil, colour=tuple(info["shadowColour"]), alpha=params["shadowAlpha"])
        for name in names
    ]
    return draws


# ---- Shadow mapping (web/js/lessons/shadow-mapping.js) ----

SHADOW_MAX_SLOPE = 20.0  # shadow-lit.frag's MAX_SLOPE: where tan θ stops growing
_SHADOW_MAPS: dict = {}


class ShadowMap:
    """The depth texture pass 1 leaves, ray-cast from the light through texel centres:
    texel (iu, iv), iv = 0 the bottom row (v = 0) as in the texture. Texels are cast
    when first asked for (a whole 1024² map is a million rays; a test needs a part)."""

    def __init__(self, info: dict, cull_front: bool, size: int, offset: tuple[float, float] = (0.0, 0.0)):
        self.light, self.objects, self.cull_front, self.size = info["light"], info["objects"], cull_front, size
        self.offset = offset  # rays through the texel centres moved by this (in texels): near-silhouette tests
        self.inverse = np.linalg.inv(matrix(self.light["projection"]) @ matrix(self.light["view"]))
        self._depth = np.full(size * size, np.nan)  # window depth; 1 (the clear value) where nothing is drawn
        self._surface = np.full(size * size, -2)  # 8 · object index + face; -1 for nothing

    def lookup(self, iu: np.ndarray, iv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Stored depth and surface of texels (clamped to the edge, as CLAMP_TO_EDGE)."""
        flat = np.clip(iv, 0, self.size - 1) * self.size + np.clip(iu, 0, self.size - 1)
        missing = np.unique(flat[np.isnan(self._depth[flat])])
        if len(missing):
            self._cast(missing)
        return self._depth[flat], self._surface[flat]

    def _cast(self, flat: np.ndarray) -> None:
        ndc = np.c_[(flat % self.size + 0.5 + self.offset[0]) / self.size * 2 - 1,
                    (flat // self.size + 0.5 + self.offset[1]) / self.size * 2 - 1]
        ends = []
        for z in (-1.0, 1.0):  # near and far planes: perspective or orthographic alike
            points = np.c_[ndc, np.full(len(flat), z), np.ones(len(flat))] @ self.inverse.T
            ends.append(points[:, :3] / points[:, 3:])
        direction = ends[1] - ends[0]
        rays = Rays(ends[0], direction / np.linalg.norm(direction, axis=1, keepdims=True), (len(flat),))
        t = np.full(len(flat), np.inf)
        surface = np.full(len(flat), -1)
        for index, obj in enumerate(self.objects):
            model = matrix(obj["model"])
            if obj["shape"] == "plane":
                hit = hit_plane(model, rays)
                crossings = [(hit.t, np.full(len(flat), 2), hit.front_facing)]
            else:
                span = _cube_span if obj["shape"] == "cube" else _sphere_span
                t_in, t_out, crosses, face_in, face_out = span(model, rays)
                crosses &= t_in > 0
                crossings = [(np.where(crosses, t_in, np.nan), face_in, True),  # entering: faces the light
                             (np.where(crosses, t_out, np.nan), face_out, False)]
            for hit_t, face, front in crossings:
                keep = ~np.isnan(hit_t) & (hit_t < t) & ~(front & self.cull_front)
                t = np.where(keep, hit_t, t)
                surface = np.where(keep, 8 * index + face, surface)
        depth = np.ones(len(flat))
        drawn = np.isfinite(t)
        points = rays.origin[drawn] + t[drawn, None] * rays.direction[drawn]
        depth[drawn] = window_depth(self.light["view"], self.light["projection"], points)
        self._depth[flat], self._surface[flat] = depth, surface

    def interior(self, iu: np.ndarray, iv: np.ndarray, margin: int) -> np.ndarray:
        """Whether the texels up to `margin` away from each (iu, iv) store the same surface:
        no shadow edge (a caster's silhouette in the light's view) runs within `margin`."""
        _, centre = self.lookup(iu, iv)
        same = np.ones(len(iu), dtype=bool)
        for dv in range(-margin, margin + 1):
            for du in range(-margin, margin + 1):
                same &= self.lookup(iu + du, iv + dv)[1] == centre
        return same


def shadow_map(info: dict, cull_front: bool = False, size: int | None = None, offset=(0.0, 0.0)) -> ShadowMap:
    """Pass 1 of the lesson for info()'s light and objects (cached per light and scene)."""
    light = info["light"]
    size = size or info["mapSize"]
    key = (tuple(light["view"]), tuple(light["projection"]), size, cull_front, tuple(offset),
           tuple(tuple(obj["model"]) for obj in info["objects"]))
    if key not in _SHADOW_MAPS:
        _SHADOW_MAPS[key] = ShadowMap(info, cull_front, size, offset)
    return _SHADOW_MAPS[key]


def shadow_coordinates(info: dict, points: np.ndarray) -> np.ndarray:
    """s = B · P_light · V_light · p, divided by w: texture u, v and the depth from the light."""
    s = np.c_[points, np.ones(len(points))] @ matrix(info["light"]["shadowMatrix"]).T
    return s[:, :3] / s[:, 3:]


def towards_light(info: dict, points: np.ndarray) -> np.ndarray:
    light = info["light"]
    if light.get("direction") is not None:
        return np.tile(light["direction"], (len(points), 1))
    to_light = np.asarray(light["position"]) - points
    return to_light / np.linalg.norm(to_light, axis=1, keepdims=True)


def shadow_depth_bias(info: dict, params: dict, points, normals) -> np.ndarray:
    """b = bias + slopeBias · min(tan θ, 10), cos θ = N · L (shadow-lit.frag)."""
    cos = np.maximum(np.einsum("ij,ij->i", normals, towards_light(info, points)), 1e-4)
    return params["bias"] + params["slopeBias"] * np.minimum(np.sqrt(1 - cos**2) / cos, SHADOW_MAX_SLOPE)


def shadow_map_visibility(smap: ShadowMap, info: dict, params: dict, points, normals, gaps: bool = False,
                          shift: tuple[float, float] = (0.0, 0.0)):
    """The lesson's lookup: PCF over N × N whole-texel offsets of textureProj on the map,
    each a LEQUAL comparison of the biased reference depth at the nearest texel, or the
    bilinear blend of the 2 × 2 nearest comparisons with filter=linear. With `gaps`, also
    the smallest |reference − stored| of all the comparisons: how close the pixel is to
    a tie, which the GPU's fixed-point rasterization may break the other way. `shift`
    moves the lookups by a fraction of a texel (to find pixels on a texel's border)."""
    u, v, z = shadow_coordinates(info, points).T
    reference = z - shadow_depth_bias(info, params, points, normals)
    radius = (int(params["pcf"]) - 1) // 2
    gap = np.full(len(points), np.inf)

    def lit(iu, iv):
        nonlocal gap
        stored = smap.lookup(iu, iv)[0]
        gap = np.minimum(gap, np.abs(reference - stored))
        return (reference <= stored).astype(np.float64)

    total = np.zeros(len(points))
    for dv in range(-radius, radius + 1):
        for du in range(-radius, radius + 1):
            x, y = u * smap.size + du + shift[0], v * smap.size + dv + shift[1]
            if params["filter"] == "nearest":
                total += lit(np.floor(x).astype(np.int64), np.floor(y).astype(np.int64))
                continue
            x0, y0 = np.floor(x - 0.5), np.floor(y - 0.5)
            fx, fy = x - 0.5 - x0, y - 0.5 - y0
            x0, y0 = x0.astype(np.int64), y0.astype(np.int64)
            total += ((1 - fx) * (1 - fy) * lit(x0, y0) + fx * (1 - fy) * lit(x0 + 1, y0)
                      + (1 - fx) * fy * lit(x0, y0 + 1) + fx * fy * lit(x0 + 1, y0 + 1))
    visibility = total / (2 * radius + 1) ** 2
    return (visibility, gap) if gaps else visibility


def exact_light_visibility(info: dict, points: np.ndarray, only_away: bool = False) -> np.ndarray:
    """1 where the exact segment to the light (or, directional, 100 units towards it)
    crosses no surface, 0 where it does."""
    light = info["light"]
    target = light["position"] if light.get("direction") is None else points + 100 * np.asarray(light["direction"])
    return (segment_crossings(points, target, info["objects"], only_away) == 0).astype(np.float64)


@dataclass
class ShadowView:
    """The lesson's scene view: what every pixel sees, with the light marker."""

    scene: Scene
    points: np.ndarray  # (N, 3) the nearest surface point (the eye where nothing is hit)
    normals: np.ndarray
    which: np.ndarray  # index in info()["objects"], len(objects) for the marker, -1 for none

    def image(self, visibility: np.ndarray) -> np.ndarray:
        """Phong with the light's visibility per pixel; the marker unlit; background elsewhere."""
        info = self.scene.info
        colour = np.tile(np.asarray(info["background"], dtype=np.float64), (len(self.which), 1))
        for index, obj in enumerate(info["objects"]):
            mask = self.which == index
            colour[mask] = phong(self.points[mask], self.normals[mask], self.scene.rays.origin, info["light"],
                                 obj["material"], visibility[mask])
        colour[self.which == len(info["objects"])] = info["marker"]["colour"]
        return to_bytes(quantize(colour)).reshape(*self.scene.rays.shape, 3)

    def on(self, name: str) -> np.ndarray:
        names = [obj["name"] for obj in self.scene.info["objects"]]
        return (self.which == names.index(name)).reshape(self.scene.rays.shape)


def shadow_view(info: dict) -> ShadowView:
    scene = Scene(info)
    marker = info["marker"]
    scene.add_surface("marker", hit_object(marker["shape"], matrix(marker["model"]), scene.rays))
    names = [obj["name"] for obj in info["objects"]] + ["marker"]
    t, which, normals = nearest_hit(scene.hits, names)
    return ShadowView(scene, scene.points(t), normals, which)


def shadow_map_grey(smap: ShadowMap, info: dict, side: int) -> tuple[np.ndarray, np.ndarray]:
    """shadow-map-view.frag in a side × side viewport (rows top to bottom): the texel
    under each pixel centre as linear depth, near plane 0 to far plane 1, in bytes;
    and the stored surface of that texel."""
    light = info["light"]
    index = np.floor((np.arange(side) + 0.5) / side * smap.size).astype(np.int64)
    iu, iv = np.meshgrid(index, index[::-1])
    depth, surface = (values.reshape(side, side) for values in smap.lookup(iu.ravel(), iv.ravel()))
    near, far = light["near"], light["far"]
    if light.get("direction") is None:
        depth = near * far / (far - depth * (far - near))
        depth = (depth - near) / (far - near)
    return np.round(np.clip(depth, 0, 1) * 255).astype(np.int32), surface


# ---- Mirrors (web/js/lessons/mirrors.js) ----


@dataclass
class MirrorView:
    """One view of the mirrors lesson: the real scene, the reflected one (the reflected
    camera's rays, clipped at the mirror's plane) and where the mirror's front is seen."""

    real: Scene
    reflected: Scene
    marked: np.ndarray  # (H, W) bool: the stencil's 1 (the mirror's front, nothing drawn before it)

    def interior(self, margin: int = 1) -> np.ndarray:
        return self.real.interior(margin) & self.reflected.interior(margin)

    def seen(self) -> np.ndarray:
        """Where the mirror is the nearest real surface (the glass, not a thing in front of it)."""
        _, which, _ = nearest_hit(self.real.hits)
        return (which == list(self.real.hits).index("mirror")).reshape(self.real.rays.shape) & self.marked

    def ties(self) -> np.ndarray:
        """Pixels where a reflected surface and a real one are at the same depth (the
        reflected floor on the real floor behind a wall mirror, with stencil=off): which
        one wins LESS is the rasterizer's whim."""
        real, _, _ = nearest_hit(self.real.hits)
        reflected, _, _ = nearest_hit(self.reflected.hits)
        with np.errstate(invalid="ignore"):
            tie = np.abs(real - reflected) < 0.01 * np.minimum(real, reflected)
        return tie.reshape(self.real.rays.shape)


def mirror_view(info: dict, view_index: int = 0, clip: bool = True) -> MirrorView:
    reflection = matrix(info["reflection"])
    scene_objects = [obj for obj in info["objects"] if not obj.get("mirror")]
    reflected = Scene({**reflected_view(info, reflection, view_index), "objects": scene_objects})
    if clip:
        for name, hits in reflected.hits.items():
            reflected.hits[name] = [clip_to_plane(hit, reflected.rays, info["mirror"]["plane"]) for hit in hits]
    real = Scene(info, view_index)
    mirror = real.hits["mirror"][0]
    return MirrorView(real, reflected, (mirror.valid & mirror.front_facing).reshape(real.rays.shape))


def mirror_render(view: MirrorView, params: dict) -> np.ndarray:
    """The lesson's image in bytes. Stencil method: (1) mark the mirror, (2) the reflected
    scene (culled, lit by the real light from the reflected eye: the same as R-transformed
    objects with the mirrored light), only where marked unless stencil=off, (3) the
    mirror's depth, (4) the real scene, (5) the mirror's tint over at mirrorAlpha. The
    texture method gives the same image: its reflection only shows through the mirror."""
    info = view.real.info
    names = [obj["name"] for obj in info["objects"] if not obj.get("mirror")]
    reflection = view.reflected.run([Draw(name, cull="back") for name in names], info["background"])
    colour, depth = reflection.colour, reflection.depth
    marked = view.marked.ravel()
    if params["method"] == "texture" or params["stencil"] == "on":
        colour = np.where(marked[:, None], colour, quantize(np.asarray(info["background"], dtype=np.float64)))
        depth = np.where(marked, depth, np.inf)
    start = Buffers(colour, depth, marked.astype(np.int64))
    draws = [Draw("mirror", cull="back", colour_write=False)]
    draws += [Draw(name, cull="back") for name in names]
    draws.append(Draw("mirror", cull="back", blend="over", depth_write=False, polygon_offset=True,
                      colour=tuple(info["mirror"]["tint"]), alpha=params["mirrorAlpha"]))
    image = view.real.run(draws, info["background"], start).colour
    return to_bytes(image).reshape(*view.real.rays.shape, 3)



# --- SSAO (lesson ssao) ---


@dataclass
class GBuffer:
    """SSAO pass 1, exact: per pixel, in GL's orientation (row 0 at the bottom, like texelFetch)."""

    position: np.ndarray  # (H, W, 3) eye-space point seen through the pixel centre
    normal: np.ndarray  # (H, W, 3) eye-space normal, turned towards the camera
    depth: np.ndarray  # (H, W) eye-space depth −z; 0 where the background shows
    which: np.ndarray  # (H, W) index in info()["objects"] of what is seen, −1 for background
    world: np.ndarray  # (H, W, 3) the world point
    world_normal: np.ndarray  # (H, W, 3)
    projection_scale: tuple[float, float]  # P[0][0], P[1][1]


def to_gl_rows(image: np.ndarray) -> np.ndarray:
    """Image rows (top first) to GL rows (bottom first), and back: the same flip."""
    return image[::-1]


def ssao_gbuffer(info: dict, view_index: int = 0, size: tuple[int, int] | None = None) -> GBuffer:
    """Pass 1 for one view, at the view's size or at `size` (width, height): the same
    camera through the pixel centres of a smaller buffer (aoResolution=half)."""
    if size is not None:
        view = info["views"][view_index]
        info = {**info, "views": [{**view, "viewport": [0, 0, *size]}]}
        view_index = 0
    scene = Scene(info, view_index)
    t, which, normal = nearest_hit(scene.hits)
    hit = np.isfinite(t)
    world = scene.points(np.where(hit, t, 0.0))
    eye = world @ scene.view[:3, :3].T + scene.view[:3, 3]
    eye_normal = normal @ scene.view[:3, :3].T
    facing_away = np.einsum("ij,ij->i", eye_normal, eye) > 0  # a one-sided plane seen from behind
    eye_normal[facing_away] *= -1
    height, width = scene.rays.shape
    shape = lambda a: to_gl_rows(a.reshape(height, width, *a.shape[1:]))  # noqa: E731
    projection = matrix(info["views"][view_index]["projection"])
    return GBuffer(
        shape(np.where(hit[:, None], eye, 0.0)),
        shape(np.where(hit[:, None], eye_normal, 0.0)),
        shape(np.where(hit, -eye[:, 2], 0.0)),
        shape(np.where(hit, which, -1)),
        shape(world),
        shape(normal),
        (float(projection[0, 0]), float(projection[1, 1])),
    )


def noise_rotations(info: dict) -> np.ndarray:
    """The 4×4 rotation texture as ssao.frag reads it: (cos, sin) through 8 bits, (4, 4, 2)."""
    angles = np.asarray(info["rotationAngles"])
    stored = np.round((np.stack([np.cos(angles), np.sin(angles)], axis=1) * 0.5 + 0.5) * 255)
    return (stored / 255 * 2 - 1).reshape(4, 4, 2)  # texel (x, y) is entry 4 y + x


def ssao_occlusion(g: GBuffer, info: dict, params: dict) -> np.ndarray:
    """SSAO pass 2 (web/shaders/ssao.frag) from the lecture's term: the mean over the
    kernel of max(0, n · v) / (1 + d), then 1 − strength · that, clamped; GL rows."""
    height, width = g.depth.shape
    kernel = np.asarray(info["kernel"], dtype=np.float32).astype(np.float64)
    ys, xs = np.mgrid[0:height, 0:width]
    if params["noise"] == "on":
        rotation = noise_rotations(info)[ys % 4, xs % 4]
    else:
        rotation = np.broadcast_to([1.0, 0.0], (height, width, 2))
    surface = g.depth > 0
    depth = np.where(surface, g.depth, 1.0)
    size = np.array([width, height], dtype=np.float64)
    pixels = params["radius"] * np.array(g.projection_scale) * 0.5 * size / depth[..., None]
    occlusion = np.zeros((height, width))
    for kx, ky in kernel:
        offset = np.stack([kx * rotation[..., 0] - ky * rotation[..., 1], kx * rotation[..., 1] + ky * rotation[..., 0]], -1)
        step = np.floor(offset * pixels + 0.5).astype(np.int64)
        nx = np.clip(xs + step[..., 0], 0, width - 1)
        ny = np.clip(ys + step[..., 1], 0, height - 1)
        to_neighbour = g.position[ny, nx] - g.position
        d = np.linalg.norm(to_neighbour, axis=-1)
        counts = (g.depth[ny, nx] > 0) & (d >= 1e-4)
        cosine = np.einsum("...i,...i->...", g.normal, to_neighbour) / np.where(counts, d, 1.0)
        occlusion += np.where(counts, np.maximum(0.0, cosine) / (1.0 + d), 0.0)
    occlusion /= len(kernel)
    return np.where(surface, np.clip(1.0 - params["strength"] * occlusion, 0.0, 1.0), 1.0)


def ssao_blur(raw: np.ndarray, depth: np.ndarray, bilateral: bool) -> np.ndarray:
    """SSAO pass 3 (web/shaders/ssao-blur.frag): the mean over the 4×4 block from −2 to
    +1, edges clamped; bilateral weights exp(−Δz² / (0.02 z)²); GL rows."""
    height, width = raw.shape
    ys, xs = np.mgrid[0:height, 0:width]
    total = np.zeros_like(raw)
    weights = np.zeros_like(raw)
    sigma = 0.02 * np.where(depth > 0, depth, 1.0)
    for dy in range(-2, 2):
        for dx in range(-2, 2):
            ny, nx = np.clip(ys + dy, 0, height - 1), np.clip(xs + dx, 0, width - 1)
            weight = np.exp(-((depth[ny, nx] - depth) ** 2) / sigma**2) if bilateral else np.ones_like(raw)
            total += weight * raw[ny, nx]
            weights += weight
    return np.where(depth > 0, total / weights, 1.0)


def ssao_lit(g: GBuffer, info: dict, accessibility: np.ndarray) -> np.ndarray:
    """SSAO pass 4: Phong with its ambient term times the accessibility; GL rows, (H, W, 3)."""
    eye = np.asarray(info["camera"]["eye"], dtype=np.float64)
    image = np.tile(np.asarray(info["background"], dtype=np.float64), (*g.depth.shape, 1))
    for index, obj in enumerate(info["objects"]):
        seen = g.which == index
        if seen.any():
            image[seen] = phong(g.world[seen], g.world_normal[seen], eye, info["light"], obj["material"],
                                accessibility=accessibility[seen])
    return image


def upsample(image: np.ndarray, size: tuple[int, int], linear: bool) -> np.ndarray:
    """A (h, w, …) buffer read at the pixel centres of a (height, width) = size view, as
    texture() does: NEAREST, or LINEAR between texel centres, clamped at the edges."""
    height, width = size
    if image.shape[:2] == (height, width):
        return image
    coordinates = []
    for target, source in ((height, image.shape[0]), (width, image.shape[1])):
        u = (np.arange(target) + 0.5) / target * source
        if not linear:
            coordinates.append((np.minimum(np.floor(u).astype(np.int64), source - 1),))
            continue
        u = u - 0.5
        low = np.floor(u)
        fraction = u - low
        low = low.astype(np.int64)
        coordinates.append((np.clip(low, 0, source - 1), np.clip(low + 1, 0, source - 1), fraction))
    if not linear:
        return image[coordinates[0][0]][:, coordinates[1][0]]
    (y0, y1, fy), (x0, x1, fx) = coordinates
    fy = fy.reshape(-1, 1, *([1] * (image.ndim - 2)))
    fx = fx.reshape(1, -1, *([1] * (image.ndim - 2)))
    top = image[y0][:, x0] * (1 - fx) + image[y0][:, x1] * fx
    bottom = image[y1][:, x0] * (1 - fx) + image[y1][:, x1] * fx
    return top * (1 - fy) + bottom * fy


@dataclass
class SsaoViews:
    """The lesson's buffers for one view as the canvas shows them (GL rows, view size)."""

    full: GBuffer  # pass 1 at the view's own size: what the lighting pass shades
    normal: np.ndarray
    depth: np.ndarray
    raw: np.ndarray  # pass 2, 8-bit, read LINEAR
    accessibility: np.ndarray  # what the lighting pass multiplies the ambient term by


def ssao_views(info: dict, params: dict, view_index: int = 0) -> SsaoViews:
    """Passes 1–3 at the lesson's buffer size (half the view with aoResolution=half),
    each buffer stored in 8 bits where the GPU does, then read at the view's pixels."""
    _, _, width, height = info["views"][view_index]["viewport"]
    scale = 0.5 if params["aoResolution"] == "half" else 1
    small = ssao_gbuffer(info, view_index, (int(np.ceil(width * scale)), int(np.ceil(height * scale))))
    raw = np.round(ssao_occlusion(small, info, params) * 255) / 255
    blurred = raw if params["blur"] == "off" else ssao_blur(raw, small.depth, params["blur"] == "bilateral")
    size = (height, width)
    return SsaoViews(
        ssao_gbuffer(info, view_index),
        upsample(small.normal, size, linear=False),
        upsample(small.depth, size, linear=False),
        upsample(raw, size, linear=True),
        upsample(np.round(blurred * 255) / 255, size, linear=True),
    )
