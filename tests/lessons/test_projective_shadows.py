"""The projective-shadows lesson against the lecture's math.

The shadow matrix is checked against formula (2) in numpy; the images against
tests/oracle/projective_shadows.py, which projects every caster onto the floor's
plane from the light (the exact shadow ray from each plane point to the light,
against the casters) and runs the lesson's draw sequence through the modelled
pipeline. Only pixels away from edges are compared: ±2/255 where the model is exact.
"""

from __future__ import annotations

import base64
import re

import numpy as np

from tests.oracle.phong import phong
from tests.oracle.pipeline import Scene, over, quantize, to_bytes
from tests.oracle.projective_shadows import (
    add_projective_shadows,
    casters,
    project_onto_plane,
    projective_draws,
    projective_shadow_layers,
    shadow_matrix,
)
from tests.oracle.rays import hit_infinite_plane, matrix, nearest_hit, segment_crossings

SLUG = "projective-shadows"
TOLERANCE = 2
DEFAULTS = {"stencil": "on", "doubleBlend": "off", "polygonOffset": "on"}


def render(scene: Scene, params: dict) -> np.ndarray:
    return to_bytes(scene.render(projective_draws(scene, params), scene.info["background"]))


def state(demo_page):
    """The snapshot, a Scene with the shadow objects added, and the page's parameters."""
    actual = demo_page.snapshot()[..., :3].astype(np.int32)
    scene = Scene(demo_page.info())
    add_projective_shadows(scene)
    return scene, actual, demo_page.params()


def interior(scene: Scene) -> np.ndarray:
    # The shadow objects are surfaces of the scene: their outlines count as edges too.
    return scene.interior(margin=1)


def worst(expected, actual, mask) -> tuple[int, int]:
    error = np.abs(expected - actual).max(axis=2)[mask]
    return int((error > TOLERANCE).sum()), int(error.max())


def floor_shadow_masks(scene: Scene):
    """Interior pixels where the floor is the nearest surface: lit (no caster between the
    point and the light) and shadowed, and the number of casters each one is behind."""
    t, which, _ = nearest_hit(scene.hits, [obj["name"] for obj in scene.info["objects"]])
    names = [obj["name"] for obj in scene.info["objects"]]
    on_floor = (which == names.index("floor")).reshape(scene.rays.shape)
    layers = projective_shadow_layers(scene)
    inside = interior(scene)
    return on_floor & inside & (layers == 0), on_floor & inside & (layers > 0), layers


def test_matrix_is_formula_two_for_random_lights_and_planes(demo_page):
    demo_page.open(SLUG, width=120, height=90)
    info = demo_page.info()
    assert info["plane"] == [0, 1, 0, 0]
    light = info["light"]["position"]
    assert np.allclose(matrix(info["shadowMatrix"]), shadow_matrix(light, info["plane"]), atol=1e-6)
    rng = np.random.default_rng(5)
    cases = []
    for _ in range(8):
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        cases.append((list(rng.uniform(-6, 6, size=3)), [*normal, float(rng.uniform(-2, 2))]))
    pages = demo_page.page.evaluate(
        """cases => import('/static/js/lessons/projective-shadows.js').then(m =>
            cases.map(([light, plane]) => Array.from(m.shadowMatrix(light, plane))))""",
        cases,
    )
    for (light, plane), page_matrix in zip(cases, pages):
        M = matrix(page_matrix)
        assert np.allclose(M, shadow_matrix(light, plane), rtol=1e-5, atol=1e-5)
        # M maps points onto the plane, on the line from the light through them.
        points = rng.uniform(-3, 3, size=(20, 3))
        image = np.c_[points, np.ones(20)] @ M.T
        image = image[:, :3] / image[:, 3:]
        assert np.abs(image @ plane[:3] + plane[3]).max() < 1e-4
        assert np.allclose(image, project_onto_plane(points, light, plane), atol=1e-4)
    for lightX, lightY, lightZ in ((2.0, 4.0, -1.0), (-3.5, 8.0, 2.5)):
        demo_page.set(lightX=lightX, lightY=lightY, lightZ=lightZ)
        info = demo_page.info()
        assert info["light"]["position"] == [lightX, lightY, lightZ]
        assert np.allclose(matrix(info["shadowMatrix"]), shadow_matrix([lightX, lightY, lightZ], [0, 1, 0, 0]), atol=1e-5)


