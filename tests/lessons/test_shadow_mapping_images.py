"""The shadow-mapping lesson against recorded images, each image itself checked
against the oracles of tests/lessons/test_shadow_mapping.py, and proof those checks can fail."""

from __future__ import annotations

import numpy as np
import pytest

from server.references.area_light import load_scene, visibility_image
from tests.expected_images import EXPECTED_DIR, check_expected, compare, read_png
from tests.lessons.test_shadow_mapping import MISTAKES, MODEL_FLIPS, TOLERANCE, Judged, flat_neighbourhood
from tests.oracle.phong import phong
from tests.oracle.pipeline import Scene, quantize, to_bytes
from tests.oracle.rays import matrix
from tests.oracle.shadow_mapping import exact_light_visibility, shadow_map, shadow_map_grey

# Correct states: the defaults, the other light, and the two views of the map.
GOLDEN = {
    "shadow-mapping-default": {},
    "shadow-mapping-directional": {"light": "directional"},
    "shadow-mapping-shadow-map": {"view": "shadow-map"},
    "shadow-mapping-light-view": {"view": "light"},
}

# The soft shadows of the square light (lightSize 0.5): PCSS and VSM.
SOFT = {
    "shadow-mapping-pcss": {"softness": "pcss"},
    "shadow-mapping-vsm": {"softness": "vsm"},
}
SOFT_MARGIN = 2  # pixels between a judged pixel and any penumbra of the ray-traced truth

# Every problem switch, drawn as the algorithm's model predicts.
PROBLEMS = {
    "shadow-mapping-acne": {"bias": 0},
    "shadow-mapping-no-slope-bias": {"slopeBias": 0},
    "shadow-mapping-peter-panning": {"bias": 0.05},
    "shadow-mapping-map-64": {"mapSize": 64},
    "shadow-mapping-cull-front": {"cullFrontInDepthPass": "on"},
    "shadow-mapping-pcf-7": {"pcf": "7"},
    "shadow-mapping-linear": {"filter": "linear", "pcf": "1"},
}


class Recorded:
    """Judged, but on the recorded image instead of a fresh snapshot."""

    def __init__(self, demo_page, name, margin="own"):
        self.judged = Judged(demo_page, margin)
        self.judged.snapshot = read_png(EXPECTED_DIR / f"{name}.png")[..., :3].astype(np.int32)


@pytest.mark.parametrize("name", list(GOLDEN) + list(PROBLEMS) + list(SOFT))
def test_matches_expected_image(demo_page, request, name):
    query = {**GOLDEN, **PROBLEMS, **SOFT}[name]
    demo_page.open("shadow-mapping", query)
    check_expected(request.config, name, demo_page.snapshot(), demo_page.context["renderer"])
    # A wrong expected image is caught too: away from edges it must obey the oracle.
    expected = read_png(EXPECTED_DIR / f"{name}.png")[..., :3].astype(np.int32)
    view = query.get("view", "scene")
    if view == "shadow-map":
        info = demo_page.info()
        x, y, side, _ = info["mapViewport"]
        grey, surface = shadow_map_grey(shadow_map(info), info, side)
        steady = flat_neighbourhood(surface)
        assert np.abs(expected[:, x : x + side] - grey[..., None]).max(axis=2)[steady].max() <= TOLERANCE
        return
    if view == "light":
        assert_light_sees_only_lit_surfaces(demo_page.info(), expected)
        return
    if name in GOLDEN:
        judged = Recorded(demo_page, name).judged
        judged.assert_matches(judged.exact())
        return
    if name in SOFT:
        # Where the whole square light is seen, or none of it, a soft shadow is the hard one.
        judged = Recorded(demo_page, name, margin=None).judged
        judged.assert_matches(judged.exact(), where=judged.exact_judged & settled_light(judged.info), flips=MODEL_FLIPS)
        return
    judged = Recorded(demo_page, name, margin=None).judged  # the model draws the shadow edges too
    model, decided = judged.model_and_decided()
    judged.assert_matches(model, where=judged.judged & decided, minimum_pixels=3000, flips=MODEL_FLIPS)


def settled_light(info) -> np.ndarray:
    """Pixels at least SOFT_MARGIN pixels from any penumbra of the square light (its
    ray-traced visibility, server/references/area_light.py, is 0 or 1 around them), flattened."""
    camera, (width, height) = info["camera"], info["canvas"]
    truth = visibility_image(load_scene(), camera["view"], camera["projection"], width, height,
                             info["light"]["position"], info["softness"]["lightSize"])
    soft = np.pad(~((truth == 0) | (truth == 1)), SOFT_MARGIN, constant_values=True)
    settled = np.ones_like(truth, dtype=bool)
    for dy in range(-SOFT_MARGIN, SOFT_MARGIN + 1):
        for dx in range(-SOFT_MARGIN, SOFT_MARGIN + 1):
            settled &= ~soft[SOFT_MARGIN + dy : SOFT_MARGIN + dy + height, SOFT_MARGIN + dx : SOFT_MARGIN + dx + width]
    return settled.ravel()


