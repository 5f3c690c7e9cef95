"""The Phong model of web/shaders/phong.frag, evaluated in numpy in world space.

The lecture takes Phong as known and names its ambient term a constant («Ambient
Occlusion»: "el modelo de Phong utiliza un valor constante para la iluminación
ambiente"). Two factors attenuate the model here: a light visibility in [0, 1] scales
the diffuse and specular terms (a shadow: 0 or 1 for the exact ray, the share of lit
texels with percentage-closer filtering, "valor de atenuación de la luz"), and an
accessibility scales the ambient term alone (ambient occlusion).
"""

from __future__ import annotations

import numpy as np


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