def test_a_tilted_lowered_floor_is_the_plane_of_m_and_the_image_obeys_the_oracle(demo_page):
    """floorTiltX, floorTiltZ and floorHeight move the receiver: its plane (every entry of N
    and d in use) is the floor model's, M is formula (2) for it, and the image is the oracle's."""
    tilted = {"floorTiltX": 8.0, "floorTiltZ": -10.0, "floorHeight": -0.9, "lightX": 1.5, "lightZ": -1.0}
    demo_page.open(SLUG, tilted)
    info = demo_page.info()
    floor = matrix(next(obj for obj in info["objects"] if obj["name"] == "floor")["model"])
    tx, tz = np.radians(tilted["floorTiltX"]), np.radians(tilted["floorTiltZ"])
    normal = np.array([-np.sin(tz), np.cos(tz) * np.cos(tx), np.cos(tz) * np.sin(tx)])
    assert np.allclose(info["plane"][:3], normal, atol=1e-6)
    assert np.isclose(info["plane"][3], -normal @ [0, tilted["floorHeight"], 0], atol=1e-6)
    corners = floor @ np.array([[-0.5, 0, -0.5, 1], [0.5, 0, 0.5, 1], [0.5, 0, -0.5, 1]]).T
    assert np.abs(normal @ corners[:3] + info["plane"][3]).max() < 1e-5, "the floor lies in the plane"
    light = info["light"]["position"]
    assert np.allclose(matrix(info["shadowMatrix"]), shadow_matrix(light, info["plane"]), atol=1e-5)
    scene, actual, params = state(demo_page)
    inside = interior(scene)
    bad, error = worst(render(scene, params), actual, inside)
    # A handful of single pixels (4 of 20 000 measured), on the edges of the slanted
    # projections, fall on the other side of a pixel centre than the oracle's exact ones.
    assert bad <= 8, f"{bad} pixels off by more than {TOLERANCE}/255 (worst {error})"
    _, shadowed, _ = floor_shadow_masks(scene)
    assert shadowed.sum() > 500
    # The horizontal floor's shadows are not these: the oracle of y = 0 rejects the image.
    flat = Scene({**info, "plane": [0, 1, 0, 0]})
    add_projective_shadows(flat)
    assert worst(render(flat, params), actual, inside)[0] > 200


def test_info_describes_the_scene(demo_page):
    demo_page.open(SLUG, width=120, height=90)
    info = demo_page.info()
    objects = {obj["name"]: obj for obj in info["objects"]}
    assert objects["floor"]["receiver"] and not objects["floor"]["caster"]
    assert {"column", "l-post", "l-base", "cube", "sphere"} <= {obj["name"] for obj in casters(info)}
    assert objects["sphere"]["shape"] == "sphere" and objects["light"]["shape"] == "sphere"
    assert not objects["light"]["caster"]
    assert np.allclose(matrix(objects["light"]["model"])[:3, 3], info["light"]["position"])
    # The floor is finite (5 × 5) and every caster stays below the lowest light allowed.
    assert np.allclose(np.diag(matrix(objects["floor"]["model"]))[:3], [5, 1, 5])
    lowest = next(p for p in demo_page.page.evaluate("JSON.parse(document.getElementById('page-data').textContent).demo.params") if p["name"] == "lightY")["range"]["min"]
    for obj in casters(info):
        top = matrix(obj["model"]) @ np.array([0, 0.5, 0, 1])
        assert top[1] < lowest


