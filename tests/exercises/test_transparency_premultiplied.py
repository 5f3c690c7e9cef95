"""The transparency lesson's alphaMode=premultiplied against the math, pixel by pixel.

gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA) expects the fragment's colour already
multiplied by its alpha; the lesson's shader writes it straight, so the glass adds its
colour: C_final = C_fragment + (1 − alpha) · C_framebuffer (tests/oracle/transparency.py),
brighter than the over operator of formula (1). The open exercise
transparency-premultiplied asks for the shader that makes it right. Tolerance: ±2/255.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.expected_images import assert_each_mistake_rejected
from tests.lessons.test_transparency_oracle import (
    TOLERANCE,
    assert_matches,
    blue_alone_measured,
    differing_pixels,
    expected_and_actual,
)
from tests.oracle.pipeline import to_bytes
from tests.oracle.transparency import transparency_draws

PREMULTIPLIED = {"alphaMode": "premultiplied"}
GLASS = ("red", "green", "blue", "cyan", "yellow")


@pytest.mark.parametrize("params", [
    {"selected": "green", "alpha": 0.04},
    {"selected": "blue", "alpha": 0.93, "yaw": -137, "pitch": 45},
    {"selected": "yellow", "alpha": 0.64, "faces": "none"},
], ids=lambda p: f"{p['selected']}-{p['alpha']}")
def test_premultiplied_blending_of_straight_colour_adds_it(demo_page, params):
    demo_page.open("transparency", {**PREMULTIPLIED, **params})
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual)
    # The over operator rejects it: the glass is brighter, never darker.
    straight = to_bytes(scene.render(transparency_draws(scene, {**demo_page.params(), "alphaMode": "straight"}),
                                     scene.info["background"]))
    assert differing_pixels(scene, straight, actual) > 1000
    glass = np.zeros_like(scene.interior())
    for name in GLASS:
        glass |= scene.covered_by(name)
    glass &= scene.interior()
    assert (actual - straight).min(axis=2)[glass].min() >= -TOLERANCE
    assert (actual - straight).sum(axis=2)[glass].mean() > 20


@pytest.mark.parametrize("alpha", [0.3, 0.7])
def test_the_colour_added_from_pixels_alone(demo_page, alpha):
    """C_final = C_fragment + (1 − alpha)·C_framebuffer, clamped by the 8-bit framebuffer, with
    both colours measured on the canvas in straight mode: C_framebuffer with alpha 0, C_fragment
    with alpha 1."""
    alone, framebuffer, fragment, final = blue_alone_measured(demo_page, alpha, **PREMULTIPLIED)
    predicted = np.minimum(fragment + (1 - alpha) * framebuffer, 255)
    assert np.abs(final - predicted)[alone].max() <= TOLERANCE


def test_swapped_factors_stay_the_swapped_mistake(demo_page):
    """«swapped» is the lecture's SRC_ALPHA pair turned round, whatever alphaMode says."""
    demo_page.open("transparency", {"blend": "swapped", **PREMULTIPLIED})
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual)
    demo_page.set(alphaMode="straight")
    assert np.array_equal(demo_page.snapshot()[..., :3], actual)


def test_the_page_shows_the_factors(demo_page):
    demo_page.open("transparency", PREMULTIPLIED)
    page = demo_page.page
    blending = page.locator("#pipeline-diagram .stage.wrong")
    assert "ONE," in blending.inner_text() and "SRC_ALPHA," not in blending.inner_text()
    assert "1.00" in page.locator("#formula-live").get_attribute("data-shown")
    listing = " ".join(page.locator("code.listing").all_text_contents())
    assert "gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA)" in listing
    demo_page.set(alphaMode="straight")
    assert page.locator("#pipeline-diagram .stage.wrong").count() == 0


def test_the_expected_image_rejects_it(demo_page):
    assert_each_mistake_rejected(demo_page, "transparency", "transparency-default",
                                 {"alphaMode=premultiplied": PREMULTIPLIED})
