"""The SSAO lesson's four passes (web/js/lessons/ssao.js, web/shaders/ssao*.frag) in numpy.

Pass 1 (`ssao_gbuffer`): normal and depth per pixel, exact, from the camera rays ("en un
FBO se almacena normal y profundidad por píxel"). Pass 2 (`ssao_occlusion`): the
lecture's occlusion term max(0, dot(n, v)) · (1,0 / (1,0 + d)) averaged over the page's
kernel, turned by its rotation texture ("los vecinos se muestrean de forma aleatoria").
Pass 3 (`ssao_blur`): the 4×4 box or bilateral blur ("para ser suavizado"). Pass 4
(`ssao_lit`): Phong with its ambient term times the accessibility. `ssao_views` chains
them at the lesson's buffer size, with its 8-bit storage and texture filtering
(`upsample`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tests.oracle.phong import phong
from tests.oracle.pipeline import Scene
from tests.oracle.rays import matrix, nearest_hit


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
