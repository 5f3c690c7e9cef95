"""The SSAO lesson against recorded images (the defaults and every view), each image
itself checked against the oracle of tests/lessons/test_ssao.py, and proof that the checks
can fail: every wrong setting is rejected by the correct image."""

from __future__ import annotations

import numpy as np
import pytest

from server.references import ambient_occlusion as reference
from tests.expected_images import EXPECTED_DIR, assert_each_mistake_rejected, check_expected, read_png
from tests.lessons.test_ssao import MEAN_TOLERANCE, TOLERANCE, assert_matches, interior
from tests.oracle.pipeline import quantize
from tests.oracle.ssao import ssao_lit, ssao_views, to_gl_rows

SLUG = "ssao"
SIZE = {"width": 160, "height": 120}
COMPARE_SIZE = {"width": 240, "height": 120}
VIEWS = ("final", "no-ao", "ao-raw", "ao-blurred", "normals", "depth", "ground-truth", "error")
GOLDEN = {f"ssao-{view}": {"view": view} for view in VIEWS} | {"ssao-compare": {"compare": True}}
MISTAKES = {"noise=off": {"noise": "off"}, "blur=off": {"blur": "off"}, "blur=box": {"blur": "box"}}
MAX_ERROR_SHOWN = 0.5  # ssao.js: |SSAO − reference| shown white
# The heat map's channels rise 3/MAX_ERROR_SHOWN = 6 times as fast as the error: one
# 1/255 step of the accessibility is 6/255 of colour there.
HEAT_GAIN = 3 / MAX_ERROR_SHOWN


def heat(error: np.ndarray) -> np.ndarray:
    """ssao-view.frag's heat map: black, red, yellow, white at MAX_ERROR_SHOWN."""
    x = np.clip(error / MAX_ERROR_SHOWN, 0, 1)[..., None] * 3
    return np.clip(np.concatenate([x, x - 1, x - 2], axis=-1), 0, 1)


def as_bytes(image: np.ndarray) -> np.ndarray:
    return np.round(image * 255)


def expected_view(info: dict, params: dict, index: int) -> tuple[np.ndarray, np.ndarray]:
    """What view `index` must show (GL rows, (H, W, 3) in [0, 1]) and where it is judged."""
    views = ssao_views(info, params, index)
    surface = views.full.depth > 0
    if params["aoResolution"] == "half":  # read bilinearly: edge disagreements spread
        surface &= interior(views.full.which)
    background = np.asarray(info["background"])
    grey = lambda image: np.where(surface[..., None], np.repeat(image[..., None], 3, axis=-1), background)  # noqa: E731
    view = params["view"]
    if view in ("final", "no-ao"):
        lit = ssao_lit(views.full, info, views.accessibility if view == "final" else np.ones_like(views.depth))
        return quantize(lit.reshape(-1, 3)).reshape(lit.shape), surface
    if view == "ao-raw":
        return grey(views.raw), surface
    if view == "ao-blurred":
        return grey(views.accessibility), surface
    if view == "normals":
        return np.where(surface[..., None], views.normal * 0.5 + 0.5, background), surface
    if view == "depth":
        near, far = 0.5 * params["distance"], 1.5 * params["distance"]
        return grey(np.clip((views.depth - near) / (far - near), 0, 1)), surface
    camera = info["views"][index]
    truth = reference.ray_traced_image(reference.load_scene(), camera["view"], camera["projection"],
                                       *info["canvas"], params["radius"])
    seen = to_gl_rows(truth[..., 3] > 0)
    gt = to_gl_rows(truth[..., 0] / 255)
    if view == "ground-truth":
        return np.repeat(gt[..., None], 3, axis=-1), seen
    return heat(np.abs(views.accessibility - gt)), seen & surface


@pytest.mark.parametrize("name", GOLDEN)
def test_matches_expected_image(demo_page, request, name):
    # compare=1 splits the canvas: wider, so each view keeps 120×120 pixels.
    demo_page.open(SLUG, GOLDEN[name], **(COMPARE_SIZE if GOLDEN[name].get("compare") else SIZE))
    if name in ("ssao-ground-truth", "ssao-error"):
        demo_page.page.wait_for_function("() => window.demo.info().reference.status === 'done'", timeout=60_000)
    check_expected(request.config, name, demo_page.snapshot(), demo_page.context["renderer"])
    # A wrong expected image is caught too: it must obey the oracle, view by view.
    recorded = to_gl_rows(read_png(EXPECTED_DIR / f"{name}.png")[..., :3].astype(np.int64))
    info, params = demo_page.info(), demo_page.params()
    for index, view in enumerate(info["views"]):
        x, _, width, _ = view["viewport"]
        shown = {**params, **view["params"]}
        image, judged = expected_view(info, shown, index)
        gain = HEAT_GAIN if shown["view"] == "error" else 1
        assert_matches(recorded[:, x : x + width], as_bytes(image) / 255, judged, f"{name}.png, view {index}",
                       tolerance=round(gain * TOLERANCE), mean=gain * MEAN_TOLERANCE)


def test_every_mistake_is_rejected_by_the_expected_image(demo_page):
    assert_each_mistake_rejected(demo_page, SLUG, "ssao-final", MISTAKES, **SIZE)
    # Deterministic: the same parameters give the same bytes after other states.
    demo_page.reset()
    first = demo_page.snapshot()
    demo_page.set(samples=64, radius=1.5, blur="off", noise="off", view="normals", compare=True)
    demo_page.set(samples=16, radius=0.5, blur="bilateral", noise="on", view="final", compare=False)
    assert (first == demo_page.snapshot()).all(), "the same parameters must give the same bytes"
