"""The shadow-mapping lesson against the lecture's geometry, pixel by pixel.

Two oracles from tests/oracle/shadow_mapping.py, neither of which reads the GPU's
shadow map:

- the exact one: for the surface point every pixel sees, a segment to the light
  (`segment_crossings` against the boxes, the planes and the sphere) decides lit or
  shadowed; the pixel must then be Phong with visibility 1 or 0;
- the algorithm's model (`shadow_map`, `shadow_map_visibility`): pass 1 ray-cast from
  the light through texel centres, then the lesson's biased LEQUAL comparison, PCF
  and filter in numpy. It predicts what a mistake looks like (acne, peter-panning, the
  blocks of a small map, the levels of PCF), which the exact oracle must reject.

Against the exact oracle only pixels away from edges are judged: away from every
silhouette and checker line on the screen (one pixel, Scene.interior); away from every
shadow edge by SHADOW_MARGIN = 2 texels of the map beyond the PCF kernel's radius (one
more with LINEAR): no caster's silhouette runs that close in the light's view
(ShadowMap.interior); not where the light grazes the surface (N·L < 0.15); not where a
caster is within three biases of the receiver along the light's ray (contact: there
the bias decides). Against the model, the pixels whose comparisons are all decided
(`Judged.model_and_decided`: no depth tie within TIE, same answer with the lookups or
the map's texel centres moved 0.1 texel), with at most 0.1 % of them off.

Tolerance ±2/255 (measured: 1/255 on the planes and boxes); ±4/255 on the ball, which
the GPU draws as 64 × 32 flat triangles with interpolated normals while the oracle's
sphere is exact (measured: 3 to 4 on a pixel or two of its highlight).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.oracle.rays import matrix
from tests.oracle.shadow_mapping import (
    exact_light_visibility,
    outside_the_lights_frustum,
    shadow_coordinates,
    shadow_depth_bias,
    shadow_map,
    shadow_map_grey,
    shadow_map_visibility,
    shadow_view,
    towards_light,
)

TOLERANCE = 2
SPHERE_TOLERANCE = 4
SHADOW_MARGIN = 2  # texels, beyond the PCF kernel's radius (and one more for LINEAR)
GRAZING = 0.15  # N·L below which the exact ray does not judge (see not_grazing_nor_in_contact)
CONTACT_BIASES = 3
# Share of decided pixels where the model may still compare the other way: the ball is
# a 64 × 32 mesh whose silhouette in the light's view departs from the exact sphere by
# up to 0.2 texel, more than BORDER (measured: at most 2 floor pixels in 7600, 17/255).
MODEL_FLIPS = 0.001
# Depth (0..1) by which a comparison of the model must be decided to be judged: vertices
# are snapped to a sub-pixel grid when the map is rasterized, which moves a stored depth
# by up to about 1/32 of a texel's depth change (measured: acne pixels off by < 3e-5).
TIE = 1e-4
# The GPU interpolates the shadow coordinates across the floor's two large triangles:
# they land up to about 0.07 texel from the model's (measured), so a lookup that close
# to a texel's border may read its neighbour.
BORDER = 0.1
CORRECT = {"bias": 0.003, "slopeBias": 0.001, "mapSize": 1024, "cullFrontInDepthPass": "off"}


class Judged:
    """One snapshot of the scene view with both oracles and the pixels fit to judge."""

    def __init__(self, demo_page, margin: str | None = "own"):
        """margin: away from the shadow edges of this state's map ("own"), of the
        correct state's map ("correct": to judge a mistake) or not at all (None)."""
        self.snapshot = demo_page.snapshot()[..., :3].astype(np.int32)
        self.info = demo_page.info()
        self.params = demo_page.params()
        self.view = shadow_view(self.info)
        self.cull = self.params["cullFrontInDepthPass"] == "on"
        self.map = shadow_map(self.info, self.cull)
        objects = len(self.info["objects"])
        judged = self.view.scene.interior().ravel() & (self.view.which >= 0) & (self.view.which < objects)
        # The state whose shadow edges and contacts are kept away from.
        if margin == "correct":
            smap, params, cull = shadow_map(self.info, False, 1024), {**self.params, **CORRECT}, False
        else:
            smap, params, cull = self.map, self.params, self.cull
        if margin is not None:
            judged[judged] = self.away_from_shadow_edges(smap, params, judged)
        judged &= ~self.inset_mask().ravel()
        self.judged = judged
        self.exact_judged = judged & self.not_grazing_nor_in_contact(smap, params, cull)
        self.ball = self.view.which == [obj["name"] for obj in self.info["objects"]].index("ball")

    def away_from_shadow_edges(self, smap, params, pixels) -> np.ndarray:
        radius = (int(params["pcf"]) - 1) // 2
        margin = SHADOW_MARGIN + radius + (params["filter"] == "linear")
        u, v, _ = shadow_coordinates(self.info, self.view.points[pixels]).T
        iu, iv = np.floor(u * smap.size).astype(np.int64), np.floor(v * smap.size).astype(np.int64)
        return smap.interior(iu, iv, margin)

    def not_grazing_nor_in_contact(self, smap, params, cull) -> np.ndarray:
        """Where the exact ray can judge the shadow map: not where the light grazes the
        surface (N·L < GRAZING: a texel then spans a long strip of it and the PCF
        kernel reaches deeper than the clamped slope bias), and not where the caster
        is within CONTACT_BIASES biases of the receiver along the light's ray (there
        the bias decides, by design, not the geometry)."""
        points, normals = self.view.points, self.view.normals
        cos = np.einsum("ij,ij->i", normals, towards_light(self.info, points))
        u, v, z = shadow_coordinates(self.info, points).T
        stored, _ = smap.lookup(np.floor(u * smap.size).astype(np.int64), np.floor(v * smap.size).astype(np.int64))
        bias = shadow_depth_bias(self.info, params, points, normals)
        contact = (exact_light_visibility(self.info, points, cull) == 0) & (z - stored < CONTACT_BIASES * bias)
        return (cos >= GRAZING) & ~contact

    def inset_mask(self) -> np.ndarray:
        """The inset of the map and a pixel around it (not the scene)."""
        mask = np.zeros(self.snapshot.shape[:2], dtype=bool)
        if self.info["inset"]:
            x, y, width, height = self.info["inset"]
            top = self.snapshot.shape[0] - y - height
            mask[max(top - 1, 0) : top + height + 1, max(x - 1, 0) : x + width + 1] = True
        return mask

    def exact(self, **params) -> np.ndarray:
        return exact_light_visibility(self.info, self.view.points, params.get("only_away", self.cull))

    def model(self, **override) -> np.ndarray:
        return self.model_and_decided(**override)[0]

    def model_and_decided(self, **override) -> tuple[np.ndarray, np.ndarray]:
        """The algorithm's visibility, and where it is decided: every comparison by more
        than TIE in depth, and the same answer with the lookups, or the texel centres of
        the map, moved BORDER texels either way (elsewhere the GPU's rounding may tip it)."""
        params = {**self.params, **override}
        smap = shadow_map(self.info, params["cullFrontInDepthPass"] == "on", params["mapSize"])
        points, normals = self.view.points, self.view.normals
        visibility, gap = shadow_map_visibility(smap, self.info, params, points, normals, gaps=True)
        decided = gap > TIE
        cull = params["cullFrontInDepthPass"] == "on"
        for shift in ((BORDER, 0), (-BORDER, 0), (0, BORDER), (0, -BORDER)):
            # The lookups moved, and the map cast through moved texel centres (a caster's
            # silhouette that close to a texel centre may cover it or not on the GPU).
            decided &= shadow_map_visibility(smap, self.info, params, points, normals, shift=shift) == visibility
            moved = shadow_map(self.info, cull, params["mapSize"], offset=shift)
            decided &= shadow_map_visibility(moved, self.info, params, points, normals) == visibility
        return visibility, decided

    def errors(self, visibility: np.ndarray) -> np.ndarray:
        return np.abs(self.view.image(visibility) - self.snapshot).max(axis=2).ravel()

    def bad(self, visibility: np.ndarray, where=None) -> np.ndarray:
        """Judged pixels beyond tolerance for this visibility (by default the pixels the
        exact ray can judge)."""
        error = self.errors(visibility)
        limit = np.where(self.ball, SPHERE_TOLERANCE, TOLERANCE)
        return (self.exact_judged if where is None else where) & (error > limit)

    def assert_matches(self, visibility: np.ndarray, where=None, minimum_pixels: int = 5000, flips: float = 0) -> None:
        """Every judged pixel within tolerance; the model of the algorithm may be off by
        `flips` (a share of the pixels): a texel whose centre lies on a caster's
        silhouette (or on the tessellated ball's, which is not the exact sphere) may
        compare the other way on the GPU."""
        where = self.exact_judged if where is None else where
        assert where.sum() >= minimum_pixels, f"only {where.sum()} pixels to judge"
        bad = self.bad(visibility, where)
        worst = self.errors(visibility)[where].max()
        names = [obj["name"] for obj in self.info["objects"]]
        on = {name: int((bad & (self.view.which == index)).sum()) for index, name in enumerate(names)}
        assert bad.sum() <= flips * where.sum(), f"{bad.sum()} of {where.sum()} pixels off (worst {worst}/255): {on}"