def test_defaults_shadow_is_the_over_operator_on_the_lit_floor(demo_page):
    demo_page.open(SLUG)
    scene, actual, params = state(demo_page)
    expected = render(scene, params)
    inside = interior(scene)
    assert inside.sum() > 20000
    bad, error = worst(expected, actual, inside)
    assert bad == 0, f"{bad} pixels off by more than {TOLERANCE}/255 (worst {error})"
    lit, shadowed, _ = floor_shadow_masks(scene)
    assert shadowed.sum() > 500 and lit.sum() > 1500
    # The same prediction by hand: the lit floor from Phong, then formula (1) once.
    info = scene.info
    floor = scene.hits["floor"][0]
    points = scene.points(floor.t)
    with np.errstate(invalid="ignore"):  # rays that miss the floor: judged nowhere
        lit_floor = quantize(phong(points, floor.normal, scene.rays.origin, info["light"], scene.objects["floor"]["material"]))
    darkened = quantize(over(np.asarray(info["shadowColour"]), params["shadowAlpha"], lit_floor))
    lit_floor, darkened = (to_bytes(image).reshape(*scene.rays.shape, 3) for image in (lit_floor, darkened))
    assert np.abs(actual - darkened).max(axis=2)[shadowed].max() <= TOLERANCE
    assert np.abs(actual - lit_floor).max(axis=2)[lit].max() <= TOLERANCE
    assert (lit_floor - actual)[shadowed].mean() > 40, "the shadow must be clearly darker"


def test_shadow_alpha_blends_with_the_floor(demo_page):
    demo_page.open(SLUG)
    scene = Scene(demo_page.info())
    add_projective_shadows(scene)
    _, shadowed, _ = floor_shadow_masks(scene)
    for alpha in (0.3, 1.0):
        demo_page.set(shadowAlpha=alpha)
        actual = demo_page.snapshot()[..., :3].astype(np.int32)
        bad, error = worst(render(scene, demo_page.params()), actual, interior(scene))
        assert bad == 0, f"alpha {alpha}: {bad} pixels off (worst {error})"
        # alpha 1: one flat colour; below it the checkerboard still shows through.
        spread = np.ptp(actual[shadowed].sum(axis=1))
        assert (spread <= 3) if alpha == 1.0 else (spread > 30)


def test_stencil_off_hangs_the_shadow_past_the_edge(demo_page):
    demo_page.open(SLUG, {"stencil": "off"})
    scene, actual, params = state(demo_page)
    expected = render(scene, params)
    inside = interior(scene)
    bad, error = worst(expected, actual, inside)
    assert bad == 0, f"{bad} pixels off (worst {error})"
    # Probes: the plane beyond the floor's edge, seen with nothing in front, behind a caster.
    plane_t = hit_infinite_plane(scene.info["plane"], scene.rays).t
    t, _, _ = nearest_hit(scene.hits, [obj["name"] for obj in scene.info["objects"]])
    past_edge = (np.isinf(t) & ~np.isnan(plane_t)).reshape(scene.rays.shape) & inside
    hanging = past_edge & (projective_shadow_layers(scene) > 0)
    background = np.round(np.asarray(scene.info["background"]) * 255)
    dark = quantize(over(np.asarray(scene.info["shadowColour"]), params["shadowAlpha"], quantize(np.asarray(scene.info["background"]))))
    assert hanging.sum() > 300, "the default light must hang a shadow visibly past the floor"
    assert np.abs(actual[hanging] - np.round(dark * 255)).max() <= TOLERANCE
    demo_page.set(stencil="on")
    clipped = demo_page.snapshot()[..., :3].astype(np.int32)
    assert np.abs(clipped[past_edge] - background).max() <= TOLERANCE, "with the stencil nothing hangs"
    # The correct oracle rejects the mistake.
    correct = render(scene, {**params, "stencil": "on"})
    assert worst(correct, actual, inside)[0] > 300


