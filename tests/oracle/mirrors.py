"""The mirrors lesson (web/js/lessons/mirrors.js): the lecture's «Espejo por simetría».

`reflection_matrix` is the symmetry about the mirror's plane N·x + d = 0,
x' = x − 2 (N·x + d) N; the reflected scene is what the reflected camera V · R sees
(`reflected_view`), clipped at the plane so that nothing behind the mirror shows
(`clip_to_plane`). `mirror_render` follows the lecture's «Procedimiento»: the mirror
into the stencil buffer, the reflected scene where it is marked, the normal scene, then
the mirror with transparency (formula (1)). The texture method (a camera behind the
mirror, «Espejos, Descripción») gives the same image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tests.oracle.pipeline import Buffers, Draw, Scene, quantize, to_bytes
from tests.oracle.rays import Hit, Rays, matrix, nearest_hit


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
