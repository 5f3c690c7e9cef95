"""The SSAO lesson's ground truth: ambient occlusion by casting rays, in numpy.

The lecture: accessibility «se puede calcular lanzando rayos desde el punto y
comprobar si intersectan en una distancia próxima». For every pixel of the page's
camera we find the visible surface point (primary rays against the scene's analytic
shapes), cast cosine-weighted rays over the hemisphere around its normal, and count
the ones that hit any object closer than `radius`: A = 1 − blocked / rays.

The scene is web/scenes/ssao.json, the same file the page draws, cast against as
server/references/ray_scene.py does. The page's default view is here too (`orbit_camera`,
DEFAULT_*), for the tests and the benchmark.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from server.references import ray_scene
from server.references.ray_scene import Progress, Scene, grey_image, primary_hits, span, stratified_square
from server.site.paths import WEB_DIR

SCENE_FILE = WEB_DIR / "scenes" / "ssao.json"

# Part of the cache key: bump it whenever a change alters the computed values.
ALGORITHM_VERSION = 1
RAYS = 64  # an 8×8 grid of strata
SEED = 1221
# Occlusion rays start this far off the surface, along the normal, so that rounding in
# the primary hit does not make a surface occlude itself.
EPSILON = 1e-4
# Points per chunk: 2048 × 64 rays keeps each temporary array at a few megabytes.
CHUNK = 2048

# The lesson's default reference: the page's default view at its largest size, its radius.
DEFAULT_SIZE = (384, 256)
DEFAULT_RADIUS = 0.5


def load_scene(path: Path = SCENE_FILE) -> Scene:
    return ray_scene.load_scene(path)


def concentric_disk(square: np.ndarray) -> np.ndarray:
    """Shirley and Chiu's map of the unit square onto the unit disk: area-preserving, and it
    keeps strata compact, so the stratified estimate stays low in noise."""
    a, b = 2 * square[..., 0] - 1, 2 * square[..., 1] - 1
    wide = np.abs(a) > np.abs(b)
    radius = np.where(wide, a, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        angle = np.where(wide, np.pi / 4 * (b / a), np.pi / 2 - np.pi / 4 * (a / b))
    angle = np.nan_to_num(angle)  # the centre, a = b = 0
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to each normal and to each other (Duff et al. 2017:
    no branch, no singularity)."""
    x, y, z = normals[:, 0], normals[:, 1], normals[:, 2]
    sign = np.where(z >= 0, 1.0, -1.0)
    a = -1 / (sign + z)
    b = x * y * a
    tangent = np.stack([1 + sign * x * x * a, sign * b, -sign * x], axis=1)
    bitangent = np.stack([b, sign + y * y * a, -y], axis=1)
    return tangent, bitangent


def hemisphere_directions(normals: np.ndarray, square: np.ndarray) -> np.ndarray:
    """Cosine-weighted directions by Malley's method: a uniform point on the disk, lifted to
    the hemisphere. square is (N, R, 2); the result (N, R, 3)."""
    disk = concentric_disk(square)
    up = np.sqrt(np.maximum(0, 1 - (disk * disk).sum(axis=-1)))
    tangent, bitangent = tangent_frames(normals)
    return (
        disk[..., :1] * tangent[:, None] + disk[..., 1:] * bitangent[:, None] + up[..., None] * normals[:, None]
    )


def accessibility(
    scene: Scene,
    points: np.ndarray,
    normals: np.ndarray,
    radius: float,
    rays: int = RAYS,
    seed: int = SEED,
    own: np.ndarray | None = None,
    progress: Progress | None = None,
) -> np.ndarray:
    """A in [0, 1] for each surface point: the share of `rays` cosine-weighted rays over the
    hemisphere of its normal that hit no object at 0 < t < radius.

    `own` (optional) is each point's object index: it is skipped for that point, since a
    ray leaving a plane or a convex solid on its outer side never meets it again.

    The strata are the same for every point, shifted by a random offset per point
    (Cranley–Patterson rotation): each estimate stays unbiased and stratified, and the
    noise does not line up across the image. Deterministic for a given seed, however the
    work is chunked."""
    pattern = stratified_square(rays, seed)
    shifts = np.random.default_rng(seed + 1).random((len(points), 2))
    origins = points + EPSILON * normals
    indices = np.arange(len(scene.objects))[:, None]
    result = np.ones(len(points))
    for start in range(0, len(points), CHUNK):
        chunk = slice(start, min(start + CHUNK, len(points)))
        # Only points within `radius` of an object's box can reach it in time; points
        # that reach none (the open floor) keep A = 1 without casting a ray.
        near = np.array([obj.distance_to_bounds(origins[chunk]) < radius for obj in scene.objects])
        if own is not None:
            near &= indices != own[chunk]
        active = near.any(axis=0)
        directions = hemisphere_directions(normals[chunk][active], (pattern[None] + shifts[chunk][active, None]) % 1.0)
        blocked = np.zeros((len(directions), rays), dtype=bool)
        for obj, reach in zip(scene.objects, near[:, active]):
            if reach.any():
                local_origins, local_directions = obj.to_local(origins[chunk][active][reach], directions[reach])
                t_in, t_out = span(obj.shape, local_origins[:, None], local_directions)
                blocked[reach] |= (t_out > 0) & (t_in < radius)
        result[start + np.flatnonzero(active)] = 1 - blocked.mean(axis=1)
        if progress is not None:
            progress(chunk.stop / len(points))
    return result


def ray_traced_image(
    scene: Scene,
    view: Sequence[float],
    projection: Sequence[float],
    width: int,
    height: int,
    radius: float,
    rays: int = RAYS,
    progress: Progress | None = None,
) -> np.ndarray:
    """H×W×4 uint8, rows top to bottom: grey round(255·A) on surfaces with alpha 255,
    transparent black on the background (what the cache stores as PNG)."""
    surface = primary_hits(scene, view, projection, width, height)
    seen = surface.objects >= 0
    values = np.zeros(len(seen))
    values[seen] = accessibility(
        scene, surface.points[seen], surface.normals[seen], radius, rays, own=surface.objects[seen], progress=progress
    )
    return grey_image(values, seen, width, height)
