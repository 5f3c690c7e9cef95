"""The transparency lesson's draw order (web/js/lessons/transparency.js), from its parameters.

Listado 1 of the lecture: the opaque objects first, then the transparent ones back to
front, blended with the over operator of formula (1), without depth writes, each closed
object drawn twice (cullFace FRONT, then BACK). Each of the demo's mistake switches
changes one of those steps; alphaMode=premultiplied blends the lesson's straight colour
with the factors for premultiplied alpha, C_final = C_fragment + (1 − alpha) · C_framebuffer.
`LECTURE_ALPHAS` are the alphas of «Ejemplo de transparencia».
"""

from __future__ import annotations

from tests.oracle.pipeline import Draw, Scene

# Lecture, "Ejemplo de transparencia": alpha 0.3, 0.5 and 0.7.
LECTURE_ALPHAS = {"red": 0.3, "green": 0.5, "blue": 0.7}


def transparency_draws(scene: Scene, params: dict) -> list[Draw]:
    """Listado 1 of the lecture, with the demo's mistake switches."""
    objects = scene.info["objects"]
    opaque = [obj["name"] for obj in objects if not obj["transparent"]]
    transparent = [obj["name"] for obj in objects if obj["transparent"]]
    if params["sort"] != "none":
        transparent.sort(key=scene.view_depth, reverse=params["sort"] == "back-to-front")
    passes = {"two-pass": ["front", "back"], "cull-back": ["back"], "none": [None]}[params["faces"]]
    blend = params["blend"]
    if blend == "over" and params.get("alphaMode") == "premultiplied":
        blend = "premultiplied"  # gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA) on the lesson's straight colour
    glass = [
        Draw(name, cull, blend=blend, depth_write=params["depthWrite"] == "on")
        for name in transparent
        for cull in passes
    ]
    solid = [Draw(name) for name in opaque]
    return solid + glass if params["order"] == "opaque-first" else glass + solid
