"""The mirrors lesson against the lecture's math.

The oracle (tests/oracle/mirrors.py) takes the mirror's plane and R from
demo.info(), casts the reflected camera's rays (V · R: each pixel's ray bounced
off the plane) against the real objects, clipped at the plane, lights them with
the real light from the reflected eye (the same as R-transformed objects lit by
the mirrored light), and runs the lesson's steps through the modelled pipeline.

Tolerances, away from edges (one pixel of margin, on both the real and the
reflected scene):
- everything outside the mirror: ±2/255, the model is exact; inside it, the stencil
  method's pixel is rounded twice (the reflection in 8 bits, then the over blend):
  ±3/255 (measured worst 3, at 1 of ~1050 pixels; 0 beyond 3);
- the texture method inside the mirror: the reflection is resampled from a
  textureSize² texture with LINEAR filtering, so a pixel is a blend of texels
  centred up to half a texel away. Measured at 512² (160² and 200×150 views): worst
  3–4/255 at ≤ 2 of ~1000 interior mirror pixels, 99th percentile 1/255, mean 0.15;
  at 2048² worst 1/255; at 64² mean 4.2/255, worst 59/255.
  TEXTURE_TOLERANCE = 6/255 on every interior mirror pixel but at most
  TEXTURE_OUTLIERS (1 %) of them up to 12/255: the stencil method passes it too, and
  a wrong reflection (no clip plane, other alpha, no reflection at all) fails it at
  dozens of pixels.
"""

from __future__ import annotations

import base64
import re

import numpy as np

from server.quizzes.quiz import load_quizzes
from tests.oracle.mirrors import mirror_render, mirror_view, reflection_matrix
from tests.oracle.phong import phong
from tests.oracle.pipeline import Draw, crop, over, quantize, to_bytes
from tests.oracle.rays import matrix, nearest_hit

SLUG = "mirrors"
TOLERANCE = 2
BLENDED_TOLERANCE = TOLERANCE + 1  # in the mirror: two roundings (the reflection, then the over blend)
TEXTURE_TOLERANCE = 6
TEXTURE_OUTLIERS = 0.01
TEXTURE_OUTLIER_LIMIT = 12


def snapshot(demo_page) -> np.ndarray:
    return demo_page.snapshot()[..., :3].astype(np.int32)


def error(expected, actual) -> np.ndarray:
    return np.abs(expected - actual).max(axis=2)


def texture_ok(err: np.ndarray, mask: np.ndarray) -> bool:
    values = err[mask]
    return bool((values <= TEXTURE_OUTLIER_LIMIT).all() and (values > TEXTURE_TOLERANCE).mean() <= TEXTURE_OUTLIERS)


