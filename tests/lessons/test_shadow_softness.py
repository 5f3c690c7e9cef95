"""The shadow-mapping lesson's soft shadows (softness = pcss | vsm) against their formulas
and against the ray-traced area light (server/references/area_light.py).

The page's visibility is read from view=error while the server's reference is held back
(the route below never answers "done"): until it arrives, that view shows the page's own
visibility as grey, 0 where a face turns away from the light, as the reference does. The
ground truth is computed here, in the test process, by server.references.area_light for the same
camera, light and canvas.

- PCSS (Fernando 2005) must match the square light better than the lecture's PCF 3×3,
  by the mean absolute error over the penumbrae (ground truth strictly between 0.02 and
  0.98): the issue's key test. Its penumbra must widen with lightSize as
  w = (d_r − d_b) · lightSize / d_b does (linearly), as the truth's does, and cover about
  as many floor pixels as the truth's.
- VSM (Donnelly and Lauritzen 2006): the page's value at floor pixels is Chebyshev's
  bound of the moments numpy computes from the exact depths the light sees (the map
  ray-cast through texel centres, the box blur, the bilinear lookup), with the minimum
  variance and the bleed reduction.
- Mutants (each a one-line change to shadow-soft.glsl, loaded in place of the lesson's
  file): the penumbra's ratio inverted, and VSM without the bleed reduction; each must
  fail the assertions that name it. Two others cannot be told apart in this scene and
  are not tested: VSM without the minimum variance changes one pixel (every surface the
  light sees has a depth convex in (u, v), planes under perspective and the ball's front,
  so the box and bilinear means never fall below the receiver's depth: no acne to hide),
  and a blocker search without the factor (d_r − n)/d_r only widens the search, which
  moves the blockers' mean depth little (0.071 against 0.069 along the penumbrae; a
  search shrunk to the light's size at the receiver even comes closer, 0.060, as the
  cone's near-plane radius is a bound that lets in blockers the light never meets).
"""

from __future__ import annotations

import base64
import json

import numpy as np
import pytest

from server.references.area_light import load_scene, visibility_image
from server.site.paths import WEB_DIR
from tests.oracle.shadow_mapping import shadow_coordinates, shadow_map, shadow_view

WIDTH, HEIGHT = 240, 180
PENUMBRA = (0.02, 0.98)  # the ground truth strictly between: the penumbrae
SHADER = "/static/shaders/shadow-soft.glsl"


def hold_the_reference(page) -> None:
    """The server's reference never arrives: view=error keeps showing the page's visibility."""
    page.route("**/api/shadow-mapping/reference?*", lambda route: route.fulfill(
        status=202, content_type="application/json", body=json.dumps({"status": "queued", "progress": 0})))


@pytest.fixture
def visibility(demo_page):
    """visibility(**params) → (H×W visibility in [0, 1], NaN on the background, info)."""
    hold_the_reference(demo_page.page)

    def read(**params):
        demo_page.open("shadow-mapping", {"view": "error", **params}, width=WIDTH, height=HEIGHT)
        rgb = raw_snapshot(demo_page.page)[..., :3].astype(np.float64)
        info = demo_page.info()
        background = np.round(np.asarray(info["background"]) * 255)
        values = rgb[..., 0] / 255
        values[(np.abs(rgb - background).max(axis=2) == 0)] = np.nan
        return values, info

    return read


def raw_snapshot(page) -> np.ndarray:
    """demo.snapshot() without DemoPage's blank check: PCF 3×3's visibility has only 10 greys."""
    shot = page.evaluate("() => window.demo.snapshot()")
    return np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8).reshape(shot["height"], shot["width"], 4)


_TRUTH: dict = {}


def ground_truth(info: dict, light_size: float) -> np.ndarray:
    width, height = info["canvas"]
    key = (tuple(info["camera"]["view"]), tuple(info["light"]["position"]), light_size, width, height)
    if key not in _TRUTH:
        camera = info["camera"]
        _TRUTH[key] = visibility_image(load_scene(), camera["view"], camera["projection"], width, height,
                                       info["light"]["position"], light_size)
    return _TRUTH[key]


