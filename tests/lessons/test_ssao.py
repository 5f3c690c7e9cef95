"""The SSAO lesson against the lecture's math and against the ray-traced reference.

The oracle (tests/oracle/ssao.py) builds pass 1 exactly, by casting each pixel's
ray against the scene of demo.info() (eye-space normal and depth per pixel), then
runs the lesson's passes in numpy: the lecture's term max(0, n·v)/(1 + d) over the
page's own kernel and rotation texture (pass 2), the 4×4 box or bilateral blur
(pass 3) and Phong with the ambient term times the accessibility (pass 4).

Tolerances, measured at 200×150 on SwiftShader: a pass matches the oracle within
±2/255 at all but 0.4–0.8 % of the surface pixels (mean error 0.1/255); the rest
sit on silhouettes, where the rasterized and the exact pass 1 see different
objects, and at the ball, a 64×32 mesh. So: at most OUTLIERS of the surface
pixels beyond ±TOLERANCE, and a mean error under MEAN_TOLERANCE.
"""

from __future__ import annotations

import numpy as np
import pytest

from server.references import ambient_occlusion as reference
from server.site.png import decode_png
from tests.oracle.pipeline import quantize
from tests.oracle.rays import matrix
from tests.oracle.ssao import ssao_blur, ssao_gbuffer, ssao_lit, ssao_occlusion, ssao_views, to_gl_rows

SLUG = "ssao"
SIZE = {"width": 200, "height": 150}
TOLERANCE = 2
OUTLIERS = 0.015
MEAN_TOLERANCE = 0.4
# The default view against the ray-traced reference, at 384×288 (the largest reference
# the page asks for), over the pixels where both see a surface. Measured on SwiftShader:
# correlation 0.865, mean |SSAO − reference| 0.0256 (full resolution: 0.855 and 0.0266;
# 64 samples: 0.869 and 0.0252). The limits leave room for another renderer's rounding
# and catch a wrong term, kernel or blur (noise=off: see test_occlusion_pass_…).
REFERENCE_SIZE = {"width": 384, "height": 288}
MIN_CORRELATION = 0.82
MAX_MEAN_ERROR = 0.035


def grey(demo_page) -> np.ndarray:
    """The red channel of the view in [0, 1], GL rows (bottom first) like the oracle."""
    return to_gl_rows(demo_page.snapshot()[..., 0].astype(np.float64)) / 255


def colour(demo_page) -> np.ndarray:
    return to_gl_rows(demo_page.snapshot()[..., :3].astype(np.int64))


def assert_matches(actual_bytes, expected, surface, what: str, tolerance: int = TOLERANCE, mean: float = MEAN_TOLERANCE):
    error = np.abs(actual_bytes - np.round(expected * 255))
    if error.ndim == 3:
        error = error.max(axis=2)
    error = error[surface]
    outliers = (error > tolerance).mean()
    assert outliers <= OUTLIERS and error.mean() <= mean, (
        f"{what}: {100 * outliers:.2f} % of surface pixels beyond ±{tolerance}/255 (allowed {100 * OUTLIERS} %), "
        f"mean error {error.mean():.2f}/255"
    )


def assert_rejected(actual_bytes: np.ndarray, expected: np.ndarray, surface: np.ndarray, what: str) -> None:
    error = np.abs(actual_bytes - np.round(expected * 255))
    if error.ndim == 3:
        error = error.max(axis=2)
    assert (error[surface] > TOLERANCE).mean() > 5 * OUTLIERS, f"{what} must fail the correct oracle"


def interior(which: np.ndarray, margin: int = 3) -> np.ndarray:
    """Pixels whose (2 margin + 1)² neighbourhood sees one object only. With
    aoResolution=half the buffers are read bilinearly, so an edge pixel where the
    rasterized and the exact pass 1 disagree spreads over a few view pixels."""
    same = np.ones(which.shape, dtype=bool)
    padded = np.pad(which, margin, mode="edge")
    height, width = which.shape
    for dy in range(2 * margin + 1):
        for dx in range(2 * margin + 1):
            same &= padded[dy : dy + height, dx : dx + width] == which
    return same


def raw_texture(demo_page, surface) -> np.ndarray:
    """What pass 2 stored: the ao-raw view, with the background's 1 (the view paints it)."""
    demo_page.set(view="ao-raw")
    return np.where(surface, grey(demo_page), 1.0)


def pixel_variation(image: np.ndarray, region: np.ndarray) -> float:
    """The mean second difference along rows inside `region`: noise, not the gradients
    that occlusion has near a wall (a linear ramp has none)."""
    triples = region[:, 2:] & region[:, 1:-1] & region[:, :-2]
    return float(np.abs(image[:, 2:] - 2 * image[:, 1:-1] + image[:, :-2])[triples].mean())


