"""The projective-shadows lesson against recorded images, and proof those checks can fail."""

from __future__ import annotations

import numpy as np
import pytest

from tests.expected_images import EXPECTED_DIR, assert_each_mistake_rejected, check_expected, read_png
from tests.oracle.pipeline import Scene, crop, to_bytes
from tests.oracle.projective_shadows import add_projective_shadows, projective_draws

SLUG = "projective-shadows"
TOLERANCE = 2

# The defaults and every problem switch.
GOLDEN = {
    "projective-shadows-default": {},
    "projective-shadows-stencil-off": {"stencil": "off"},
    "projective-shadows-double-blend": {"doubleBlend": "on"},
    "projective-shadows-polygon-offset-off": {"polygonOffset": "off"},
}
MISTAKES = {name: params for name, params in GOLDEN.items() if params}


def oracle_images(info: dict, params: dict) -> tuple[Scene, list[np.ndarray]]:
    """The oracle's image, or for polygonOffset=off the two values a tied pixel may take
    (shadow or lit floor: stitching is the rasterizer's whim, not the lecture's)."""
    scene = Scene(info)
    add_projective_shadows(scene)
    variants = [params] if params["polygonOffset"] == "on" else [params, {**params, "polygonOffset": "on"}]
    return scene, [to_bytes(scene.render(projective_draws(scene, p), info["background"])) for p in variants]


def obeys(scene: Scene, images: list[np.ndarray], actual: np.ndarray) -> np.ndarray:
    """Interior pixels that match none of the oracle's images."""
    close = np.zeros(scene.rays.shape, dtype=bool)
    for image in images:
        close |= np.abs(image - actual).max(axis=2) <= TOLERANCE
    return ~close & scene.interior()


@pytest.mark.parametrize("name", GOLDEN)
def test_matches_expected_image(demo_page, request, name):
    demo_page.open(SLUG, GOLDEN[name])
    snapshot = demo_page.snapshot()
    check_expected(request.config, name, snapshot, demo_page.context["renderer"])
    # A wrong expected image is caught too: away from edges it must obey the oracle...
    expected = read_png(EXPECTED_DIR / f"{name}.png")
    info = demo_page.info()
    params = demo_page.params()
    scene, images = oracle_images(info, params)
    wrong = obeys(scene, images, crop(expected, [0, 0, *info["canvas"]]))
    assert wrong.sum() == 0, f"{name}.png disagrees with the oracle at {int(wrong.sum())} pixels"
    # ...and the correct oracle rejects each mistake's image.
    if GOLDEN[name]:
        _, correct = oracle_images(info, {**params, "stencil": "on", "doubleBlend": "off", "polygonOffset": "on"})
        differing = (np.abs(correct[0] - crop(expected, [0, 0, *info["canvas"]])).max(axis=2) > TOLERANCE) & scene.interior()
        assert differing.sum() > 50, f"the correct oracle does not reject {name}"


def test_every_mistake_is_rejected_by_the_expected_image(demo_page):
    assert_each_mistake_rejected(demo_page, SLUG, "projective-shadows-default", MISTAKES)


def test_snapshots_are_deterministic(demo_page):
    demo_page.open(SLUG)
    first = demo_page.snapshot()
    assert (first == demo_page.snapshot()).all()
    demo_page.set(lightX=2.0, stencil="off", yaw=10, shadowAlpha=0.9)
    demo_page.set(lightX=-1.5, stencil="on", yaw=35, shadowAlpha=0.6)
    assert (first == demo_page.snapshot()).all(), "the same parameters must give the same bytes"
