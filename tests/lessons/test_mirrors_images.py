"""The mirrors lesson against recorded images, and proof those checks can fail."""

from __future__ import annotations

import pytest

from tests.expected_images import EXPECTED_DIR, assert_each_mistake_rejected, check_expected, read_png
from tests.lessons.test_mirrors import BLENDED_TOLERANCE, TOLERANCE, error, texture_ok
from tests.oracle.mirrors import mirror_render, mirror_view
from tests.oracle.pipeline import crop

SLUG = "mirrors"
DEFAULTS = {"mirror": "wall", "method": "stencil", "stencil": "on"}

# The defaults (wall mirror, stencil method), both methods on both mirrors and the
# problem switch.
GOLDEN = {
    "mirrors-default": {},
    "mirrors-texture": {"method": "texture"},
    "mirrors-floor": {"mirror": "floor"},
    "mirrors-floor-texture": {"mirror": "floor", "method": "texture"},
    "mirrors-stencil-off": {"stencil": "off"},
}
MISTAKES = {"stencil-off": {"stencil": "off"}}


@pytest.mark.parametrize("name", GOLDEN)
def test_matches_expected_image(demo_page, request, name):
    demo_page.open(SLUG, GOLDEN[name], width=200, height=150)
    check_expected(request.config, name, demo_page.snapshot(), demo_page.context["renderer"])
    # A wrong expected image is caught too: away from edges it must obey the oracle
    # (the texture method's mirror within its resampling tolerance, see test_mirrors.py)...
    info = demo_page.info()
    params = demo_page.params()
    expected = crop(read_png(EXPECTED_DIR / f"{name}.png"), [0, 0, *info["canvas"]])
    mv = mirror_view(info)
    inside = mv.interior(1) & ~mv.ties()
    err = error(mirror_render(mv, params), expected)
    outside, mirror = inside & ~mv.marked, inside & mv.marked
    assert err[outside].max() <= TOLERANCE, f"{name}.png disagrees with the oracle (worst {err[outside].max()})"
    if params["method"] == "stencil":
        assert err[mirror].max() <= BLENDED_TOLERANCE, f"{name}.png: the mirror (worst {err[mirror].max()})"
    assert texture_ok(err, mirror), f"{name}.png: the mirror (worst {err[mirror].max()})"
    # ...and the correct oracle rejects the mistake's image.
    if params["stencil"] == "off":
        correct = mirror_render(mv, {**params, "stencil": "on"})
        assert (error(correct, expected)[inside] > TOLERANCE).sum() > 150, "the correct oracle does not reject it"


def test_every_mistake_is_rejected_by_the_expected_image(demo_page):
    assert_each_mistake_rejected(demo_page, SLUG, "mirrors-default", MISTAKES, width=200, height=150)
    # Deterministic: the same parameters give the same bytes after other states.
    demo_page.reset()
    first = demo_page.snapshot()
    demo_page.set(method="texture", mirror="floor", stencil="off", yaw=10, textureSize=64, compare=True)
    demo_page.set(**DEFAULTS, yaw=35, textureSize=512, compare=False)
    assert (first == demo_page.snapshot()).all(), "the same parameters must give the same bytes"

