"""Order-independent transparency (the lesson's `oit`) against tests/oracle/oit.py.

Depth peeling is checked against the exact answer computed in numpy (every glass
fragment of each pixel, sorted, the nearest `peels` composited with the under operator
over the opaque image) and weighted blended OIT against McGuire and Bavoil's formula
with the same weight (their equation 7). Only pixels away from edges are compared
(Scene.interior: no silhouette, checker line or crossing of two surfaces runs
through them). Tolerance: ±2/255, on the crossing panes and everywhere else alike.
The checks are shown to fail: sorting on the crossing panes, too few peels, the
under operator swapped for over, and weighted blended against the exact answer.
Weighted blended is checked in its one geometry pass (OES_draw_buffers_indexed) and
in the two of its fallback, with the extension hidden from the page.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.oracle import oit
from tests.oracle.pipeline import Scene, crop, to_bytes

TOLERANCE = 2
SIZE = {"width": 160, "height": 120}
WRONG = 6  # a pixel this far from the right answer is visibly wrong


def open_scene(demo_page, **params) -> tuple[Scene, np.ndarray]:
    demo_page.open("transparency", params, **SIZE)
    scene = Scene(demo_page.info())
    return scene, demo_page.snapshot()[..., :3].astype(np.int32)


def error(expected: np.ndarray, actual: np.ndarray) -> np.ndarray:
    return np.abs(expected - actual).max(axis=2)


def panes_region(scene: Scene) -> np.ndarray:
    return scene.covered_by("cyan") & scene.covered_by("yellow") & scene.interior()


def assert_close(expected, actual, region, what):
    assert region.sum() > 100, f"{what}: too few pixels to judge"
    worst = error(expected, actual)[region]
    assert worst.max() <= TOLERANCE, f"{what}: {(worst > TOLERANCE).sum()} pixels off by more than {TOLERANCE}/255 (worst {worst.max()})"


@pytest.mark.parametrize("peels", [1, 2, 4, 8])
def test_depth_peeling_is_the_exact_oracle(demo_page, peels):
    scene, actual = open_scene(demo_page, oit="depth-peeling", peels=peels)
    expected = to_bytes(oit.peeled_image(scene, peels))
    interior = scene.interior()
    assert_close(expected, actual, panes_region(scene), "the crossing panes")
    assert_close(expected, actual, interior & ~panes_region(scene), "elsewhere")
    info = demo_page.info()["oit"]
    assert info["mode"] == "depth-peeling" and info["peels"] == peels


def test_peeling_fixes_the_crossing_panes_where_sorting_fails(demo_page):
    """The lecture's limit, fixed: the panes' crossing needs 4 layers (2 panes × 2 faces).
    Sorting objects gets part of it wrong; peeling with enough layers gets all of it."""
    scene, sorted_image = open_scene(demo_page)
    exact = to_bytes(oit.peeled_image(scene, oit.glass_fragments(scene).t.shape[1]))
    panes = panes_region(scene)
    assert oit.depth_complexity(scene)[panes].min() == 4
    wrong = error(exact, sorted_image)[panes] > WRONG
    assert wrong.sum() > 20 and wrong.mean() < 0.9, "sorting is wrong on part of the crossing"
    demo_page.set(oit="depth-peeling", peels=4)
    assert_close(exact, demo_page.snapshot()[..., :3].astype(np.int32), panes, "4 peels on the crossing panes")


def test_too_few_peels_lose_the_farthest_layers(demo_page):
    """peels=1 differs from peels=4 exactly where a pixel has more than one glass
    fragment; the exact image rejects it there, and accepts peels=4 wherever at most 4."""
    scene, one = open_scene(demo_page, oit="depth-peeling", peels=1)
    demo_page.set(peels=4)
    four = demo_page.snapshot()[..., :3].astype(np.int32)
    complexity = oit.depth_complexity(scene)
    interior = scene.interior()
    several = interior & (complexity > 1)
    assert several.sum() > 300
    assert (error(one, four)[several] > WRONG).mean() > 0.9, "the second layer must show"
    assert error(one, four)[interior & (complexity <= 1)].max() <= TOLERANCE
    exact = to_bytes(oit.peeled_image(scene, 8))
    assert (error(exact, one)[several] > WRONG).mean() > 0.9, "one peel must be rejected where there are more layers"
    assert_close(exact, four, interior & (complexity <= 4), "4 peels where at most 4 layers")
    deeper = interior & (complexity > 4)
    if deeper.any():  # the blue cube over the green one: 6 layers from the default camera
        assert (error(exact, four)[deeper] > TOLERANCE).any(), "4 peels cannot be exact with 6 layers"


def test_the_swapped_under_operator_is_rejected(demo_page):
    """Compositing the layers with over instead of under (each farther layer on top) is
    what the page does not do, and the oracle tells the two apart."""
    scene, actual = open_scene(demo_page, oit="depth-peeling", peels=4)
    swapped = to_bytes(oit.peeled_image(scene, 4, composite="over"))
    several = scene.interior() & (oit.depth_complexity(scene) > 1)
    assert (error(swapped, actual)[several] > WRONG).mean() > 0.5


def test_weighted_blended_is_its_formula_and_not_the_exact_answer(demo_page):
    """Weighted blended OIT follows McGuire and Bavoil's formula; it is exact where at
    most one glass fragment covers a pixel and wrong where several at similar depths
    differ in colour or alpha: most on the crossing panes and where the blue cube
    (alpha 0.7) lies over the green one."""
    scene, actual = open_scene(demo_page, oit="weighted-blended")
    interior = scene.interior()
    panes = panes_region(scene)
    expected = to_bytes(oit.weighted_image(scene))
    assert_close(expected, actual, panes, "the crossing panes")
    assert_close(expected, actual, interior & ~panes, "elsewhere")
    exact = to_bytes(oit.peeled_image(scene, 8))
    complexity = oit.depth_complexity(scene)
    assert error(exact, actual)[interior & (complexity <= 1)].max() <= TOLERANCE
    assert (error(exact, actual)[panes] > WRONG).mean() > 0.9
    single_cube = interior & (complexity == 2)
    overlapping = interior & (complexity >= 4)
    assert error(exact, actual)[overlapping].mean() > 2 * error(exact, actual)[single_cube].mean(), (
        "the error grows with the fragments that share a pixel")
    info = demo_page.info()["oit"]
    assert info == {"mode": "weighted-blended", "weight": "mcguire-bavoil-7", "accumulation": "RGBA16F",
                    "revealage": "R8", "floatTargets": True, "geometryPasses": 1}


@pytest.mark.parametrize("layer", [1, 2, 3])
def test_peel_layer_view_shows_one_layer_alone(demo_page, layer):
    scene, actual = open_scene(demo_page, view="peel-layer", layer=layer)
    expected = to_bytes(oit.layer_image(scene, layer))
    assert_close(expected, actual, scene.interior(), f"layer {layer}")
    assert demo_page.info()["oit"]["layerShown"] == layer
    assert demo_page.info()["views"][0]["params"]["oit"] == "depth-peeling"


def test_peel_layer_beyond_peels_shows_the_last_peeled(demo_page):
    scene, actual = open_scene(demo_page, view="peel-layer", layer=6, peels=3)
    assert demo_page.info()["oit"]["layerShown"] == 3
    assert_close(to_bytes(oit.layer_image(scene, 3)), actual, scene.interior(), "layer 3")
    assert "3" in demo_page.page.locator("#demo-status").inner_text()


def test_oit_error_view_is_the_heat_map_of_the_difference(demo_page):
    scene, actual = open_scene(demo_page, view="oit-error")
    info = demo_page.info()["oit"]
    assert info["exactPeels"] == 8
    weighted, exact = oit.weighted_image(scene), oit.peeled_image(scene, info["exactPeels"])
    expected = to_bytes(oit.error_heat(weighted, exact, info["maxErrorShown"]))
    # The heat is the difference of two 8-bit images times 3 / maxError: ±TOLERANCE in
    # each image is ±2 · TOLERANCE · 3 / maxError (48/255) in the heat, at worst.
    worst = error(expected, actual)[scene.interior()]
    assert worst.max() <= round(2 * TOLERANCE * 3 / info["maxErrorShown"]) and worst.mean() < 1
    complexity = oit.depth_complexity(scene)
    assert actual[scene.interior() & (complexity == 0)].max() == 0, "no glass, no error: black"
    assert actual[panes_region(scene)].max(axis=1).min() > 100, "the crossing panes are hot"


def test_compare_oit_shows_sorting_peeling_and_weighted_side_by_side(demo_page):
    """Each panel is the single view with that method (sorting with back-to-front)."""
    demo_page.open("transparency", {"view": "compare-oit"}, width=240, height=80)
    info = demo_page.info()
    compare = demo_page.snapshot()
    assert [view["params"]["oit"] for view in info["views"]] == ["off", "depth-peeling", "weighted-blended"]
    labels = demo_page.page.locator("#demo-overlay span").all_inner_texts()
    assert len(labels) == 3 and all(labels)
    for view in info["views"]:
        demo_page.set(view="single", width=80, height=80, oit=view["params"]["oit"])
        single = demo_page.snapshot()
        assert np.array_equal(crop(compare, view["viewport"]), single[..., :3].astype(np.int32)), view["params"]
        demo_page.set(view="compare-oit", width=240, height=80, oit="off")


def wait_for_layers(demo_page) -> int:
    """The occlusion queries' answer: how many peels found glass (it arrives frames later)."""
    demo_page.page.wait_for_function("() => window.demo.info().oit.layersWithGlass !== null", timeout=30_000)
    return demo_page.info()["oit"]["layersWithGlass"]