def test_the_light_is_a_camera_fitted_to_the_scene(demo_page):
    """numpy builds the light's view (lookAt the scene centre), its projection (spot:
    perspective whose field of view holds the scene's sphere; directional: an
    orthographic box around it) and B · P · V, and compares them with the page's."""
    demo_page.open("shadow-mapping", width=64, height=48)
    bias = np.array([[0.5, 0, 0, 0.5], [0, 0.5, 0, 0.5], [0, 0, 0.5, 0.5], [0, 0, 0, 1]])
    for light_type, position in (("spot", (-4.0, 5.0, 0.5)), ("directional", (2.5, 7.0, -3.0)), ("spot", (0.0, 6.0, 0.0))):
        demo_page.set(light=light_type, lightX=position[0], lightY=position[1], lightZ=position[2])
        info = demo_page.info()
        light = info["light"]
        target, radius = np.asarray(light["target"]), light["sceneRadius"]
        eye = np.asarray(position)
        forward = (target - eye) / np.linalg.norm(target - eye)
        up = np.array([0.0, 1.0, 0.0]) if np.hypot(*(eye - target)[[0, 2]]) > 1e-3 else np.array([0.0, 0.0, -1.0])
        side = np.cross(forward, up)
        side /= np.linalg.norm(side)
        true_up = np.cross(side, forward)
        view = np.eye(4)
        view[0, :3], view[1, :3], view[2, :3] = side, true_up, -forward
        view[:3, 3] = -view[:3, :3] @ eye
        distance = np.linalg.norm(target - eye)
        near, far = max(distance - radius, 0.05) if light_type == "spot" else distance - radius, distance + radius
        projection = np.zeros((4, 4))
        if light_type == "spot":
            f = 1 / np.tan(np.arcsin(min(radius / distance, 0.97)))
            projection[0, 0] = projection[1, 1] = f
            projection[2, 2], projection[2, 3], projection[3, 2] = (far + near) / (near - far), 2 * far * near / (near - far), -1
        else:
            projection[0, 0] = projection[1, 1] = 1 / radius
            projection[2, 2], projection[2, 3], projection[3, 3] = -2 / (far - near), -(far + near) / (far - near), 1
        assert np.allclose(matrix(light["view"]), view, atol=1e-5)
        assert np.allclose(matrix(light["projection"]), projection, atol=1e-5)
        assert np.allclose(matrix(info["biasMatrix"]), bias)
        assert np.allclose(matrix(light["shadowMapMatrix"]), bias @ projection @ view, atol=1e-5)
        assert (light["near"], light["far"]) == pytest.approx((near, far))
        # Every corner of every object lies inside the light's frustum: the map holds the scene.
        corners = np.array([[x, y, z, 1] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
        for obj in info["objects"]:
            s = corners @ (matrix(light["shadowMapMatrix"]) @ matrix(obj["model"])).T
            assert ((s[:, :3] / s[:, 3:] > 0) & (s[:, :3] / s[:, 3:] < 1)).all(), obj["name"]
    assert info["mapSize"] == 1024
    # The page shows the code that runs: both passes, and the shadow lookup.
    listings = "\n".join(demo_page.page.locator("code.listing").all_text_contents())
    for line in ("gl.cullFace(gl.FRONT);", 'depth: { format: "DEPTH_COMPONENT24", compare: "LEQUAL" }',
                 "withTarget(gl, state.shadow, frame, () => {", "textureProj(shadowMap,", "uniform highp sampler2DShadow shadowMap;"):
        assert line in listings, line
    assert demo_page.page.locator("#pipeline-diagram .stage.wrong").count() == 0


@pytest.mark.parametrize("light", ["spot", "directional"])
def test_lit_and_shadowed_follow_the_exact_shadow_ray(demo_page, light):
    demo_page.open("shadow-mapping", {"light": light})
    judged = Judged(demo_page)
    exact = judged.exact()
    judged.assert_matches(exact)
    shadowed = judged.exact_judged & (exact == 0)
    lit = judged.exact_judged & (exact == 1)
    assert shadowed.sum() > 300 and lit.sum() > 4000, f"both lit ({lit.sum()}) and shadowed ({shadowed.sum()}) pixels"
    # Shadows fall on the floor and on other objects, and the ball shadows its own underside.
    names = [obj["name"] for obj in judged.info["objects"]]
    on = {name: int((shadowed & (judged.view.which == names.index(name))).sum()) for name in names}
    assert on["floor"] > 300, on
    # The inset is the shadow map, texel under pixel, as view=shadow-map draws it.
    x, y, width, height = judged.info["inset"]
    grey, surface = shadow_map_grey(judged.map, judged.info, width)
    top = judged.snapshot.shape[0] - y - height
    inset = judged.snapshot[top : top + height, x : x + width]
    steady = flat_neighbourhood(surface)
    assert np.abs(inset - grey[..., None]).max(axis=2)[steady].max() <= TOLERANCE


def flat_neighbourhood(surface: np.ndarray) -> np.ndarray:
    """Pixels whose 3 × 3 neighbours show the same stored surface (no depth jump)."""
    padded = np.pad(surface, 1, mode="edge")
    same = np.ones_like(surface, dtype=bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            same &= padded[1 + dy : 1 + dy + surface.shape[0], 1 + dx : 1 + dx + surface.shape[1]] == surface
    return same


@pytest.mark.parametrize("light", ["spot", "directional"])
def test_shadow_map_view_is_the_depth_from_the_light(demo_page, light):
    """view=shadow-map shows the texture in the largest centred square: linear depth from
    the light's near plane (black) to its far plane (white), as the oracle ray-casts it
    through each texel centre; the cleared depth (nothing there) is white. view=light
    draws the scene in the same square: exactly where the map holds something."""
    demo_page.open("shadow-mapping", {"light": light, "view": "shadow-map"})
    info = demo_page.info()
    snapshot = demo_page.snapshot()[..., :3].astype(np.int32)
    x, y, side, _ = info["mapViewport"]
    assert (x, y, side) == (30, 0, 180)
    grey, surface = shadow_map_grey(shadow_map(info), info, side)
    shown = snapshot[:, x : x + side]
    steady = flat_neighbourhood(surface)
    error = np.abs(shown - grey[..., None]).max(axis=2)
    assert steady.sum() > 20000 and error[steady].max() <= TOLERANCE, f"worst {error[steady].max()}"
    assert (grey[surface >= 0] < 250).all() and (grey[surface < 0] == 255).all(), "darker is nearer; empty is white"
    background = np.round(np.asarray(info["background"]) * 255).astype(np.int32)
    assert (snapshot[:, :x] == background).all() and (snapshot[:, x + side :] == background).all()
    demo_page.set(view="light")
    scene = demo_page.snapshot()[..., :3].astype(np.int32)[:, x : x + side]
    empty = (scene == background).all(axis=2)
    assert (empty[steady] == (surface < 0)[steady]).all()


def test_bias_zero_gives_acne_and_the_default_none(demo_page):
    """Without the constant bias (the slope-scaled one at its default), the lit floor
    shadows itself in bands (acne): many pixels the exact ray says are lit come out
    dark. With the defaults, none."""
    demo_page.open("shadow-mapping", {"bias": 0})
    judged = Judged(demo_page)
    exact = judged.exact()
    floor_lit = judged.exact_judged & (judged.view.which == 0) & (exact == 1)
    lit = judged.view.image(exact).max(axis=2).ravel()
    dark = floor_lit & (lit - judged.snapshot.max(axis=2).ravel() > 8)
    assert floor_lit.sum() > 3000
    assert dark.sum() > 0.1 * floor_lit.sum(), f"only {dark.sum()} of {floor_lit.sum()} lit floor pixels in acne"
    assert "bias 0 + " in demo_page.page.locator("#pipeline-diagram .stage.wrong").inner_text()
    demo_page.set(**CORRECT)
    assert Judged(demo_page).bad(exact).sum() == 0


def test_too_much_bias_detaches_the_shadows(demo_page):
    """Peter-panning: with bias 0.05 points right behind a caster pass the comparison
    too. The image is exactly the model's, and the exact ray rejects it near the casters."""
    demo_page.open("shadow-mapping", {"bias": 0.05})
    judged = Judged(demo_page)
    model, decided = judged.model_and_decided()
    judged.assert_matches(model, where=judged.judged & decided, flips=MODEL_FLIPS)
    exact = judged.exact()
    leaked = judged.bad(exact, judged.judged) & (exact == 0)
    assert leaked.sum() > 200, f"only {leaked.sum()} shadowed pixels lit"


def test_front_culling_in_the_depth_pass_loses_the_open_board(demo_page):
    """With cullFace(FRONT) the map keeps the faces turned away from the light: the
    closed objects still cast their shadows but the one-sided board, facing the light,
    casts none. The image is the exact ray through back faces only."""
    demo_page.open("shadow-mapping", {"cullFrontInDepthPass": "on"})
    judged = Judged(demo_page)
    only_away = judged.exact(only_away=True)
    judged.assert_matches(only_away)
    all_faces = judged.exact(only_away=False)
    lost = judged.bad(all_faces)
    assert lost.sum() > 150, f"only {lost.sum()} pixels of the board's shadow lost"
    assert "cullFace(FRONT)" in demo_page.page.locator("#pipeline-diagram .stage.wrong").inner_text()


def test_pcf_gives_levels_between_light_and_shadow(demo_page):
    """pcf=1 leaves two levels on the floor (each pixel one comparison); pcf=5 averages
    25 and gives intermediate values along the shadow edges: the model's, ±2/255."""
    demo_page.open("shadow-mapping", {"pcf": "1", "inset": "off"})
    judged = Judged(demo_page, margin=None)
    floor = judged.judged & (judged.view.which == 0)
    for pcf in ("1", "5"):
        demo_page.set(pcf=pcf)
        judged = Judged(demo_page, margin=None)
        model, decided = judged.model_and_decided()
        judged.assert_matches(model, where=floor & decided, minimum_pixels=3000, flips=MODEL_FLIPS)
        between = floor & (model > 0.1) & (model < 0.9)
        assert (between.sum() == 0) if pcf == "1" else (between.sum() > 60), f"pcf={pcf}: {between.sum()} between"


def test_map_size_reallocates_the_map(demo_page):
    """mapSize=64 allocates a 64² texture: the image follows the model of a 64² map (big
    steps along the shadow edges) and not the 1024² one; back to 1024, the same bytes."""
    demo_page.open("shadow-mapping", {"pcf": "1", "bias": 0.02, "inset": "off"})
    first = demo_page.snapshot()
    demo_page.set(mapSize=64)
    judged = Judged(demo_page, margin=None)
    assert judged.info["mapSize"] == 64
    floor = judged.judged & (judged.view.which == 0)
    (small, decided), large = judged.model_and_decided(mapSize=64), judged.model(mapSize=1024)
    judged.assert_matches(small, where=floor & decided, minimum_pixels=3000, flips=MODEL_FLIPS)
    assert judged.bad(large, floor).sum() > 150, "a 64² map must show its blocks"
    demo_page.set(mapSize=1024)
    assert (demo_page.snapshot() == first).all()


MISTAKES = {
    "bias=0": {"bias": 0},
    "bias=0.05": {"bias": 0.05},
    "mapSize=64": {"mapSize": 64},
    "cullFrontInDepthPass=on": {"cullFrontInDepthPass": "on"},
}


def test_each_mistake_is_rejected_by_the_exact_oracle(demo_page):
    """Judged away from the correct state's shadow edges, every mistake leaves more than
    a hundred pixels that the exact shadow ray does not allow."""
    demo_page.open("shadow-mapping")
    for name, mistake in MISTAKES.items():
        demo_page.reset()
        demo_page.set(**mistake)
        judged = Judged(demo_page, margin="correct")
        bad = judged.bad(judged.exact(only_away=False)).sum()
        assert bad > 100, f"{name}: only {bad} pixels off the exact oracle"



@pytest.mark.parametrize("softness", ["pcf", "pcss", "vsm"])
def test_what_falls_outside_the_lights_frustum_is_lit(demo_page, softness):
    """A light inside the scene's bounding sphere: its frustum (the field of view capped)
    misses part of the floor, and the floor behind the light has w ≤ 0. Nothing there was
    drawn into the map, so those points are lit, as engines do: without the test the
    lookup would repeat the edge texel's comparison (CLAMP_TO_EDGE), or be undefined
    behind the light."""
    demo_page.open("shadow-mapping", {"lightX": -1.0, "lightY": 1.5, "lightZ": 0.0, "inset": "off",
                                      "softness": softness})
    judged = Judged(demo_page, margin=None)
    points, normals = judged.view.points, judged.view.normals
    outside = outside_the_lights_frustum(judged.info, points)
    facing = np.einsum("ij,ij->i", normals, towards_light(judged.info, points)) >= GRAZING
    where = judged.judged & outside & facing
    judged.assert_matches(np.ones(len(points)), where=where, minimum_pixels=300)
    assert (judged.judged & ~outside).sum() > 1000, "the light still sees most of the scene"