def steady(truth: np.ndarray) -> np.ndarray:
    """Pixels whose 3×3 neighbourhood all sees a surface (no silhouette against the background)."""
    seen = ~np.isnan(truth)
    padded = np.pad(seen, 1)
    keep = np.ones_like(seen)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            keep &= padded[1 + dy : 1 + dy + seen.shape[0], 1 + dx : 1 + dx + seen.shape[1]]
    return keep


def penumbra_error(page: np.ndarray, truth: np.ndarray) -> tuple[float, int]:
    where = steady(truth) & ~np.isnan(page) & (truth > PENUMBRA[0]) & (truth < PENUMBRA[1])
    return float(np.abs(page[where] - truth[where]).mean()), int(where.sum())


@pytest.mark.dirty_page
def test_pcss_matches_the_area_light_better_than_pcf(visibility):
    """The issue's key test: over the penumbrae of the square light of side 0.5, PCSS's
    mean error is below the lecture's PCF 3×3's (and well below: it is the better model
    of a light with a size, not a lucky blur). VSM's is measured and reported too."""
    errors = {}
    for name, params in {"pcf=3": {"softness": "pcf", "pcf": "3"}, "pcss": {"softness": "pcss"}, "vsm": {"softness": "vsm"}}.items():
        page, info = visibility(**params)
        truth = ground_truth(info, 0.5)
        errors[name], pixels = penumbra_error(page, truth)
        assert pixels > 500, f"only {pixels} penumbra pixels"
        # Away from the penumbrae (fully lit, or in the umbra) every mode agrees with the truth.
        settled = steady(truth) & ((truth <= PENUMBRA[0]) | (truth >= PENUMBRA[1]))
        assert np.nanmean(np.abs(page - truth)[settled]) < 0.03, name
    print(f"penumbra mean |page − truth|: {errors}")
    assert errors["pcss"] < 0.75 * errors["pcf=3"], errors


# Wrong answers, each one line of shadow-soft.glsl changed, and the test that rejects it.
INVERTED_RATIO = ("* lightSize / (directional ? lightDistance : blocker);", "* (directional ? lightDistance : blocker) / lightSize;")
NO_BLEED_REDUCTION = ("return clamp((pMax - bleedReduction) / (1.0 - bleedReduction), 0.0, 1.0);", "return pMax;")


class Mutant:
    """The lesson drawn with one line of shadow-soft.glsl replaced, until the block ends."""

    def __init__(self, demo_page, change: tuple[str, str]):
        self.page, self.change = demo_page.page, change

    def __enter__(self):
        old, replacement = self.change
        source = (WEB_DIR / SHADER.removeprefix("/static/")).read_text(encoding="utf-8")
        assert old in source, f"shadow-soft.glsl has no «{old}»"
        self.page.evaluate("(shader) => demo.useShader(shader)", {"url": SHADER, "source": source.replace(old, replacement)})

    def __exit__(self, *exc):
        self.page.evaluate("() => demo.resetShaders()")


@pytest.mark.dirty_page
def test_the_inverted_penumbra_ratio_is_rejected(visibility, demo_page):
    """w = (d_r − d_b) · d_b / lightSize (the ratio upside down) blurs every shadow far
    more than the square light does: worse than PCF 3×3 along the penumbrae."""
    pcf, info = visibility(softness="pcf", pcf="3")
    truth = ground_truth(info, 0.5)
    with Mutant(demo_page, INVERTED_RATIO):
        inverted, _ = visibility(softness="pcss")
    assert penumbra_error(inverted, truth)[0] > penumbra_error(pcf, truth)[0]