def test_the_queries_count_the_layers_that_find_glass(demo_page):
    """With 8 peels, the peels that find glass are the scene's depth complexity (the
    busiest pixel's glass fragments: 6 from the default camera, the blue cube over the
    green one); with 4, all 4; and it follows the camera."""
    scene, _ = open_scene(demo_page, oit="depth-peeling", peels=8)
    assert wait_for_layers(demo_page) == oit.depth_complexity(scene).max() == 6
    demo_page.set(peels=4)
    assert wait_for_layers(demo_page) == 4
    assert "4" in demo_page.page.locator("#demo-status").inner_text()
    demo_page.set(peels=8, yaw=-90, pitch=60)  # from above, the cubes no longer overlap
    complexity = oit.depth_complexity(Scene(demo_page.info())).max()
    assert complexity < 6
    assert wait_for_layers(demo_page) == complexity
    status = demo_page.page.locator("#demo-status").inner_text()
    assert f"{complexity} " in status and "8" in status, status


def test_the_page_names_the_method_and_its_layers(demo_page):
    demo_page.open("transparency", {"oit": "depth-peeling", "peels": 3}, **SIZE)
    status = demo_page.page.locator("#demo-status").inner_text()
    assert "3" in status
    diagram = " ".join(demo_page.page.locator("#pipeline-diagram .stage.active").all_inner_texts())
    assert "ONE_MINUS_DST_ALPHA" in diagram and "3" in diagram
    demo_page.set(oit="weighted-blended")
    diagram = " ".join(demo_page.page.locator("#pipeline-diagram .stage.active").all_inner_texts())
    assert "ONE_MINUS_SRC_COLOR" in diagram
    assert demo_page.page.locator("#pipeline-diagram .stage.wrong").count() == 0