def test_double_blend_darkens_exactly_where_projections_overlap(demo_page):
    demo_page.open(SLUG, {"doubleBlend": "on"})
    scene, actual, params = state(demo_page)
    inside = interior(scene)
    bad, error = worst(render(scene, params), actual, inside)
    assert bad == 0, f"{bad} pixels off (worst {error})"
    _, shadowed, layers = floor_shadow_masks(scene)
    demo_page.set(doubleBlend="off")
    guarded = demo_page.snapshot()[..., :3].astype(np.int32)
    once, twice = shadowed & (layers == 1), shadowed & (layers == 2)
    assert once.sum() > 400 and twice.sum() > 100, "the projections of two boxes must overlap on screen"
    assert np.abs(actual - guarded).max(axis=2)[once].max() <= TOLERANCE, "one layer: no difference"
    # Two layers: the over operator applied twice, measured on the guarded image itself.
    colour, alpha = np.asarray(scene.info["shadowColour"]) * 255, params["shadowAlpha"]
    floor_again = (guarded[twice] - alpha * colour) / (1 - alpha)  # undo one over: the lit floor
    predicted = over(colour, alpha, guarded[twice])
    assert np.abs(actual[twice] - predicted).max() <= TOLERANCE + 1  # two roundings
    assert (guarded[twice] - actual[twice]).mean() > 10
    assert (floor_again > guarded[twice]).all()
    rest = inside & ~twice & ~(layers > 2)
    assert np.abs(actual - guarded).max(axis=2)[rest].max() <= TOLERANCE, "darker nowhere else"
    assert worst(render(scene, {**params, "doubleBlend": "off"}), actual, inside)[0] > 100


def test_polygon_offset_off_shows_stitching(demo_page):
    """Without polygon offset the coplanar shadow ties with the floor: each pixel is the
    shadow or the lit floor, at the rasterizer's whim (the lecture's stitching). The
    oracle gives both values; a measurable share of shadow pixels must be wrong."""
    demo_page.open(SLUG, {"polygonOffset": "off"})
    scene, actual, params = state(demo_page)
    inside = interior(scene)
    with_offset = render(scene, {**params, "polygonOffset": "on"})
    without = render(scene, params)  # exact ties fail LESS: no shadow on the floor
    close = lambda image: np.abs(image - actual).max(axis=2) <= TOLERANCE  # noqa: E731
    assert (close(with_offset) | close(without))[inside].all(), "each pixel is the shadow or the floor"
    _, shadowed, _ = floor_shadow_masks(scene)
    wrong = (~close(with_offset))[shadowed].mean()
    assert 0.05 < wrong, f"only {wrong:.1%} of the shadow is stitched"
    demo_page.set(polygonOffset="on")
    fixed = demo_page.snapshot()[..., :3].astype(np.int32)
    assert (np.abs(fixed - with_offset).max(axis=2)[shadowed] > TOLERANCE).sum() == 0, "with the offset, none"


def test_limits_sphere_and_casters_receive_no_shadow(demo_page):
    """The exact shadow ray says «shadowed» on part of the sphere and of the L's base (the
    post is between it and the light), yet they render lit: plain Phong."""
    demo_page.open(SLUG)
    scene, actual, params = state(demo_page)
    info = scene.info
    names = [obj["name"] for obj in info["objects"]]
    t, which, normal = nearest_hit(scene.hits, names)
    points = scene.points(np.where(np.isinf(t), np.nan, t))
    light = np.asarray(info["light"]["position"])
    inside = interior(scene).ravel()
    for receiver in ("sphere", "l-base"):
        on = (which == names.index(receiver)) & inside
        others = [obj for obj in casters(info) if obj["name"] != receiver]
        faces_light = np.einsum("ij,ij->i", normal, light - points) > 0
        blocked = on & faces_light & (segment_crossings(points, light, others) > 0)
        assert blocked.sum() > 40, f"the default light must put part of the {receiver} in a caster's shadow"
        lit = to_bytes(phong(points[blocked], normal[blocked], scene.rays.origin, info["light"], scene.objects[receiver]["material"]))
        shadowed = to_bytes(phong(points[blocked], normal[blocked], scene.rays.origin, info["light"], scene.objects[receiver]["material"], np.zeros(int(blocked.sum()))))
        shown = actual.reshape(-1, 3)[blocked]
        assert np.abs(shown - lit).max() <= TOLERANCE, f"the {receiver} renders lit where it should be shadowed"
        # ...and a shadow there would have been visible: a clear difference on average.
        assert np.abs(shown - shadowed).max(axis=1).mean() > 30