def floor_penumbra(values: np.ndarray, info: dict) -> np.ndarray:
    view = shadow_view({**info, "views": [{"view": info["camera"]["view"], "projection": info["camera"]["projection"],
                                           "viewport": [0, 0, WIDTH, HEIGHT]}]})
    floor = view.on("floor") & steady(values)
    return floor & (values > 0.05) & (values < 0.95)


@pytest.mark.dirty_page
def test_the_pcss_penumbra_grows_with_the_light_as_w_does(visibility, demo_page):
    """w = (d_r − d_b) · lightSize / d_b is proportional to lightSize: doubling the square
    doubles the floor's penumbra (counted in pixels between 0.05 and 0.95), as it does in
    the ray-traced truth. With the ratio inverted it shrinks instead."""
    counts, truths = {}, {}
    for size in (0.25, 0.5, 1.0):
        page, info = visibility(softness="pcss", lightSize=size, inset="off")
        counts[size] = int(floor_penumbra(page, info).sum())
        truths[size] = int(floor_penumbra(ground_truth(info, size), info).sum())
    for small, large in ((0.25, 0.5), (0.5, 1.0)):
        assert 1.5 < counts[large] / counts[small] < 2.5, (counts, truths)
        assert 1.5 < truths[large] / truths[small] < 2.5, (counts, truths)
    assert 0.7 < counts[0.5] / truths[0.5] < 1.4, (counts, truths)
    with Mutant(demo_page, INVERTED_RATIO):
        page, info = visibility(softness="pcss", lightSize=1.0, inset="off")
        wider, _ = visibility(softness="pcss", lightSize=0.5, inset="off")
    assert not 1.5 < floor_penumbra(page, info).sum() / floor_penumbra(wider, info).sum() < 2.5


def linear(depth: np.ndarray, light: dict) -> np.ndarray:
    """shadow-light-depth.glsl: the depth-buffer value back to the distance along the light's axis."""
    near, far = light["near"], light["far"]
    if light.get("direction") is None:
        return near * far / (far - depth * (far - near))
    return near + depth * (far - near)