def hide_extension(demo_page, name: str) -> None:
    """The page's WebGL 2 context without the extension `name`, as in a browser that lacks it."""
    demo_page.page.add_init_script(
        """((name) => {
            const getExtension = WebGL2RenderingContext.prototype.getExtension;
            WebGL2RenderingContext.prototype.getExtension = function (asked) {
                return asked === name ? null : getExtension.call(this, asked);
            };
        })(%s);""" % json.dumps(name)
    )


@pytest.mark.dirty_page
def test_missing_float_targets_are_reported_not_drawn_wrong(demo_page):
    """Without EXT_color_buffer_float weighted blended OIT cannot render into RGBA16F:
    the page says so (the other methods still draw)."""
    hide_extension(demo_page, "EXT_color_buffer_float")
    demo_page.open("transparency", {"oit": "depth-peeling"}, fresh=True, **SIZE)
    scene = Scene(demo_page.info())
    assert_close(to_bytes(oit.peeled_image(scene, 4)), demo_page.snapshot()[..., :3].astype(np.int32),
                 scene.interior(), "depth peeling needs no float targets")
    assert demo_page.info()["oit"]["mode"] == "depth-peeling"
    rejected = demo_page.page.evaluate("() => window.demo.set({ oit: 'weighted-blended' }).then(() => false, () => true)")
    assert rejected
    error_box = demo_page.page.locator("#demo-error")
    assert error_box.is_visible() and "EXT_color_buffer_float" in error_box.inner_text()
    demo_page.problems.clear()  # the failed frame is logged as an error on purpose


@pytest.mark.dirty_page
def test_weighted_blended_without_indexed_blending_draws_each_target_alone(demo_page):
    """Without OES_draw_buffers_indexed (one blendFunc per draw buffer) the glass is drawn
    once per target, and the image is the same formula; the page says which it did."""
    hide_extension(demo_page, "OES_draw_buffers_indexed")
    demo_page.open("transparency", {"oit": "weighted-blended"}, fresh=True, **SIZE)
    scene = Scene(demo_page.info())
    assert_close(to_bytes(oit.weighted_image(scene)), demo_page.snapshot()[..., :3].astype(np.int32),
                 scene.interior(), "two geometry passes")
    assert demo_page.info()["oit"]["geometryPasses"] == 2
    assert "OES_draw_buffers_indexed" in demo_page.page.locator("#demo-status").inner_text()