def test_stencil_view_shows_the_stencil_buffer(demo_page):
    """buffer=stencil against the oracle's stencil buffer, for the defaults and the
    stencil switches (the geometry is the same: one Scene serves them all)."""
    demo_page.open(SLUG, {"buffer": "stencil"})
    info = demo_page.info()
    scene = Scene(info)
    add_projective_shadows(scene)
    palette = np.asarray(info["stencilView"]["palette"])
    # Floor 1 and shadow 2; without the guard the shadow leaves the floor's 1; unclipped,
    # the floor is not marked and the guard's INCR alone writes 1 under the shadow.
    cases = [({}, {0, 1, 2}), ({"doubleBlend": "on"}, {0, 1}), ({"stencil": "off"}, {0, 1}),
             ({"stencil": "off", "doubleBlend": "on"}, {0})]
    for mistake, seen in cases:
        demo_page.set(**{**DEFAULTS, **mistake})
        values = scene.stencil_buffer(projective_draws(scene, demo_page.params()))
        image = demo_page.page.evaluate("() => window.demo.snapshot()")
        shot = np.frombuffer(base64.b64decode(image["rgba"]), np.uint8).reshape(image["height"], image["width"], 4)
        # Away from every edge of the stencil image itself (the floor's edge hidden behind a
        # caster is one: the floor marked it before the caster was drawn).
        padded = np.pad(values, 1, mode="edge")
        steady = interior(scene) & np.all(
            [padded[1 + dy : 1 + dy + values.shape[0], 1 + dx : 1 + dx + values.shape[1]] == values
             for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
        expected = palette[np.minimum(values, len(palette) - 1)]
        assert (shot[..., :3].astype(int) == expected)[steady].all(), mistake
        assert set(np.unique(values[steady])) == seen, mistake
        counts = demo_page.info()["stencilView"]["counts"]
        assert sum(counts) == shot.shape[0] * shot.shape[1] and counts[3:] == [0] * (len(counts) - 3)


def test_shift_drag_moves_the_light_and_plain_drag_orbits(demo_page):
    demo_page.open(SLUG)
    info = demo_page.info()
    view, projection = matrix(info["camera"]["view"]), matrix(info["camera"]["projection"])
    width, height = info["canvas"]
    box = demo_page.page.locator("#demo-canvas").bounding_box()

    def to_screen(point):
        clip = projection @ view @ np.append(point, 1)
        ndc = clip[:3] / clip[3]
        return box["x"] + (ndc[0] + 1) / 2 * width, box["y"] + (1 - ndc[1]) / 2 * height

    start = info["light"]["position"]
    x0, y0 = to_screen(start)
    x1, y1 = x0 + 40, y0 + 12
    mouse, keyboard = demo_page.page.mouse, demo_page.page.keyboard
    keyboard.down("Shift")
    mouse.move(x0, y0)
    mouse.down()
    mouse.move(x1, y1, steps=6)
    mouse.up()
    keyboard.up("Shift")
    demo_page.page.wait_for_function(f"() => window.demo.params.lightX !== {start[0]}")
    demo_page.page.evaluate("() => new Promise(requestAnimationFrame)")
    params = demo_page.params()
    assert (params["yaw"], params["pitch"], params["lightY"]) == (35, 28, start[1]), "Shift-drag does not orbit"
    # The pointer's ray (through the pixel it was released on) meets y = lightY there.
    inverse = np.linalg.inv(projection @ view)
    ndc = np.array([(x1 - box["x"]) / width * 2 - 1, 1 - (y1 - box["y"]) / height * 2])
    near, far = (inverse @ np.array([*ndc, z, 1]) for z in (-1, 1))
    near, far = near[:3] / near[3], far[:3] / far[3]
    s = (start[1] - near[1]) / (far[1] - near[1])
    target = near + s * (far - near)
    assert abs(params["lightX"] - target[0]) <= 0.06 and abs(params["lightZ"] - target[2]) <= 0.06
    assert f"lightX={params['lightX']}" in demo_page.page.url
    assert float(demo_page.page.locator("input[name=lightX]").input_value()) == params["lightX"]
    # Far enough to leave the range: clamped.
    keyboard.down("Shift")
    mouse.move(x1, y1)
    mouse.down()
    mouse.move(box["x"] + 2, box["y"] + height - 2, steps=4)
    mouse.up()
    keyboard.up("Shift")
    demo_page.page.evaluate("() => new Promise(requestAnimationFrame)")
    moved = demo_page.params()
    assert -6 <= moved["lightX"] <= 6 and -6 <= moved["lightZ"] <= 6 and moved != params
    # Without Shift the same press orbits the camera and leaves the light alone.
    light = [moved["lightX"], moved["lightY"], moved["lightZ"]]
    mouse.move(box["x"] + 100, box["y"] + 90)
    mouse.down()
    mouse.move(box["x"] + 150, box["y"] + 90, steps=5)
    mouse.up()
    demo_page.page.wait_for_function("() => window.demo.params.yaw < 30")
    after = demo_page.params()
    assert [after["lightX"], after["lightY"], after["lightZ"]] == light


def test_page_shows_formula_live_matrix_and_listing(demo_page):
    demo_page.open(SLUG, width=120, height=90)
    page = demo_page.page
    assert page.locator(".formula .katex").count() >= 2
    demo_page.set(lightX=2.0, lightY=4.0, lightZ=-1.0)
    # The live 4×4 numbers are the page's M, row by row, to two decimals.
    shown = page.locator("#formula-live").get_attribute("data-shown")
    numbers = [float(value) for value in re.findall(r"-?\d+\.\d\d", shown)]
    M = matrix(demo_page.info()["shadowMatrix"])
    assert np.allclose(numbers, M.ravel(), atol=0.006) and M[0, 0] == 4.0 and M[0, 1] == -2.0
    assert page.locator("#formula-live .katex").count() == 1
    listing = " ".join(page.locator("code.listing").all_text_contents())
    for call in ("gl.stencilFunc(gl.EQUAL", "gl.stencilOp(gl.KEEP, gl.KEEP, gl.INCR)", "gl.polygonOffset(-1.0, -1.0)",
                 "gl.enable(gl.POLYGON_OFFSET_FILL)", "gl.stencilOp(gl.KEEP, gl.KEEP, gl.REPLACE)", "shadowMatrix"):
        assert call in listing, call
    demo_page.set(stencil="off")
    assert page.locator("#pipeline-diagram .stage.wrong").count() == 1
    demo_page.set(stencil="on", polygonOffset="off")
    assert "POLYGON_OFFSET_FILL" in page.locator("#pipeline-diagram .stage.wrong").inner_text()


def test_the_live_formula_names_the_floor_it_projects_onto(demo_page):
    """A tilted, raised floor (the projective-matrix exercise grades on such floors): the
    label gives that floor's N and d, the plane M is built from, not y = 0."""
    demo_page.open(SLUG, width=120, height=90)
    label = demo_page.page.locator("#formula-live-plane")
    assert "N = (0,\\ 1,\\ 0),\\quad d = 0" in label.get_attribute("data-shown")
    demo_page.set(floorTiltX=20.0, floorTiltZ=-10.0, floorHeight=0.3)
    plane = demo_page.info()["plane"]
    shown = label.get_attribute("data-shown").split("N = ", 1)[1]
    numbers = [float(value) for value in re.findall(r"-?\d+(?:\.\d+)?", shown)]
    assert np.allclose(numbers, plane, atol=0.006) and abs(plane[3]) > 0.2 and abs(plane[0]) > 0.1