def floor_region(g, info, x_range, z_range) -> np.ndarray:
    names = [obj["name"] for obj in info["objects"]]
    x, z = g.world[..., 0], g.world[..., 2]
    return (g.which == names.index("floor")) & (x >= x_range[0]) & (x <= x_range[1]) & (z >= z_range[0]) & (z <= z_range[1])


def probes(g, info) -> tuple[np.ndarray, np.ndarray]:
    """The floor along the back wall (a concave corner, between the block and the pillar)
    and an open stretch of floor more than 1.3 units from everything."""
    corner = floor_region(g, info, (-0.2, 0.8), (-2.5, -2.3))
    open_area = floor_region(g, info, (2.2, 3.4), (1.6, 3.4))
    assert corner.sum() >= 20 and open_area.sum() >= 100, (corner.sum(), open_area.sum())
    return corner, open_area


def test_occlusion_pass_is_the_lecture_formula(demo_page):
    # At full resolution the ao-raw view shows pass 2's texels one to one.
    demo_page.open(SLUG, {"view": "ao-raw", "aoResolution": "full"}, **SIZE)
    info = demo_page.info()
    g = ssao_gbuffer(info)
    surface = g.depth > 0
    correct = ssao_occlusion(g, info, demo_page.params())
    for params in ({}, {"noise": "off"}, {"samples": 40, "radius": 1.0, "strength": 1.0}):
        demo_page.set(**params)
        shown = grey(demo_page) * 255
        assert_matches(shown, ssao_occlusion(g, demo_page.info(), demo_page.params()), surface, f"ao-raw {params}")
    demo_page.set(samples=16, radius=0.5, strength=2.5, noise="off")
    assert_rejected(grey(demo_page) * 255, correct, surface, "noise=off")
    # The kernel: `samples` seeded offsets in the unit disk, one per stratum of radius.
    for samples in (4, 16, 64):
        demo_page.set(samples=samples)
        kernel = np.asarray(demo_page.info()["kernel"])
        radii = np.linalg.norm(kernel, axis=1)
        assert kernel.shape == (samples, 2) and (radii <= 1).all() and (np.diff(radii) > 0).all()
    assert demo_page.info()["kernel"] == demo_page.info()["kernel"], "the kernel must be the same every frame"


def test_blur_and_lighting_passes(demo_page):
    demo_page.open(SLUG, {"view": "ao-blurred", "aoResolution": "full"}, **SIZE)
    info = demo_page.info()
    g = ssao_gbuffer(info)
    surface = g.depth > 0
    raw = raw_texture(demo_page, surface)
    blurred = {}
    for blur in ("box", "bilateral"):
        demo_page.set(view="ao-blurred", blur=blur)
        blurred[blur] = grey(demo_page)
        assert_matches(blurred[blur] * 255, ssao_blur(raw, g.depth, blur == "bilateral"), surface, f"blur={blur}")
    # The blur really smooths: on a flat, partly occluded stretch of floor (along the
    # left wall) the blurred buffer varies from pixel to pixel far less than the raw one.
    flat = floor_region(g, info, (-2.4, -1.9), (-0.6, 0.8))
    assert flat.sum() > 50
    variation = {name: pixel_variation(image, flat) for name, image in {"raw": raw, **blurred}.items()}
    assert variation["bilateral"] < 0.5 * variation["raw"] and variation["box"] < 0.5 * variation["raw"], variation
    # The bilateral keeps depth edges: across every silhouette (neighbours whose depths
    # differ by more than 0.5), its values differ more than the box's.
    edge = surface[:, 1:] & surface[:, :-1] & (np.abs(np.diff(g.depth, axis=1)) > 0.5)
    contrast = {name: np.abs(np.diff(image, axis=1))[edge].mean() for name, image in blurred.items()}
    assert edge.sum() > 30 and contrast["bilateral"] > 1.5 * contrast["box"], contrast
    # Pass 4: Phong whose ambient term is scaled by the blurred accessibility.
    demo_page.set(view="final", blur="bilateral")
    expected = quantize(ssao_lit(g, info, blurred["bilateral"]).reshape(-1, 3)).reshape(*g.depth.shape, 3)
    assert_matches(colour(demo_page), expected, surface, "final image")
    demo_page.set(view="no-ao")
    constant = quantize(ssao_lit(g, info, np.ones_like(g.depth)).reshape(-1, 3)).reshape(*g.depth.shape, 3)
    assert_matches(colour(demo_page), constant, surface, "view=no-ao (constant ambient)")
    # The default: passes 1–3 on half the width and height, read back bilinearly. The
    # lighting pass multiplies by exactly what the ao-blurred view shows.
    demo_page.set(aoResolution="half", view="ao-blurred")
    half = ssao_views(info, demo_page.params())
    shown = grey(demo_page)
    assert_matches(shown * 255, half.accessibility, surface & interior(g.which), "aoResolution=half, ao-blurred")
    demo_page.set(view="final")
    expected = quantize(ssao_lit(g, info, shown).reshape(-1, 3)).reshape(*g.depth.shape, 3)
    assert_matches(colour(demo_page), expected, surface & interior(g.which), "aoResolution=half, final image")


