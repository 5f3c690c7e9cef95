"""The transparency lesson against recorded images, and proof those checks can fail."""

from __future__ import annotations

import pytest

import numpy as np

from tests.expected_images import EXPECTED_DIR, assert_each_mistake_rejected, check_expected, read_png
from tests.oracle.pipeline import Scene, crop, to_bytes
from tests.oracle.transparency import transparency_draws

# Correct states worth keeping an eye on: defaults, the side-by-side view, another angle.
GOLDEN = {
    "transparency-default": {},
    "transparency-compare-faces": {"view": "compare-faces"},
    "transparency-from-behind": {"yaw": -150, "pitch": 35},
}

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
        model = to_bytes(scene.render(transparency_draws(scene, view["params"]), info["background"]))
        error = np.abs(model - crop(expected, view["viewport"])).max(axis=2)[scene.interior()]
        assert error.max() <= 2, f"{name}.png disagrees with the oracle in view {index}"


def test_every_mistake_is_rejected_by_the_expected_image(demo_page):
    assert_each_mistake_rejected(demo_page, "transparency", "transparency-default", MISTAKES)


def test_snapshots_are_deterministic(demo_page):
    demo_page.open("transparency")
    first = demo_page.snapshot()
    assert (first == demo_page.snapshot()).all()
    demo_page.set(faces="none", yaw=10, alpha=0.9)
    demo_page.set(faces="two-pass", yaw=35, alpha=0.5)
    assert (first == demo_page.snapshot()).all(), "the same parameters must give the same bytes"
