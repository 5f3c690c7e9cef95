"""The lessons' figures, drawn from the numbers their code runs with.

Each figure is an inline SVG (server/templates/figures/<name>.html, framed by
figures/frame.html) that the server draws when it serves the page, from the lesson's
manifest defaults (server/lessons/catalog.py), its scene file (web/scenes/*.json) and the
constants of its module or shaders, read here as the browser reads them, so that a new
default or a moved object moves the figure with it: there is no picture to regenerate.
What is computed here is what a template places: points in the figure's own units (x to
the right, y down, as SVG's viewBox) and the numbers its labels and caption give.

Three of the lessons' computations are repeated here in Python because no server code had
them: shadow-mapping.js's light camera, mirrors.js's mirror plane and ssao.js's disc kernel.
tests/references/test_figures.py holds each to what the page itself reports (window.demo.info()).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Callable

import numpy as np

from server.lessons.catalog import DEMOS_BY_SLUG
from server.references.ambient_occlusion import RAYS, SEED, hemisphere_directions
from server.references.ray_scene import (
    DEFAULT_TARGET,
    column_major,
    look_at,
    model_matrix,
    orbit_camera,
    perspective,
    rotation,
    stratified_square,
)
from server.site.paths import WEB_DIR

# The bias the text of shadowmap.peter-panning tells the student to try: too large.
# tests/references/test_figures.py checks that the paragraph names it.
TOO_LARGE_BIAS = 0.03


def defaults(slug: str) -> dict:
    """The lesson's parameters at their defaults, the correct values, as its manifest gives them."""
    return {param.name: param.default for param in DEMOS_BY_SLUG[slug].params}


def scene_of(slug: str) -> dict:
    """The lesson's scene file, read when the page is served (as the page fetches it)."""
    return json.loads((WEB_DIR / DEMOS_BY_SLUG[slug].scene).read_text(encoding="utf-8"))


def source_constant(relative_path: str, name: str):
    """`const NAME = …;` of a module or shader under web/ (a number, an array or an object
    literal, `export` and a GLSL type allowed), as Python values."""
    source = (WEB_DIR / relative_path).read_text(encoding="utf-8")
    match = re.search(rf"^(?:export )?const (?:int |float )?{re.escape(name)} = (.*?);$", source, re.MULTILINE | re.DOTALL)
    if match is None:
        raise LookupError(f"{relative_path} has no 'const {name} = …;'")
    literal = re.sub(r"([{,]\s*)([A-Za-z_]\w*):", r'\1"\2":', match.group(1))  # JSON quotes the keys
    return json.loads(re.sub(r",(\s*[}\]])", r"\1", literal))  # and allows no trailing comma


def unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=np.float64)
    return vector / np.linalg.norm(vector)


def bisect(rises: Callable[[float], float], low: float, high: float) -> float:
    """Where `rises`, negative at `low` and positive at `high`, crosses zero."""
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (middle, high) if rises(middle) < 0 else (low, middle)
    return (low + high) / 2


@dataclass(frozen=True)
class Point:
    """A point of a figure, in its SVG units, rounded as the SVG is written."""

    x: float
    y: float

    def __str__(self) -> str:  # as a polygon's or polyline's `points` list it
        return f"{self.x},{self.y}"


@dataclass(frozen=True)
class Plot:
    """A 2D cut of the scene onto the figure: world (u, v), v upwards, to SVG units,
    `scale` units per world unit (`stretch` times more across, where a figure says so)."""

    origin: Point  # where the world's (0, 0) falls
    scale: float
    stretch: float = 1.0

    def at(self, u: float, v: float) -> Point:
        return Point(round(float(self.origin.x + self.scale * u), 1),
                     round(float(self.origin.y - self.scale * self.stretch * v), 1))


@dataclass(frozen=True)
class SceneObject:
    name: str
    model: np.ndarray  # 4×4, column vectors, as core/scene.js's placement() builds it

    def point(self, local) -> np.ndarray:
        return self.model[:3, :3] @ np.asarray(local, dtype=np.float64) + self.model[:3, 3]

    def normal(self) -> np.ndarray:
        """A plane's: the unit square faces +Y in its own space."""
        return unit(np.linalg.inv(self.model[:3, :3]).T @ (0.0, 1.0, 0.0))


def scene_object(scene: dict, name: str) -> SceneObject:
    item = next(item for item in scene["objects"] if item["name"] == name)
    return SceneObject(name, model_matrix(item["translate"], item["rotate"], item["scale"], item.get("rotationOrder", "XYZ")))