def test_corners_are_darker_than_the_open_floor(demo_page):
    demo_page.open(SLUG, {"view": "ao-blurred"}, **SIZE)
    info = demo_page.info()
    g = ssao_gbuffer(info)
    corner, open_area = probes(g, info)
    ao = grey(demo_page)
    assert ao[open_area].mean() >= 0.95, f"the open floor gets {ao[open_area].mean():.3f} of the ambient light"
    assert ao[corner].mean() < ao[open_area].mean() - 0.15, (ao[corner].mean(), ao[open_area].mean())
    # A larger radius reaches more occluders: the corner never gets lighter.
    means = []
    for radius in (0.25, 0.5, 1.0):
        demo_page.set(radius=radius)
        means.append(grey(demo_page)[corner].mean())
    assert means[0] >= means[1] >= means[2], means
    # More samples: less noise in the raw buffer, the same mean within 0.03 (measured
    # spread 0.01), over the corner and an occluded stretch of floor.
    demo_page.set(radius=0.5)
    region = corner | floor_region(g, info, (-2.4, -1.9), (-0.6, 0.8))
    noise, mean = {}, {}
    for samples in (8, 16, 32, 64):
        demo_page.set(samples=samples, view="ao-blurred")
        mean[samples] = grey(demo_page)[region].mean()
        demo_page.set(view="ao-raw")
        noise[samples] = pixel_variation(grey(demo_page), region)
    assert max(mean.values()) - min(mean.values()) <= 0.03, mean
    assert noise[64] < noise[8], noise


def test_the_scene_file_is_what_the_page_draws(demo_page):
    demo_page.open(SLUG, **SIZE)
    info = demo_page.info()
    scene = reference.load_scene()
    assert [obj["name"] for obj in info["objects"]] == [obj.name for obj in scene.objects]
    for shown, placed in zip(info["objects"], scene.objects):
        assert shown["shape"] == placed.shape
        assert np.allclose(matrix(shown["model"]), placed.model, atol=1e-6), shown["name"]
    assert info["buffers"]["normals"] == "RGBA16F" and info["buffers"]["eyeDepth"] == "R32F"
    assert len(info["rotationAngles"]) == 16


def test_ssao_follows_the_ray_traced_reference(demo_page):
    # At the defaults, on a canvas whose half-resolution buffers are 200×150.
    demo_page.open(SLUG, {"view": "ao-blurred"}, **REFERENCE_SIZE)
    info = demo_page.info()
    view = info["views"][0]
    truth = reference.ray_traced_image(reference.load_scene(), view["view"], view["projection"],
                                       *REFERENCE_SIZE.values(), 0.5)
    # Where both see a surface (the view paints the background where its half-size
    # depth buffer, read NEAREST, has none).
    mask = to_gl_rows(truth[..., 3] > 0) & (ssao_views(info, demo_page.params()).depth > 0)
    ssao, gt = grey(demo_page)[mask], to_gl_rows(truth[..., 0] / 255)[mask]
    correlation = np.corrcoef(ssao, gt)[0, 1]
    mean_error = np.abs(ssao - gt).mean()
    assert correlation >= MIN_CORRELATION and mean_error <= MAX_MEAN_ERROR, (correlation, mean_error)
    # The page's own error view: it fetches the same reference from the server (queued,
    # computed, cached) and prints the same numbers.
    demo_page.set(view="error")
    demo_page.page.wait_for_function("() => window.demo.info().reference.status === 'done'", timeout=60_000)
    demo_page.set(view="error")
    shown = demo_page.info()["reference"]
    assert shown["size"] == list(REFERENCE_SIZE.values())
    # The page pairs each reference pixel with the nearest texel of its (half-size)
    # buffer, this test with the canvas pixel, read bilinearly: close, not equal.
    assert shown["correlation"] == pytest.approx(correlation, abs=0.02)
    assert shown["meanError"] == pytest.approx(mean_error, abs=0.005)
    status = demo_page.page.locator("#demo-status").inner_text()
    assert f"{shown['correlation']:.3f}" in status
    # view=ground-truth shows the server's PNG, byte for byte, on its surface pixels.
    status = demo_page.page.request.get(demo_page.base_url + shown["url"]).json()
    served = decode_png(demo_page.page.request.get(demo_page.base_url + status["image"]).body())
    demo_page.set(view="ground-truth")
    picture = demo_page.snapshot()[..., :3]
    seen = served[..., 3] > 0
    assert (picture[seen] == served[..., :3][seen]).all(), "view=ground-truth must show the reference PNG"
