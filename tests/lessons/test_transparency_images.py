"""The transparency lesson against recorded images, and proof those checks can fail."""

from __future__ import annotations

import numpy as np
import pytest

from tests.expected_images import EXPECTED_DIR, assert_each_mistake_rejected, check_expected, compare, read_png
from tests.oracle import oit
from tests.oracle.pipeline import Scene, crop, to_bytes
from tests.oracle.transparency import transparency_draws

# Correct states worth keeping an eye on: defaults, the side-by-side view, another angle.
GOLDEN = {
    "transparency-default": {},
    "transparency-compare-faces": {"view": "compare-faces"},
    "transparency-from-behind": {"yaw": -150, "pitch": 35},
    "transparency-depth-peeling": {"oit": "depth-peeling"},
    "transparency-weighted-blended": {"oit": "weighted-blended"},
}

# What the depth-peeling image rejects: too few layers, the approximation, and sorting.
OIT_MISTAKES = {
    "peels=1": {"peels": 1},
    "peels=2": {"peels": 2},
    "peels=3": {"peels": 3},
    "oit=weighted-blended": {"oit": "weighted-blended"},
    "oit=off": {"oit": "off"},
}


def model_image(scene: Scene, params: dict):
    """The oracle's image of one view: the lecture's draws, or one of the OIT methods."""
    if params.get("oit") == "depth-peeling":
        return oit.peeled_image(scene, params["peels"])
    if params.get("oit") == "weighted-blended":
        return oit.weighted_image(scene)
    return scene.render(transparency_draws(scene, params), scene.info["background"])

MISTAKES = {
    "sort=none": {"sort": "none"},
    "sort=front-to-back": {"sort": "front-to-back"},
    "depthWrite=on": {"depthWrite": "on"},
    "order=transparent-first": {"order": "transparent-first"},
    "blend=swapped": {"blend": "swapped"},
    "faces=cull-back": {"faces": "cull-back"},
    "faces=none": {"faces": "none"},
}


@pytest.mark.parametrize("name", GOLDEN)
def test_matches_expected_image(demo_page, request, name):
    demo_page.open("transparency", GOLDEN[name])
    check_expected(request.config, name, demo_page.snapshot(), demo_page.context["renderer"])
    # A wrong expected image is caught too: away from edges it must obey the oracle.
    expected = read_png(EXPECTED_DIR / f"{name}.png")
    info = demo_page.info()
    for index, view in enumerate(info["views"]):
        scene = Scene(info, index)
        model = to_bytes(model_image(scene, view["params"]))
        error = np.abs(model - crop(expected, view["viewport"])).max(axis=2)[scene.interior()]
        assert error.max() <= 2, f"{name}.png disagrees with the oracle in view {index}"


def test_every_mistake_is_rejected_by_the_expected_image(demo_page):
    assert_each_mistake_rejected(demo_page, "transparency", "transparency-default", MISTAKES)


def test_too_few_peels_and_the_approximation_are_rejected_by_the_peeled_image(demo_page):
    expected = read_png(EXPECTED_DIR / "transparency-depth-peeling.png")
    demo_page.open("transparency", GOLDEN["transparency-depth-peeling"])
    assert compare(demo_page.snapshot(), expected).matches, "the correct image must match first"
    for name, mistake in OIT_MISTAKES.items():
        demo_page.set(**{**GOLDEN["transparency-depth-peeling"], "peels": 4, **mistake})
        result = compare(demo_page.snapshot(), expected)
        assert not result.matches, f"{name} was not rejected: {result}"


def test_snapshots_are_deterministic(demo_page):
    demo_page.open("transparency")
    first = demo_page.snapshot()
    assert (first == demo_page.snapshot()).all()
    demo_page.set(faces="none", yaw=10, alpha=0.9)
    demo_page.set(faces="two-pass", yaw=35, alpha=0.5)
    assert (first == demo_page.snapshot()).all(), "the same parameters must give the same bytes"
