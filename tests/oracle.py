"""Analytic oracle: what every pixel must be, computed in numpy from the lecture.

Rays are cast through pixel centres with the demo's own camera matrices; each
object (all are cubes or planes) is intersected exactly; the Phong model is
evaluated at each hit; and the fragments are pushed through a small model of
the per-fragment pipeline (culling, depth test with LESS, depth mask, blending
with the lecture's formula (1), an 8-bit framebuffer). The draw sequence is
built here from the parameters, independently of the JavaScript.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Lecture, "Ejemplo de transparencia": alpha 0.3, 0.5 and 0.7.
LECTURE_ALPHAS = {"red": 0.3, "green": 0.5, "blue": 0.7}


def matrix(column_major: list[float]) -> np.ndarray:
    return np.array(column_major, dtype=np.float64).reshape(4, 4).T


@dataclass
class Rays:
    origin: np.ndarray  # (3,) the eye
    direction: np.ndarray  # (N, 3)
    shape: tuple[int, int]  # (height, width) of the image they cover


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
    inverse = np.linalg.inv(model)
    origin = inverse[:3, :3] @ rays.origin + inverse[:3, 3]
    return origin, rays.direction @ inverse[:3, :3].T


def _world_normals(model: np.ndarray, faces: np.ndarray) -> np.ndarray:
    normal_matrix = np.linalg.inv(model[:3, :3]).T
    normals = FACE_NORMALS[np.maximum(faces, 0)] @ normal_matrix.T
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _hit(model, rays, t, faces) -> Hit:
    normals = _world_normals(model, faces)
    front = np.einsum("ij,ij->i", normals, rays.direction) < 0
    return Hit(t, np.where(np.isnan(t), -1, faces), normals, front)


def hit_cube(model: np.ndarray, rays: Rays) -> tuple[Hit, Hit]:
    """Entry and exit of the unit cube [-0.5, 0.5]^3 placed by `model` (slab method)."""
    origin, direction = _to_object(model, rays)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-0.5 - origin) / direction
        t2 = (0.5 - origin) / direction
    near, far = np.minimum(t1, t2), np.maximum(t1, t2)
    t_in, t_out = near.max(axis=1), far.min(axis=1)
    axis_in, axis_out = near.argmax(axis=1), far.argmin(axis=1)
    rows = np.arange(len(direction))
    positive_dir_in = direction[rows, axis_in] > 0
    positive_dir_out = direction[rows, axis_out] > 0
    face_in = 2 * axis_in + positive_dir_in  # entering through the −axis face when moving along +axis
    face_out = 2 * axis_out + ~positive_dir_out
    hit = (t_out > t_in) & (t_in > 0)
    return (
        _hit(model, rays, np.where(hit, t_in, np.nan), face_in),
        _hit(model, rays, np.where(hit, t_out, np.nan), face_out),
    )


def hit_plane(model: np.ndarray, rays: Rays) -> Hit:
    """The unit square y = 0, |x|, |z| <= 0.5 placed by `model`; its only face faces +Y."""
    origin, direction = _to_object(model, rays)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -origin[1] / direction[:, 1]
    local = origin + t[:, None] * direction
    inside = (t > 0) & (np.abs(local[:, 0]) <= 0.5) & (np.abs(local[:, 2]) <= 0.5)
    return _hit(model, rays, np.where(inside, t, np.nan), np.full(len(t), 2))


def phong(points, normals, eye, light: dict, material: dict) -> np.ndarray:
    """web/shaders/phong.frag in world space (the same vectors, another frame)."""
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
    colour = (
        np.asarray(material["ambient"]) * tint * light["ambient"]
        + np.asarray(material["diffuse"]) * tint * light["diffuse"] * lit[:, None]
        + np.asarray(material["specular"]) * light["specular"] * specular[:, None]
    )
    return np.clip(colour, 0, 1)


def over(source, alpha, destination) -> np.ndarray:
    """Lecture formula (1): C_final = alpha · C_fragment + (1 − alpha) · C_framebuffer."""
    return alpha * source + (1 - alpha) * destination


@dataclass(frozen=True)
class Draw:
    """One drawSolid() call and the GL state it runs with."""

    name: str
    cull: str | None = None  # None, "front" or "back"
    blend: str | None = None  # None, "over" or "swapped"
    depth_write: bool = True


def quantize(colour: np.ndarray) -> np.ndarray:
    """What an 8-bit framebuffer keeps of a colour."""
    return np.round(np.clip(colour, 0, 1) * 255) / 255


class Scene:
    """The demo's objects (from info()) intersected with every ray of one view."""

    def __init__(self, info: dict, view_index: int = 0):
        view = info["views"][view_index]
        self.info = info
        self.rays = camera_rays(view["view"], view["projection"], view["viewport"])
        self.viewport = view["viewport"]
        self.view = matrix(view["view"])
        self.objects = {obj["name"]: obj for obj in info["objects"]}
        self.hits: dict[str, list[Hit]] = {}
        for obj in info["objects"]:
            model = matrix(obj["model"])
            self.hits[obj["name"]] = list(hit_cube(model, self.rays)) if obj["shape"] == "cube" else [hit_plane(model, self.rays)]

    def view_depth(self, name: str) -> float:
        centre = self.view @ matrix(self.objects[name]["model"])[:, 3]
        return -centre[2]

    def render(self, draws: list[Draw], background) -> np.ndarray:
        """Runs the draws through the per-fragment pipeline; returns an (H, W, 3) image in [0, 1]."""
        return self._run(draws, background)[0].reshape(*self.rays.shape, 3)

    def eye_depth(self, draws: list[Draw]) -> np.ndarray:
        """The depth buffer the draws leave, as eye-space depth (inf where nothing was written)."""
        t = self._run(draws, (0, 0, 0))[1]
        forward = -self.view[2, :3]  # the camera looks down −z of view space
        return (t * (self.rays.direction @ forward)).reshape(self.rays.shape)

    def _run(self, draws: list[Draw], background) -> tuple[np.ndarray, np.ndarray]:
        count = len(self.rays.direction)
        colour = np.tile(quantize(np.asarray(background, dtype=np.float64)), (count, 1))
        depth = np.full(count, np.inf)
        for draw in draws:
            material = self.objects[draw.name]["material"]
            # Within one draw call fragments arrive in triangle (face) order.
            for slot in self._face_ordered(self.hits[draw.name]):
                t, normal, front, valid = slot
                keep = valid & ~np.isnan(t)
                if draw.cull == "front":
                    keep &= ~front
                elif draw.cull == "back":
                    keep &= front
                keep &= t < depth  # gl.depthFunc(gl.LESS)
                if not keep.any():
                    continue
                points = self.rays.origin + t[keep, None] * self.rays.direction[keep]
                source = phong(points, normal[keep], self.rays.origin, self.info["light"], material)
                alpha = material["alpha"]
                if draw.blend == "over":
                    source = over(source, alpha, colour[keep])
                elif draw.blend == "swapped":
                    source = over(source, 1 - alpha, colour[keep])
                colour[keep] = quantize(source)
                if draw.depth_write:
                    depth[keep] = t[keep]
        return colour, depth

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
        """The object's fragments of each pixel, lower face index first (mesh order)."""
        if len(hits) == 1:
            hit = hits[0]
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