def vsm_visibility(info: dict, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """VSM in numpy: the moments (d, d²) of the exact depths the light sees at texel
    centres (the oracle's ray-cast map), d linear from the near (0) to the far plane (1),
    box-blurred over (2r + 1)² texels with clamped coordinates, read bilinearly at the
    point's (u, v), then Chebyshev's bound with the minimum variance and linstep. Also
    where the moments hold a texel of the ball, whose 64 × 32 mesh covers texel centres
    near its outline that the exact sphere does not (and the other way round)."""
    light, vsm = info["light"], info["softness"]["vsm"]
    smap = shadow_map(info, size=vsm["mapSize"])  # the moments map: a quarter of mapSize's side
    near, far, size, r = light["near"], light["far"], smap.size, vsm["blurRadius"]
    u, v, z = shadow_coordinates(info, points).T
    t = (linear(z, light) - near) / (far - near)
    x, y = u * size - 0.5, v * size - 0.5
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - x0, y - y0
    moments = np.zeros((len(points), 2))
    ball = [obj["name"] for obj in info["objects"]].index("ball")
    near_ball = np.zeros(len(points), dtype=bool)
    for cx, cy, weight in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)), (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
        box = np.zeros((len(points), 2))
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                iu, iv = np.clip(x0 + cx + dx, 0, size - 1), np.clip(y0 + cy + dy, 0, size - 1)
                stored, surface = smap.lookup(iu, iv)
                near_ball |= surface // 8 == ball
                d = (linear(stored, light) - near) / (far - near)
                box += np.c_[d, d * d]
        moments += weight[:, None] * box / (2 * r + 1) ** 2
    mean, variance = moments[:, 0], np.maximum(moments[:, 1] - moments[:, 0] ** 2, vsm["minVariance"])
    p_max = np.where(t <= mean, 1.0, variance / (variance + (t - mean) ** 2))
    reduction = vsm["bleedReduction"]
    return np.clip((p_max - reduction) / (1 - reduction), 0, 1), near_ball


def vsm_pixels(page: np.ndarray, info: dict, count: int = 600):
    """Floor pixels (an exact plane, where the page and numpy meet the same receiver), the
    page's penumbrae and a sample of the rest, and their surface points."""
    view = shadow_view({**info, "views": [{"view": info["camera"]["view"], "projection": info["camera"]["projection"],
                                           "viewport": [0, 0, WIDTH, HEIGHT]}]})
    usable = view.scene.interior().ravel() & view.on("floor").ravel() & ~np.isnan(page.ravel())
    soft = np.flatnonzero(usable & (page.ravel() > 0.02) & (page.ravel() < 0.98))
    rest = np.flatnonzero(usable)[:: max(1, usable.sum() // count)]
    chosen = np.unique(np.r_[soft[:: max(1, len(soft) // count)], rest])
    return chosen, view.points[chosen]


@pytest.mark.dirty_page
def test_vsm_is_chebyshevs_bound_of_the_moments(visibility, demo_page):
    """At a known pixel the moments are known: numpy computes them from the exact depths
    (vsm_visibility), and the page's VSM visibility must be Chebyshev's bound of them,
    σ² / (σ² + (t − μ)²) through linstep(bleedReduction, 1, ·), within 0.03 at 97 % of
    the pixels (the rest: texels on a silhouette, which the GPU rasterizes its own way).
    At bleedReduction 0 the bound alone; and without the bleed reduction the page no
    longer follows the formula at 0.3. The moments map is the page's own (info's
    softness.vsm.mapSize: 256² at the default mapSize 1024)."""
    for reduction in (0.3, 0.0):
        page, info = visibility(softness="vsm", bleedReduction=reduction)
        chosen, points = vsm_pixels(page, info)
        model, near_ball = vsm_visibility(info, points)
        error = np.abs(page.ravel()[chosen] - model)[~near_ball]
        assert (model[~near_ball] < 0.98).sum() > 100, "too few penumbra pixels to judge"
        assert (error < 0.03).mean() > 0.97, f"bleedReduction {reduction}: {(error < 0.03).mean():.3f} within 0.03"
    page, info = visibility(softness="vsm")
    chosen, points = vsm_pixels(page, info)
    model, near_ball = vsm_visibility(info, points)
    with Mutant(demo_page, NO_BLEED_REDUCTION):
        mutant, _ = visibility(softness="vsm")
    soft = ~near_ball & (model < 0.98)
    assert (np.abs(mutant.ravel()[chosen] - model)[soft] < 0.03).mean() < 0.9, "VSM without the bleed reduction must fail"


@pytest.mark.dirty_page
def test_bleed_reduction_cuts_the_light_bleeding(visibility, demo_page):
    """Light bleeding: at bleedReduction 0, pixels the square light cannot reach at all
    (ground truth < 0.02) come out lit above 0.2 where the blurred box mixes a caster's
    depths with the floor's beside it (the ball's foot, the board's base, the block's
    edge); the default 0.3 cuts them to a handful. VSM without the reduction keeps them."""
    bleeding, info = visibility(softness="vsm", bleedReduction=0)
    truth = ground_truth(info, 0.5)
    umbra = steady(truth) & (truth < PENUMBRA[0])
    lit_at = lambda page: int((umbra & (page > 0.2)).sum())  # noqa: E731
    cut, _ = visibility(softness="vsm")
    assert lit_at(bleeding) > 20 and lit_at(cut) <= 0.2 * lit_at(bleeding), (lit_at(bleeding), lit_at(cut))
    with Mutant(demo_page, NO_BLEED_REDUCTION):
        mutant, _ = visibility(softness="vsm")
    assert lit_at(mutant) > 0.5 * lit_at(bleeding)


@pytest.mark.dirty_page
def test_the_error_view_compares_with_the_servers_reference(demo_page):
    """The real thing, end to end: view=error asks the server for the reference (the
    status line shows the progress), then paints |page − reference| and reports the mean
    error and the correlation, which are those numpy computes from the page's visibility
    and server.references.area_light's image at the reference's size. With light=directional it asks
    for nothing and says the reference is the spot light's."""
    demo_page.open("shadow-mapping", {"softness": "pcss", "view": "error"}, width=160, height=120)
    demo_page.page.wait_for_function("() => window.demo.info().reference.meanError !== undefined", timeout=120_000)
    reference = demo_page.info()["reference"]
    assert reference["status"] == "done" and reference["spot"]
    assert 0 < reference["meanError"] < 0.1 and reference["correlation"] > 0.9, reference
    assert "0." in demo_page.page.locator("#demo-status").inner_text()
    demo_page.set(light="directional")
    assert demo_page.info()["reference"]["spot"] is False
    demo_page.assert_clean()


SHAPE_BOX = {"cube": (0.5, 0.5, 0.5), "sphere": (0.5, 0.5, 0.5), "plane": (0.5, 0.0, 0.5)}  # in model coordinates


@pytest.mark.parametrize("params", [{}, {"lightX": 3.0, "lightY": 8.0, "lightZ": -2.0}, {"light": "directional"}],
                         ids=["default", "high", "directional"])
def test_the_blocker_search_stops_at_the_nearest_occluder(demo_page, params):
    """PCSS searches for blockers up to where the cone from the receiver to the light
    crosses the depth of the scene's point nearest to the light (info's nearestOccluder),
    not the near plane: the least depth, along the light's axis, of the objects' boxes'
    corners. No stored depth is nearer (the whole map, ray-cast here, agrees), and the
    bound is tight: the map's nearest texel is within 0.15 of it."""
    demo_page.open("shadow-mapping", {"softness": "pcss", **params}, width=64, height=48)
    info = demo_page.info()
    light = info["light"]
    view = np.asarray(light["view"]).reshape(4, 4).T
    corners = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    depths = [-(view @ np.asarray(obj["model"]).reshape(4, 4).T @ (corners * (*SHAPE_BOX[obj["shape"]], 1)).T)[2]
              for obj in info["objects"]]
    expected = max(min(d.min() for d in depths), light["near"])
    nearest = info["softness"]["nearestOccluder"]
    assert nearest == pytest.approx(expected, abs=1e-4)
    smap = shadow_map(info, size=128)
    iu, iv = np.meshgrid(np.arange(128), np.arange(128))
    stored, surface = smap.lookup(iu.ravel(), iv.ravel())
    seen = linear(stored[surface >= 0], light)
    assert seen.min() >= nearest - 1e-4
    assert seen.min() - nearest < 0.15, (seen.min(), nearest)
    assert nearest > light["near"] + 1.0, "tighter than the near plane, which the frustum fits to the scene's sphere"
    demo_page.assert_clean()


def test_the_pipeline_and_the_formulas_follow_the_softness(demo_page):
    demo_page.open("shadow-mapping", {"softness": "vsm", "bleedReduction": 0})
    diagram = demo_page.page.locator("#pipeline-diagram")
    assert "RG32F" in diagram.inner_text() and "bleedReduction 0" in diagram.locator(".stage.wrong").inner_text()
    demo_page.set(softness="pcss", lightSize=1.0)
    assert "PCSS: w = (d_r − d_b) · 1 / d_b" in diagram.inner_text()
    assert diagram.locator(".stage.wrong").count() == 0
    info = demo_page.info()
    assert info["softness"]["mode"] == "pcss" and info["softness"]["lightSize"] == 1.0
    disc = np.asarray(info["softness"]["filterDisc"])
    assert disc.shape == (16, 2) and (np.hypot(*disc.T) <= 1).all()
    spacing = min(np.hypot(*(disc[i] - disc[j])) for i in range(16) for j in range(i))
    assert spacing > 0.15, "a Poisson disc: no two points close together"
    demo_page.assert_clean()