def onto_plane(origin, direction, plane: SceneObject) -> np.ndarray:
    """Where the ray origin + t · direction meets the plane of `plane`."""
    normal, on_plane = plane.normal(), plane.point((0, 0, 0))
    return origin + direction * float(normal @ (on_plane - origin)) / float(normal @ direction)


# --- Shadow mapping: the light's camera, as shadow-mapping.js's lightCamera builds it --------


@dataclass(frozen=True)
class SpotLight:
    """The spot light as a camera: at the light, looking at the centre of the scene's
    bounding sphere, its field of view just holding the sphere."""

    position: np.ndarray
    view: np.ndarray  # 4×4, column vectors
    projection: np.ndarray
    near: float
    far: float
    field_of_view: float  # radians, the square map's both ways

    def depth(self, point) -> float:
        """The depth the depth pass stores for `point`: 0 at the near plane, 1 at the far one."""
        clip = self.projection @ self.view @ np.append(point, 1.0)
        return 0.5 * clip[2] / clip[3] + 0.5

    def distance(self, point) -> float:
        """How far `point` is along the light's axis (the view's −z)."""
        return -float((self.view @ np.append(point, 1.0))[2])

    def texel_width(self, distance: float, map_size: int) -> float:
        """The world width of one texel of the map, across the axis at that distance."""
        return 2 * distance * math.tan(self.field_of_view / 2) / map_size

    def towards(self, point) -> np.ndarray:
        return unit(self.position - point)


def spot_light(params: dict, bounds: dict) -> SpotLight:
    if params["light"] != "spot":
        raise ValueError("the shadow-mapping figures draw the spot light: shadow-mapping.toml's default light")
    position = np.array([params["lightX"], params["lightY"], params["lightZ"]], dtype=np.float64)
    centre, radius = np.asarray(bounds["centre"], dtype=np.float64), bounds["radius"]
    distance = float(np.linalg.norm(position - centre))
    overhead = math.hypot(*(position - centre)[[0, 2]]) < 1e-3
    near, far = max(distance - radius, 0.05), distance + radius
    field_of_view = 2 * math.asin(min(radius / distance, 0.97))
    view = column_major(look_at(position, centre, (0, 0, -1) if overhead else (0, 1, 0)))
    projection = column_major(perspective(field_of_view, 1, near, far))
    return SpotLight(position, view, projection, near, far, field_of_view)


@dataclass(frozen=True)
class ShadowSetting:
    """The shadow-mapping lesson at its defaults: its parameters, its scene, its light and
    the shader's cap on the bias's slope."""

    params: dict
    scene: dict
    light: SpotLight
    max_slope: float

    def depth_bias(self, normal, towards_light, bias: float | None = None) -> float:
        """shadow-lit.frag's b = bias + slopeBias · tan θ, tan θ capped at MAX_SLOPE; with
        `bias`, that constant instead of the default."""
        cos_theta = max(float(normal @ towards_light), 1e-4)
        tan_theta = min(math.sqrt(1 - cos_theta**2) / cos_theta, self.max_slope)
        return (self.params["bias"] if bias is None else bias) + self.params["slopeBias"] * tan_theta


def shadow_mapping_setting() -> ShadowSetting:
    params = defaults("shadow-mapping")
    scene = scene_of("shadow-mapping")
    return ShadowSetting(params, scene, spot_light(params, scene["bounds"]),
                         source_constant("shaders/shadow-lit.frag", "MAX_SLOPE"))


# --- Figure: acne ----------------------------------------------------------------------------


@dataclass(frozen=True)
class TexelColumn:
    """One texel of the map seen from the side: the rays it covers, the one depth it keeps
    (a step, at the surface's depth under its centre), the part of the surface behind that
    step (self-shadowed: acne) and the step moved b further from the light."""

    left: Point  # the column's edges, at the top of the figure
    right: Point
    step: tuple[Point, Point]
    acne: tuple[Point, Point, Point]
    biased: tuple[Point, Point]


@dataclass(frozen=True)
class Acne:
    map_size: int
    bias: float
    slope_bias: float
    angle: float  # θ, degrees: the surface's normal against the light
    b: float  # depth-texture units
    texel: float  # world units, across the light's axis
    drop: float  # world units: how much further b puts each step
    steps_deep: float  # how many of the floor's steps (its fall across one texel) that is
    columns: tuple[TexelColumn, ...]
    surface: tuple[Point, Point]
    bottom: float  # the lowest y drawn, for the columns' edges
    height: int  # the figure's, which the drop decides