def assert_light_sees_only_lit_surfaces(info, image):
    """view=light (spot) is the scene from the light's camera: everything it shows is
    lit (the exact ray from each visible point to the light crosses nothing), so away
    from edges every pixel is Phong with visibility 1 for the light's own eye."""
    light = info["light"]
    x, y, side, _ = info["mapViewport"]
    scene = Scene({**info, "views": [{"view": light["view"], "projection": light["projection"], "viewport": [x, y, side, side]}]})
    names = [obj["name"] for obj in info["objects"]]
    t = np.full(side * side, np.inf)
    which = np.full(side * side, -1)
    normal = np.zeros((side * side, 3))
    for index, name in enumerate(names):
        for hit in scene.hits[name]:
            closer = hit.valid & (hit.t < t)
            t, which = np.where(closer, hit.t, t), np.where(closer, index, which)
            normal = np.where(closer[:, None], hit.normal, normal)
    points = scene.points(t)
    seen = which >= 0
    assert (exact_light_visibility(info, points[seen]) == 1).mean() > 0.99, "the light sees only lit surfaces"
    colour = np.tile(np.asarray(info["background"], dtype=np.float64), (side * side, 1))
    for index, obj in enumerate(info["objects"]):
        mask = which == index
        colour[mask] = phong(points[mask], normal[mask], scene.rays.origin, light, obj["material"], np.ones(mask.sum()))
    model = to_bytes(quantize(colour)).reshape(side, side, 3)
    top = image.shape[0] - y - side
    shown = image[top : top + side, x : x + side]
    ball = (which == names.index("ball")).reshape(side, side)
    error = np.abs(model - shown).max(axis=2)
    interior = scene.interior()
    assert interior.sum() > 10000
    assert (error[interior & ~ball] <= TOLERANCE).all() and (error[interior & ball] <= 4).all(), f"worst {error[interior].max()}"


def test_every_mistake_is_rejected_by_the_expected_image(demo_page):
    expected = read_png(EXPECTED_DIR / "shadow-mapping-default.png")
    demo_page.open("shadow-mapping")
    assert compare(demo_page.snapshot(), expected).matches, "the correct image must match first"
    for name, mistake in {**MISTAKES, "slopeBias=0": {"slopeBias": 0}}.items():
        demo_page.reset()
        demo_page.set(**mistake)
        result = compare(demo_page.snapshot(), expected)
        assert not result.matches, f"{name} was not rejected: {result}"


def test_snapshots_are_deterministic_and_the_map_is_reallocated_cleanly(demo_page):
    demo_page.open("shadow-mapping")
    first = demo_page.snapshot()
    assert (first == demo_page.snapshot()).all()
    demo_page.set(mapSize=256, pcf="7", filter="linear", light="directional", view="shadow-map")
    demo_page.set(mapSize=1024, pcf="3", filter="nearest", light="spot", view="scene")
    assert (first == demo_page.snapshot()).all(), "the same parameters must give the same bytes"


def test_frustum_lines_only_add_the_frustum(demo_page):
    """frustum=on draws the light's frustum over the same image: the pixels it changes
    take the lines' colour and lie on the projected edges of the light's frustum."""
    demo_page.open("shadow-mapping", {"inset": "off"})
    plain = demo_page.snapshot()[..., :3].astype(np.int32)
    demo_page.set(frustum="on")
    lines = demo_page.snapshot()[..., :3].astype(np.int32)
    changed = (plain != lines).any(axis=2)
    assert changed.sum() > 100
    assert (np.abs(lines[changed] - np.round(np.array([1.0, 0.8, 0.3]) * 255)).max(axis=1) <= 1).all()
    info = demo_page.info()
    near = distance_to_frustum_edges(info, plain.shape[:2]) <= 1.0
    assert near[changed].all(), "a changed pixel away from every frustum edge"


def distance_to_frustum_edges(info, shape) -> np.ndarray:
    """Per pixel centre, the screen distance to the nearest of the 12 frustum edges,
    each clipped to the part in front of the camera's near plane."""
    height, width = shape
    camera = matrix(info["camera"]["projection"]) @ matrix(info["camera"]["view"])
    to_world = np.linalg.inv(matrix(info["light"]["projection"]) @ matrix(info["light"]["view"]))
    corners = np.array([[x, y, z, 1.0] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)]) @ (camera @ to_world).T
    columns, rows = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    best = np.full(shape, np.inf)
    for a in range(8):
        for bit in (1, 2, 4):
            if a & bit:
                continue
            p, q = corners[a], corners[a | bit]
            # Clip to z > -w (in front of the near plane).
            fp, fq = p[2] + p[3], q[2] + q[3]
            if fp < 0 and fq < 0:
                continue
            if fp < 0:
                p = p + (q - p) * fp / (fp - fq)
            elif fq < 0:
                q = q + (p - q) * fq / (fq - fp)
            ends = []
            for point in (p, q):
                ndc = point[:2] / point[3]
                ends.append(np.array([(ndc[0] + 1) / 2 * width, (1 - ndc[1]) / 2 * height]))
            segment = ends[1] - ends[0]
            along = np.clip(((columns - ends[0][0]) * segment[0] + (rows - ends[0][1]) * segment[1]) / (segment @ segment), 0, 1)
            best = np.minimum(best, np.hypot(columns - ends[0][0] - along * segment[0], rows - ends[0][1] - along * segment[1]))
    return best
