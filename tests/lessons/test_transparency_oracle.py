"""The transparency lesson against the lecture's math, pixel by pixel.

Every check compares the demo's snapshot with tests/oracle/transparency.py, which
runs Listado 1 through the lecture's pipeline modelled in numpy; only pixels away
from edges are compared (an edge pixel depends on rasterization rules, not on the
lecture). Tolerance: ±2/255.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.oracle.pipeline import Scene, crop, to_bytes
from tests.oracle.transparency import LECTURE_ALPHAS, transparency_draws

TOLERANCE = 2
CORRECT = {"sort": "back-to-front", "depthWrite": "off", "order": "opaque-first", "blend": "over"}
MISTAKES = [
    {"sort": "none"},
    {"sort": "front-to-back"},
    {"depthWrite": "on"},
    {"order": "transparent-first"},
    {"blend": "swapped"},
]


def expected_and_actual(demo_page, view_index: int = 0, **override):
    """The oracle's image for the demo's current state (or `override`) and the snapshot."""
    snapshot = demo_page.snapshot()
    info = demo_page.info()
    view = info["views"][view_index]
    scene = Scene(info, view_index)
    params = {**view["params"], **override}
    expected = to_bytes(scene.render(transparency_draws(scene, params), info["background"]))
    return scene, expected, crop(snapshot, view["viewport"])


def assert_matches(scene, expected, actual, minimum_pixels=4000):
    interior = scene.interior()
    assert interior.sum() >= minimum_pixels, "too few pixels away from edges to judge"
    error = np.abs(expected - actual).max(axis=2)[interior]
    bad = int((error > TOLERANCE).sum())
    assert bad == 0, f"{bad} pixels off by more than {TOLERANCE}/255 (worst {error.max()})"


def differing_pixels(scene, expected, actual) -> int:
    return int((np.abs(expected - actual).max(axis=2)[scene.interior()] > TOLERANCE).sum())


def test_defaults_follow_the_over_operator(demo_page):
    demo_page.open("transparency")
    info = demo_page.info()
    alphas = {obj["name"]: obj["material"]["alpha"] for obj in info["objects"]}
    assert {name: alphas[name] for name in LECTURE_ALPHAS} == LECTURE_ALPHAS
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual)
    interior = scene.interior()
    for name in LECTURE_ALPHAS:  # every alpha of the lecture is really on screen
        assert (scene.covered_by(name) & interior).sum() > 150, name
    overlap = scene.covered_by("green") & scene.covered_by("blue") & interior
    assert overlap.sum() > 100, "the green and blue cubes must overlap on screen"


def blue_alone_measured(demo_page, alpha: float, **params) -> tuple[np.ndarray, ...]:
    """Where the blue cube is alone on screen, and three canvases: its background
    (C_framebuffer, alpha 0), the cube itself (C_fragment, alpha 1) and the blend at
    `alpha` with `params`."""
    demo_page.open("transparency", {"selected": "blue", "faces": "cull-back"})
    scene = Scene(demo_page.info())
    alone = scene.covered_by("blue") & scene.interior()
    for other in ("red", "green", "cyan", "yellow", "column", "block"):
        alone &= ~scene.covered_by(other)
    assert alone.sum() > 100
    demo_page.set(alpha=0)
    framebuffer = demo_page.snapshot()[..., :3].astype(float)
    demo_page.set(alpha=1)
    fragment = demo_page.snapshot()[..., :3].astype(float)
    demo_page.set(alpha=alpha, **params)
    final = demo_page.snapshot()[..., :3].astype(float)
    return alone, framebuffer, fragment, final


@pytest.mark.parametrize("alpha", [0.3, 0.5, 0.7])
def test_formula_one_from_pixels_alone(demo_page, alpha):
    """C_final = alpha·C_fragment + (1 − alpha)·C_framebuffer with both colours measured
    on the canvas itself: C_framebuffer with alpha 0, C_fragment with alpha 1."""
    alone, framebuffer, fragment, final = blue_alone_measured(demo_page, alpha)
    predicted = alpha * fragment + (1 - alpha) * framebuffer
    assert np.abs(final - predicted)[alone].max() <= TOLERANCE
    assert np.abs(fragment - framebuffer)[alone].mean() > 20, "the cube must change the pixels it covers"


@pytest.mark.parametrize("sort", ["back-to-front", "front-to-back"])
def test_two_overlapping_objects_in_both_orders(demo_page, sort):
    demo_page.open("transparency", {"sort": sort})
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual)
    view_order = sorted(("green", "blue"), key=scene.view_depth, reverse=True)
    drawn = [name for name in demo_page.info()["drawOrder"] if name in view_order]
    assert drawn == (view_order if sort == "back-to-front" else view_order[::-1])
    # The other order gives other colours where they overlap: order matters.
    other = {"back-to-front": "front-to-back", "front-to-back": "back-to-front"}[sort]
    swapped = to_bytes(scene.render(transparency_draws(scene, {**demo_page.params(), "sort": other}), scene.info["background"]))
    overlap = scene.covered_by("green") & scene.covered_by("blue") & scene.interior()
    assert (np.abs(swapped - actual).max(axis=2)[overlap] > 10).mean() > 0.5


@pytest.mark.parametrize("faces", ["none", "cull-back", "two-pass"])
def test_closed_objects_three_options(demo_page, faces):
    demo_page.open("transparency", {"faces": faces})
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual)
    others = [option for option in ("none", "cull-back", "two-pass") if option != faces]
    for option in others:  # each option is visibly different from the other two
        params = {**demo_page.params(), "faces": option}
        image = to_bytes(scene.render(transparency_draws(scene, params), scene.info["background"]))
        assert differing_pixels(scene, image, actual) > 200, option


@pytest.mark.parametrize("mistake", MISTAKES, ids=lambda m: "-".join(f"{k}={v}" for k, v in m.items()))
def test_each_mistake_is_the_mistake_and_is_rejected(demo_page, mistake):
    """The switch draws exactly the modelled mistake, and the correct model rejects it."""
    demo_page.open("transparency", mistake)
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual)
    correct = to_bytes(scene.render(transparency_draws(scene, {**demo_page.params(), **CORRECT}), scene.info["background"]))
    assert differing_pixels(scene, correct, actual) > 40


def test_moving_the_camera_sorts_again(demo_page):
    demo_page.open("transparency")
    before = demo_page.info()["drawOrder"]
    demo_page.set(yaw=-150, pitch=35)
    scene, expected, actual = expected_and_actual(demo_page)
    assert_matches(scene, expected, actual, minimum_pixels=3000)
    after = demo_page.info()["drawOrder"]
    assert after != before
    transparent = [obj["name"] for obj in scene.info["objects"] if obj["transparent"]]
    assert after == sorted(transparent, key=scene.view_depth, reverse=True)


def test_crossing_panes_cannot_be_fixed_by_sorting(demo_page):
    """The lecture's limit: per-object sorting is wrong on part of two crossing panes,
    whichever order it picks, while each object alone is composited correctly."""
    demo_page.open("transparency")
    info = demo_page.info()
    scene = Scene(info)
    opaque = [obj["name"] for obj in info["objects"] if not obj["transparent"]]
    transparent = [obj["name"] for obj in info["objects"] if obj["transparent"]]
    truth = to_bytes(scene.render_depth_sorted(opaque, transparent, info["background"]))
    panes = scene.covered_by("cyan") & scene.covered_by("yellow") & scene.interior()
    cubes = (scene.covered_by("red") | scene.covered_by("green") | scene.covered_by("blue")) & scene.interior()
    cubes &= ~(scene.covered_by("cyan") | scene.covered_by("yellow"))
    for sort in ("back-to-front", "front-to-back"):
        demo_page.set(sort=sort)
        actual = demo_page.snapshot()[..., :3].astype(np.int32)
        wrong = np.abs(truth - actual).max(axis=2) > 6
        assert wrong[panes].sum() > 20, f"{sort}: the crossing panes should be partly wrong"
        assert wrong[panes].mean() < 0.9, f"{sort}: only part of the crossing can be wrong"
    demo_page.set(sort="back-to-front")
    actual = demo_page.snapshot()[..., :3].astype(np.int32)
    assert np.abs(truth - actual).max(axis=2)[cubes].max() <= TOLERANCE, "sorting is enough for separate cubes"


def test_compare_view_shows_the_three_options(demo_page):
    """Each panel of the side-by-side view is the single view with that option."""
    demo_page.open("transparency", {"view": "compare-faces"}, width=240, height=80)
    info = demo_page.info()
    compare = demo_page.snapshot()
    assert [view["params"]["faces"] for view in info["views"]] == ["none", "cull-back", "two-pass"]
    for index, view in enumerate(info["views"]):
        assert view["viewport"] == [80 * index, 0, 80, 80]
        demo_page.set(view="single", width=80, height=80, faces=view["params"]["faces"])
        single = demo_page.snapshot()
        assert np.array_equal(crop(compare, view["viewport"]), single[..., :3].astype(np.int32))
        demo_page.set(view="compare-faces", width=240, height=80)
    scene, expected, actual = expected_and_actual(demo_page, view_index=0)
    assert_matches(scene, expected, actual, minimum_pixels=1000)


@pytest.mark.parametrize("depth_write", ["off", "on"])
def test_depth_view_shows_the_depth_buffer(demo_page, depth_write):
    """buffer=depth shows eye-space depth from d/2 (black) to 3d/2 (white), d the camera
    distance. With depth writes off the glass leaves no trace in it."""
    demo_page.open("transparency", {"buffer": "depth", "depthWrite": depth_write})
    scene = Scene(demo_page.info())
    params = demo_page.params()
    distance = params["distance"]

    def grey(draws):
        depth = scene.eye_depth(draws)
        shown = np.where(np.isinf(depth), 1.0, np.clip((depth - 0.5 * distance) / distance, 0, 1))
        return np.round(shown * 255).astype(np.int32)

    actual = demo_page.snapshot()[..., :3].astype(np.int32)
    expected = grey(transparency_draws(scene, params))
    interior = scene.interior()
    error = np.abs(actual - expected[..., None]).max(axis=2)[interior]
    assert error.max() <= TOLERANCE, f"{(error > TOLERANCE).sum()} pixels off (worst {error.max()})"
    opaque_only = grey([draw for draw in transparency_draws(scene, params) if draw.blend is None])
    traces = int((np.abs(expected - opaque_only)[interior] > TOLERANCE).sum())
    assert (traces == 0) if depth_write == "off" else (traces > 1000)
