"""The shadow-mapping lesson's ground truth: how much of a square area light each
pixel's surface point sees, by casting shadow rays, in numpy.

The lecture's shadow test asks whether the light sees the point; a light with an area
is seen in part, and that part is the penumbra's soft shadow. For every pixel of the
page's camera we find the visible surface point (server/references/ray_scene.py), cast one
shadow ray to a jittered point in each of the strata of a square light of side
`light_size` centred on the light's position and facing the point its spot light looks
at, and count the rays no shape blocks (exact hits against the boxes, planes and
spheres): visibility = unblocked / samples. A point whose surface faces away from the
light's centre (N·L ≤ 0) has visibility 0, as the lesson's lighting has no diffuse
term there.

The scene is web/scenes/shadow-mapping.json, the same file the page draws. The
square's sides run along the light camera's own axes (shadow-mapping.js's
lightCamera: lookAt from the light to the target, with up = +Y, or −Z from straight
above), so the light is the square the light's frustum starts from. The page's
default view and light are here too (DEFAULT_*), for the tests and the benchmark.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from server.references.ray_scene import (
    Progress,
    Scene,
    column_major,
    look_at,
    objects_from,
    primary_hits,
    span,
    stratified_square,
)
from server.site.paths import WEB_DIR

SCENE_FILE = WEB_DIR / "scenes" / "shadow-mapping.json"

# Part of the cache key: bump it whenever a change alters the computed values.
ALGORITHM_VERSION = 1
SAMPLES = 256  # a 16×16 grid of strata over the light
SEED = 1705
# Shadow rays start this far off the surface, along the normal, so that rounding in the
# primary hit does not make a surface shadow itself.
EPSILON = 1e-4
# Points per chunk: 1024 × 256 rays keeps each temporary array at a few megabytes.
CHUNK = 1024
# Closer than this to the vertical through the target, the light camera's up is −Z
# (shadow-mapping.js's lightCamera: lookAt's up must not be parallel to the view).
OVERHEAD = 1e-3

# The lesson's default reference: the page's default view at the largest size the page
# asks for (as SSAO's), its default light and light size.
DEFAULT_SIZE = (384, 256)
DEFAULT_LIGHT = (-4.0, 5.0, 0.5)
DEFAULT_LIGHT_SIZE = 0.5


@dataclass
class LitScene(Scene):
    """The shapes, and the point the scene's spot light looks at (the file's light.target)."""

    target: np.ndarray


def scene_from_json(data: bytes | str) -> LitScene:
    description = json.loads(data)
    return LitScene(objects_from(description), np.asarray(description["light"]["target"], dtype=np.float64))


def load_scene(path: Path = SCENE_FILE) -> LitScene:
    return scene_from_json(path.read_bytes())


def light_axes(light_position: Sequence[float], target: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """The square's two unit side directions: the light camera's right and up (its view's
    first two rows), as lightCamera builds the view."""
    offset = np.asarray(light_position, dtype=np.float64) - np.asarray(target, dtype=np.float64)
    up = (0, 0, -1) if math.hypot(offset[0], offset[2]) < OVERHEAD else (0, 1, 0)
    rotation = column_major(look_at(light_position, target, up))[:3, :3]
    return rotation[0], rotation[1]


def visibility(
    scene: LitScene,
    points: np.ndarray,
    normals: np.ndarray,
    light_position: Sequence[float],
    light_size: float,
    samples: int = SAMPLES,
    seed: int = SEED,
    progress: Progress | None = None,
) -> np.ndarray:
    """The visible fraction of the square light, in [0, 1], for each surface point (N, 3)
    with its unit normal: the share of `samples` shadow rays, one per stratum of the
    square, that no shape blocks between the point and the light (0 < t < 1 along the
    segment). The point's own shape is tested too: the part of the light below the
    point's tangent plane is hidden by it.

    The strata are the same for every point, shifted by a random offset per point
    (Cranley–Patterson rotation, as server/references/ambient_occlusion.py does): each estimate stays
    unbiased and stratified, and the noise does not line up across the image.
    Deterministic for a given seed, however the work is chunked."""
    centre = np.asarray(light_position, dtype=np.float64)
    right, up = light_axes(centre, scene.target)
    pattern = stratified_square(samples, seed)
    shifts = np.random.default_rng(seed + 1).random((len(points), 2))
    corners = centre + light_size * np.array([sx * right + sy * up for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)])
    light_box = np.array([corners.min(axis=0), corners.max(axis=0)])
    origins = points + EPSILON * normals
    facing = (normals * (centre - points)).sum(axis=1) > 0
    result = np.zeros(len(points))
    for start in range(0, len(points), CHUNK):
        chunk = slice(start, min(start + CHUNK, len(points)))
        active = np.flatnonzero(facing[chunk])
        starts = origins[chunk][active]
        # Every shadow ray of a point lies in the box around the point and the light: a
        # shape whose box misses it (the floor, for points above it) blocks none.
        low, high = np.minimum(starts, light_box[0]), np.maximum(starts, light_box[1])
        reach = np.array([np.all((low <= obj.bounds[1]) & (high >= obj.bounds[0]), axis=1) for obj in scene.objects])
        square = (pattern[None] + shifts[chunk][active, None]) % 1.0 - 0.5
        ends = centre + light_size * (square[..., :1] * right + square[..., 1:] * up)
        directions = ends - starts[:, None]  # t = 1 at the light
        blocked = np.zeros((len(active), samples), dtype=bool)
        for obj, mine in zip(scene.objects, reach):
            if mine.any():
                local_origins, local_directions = obj.to_local(starts[mine], directions[mine])
                t_in, t_out = span(obj.shape, local_origins[:, None], local_directions)
                blocked[mine] |= (t_out > 0) & (t_in < 1)
        result[start + active] = 1 - blocked.mean(axis=1)
        if progress is not None:
            progress(chunk.stop / len(points))
    return result


def visibility_image(
    scene: LitScene,
    view: Sequence[float],
    projection: Sequence[float],
    width: int,
    height: int,
    light_position: Sequence[float],
    light_size: float,
    samples: int = SAMPLES,
    progress: Progress | None = None,
) -> np.ndarray:
    """H×W float, rows top to bottom: each pixel's visibility of the light, NaN where it
    sees no surface (the background)."""
    surface = primary_hits(scene, view, projection, width, height)
    seen = surface.objects >= 0
    values = np.full(len(seen), np.nan)
    values[seen] = visibility(
        scene, surface.points[seen], surface.normals[seen], light_position, light_size, samples, progress=progress
    )
    return values.reshape(height, width)