ACNE_COLUMNS = 5  # texels drawn, the middle one where the light's axis meets the floor
TEXEL_DRAWN = 30.0  # a texel's width in the figure


def shadow_acne() -> Acne:
    """The floor where the default light's axis meets it, seen across that axis (the light
    above, its rays vertical), to scale: each texel's step and the acne under it."""
    setting = shadow_mapping_setting()
    params, light = setting.params, setting.light
    floor = scene_object(setting.scene, "floor")
    axis = unit(np.asarray(setting.scene["bounds"]["centre"]) - light.position)
    centre = onto_plane(light.position, axis, floor)
    towards_light = light.towards(centre)
    angle = math.acos(float(floor.normal() @ towards_light))
    b = setting.depth_bias(floor.normal(), towards_light)
    texel = light.texel_width(light.distance(centre), params["mapSize"])
    # How much further from the light, along its ray, the stored depth has grown by b (at
    # most as far as the far plane, where the depth is 1).
    drop = bisect(lambda d: light.depth(centre - d * towards_light) - light.depth(centre) - b,
                  0.0, light.far - light.distance(centre))

    # u across the axis, 0 under the middle column's centre; v along it, up towards the light.
    # The floor falls by tan θ per unit across, away from the light.
    half = ACNE_COLUMNS / 2
    slope = math.tan(angle)
    plot = Plot(Point(130.0, 70.0 + half * slope * TEXEL_DRAWN), TEXEL_DRAWN / texel)
    columns = []
    for k in range(-(ACNE_COLUMNS // 2), ACNE_COLUMNS // 2 + 1):
        depth_v = -k * texel * slope  # the surface under the column's centre
        low, high = (k - 0.5) * texel, (k + 0.5) * texel
        columns.append(TexelColumn(
            left=plot.at(low, half * texel * slope + 0.9 * texel), right=plot.at(high, half * texel * slope + 0.9 * texel),
            step=(plot.at(low, depth_v), plot.at(high, depth_v)),
            acne=(plot.at(k * texel, depth_v), plot.at(high, depth_v), plot.at(high, depth_v - 0.5 * texel * slope)),
            biased=(plot.at(low, depth_v - drop), plot.at(high, depth_v - drop)),
        ))
    surface = (plot.at(-(half + 0.4) * texel, (half + 0.4) * texel * slope), plot.at((half + 0.4) * texel, -(half + 0.4) * texel * slope))
    bottom = plot.at(0, -half * texel * slope - drop - 0.6 * texel).y
    return Acne(params["mapSize"], params["bias"], params["slopeBias"], math.degrees(angle), b, texel, drop,
                drop / (texel * slope), tuple(columns), surface, bottom, math.ceil(bottom + 10))


# --- Figure: peter-panning -------------------------------------------------------------------


@dataclass(frozen=True)
class ShadowOnTheFloor:
    bias: float
    gap: float  # world units: the floor lit between the board's foot and its shadow
    lit: tuple[Point, Point]  # the gap, on its bar under the floor
    shadow: tuple[Point, Point]
    ray: tuple[Point, Point]  # from the gap's end up to the board: the ray whose depths b tells apart


@dataclass(frozen=True)
class PeterPanning:
    height: float  # the board's, world units
    shadow_length: float  # from its foot, with no bias
    floor: tuple[Point, Point]
    board: tuple[Point, Point]
    top_ray: tuple[Point, Point]  # from the light past the board's top edge to the shadow's end
    cases: tuple[ShadowOnTheFloor, ShadowOnTheFloor]  # the default bias, then TOO_LARGE_BIAS
    elevation: float  # degrees: the light above the floor, seen from the board's foot


def peter_panning() -> PeterPanning:
    """The blue board standing on the floor, cut by the vertical plane through its foot and
    the default light: the floor behind it is lit where its depth is within b of the
    board's, the same comparison the shader makes."""
    setting = shadow_mapping_setting()
    params, light = setting.params, setting.light
    board, floor = scene_object(setting.scene, "board"), scene_object(setting.scene, "floor")
    edges = sorted((board.point(local) for local in ((0, 0, 0.5), (0, 0, -0.5), (0.5, 0, 0), (-0.5, 0, 0))),
                   key=lambda point: point[1])
    foot, top = edges[0], edges[-1]
    height = float(top[1] - foot[1])
    up = floor.normal()
    away = light.position - foot
    across = unit(-(away - (away @ up) * up))  # along the floor, away from the light
    run, rise = float(-(away @ across)), float(away @ up)  # the light's distance along the floor, and its height
    shadow_end = height * run / (rise - height)

    def floor_at(s: float) -> np.ndarray:
        return foot + s * across

    def board_seen_from(s: float) -> np.ndarray:
        """Where the ray from the floor at s to the light crosses the board (its vertical through the foot)."""
        return foot + up * rise * s / (s + run)

    def gap(bias: float) -> float:
        def shadowed(s: float) -> float:  # > 0: the floor's depth, less b, is still behind the board's
            point = floor_at(s)
            return light.depth(point) - setting.depth_bias(up, light.towards(point), bias) - light.depth(board_seen_from(s))

        return shadow_end if shadowed(shadow_end) <= 0 else bisect(shadowed, 0.0, shadow_end)

    plot = Plot(Point(75.0, 215.0), 160.0)
    cases = []
    for row, bias in enumerate((params["bias"], TOO_LARGE_BIAS)):
        s = gap(bias)
        bar = 0.22 + 0.2 * row  # how far under the floor line its bar is drawn
        cases.append(ShadowOnTheFloor(
            bias, s, lit=(plot.at(0, -bar), plot.at(s, -bar)), shadow=(plot.at(s, -bar), plot.at(shadow_end, -bar)),
            ray=(plot.at(s, 0), plot.at(0, rise * s / (s + run))),
        ))
    reach = 0.2  # how far up-left the ray over the top is drawn, towards the light
    return PeterPanning(
        height, shadow_end, floor=(plot.at(-0.4, 0), plot.at(shadow_end + 0.2, 0)), board=(plot.at(0, 0), plot.at(0, height)),
        top_ray=(plot.at(-reach * run / (rise - height), height + reach), plot.at(shadow_end, 0)),
        cases=tuple(cases), elevation=math.degrees(math.atan2(rise, run)),
    )


# --- Figure: PCSS's similar triangles ------------------------------------------------------


@dataclass(frozen=True)
class Penumbra:
    light_size: float
    blocker_depth: float  # d_b, along the light's axis
    receiver_depth: float  # d_r
    width: float  # w = (d_r − d_b) · l / d_b
    stretch: float  # the figure's widths across the axis, times this
    light: tuple[Point, Point]
    edge: Point  # the blocker's edge, where the two triangles meet
    blocker: tuple[Point, Point]
    receiver: tuple[Point, Point]
    penumbra: tuple[Point, Point]
    depth_marks: tuple[Point, Point, Point]  # under the figure: at the light, the blocker, the receiver


PCSS_STRETCH = 3  # the widths across the light's axis are small beside the depths along it


def pcss_penumbra() -> Penumbra:
    """The default square light, the top of the orange column as the blocker and the floor
    where the light's ray through it lands as the receiver, along the light's axis
    (horizontal here, the light at the left)."""
    setting = shadow_mapping_setting()
    light = setting.light
    column, floor = scene_object(setting.scene, "column"), scene_object(setting.scene, "floor")
    blocker = column.point((0, 0.5, 0))  # the middle of its top face
    receiver = onto_plane(light.position, unit(blocker - light.position), floor)
    size = setting.params["lightSize"]
    d_b, d_r = light.distance(blocker), light.distance(receiver)
    width = (d_r - d_b) * size / d_b
    plot = Plot(Point(40.0, 95.0), 270.0 / d_r, PCSS_STRETCH)
    return Penumbra(
        size, d_b, d_r, width, PCSS_STRETCH,
        light=(plot.at(0, size / 2), plot.at(0, -size / 2)), edge=plot.at(d_b, 0),
        blocker=(plot.at(d_b, 0), plot.at(d_b, -0.45)), receiver=(plot.at(d_r, 0.5), plot.at(d_r, -0.5)),
        penumbra=(plot.at(d_r, width / 2), plot.at(d_r, -width / 2)),
        depth_marks=(plot.at(0, -0.55), plot.at(d_b, -0.55), plot.at(d_r, -0.55)),
    )


# --- Figure: the mirror's reflected camera -------------------------------------------------


@dataclass(frozen=True)
class ReflectedCamera:
    yaw: float  # the default orbit camera's
    pitch: float
    orbit: float  # its distance to the orbit's target
    plane_offset: float  # the mirror's plane along its normal (z = −1.8 for the wall's)
    distance: float  # the camera's to the plane, and its reflection's
    camera: Point
    reflected: Point
    looking: Point  # a step along each one's view direction: towards the orbit's target, and its reflection
    reflected_looking: Point
    mirror_ends: tuple[Point, Point]  # its top and bottom edges
    plane: tuple[Point, Point]
    normal: tuple[Point, Point]
    floor: tuple[Point, Point]
    seen: tuple[Point, Point]  # where the camera's rays past the mirror's ends meet the floor


def module_placement(relative_path: str, name: str) -> tuple[list[float], list[float]]:
    """The translation and scale of the object `name` of a module's scene, written
    `{ name: "…", mesh: …, model: placed([x, y, z], [sx, sy, sz]) …`."""
    source = (WEB_DIR / relative_path).read_text(encoding="utf-8")
    match = re.search(rf'name: "{re.escape(name)}", mesh: \w+, model: placed\((\[[^\]]*\]), (\[[^\]]*\])', source)
    if match is None:
        raise LookupError(f"{relative_path} places no object named {name!r}")
    return json.loads(match.group(1)), json.loads(match.group(2))


def reflected_camera() -> ReflectedCamera:
    """The default camera and the wall mirror seen from the side (the y–z plane, in which
    the mirror's normal lies): the camera, its reflection through the mirror's plane (the
    texture pass's camera) and the rays past the mirror's two ends."""
    params = defaults("mirrors")
    if params["mirror"] != "wall" or params["mirrorTurn"] != 0:
        raise ValueError("the mirror figure draws the wall mirror from the side: mirrors.toml's defaults"
                         " mirror = wall and mirrorTurn = 0")
    # mirrors.js's mirrorOf: the normal leant by mirrorTilt about X, the mirror moved
    # mirrorOffset along it, and its plane N·x + d = 0.
    mirror = source_constant("js/lessons/mirrors.js", "MIRRORS")["wall"]
    normal = rotation("X", params["mirrorTilt"]) @ np.asarray(mirror["normal"], dtype=np.float64)
    centre = np.asarray(mirror["centre"], dtype=np.float64) + params["mirrorOffset"] * normal
    d = -float(normal @ centre)
    half_side = rotation("X", mirror["pitch"] + params["mirrorTilt"]) @ (0, 0, mirror["size"][2] / 2)
    top, bottom = sorted((centre - half_side, centre + half_side), key=lambda end: -end[1])

    def reflected(point) -> np.ndarray:  # x′ = x − 2 (N·x + d) N
        return point - 2 * (normal @ point + d) * normal

    view = column_major(orbit_camera(params["yaw"], params["pitch"], params["distance"], 1.0)[0])
    eye = -view[:3, :3].T @ view[:3, 3]
    looking = eye + 2.5 * unit(np.asarray(DEFAULT_TARGET) - eye)  # 2.5 units along its view direction

    # The floor, as mirrors.js places it, and the plane's line from it up to above the camera.
    (_, floor_height, floor_z), floor_scale = module_placement("js/lessons/mirrors.js", "floor")
    along = np.array([0.0, -normal[2], normal[1]])
    plane = [centre + along * (height - centre[1]) / along[1] for height in (floor_height, eye[1] + 1.0)]

    def past(end) -> np.ndarray:
        """Where the camera's ray to this end of the mirror, reflected, comes down to the floor's
        height: on the line from the reflected camera through the end."""
        direction = end - reflected(eye)
        return end - direction * (end[1] - floor_height) / direction[1]
    # The side view: u is world z, v is y. The camera is far to the right, its reflection as far to the left.
    low_z, high_z = sorted((reflected(eye)[2], eye[2]))
    plot = Plot(Point(round(20 - low_z * 360 / (high_z - low_z), 1), 185.0), 360 / (high_z - low_z))

    def side(point) -> Point:
        return plot.at(point[2], point[1])

    return ReflectedCamera(
        params["yaw"], params["pitch"], params["distance"], plane_offset=-d, distance=float(normal @ eye + d),
        camera=side(eye), reflected=side(reflected(eye)), looking=side(looking), reflected_looking=side(reflected(looking)),
        mirror_ends=(side(top), side(bottom)), plane=(side(plane[0]), side(plane[1])),
        normal=(side(centre), side(centre + 0.9 * normal)),
        floor=(plot.at(floor_z - floor_scale[2] / 2, floor_height), plot.at(floor_z + floor_scale[2] / 2, floor_height)),
        seen=(side(past(top)), side(past(bottom))),
    )


# --- Figure: SSAO's disc and the normal's hemisphere ---------------------------------------


def seeded_random(seed: int):
    """core/rotationNoise.js's random(seed) (mulberry32), number for number."""
    state = seed & 0xFFFFFFFF

    def imul(a: int, b: int) -> int:
        return (a * b) & 0xFFFFFFFF

    def next_number() -> float:
        nonlocal state
        state = (state + 0x6D2B79F5) & 0xFFFFFFFF
        x = imul(state ^ (state >> 15), 1 | state)
        x ^= (x + imul(x ^ (x >> 7), 61 | x)) & 0xFFFFFFFF
        return ((x ^ (x >> 14)) & 0xFFFFFFFF) / 4294967296

    return next_number


def disc_kernel(count: int, seed: int) -> list[tuple[float, float]]:
    """ssao.js's sampleKernel(count): offsets in the unit disc, one per stratum of radius."""
    next_number = seeded_random(seed)
    kernel = []
    for i in range(count):
        angle = 2 * math.pi * next_number()
        s = (i + next_number()) / count
        r = 0.1 + 0.9 * s * s
        kernel.append((r * math.cos(angle), r * math.sin(angle)))
    return kernel


@dataclass(frozen=True)
class HemisphereFigure:
    samples: int
    radius: float
    rays: int
    disc_centre: Point
    disc_radius: float
    kernel: tuple[Point, ...]
    hemisphere_centre: Point
    rim: tuple[float, float]  # the tangent plane's circle seen from above the side: its ellipse's semi-axes
    frame: tuple[Point, Point, Point]  # the tips of t, b and n
    front: tuple[Point, ...]  # the rays' ends on the viewer's side of the hemisphere, and behind it
    back: tuple[Point, ...]


# The hemisphere is seen from above its rim (ELEVATION) and turned a little (AZIMUTH), so
# that t, b and n all show.
ELEVATION, AZIMUTH = math.radians(22), math.radians(35)
DRAWN_RADIUS = 72.0  # r, in the figure's units, in both halves


def ssao_hemisphere() -> HemisphereFigure:
    """Left, the lesson's N kernel offsets in a disc of radius r on the screen; right, the
    hemisphere of radius r around the normal with its tangent frame, and the directions
    of the server's reference rays (its stratified pattern, for a normal n = z)."""
    params = defaults("ssao")
    kernel = disc_kernel(params["samples"], source_constant("js/lessons/ssao.js", "KERNEL_SEED"))
    disc = Point(100.0, 120.0)
    # Tangent space: t = x, b = y, n = z (the reference's own frame for that normal).
    directions = hemisphere_directions(np.array([[0.0, 0.0, 1.0]]), stratified_square(RAYS, SEED)[None])[0]
    towards_viewer = np.array([math.sin(AZIMUTH) * math.cos(ELEVATION), -math.cos(AZIMUTH) * math.cos(ELEVATION),
                               math.sin(ELEVATION)])
    right = unit(np.cross((0, 0, 1), towards_viewer))
    screen_up = np.cross(towards_viewer, right)
    centre = Point(300.0, 150.0)

    def seen(vector) -> Point:
        return Point(round(centre.x + DRAWN_RADIUS * float(vector @ right), 1),
                     round(centre.y - DRAWN_RADIUS * float(vector @ screen_up), 1))

    return HemisphereFigure(
        params["samples"], params["radius"], RAYS, disc, DRAWN_RADIUS,
        tuple(Point(round(disc.x + DRAWN_RADIUS * x, 1), round(disc.y - DRAWN_RADIUS * y, 1)) for x, y in kernel),
        centre, (DRAWN_RADIUS, round(DRAWN_RADIUS * math.sin(ELEVATION), 1)),
        tuple(seen(axis * 1.3) for axis in np.eye(3)),
        tuple(seen(direction) for direction in directions if direction @ towards_viewer >= 0),
        tuple(seen(direction) for direction in directions if direction @ towards_viewer < 0),
    )


FIGURES: dict[str, Callable[[], object]] = {
    "acne": shadow_acne,
    "peter-panning": peter_panning,
    "pcss": pcss_penumbra,
    "mirror-camera": reflected_camera,
    "ssao-hemisphere": ssao_hemisphere,
}


def figure(name: str):
    """A figure's numbers, computed now from the code (templates: figure("acne"))."""
    return FIGURES[name]()