def test_reflection_matrix_info_and_page(demo_page):
    demo_page.open(SLUG, width=120, height=90)
    page = demo_page.page
    # R from random planes, in the page's own function, against numpy.
    rng = np.random.default_rng(6)
    planes = []
    for _ in range(6):
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        planes.append([*normal, float(rng.uniform(-2, 2))])
    pages = page.evaluate(
        "planes => import('/static/js/lessons/mirrors.js').then(m => planes.map(p => Array.from(m.reflectionMatrix(p))))",
        planes,
    )
    for plane, page_matrix in zip(planes, pages):
        R = matrix(page_matrix)
        assert np.allclose(R, reflection_matrix(plane), atol=1e-5)
        assert np.allclose(R @ R, np.eye(4), atol=1e-5) and np.isclose(np.linalg.det(R), -1, atol=1e-5)
        points = rng.uniform(-3, 3, size=(10, 3))
        image = (np.c_[points, np.ones(10)] @ R.T)[:, :3]
        normal, d = np.asarray(plane[:3]), plane[3]
        assert np.allclose(image @ normal + d, -(points @ normal + d), atol=1e-4), "same distance, other side"
        assert np.allclose((image + points) / 2 @ normal + d, 0, atol=1e-4), "the midpoint is on the plane"
    for mirror, plane in (("wall", [0, 0, 1, 1.8]), ("floor", [0, 1, 0, -0.02])):
        demo_page.set(mirror=mirror)
        info = page.evaluate("() => window.demo.info()")
        assert np.allclose(info["mirror"]["plane"], plane)
        R = matrix(info["reflection"])
        assert len(info["reflection"]) == 16 and np.allclose(R, reflection_matrix(plane), atol=1e-6)
        corners = np.asarray(info["mirror"]["corners"])
        assert corners.shape == (4, 3) and np.abs(corners @ plane[:3] + plane[3]).max() < 1e-5
        objects = {obj["name"]: obj for obj in info["objects"]}
        assert np.allclose(corners, [(matrix(objects["mirror"]["model"]) @ [x, 0, z, 1])[:3]
                                     for x, z in ((-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5))], atol=1e-5)
        assert np.allclose(info["mirroredLight"], (R @ [*info["light"]["position"], 1])[:3], atol=1e-5)
        # Each box's corners: in front of the plane, behind it, inside the extent or not.
        lo, hi = corners.min(axis=0) - 1e-6, corners.max(axis=0) + 1e-6
        sides, outside = {}, {}
        for name in ("column", "box", "behind"):
            box = np.array([(matrix(objects[name]["model"]) @ [x, y, z, 1])[:3]
                            for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
            sides[name] = np.sign(np.round(box @ plane[:3] + plane[3], 6))
            along = [axis for axis in range(3) if plane[axis] == 0]
            inside = np.all((box[:, along] >= lo[along]) & (box[:, along] <= hi[along]), axis=1)
            outside[name] = 0 < inside.sum() < 8
        if mirror == "wall":
            assert (sides["behind"] < 0).all(), "the green box is behind the wall mirror's plane"
            assert (sides["column"] > 0).all() and (sides["box"] > 0).all()
            assert outside["box"] or outside["column"], "some object stands partly outside the mirror"
        else:
            assert outside["box"], "the box stands partly over the floor mirror"
            ball = matrix(objects["ball"]["model"])[:3, 3]
            assert ball @ plane[:3] + plane[3] < 0.5, "the ball's bottom is cut by the plane"
    # The live R, the listing and the diagram.
    shown = page.locator("#formula-live").get_attribute("data-shown")
    numbers = [float(value) for value in re.findall(r"-?\d+\.\d\d", shown)]
    assert np.allclose(numbers, matrix(info["reflection"]).ravel(), atol=0.006)
    listing = " ".join(page.locator("code.listing").all_text_contents())
    for call in ("gl.stencilOp(gl.KEEP, gl.KEEP, gl.REPLACE)", "gl.stencilFunc(params.stencil === \"on\" ? gl.EQUAL",
                 "gl.frontFace(gl.CW)", "gl.disable(gl.STENCIL_TEST)", "gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA)",
                 "vec3.transformMat4(vec3.create(), LIGHT.position, R)", "withTarget(gl, target, frame, () => {", "gl.frontFace(gl.CCW)"):
        assert call in listing, call
    assert page.locator("#pipeline-diagram .stage.wrong").count() == 0
    demo_page.set(stencil="off")
    assert "ALWAYS" in page.locator("#pipeline-diagram .stage.wrong").inner_text()
    assert page.locator(".quiz form.quiz-item").count() == len(load_quizzes()["mirrors"].items)


def test_both_methods_agree_with_the_oracle_and_each_other(demo_page):
    """compare=1: texture on the left, stencil on the right, same camera. For each
    mirror: both against the oracle; the reflected objects' interiors and the
    reflected background checked by hand with the over operator; the two panels
    against each other; no object behind the plane in the texture method's mirror;
    and wrong predictions rejected by the same tolerances."""
    demo_page.open(SLUG, {"compare": "1"}, width=320, height=160)
    for mirror in ("wall", "floor"):
        demo_page.set(mirror=mirror)
        shot = snapshot(demo_page)
        info = demo_page.info()
        assert [view["params"]["method"] for view in info["views"]] == ["texture", "stencil"]
        panels, masks = [], []
        for index, view in enumerate(info["views"]):
            params = view["params"]
            mv = mirror_view(info, index)
            actual = crop(shot, view["viewport"])
            expected = mirror_render(mv, params)
            inside = mv.interior(1)
            err = error(expected, actual)
            in_mirror = inside & mv.marked
            assert in_mirror.sum() > 500, f"{mirror}: the mirror must be well in view"
            assert err[inside & ~mv.marked].max() <= TOLERANCE, f"{mirror} {params['method']}: outside the mirror"
            if params["method"] == "stencil":
                assert err[in_mirror].max() <= BLENDED_TOLERANCE, f"{mirror} stencil: worst {err[in_mirror].max()}"
            else:
                assert texture_ok(err, in_mirror), f"{mirror} texture: worst {err[in_mirror].max()}"
            assert texture_ok(err, in_mirror), "the stencil method passes the texture tolerance too"
            # By hand: reflected objects show their colours under the tint; empty parts of
            # the mirror show the reflected background under it.
            t, which, _ = nearest_hit(mv.reflected.hits)
            names = list(mv.reflected.hits)
            which = which.reshape(mv.real.rays.shape)
            mirror_seen = mv.seen() & in_mirror
            tint, alpha = np.asarray(info["mirror"]["tint"]), params["mirrorAlpha"]
            empty = mirror_seen & (which == -1)
            glass = to_bytes(quantize(over(tint, alpha, quantize(np.asarray(info["background"])))))
            assert empty.sum() > 30 and np.abs(actual[empty] - glass).max() <= TOLERANCE
            reflected_objects = {names[i] for i in np.unique(which[mirror_seen]) if i >= 0}
            # Each reflected object: Phong at the real point the bounced ray meets, seen from
            # the reflected eye (R·eye), under the glass: over(tint, alpha, C).
            points = mv.reflected.points(np.where(np.isinf(t), np.nan, t))
            _, _, normals = nearest_hit(mv.reflected.hits)
            for number, name in enumerate(names):
                on = (mirror_seen & (which == number)).ravel()
                if name not in reflected_objects or not on.any():
                    continue
                lit = quantize(phong(points[on], normals[on], mv.reflected.rays.origin, info["light"],
                                     mv.reflected.objects[name]["material"]))
                shown = actual.reshape(-1, 3)[on]
                worst = np.abs(shown - to_bytes(quantize(over(tint, alpha, lit)))).max()
                limit = BLENDED_TOLERANCE if params["method"] == "stencil" else TEXTURE_OUTLIER_LIMIT
                assert worst <= limit, f"{mirror} {params['method']}: the reflected {name} ({worst})"
            assert {"column", "ball"} <= reflected_objects if mirror == "wall" else {"ball", "box"} <= reflected_objects
            if params["method"] == "texture":
                # A wrong reflection fails the texture tolerance: another alpha, or no
                # clip plane (the wall's green box; behind the floor mirror only the floor
                # is, which culling already removes: seen from below, it faces away).
                wrong = error(mirror_render(mv, {**params, "mirrorAlpha": alpha + 0.15}), actual)
                assert not texture_ok(wrong, in_mirror), f"{mirror}: another alpha passes"
            if params["method"] == "texture" and mirror == "wall":
                unclipped = mirror_render(mirror_view(info, index, clip=False), params)
                assert not texture_ok(error(unclipped, actual), in_mirror), "the unclipped reflection passes"
                # Nothing behind the plane shows: where the unclipped reflection would show
                # the green box behind the mirror, the image is the clipped one.
                behind = in_mirror & (error(unclipped, expected) > 20)
                assert behind.sum() > 50, f"{mirror}: something behind the plane must face the reflected camera"
                assert (err[behind] <= TEXTURE_TOLERANCE).mean() > 0.98
            panels.append(actual)
            masks.append(in_mirror)
        both = masks[0] & masks[1]
        assert texture_ok(error(panels[0], panels[1]), both), f"{mirror}: the two methods disagree"


def test_stencil_off_leaks_and_stencil_view(demo_page):
    """stencil=off: reflected pixels outside the mirror, at probes the oracle computes;
    stencil=on: none there. buffer=stencil shows the oracle's mask (1 on the mirror)."""
    demo_page.open(SLUG, {"stencil": "off"}, width=200, height=150)
    info = demo_page.info()
    params = demo_page.params()
    mv = mirror_view(info)
    actual = snapshot(demo_page)
    leaking = mirror_render(mv, params)
    correct = mirror_render(mv, {**params, "stencil": "on"})
    inside = mv.interior(1) & ~mv.ties()
    probes = inside & ~mv.marked & (error(leaking, correct) > 20)
    assert probes.sum() > 150, f"only {probes.sum()} leaking probes"
    assert error(leaking, actual)[inside].max() <= TOLERANCE
    assert (error(correct, actual)[probes] > TOLERANCE).all(), "the correct oracle rejects the leak"
    demo_page.set(stencil="on")
    clipped = snapshot(demo_page)
    assert error(correct, clipped)[probes].max() <= TOLERANCE, "with the stencil nothing leaks"
    # The mask: 1 wherever the mirror's front is seen, for either switch; 0 in the texture method.
    palette = None
    for changes, expected in (({"buffer": "stencil"}, mv.marked.astype(int)), ({"stencil": "off"}, mv.marked.astype(int)),
                              ({"method": "texture"}, np.zeros_like(mv.marked, dtype=int))):
        demo_page.set(**changes)
        image = demo_page.page.evaluate("() => window.demo.snapshot()")
        shot = np.frombuffer(base64.b64decode(image["rgba"]), np.uint8).reshape(image["height"], image["width"], 4)
        palette = np.asarray(demo_page.info()["stencilView"]["palette"])
        steady = mv.real.interior(1)
        assert (shot[..., :3].astype(int) == palette[expected])[steady].all(), changes
    demo_page.set(buffer="color", method="stencil", stencil="on")


def test_texture_size_alpha_and_texture_view(demo_page):
    """textureSize: the error of the resampled reflection grows as the texture shrinks;
    mirrorAlpha = 1 is the flat tint; view=mirror-texture shows the reflected camera's image."""
    demo_page.open(SLUG, {"method": "texture"}, width=200, height=150)
    info = demo_page.info()
    mv = mirror_view(info)
    in_mirror = mv.interior(1) & mv.marked
    worst = {}
    for size in (512, 64):
        demo_page.set(textureSize=size)
        err = error(mirror_render(mv, demo_page.params()), snapshot(demo_page))[in_mirror]
        worst[size] = (err.mean(), err.max())
    assert worst[64][0] > 3 * worst[512][0] and worst[64][1] > TEXTURE_OUTLIER_LIMIT, worst
    demo_page.set(textureSize=512, mirrorAlpha=1.0)
    flat = snapshot(demo_page)
    glass = in_mirror & mv.seen()
    assert glass.sum() > 500 and np.abs(flat[glass] - to_bytes(np.asarray(info["mirror"]["tint"]))).max() <= TOLERANCE
    demo_page.set(mirrorAlpha=0.2, view="mirror-texture")
    texture = snapshot(demo_page)
    # The texture stretched over the view is the reflected camera's image: the oracle's
    # reflected scene alone (clipped), with nothing else.
    names = list(mv.reflected.hits)
    alone = to_bytes(mv.reflected.render([Draw(name, cull="back") for name in names], info["background"]))
    steady = mv.reflected.interior(1)
    assert texture_ok(error(alone, texture), steady) and steady.sum() > 10000
