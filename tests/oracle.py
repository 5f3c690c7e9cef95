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


def hit_object(shape: str, model: np.ndarray, rays: Rays) -> list[Hit]:
    """Every surface crossing of one of the course's shapes (info()["objects"][i]["shape"])."""
    if shape == "cube":
        return list(hit_cube(model, rays))
    if shape == "sphere":
        return list(hit_sphere(model, rays))
    if shape == "plane":
        return [hit_plane(model, rays)]
    raise ValueError(f"the oracle has no shape «{shape}»")


def segment_crossings(points: np.ndarray, target: np.ndarray, objects: list[dict]) -> np.ndarray:
    """How many times the segment from each point to `target` (a light) crosses the
    surfaces of `objects` (info() entries with shape and model), ends excluded. Zero
    means the target is visible from the point: the exact shadow ray."""
    to_target = np.asarray(target, dtype=np.float64) - points
    length = np.linalg.norm(to_target, axis=1)
    rays = Rays(points, to_target / length[:, None], (len(points),))
    inside = lambda t: (t > SEGMENT_EPSILON) & (t < length - SEGMENT_EPSILON)  # noqa: E731
    count = np.zeros(len(points), dtype=np.int64)
    for obj in objects:
        model = matrix(obj["model"])
        if obj["shape"] == "plane":
            count += inside(np.nan_to_num(hit_plane(model, rays).t))
            continue
        span = _cube_span if obj["shape"] == "cube" else _sphere_span
        t_in, t_out, crosses, _, _ = span(model, rays)
        count += crosses & inside(t_in)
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


def phong(points, normals, eye, light: dict, material: dict, visibility=None) -> np.ndarray:
    """web/shaders/phong.frag in world space (the same vectors, another frame).
    `visibility` (per point, 0..1) scales the diffuse and specular terms: the light's
    attenuation by a shadow; the ambient term is never shadowed."""
    tint = np.ones_like(points)
    if "checkerTint" in material:
        cells = np.floor(points[:, [0, 2]] / material["checkerSize"])
        odd = (cells.sum(axis=1) % 2) == 1
        tint[odd] = material["checkerTint"]
    to_light = np.asarray(light["position"]) - points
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
    colour = (
        np.asarray(material["ambient"]) * tint * light["ambient"]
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

    def run(self, draws: list[Draw], background) -> Buffers:
        count = len(self.rays.direction)
        colour = np.tile(quantize(np.asarray(background, dtype=np.float64)), (count, 1))
        depth = np.full(count, np.inf)
        stencil = np.zeros(count, dtype=np.int64)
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
