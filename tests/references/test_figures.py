"""The lessons' figures (server/references/figures.py, server/templates/figures/): each stands beside
the paragraph it explains, with its text alternative and caption in both languages, and
draws the numbers the lesson's code runs with. Those numbers are worked out here again
from the manifests, the scene files and the modules, by the plainest route (closed forms
where the figure bisects), and the Python the figures repeat of the lessons' JavaScript
is held to what the page itself reports (window.demo.info())."""

from __future__ import annotations

import html
import json
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Callable

import numpy as np
import pytest
from fastapi.testclient import TestClient
from markupsafe import Markup

from server.app import create_app
from server.lessons.catalog import DEMOS_BY_SLUG
from server.references import figures
from server.site import i18n
from server.site.i18n import LANGUAGES, translate
from server.site.pages import templates
from server.site.paths import WEB_DIR

SVG = "{http://www.w3.org/2000/svg}"
# Each figure on its lesson's page, right after the paragraph it explains.
PLACES = {
    "acne": ("shadow-mapping", "shadowmap.acne"),
    "peter-panning": ("shadow-mapping", "shadowmap.peter-panning"),
    "mirror-camera": ("mirrors", "mirrors.texture"),
    "ssao-hemisphere": ("ssao", "ssao.kernel"),
}


@pytest.fixture(scope="module")
def page() -> Callable[[str, str], str]:
    """The page at a path in a language, as the site serves it."""
    client = TestClient(create_app())

    def served(path: str, lang: str) -> str:
        response = client.get(path, params={"lang": lang})
        assert response.status_code == 200, path
        return response.text

    return served


def render_alone(name: str, lang: str) -> str:
    """A figure's partial with nothing around it, as a page that includes it renders it."""
    def t(key: str, **values) -> Markup:
        return Markup(translate(key, lang).format(**{name: Markup.escape(value) for name, value in values.items()}))
    return templates.env.get_template(f"figures/{name}.html").render(t=t, lang=lang)


def figure_in(text: str, name: str) -> ET.Element:
    """The figure's element, parsed as XML: the templates write it well-formed."""
    found = re.findall(rf'<figure class="lesson-figure" id="figure-{name}">.*?</figure>', text, re.S)
    assert len(found) == 1, f"{len(found)} figures «{name}»"
    return ET.fromstring(found[0])


def text_of(element: ET.Element) -> str:
    return "".join(element.itertext())


def says(key: str, lang: str, text: str) -> bool:
    """Whether `text` is the message, its {placeholders} filled in and its markup read."""
    parts = re.split(r"(\{\w+\})", re.sub(r"<[^>]+>", "", translate(key, lang)))
    pattern = "".join(".+?" if part.startswith("{") else re.escape(part) for part in parts)
    return re.fullmatch(pattern, text, re.S) is not None


def numbers_in(figure: ET.Element) -> str:
    """What the figure says in words: its caption, its description and its labels."""
    return " ".join(text_of(element) for element in figure.iter() if element.tag in ("figcaption", f"{SVG}desc", f"{SVG}text"))


def lines_of(figure: ET.Element, css_class: str) -> list[tuple[float, float, float, float]]:
    return [tuple(float(line.get(name)) for name in ("x1", "y1", "x2", "y2")) for line in figure.iter(f"{SVG}line")
            if css_class in line.get("class", "").split()]


def shown(value: float, digits: int, lang: str) -> str:
    return i18n.shown(value, digits, lang)


def light_setting() -> tuple[dict, dict]:
    return figures.defaults("shadow-mapping"), json.loads((WEB_DIR / "scenes" / "shadow-mapping.json").read_text())


# --- Every figure: where it stands, its text alternative and its caption ---------------------


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("name", PLACES)
def test_each_figure_stands_right_after_its_paragraph(page, name, lang):
    slug, paragraph = PLACES[name]
    text = page(f"/demos/{slug}", lang)
    assert re.search(re.escape(f"<p>{translate(paragraph, lang)}</p>") + rf'\s*<figure class="lesson-figure" id="figure-{name}">',
                     text), f"figure «{name}» is not the next thing after «{paragraph}»"


def alternatives(figure: ET.Element, name: str, lang: str) -> None:
    """The SVG is an image named by its title and described by its description, and the
    figure has its caption: each the catalog's message in the page's language."""
    svg = figure.find(f"{SVG}svg")
    assert svg.get("role") == "img"
    title = svg.find(f"{SVG}title[@id='{svg.get('aria-labelledby')}']")
    desc = svg.find(f"{SVG}desc[@id='{svg.get('aria-describedby')}']")
    assert text_of(title) == translate(f"figure.{name}.title", lang)
    assert says(f"figure.{name}.desc", lang, text_of(desc))
    assert says(f"figure.{name}.caption", lang, text_of(figure.find("figcaption")))
    assert "{" not in numbers_in(figure), "a placeholder left unfilled"
    # Phones: as wide as the text, its drawing scaled by the viewBox.
    assert svg.get("viewBox").startswith("0 0 ") and svg.get("width") is None and svg.get("height") is None


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("name", PLACES)
def test_each_figure_has_its_text_alternative_and_caption_in_the_pages_language(page, name, lang):
    figure = figure_in(page(f"/demos/{PLACES[name][0]}", lang), name)
    alternatives(figure, name, lang)


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_pcss_figure_has_its_text_alternative_and_caption_alone(lang):
    """It is included by the page beyond the lecture, beside shadowmap.pcss."""
    alternatives(figure_in(render_alone("pcss", lang), "pcss"), "pcss", lang)


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_pcss_figure_stands_after_the_pcss_paragraph_wherever_a_page_includes_it(page, lang):
    blocker_taps, filter_taps = (figures.source_constant("shaders/shadow-soft.glsl", name) for name in ("BLOCKER_TAPS", "FILTER_TAPS"))
    paragraph = f"<p>{translate('shadowmap.pcss', lang).format(blocker_taps=blocker_taps, filter_taps=filter_taps)}</p>"
    pages = [page(path, lang) for path in ("/demos/shadow-mapping", "/demos/shadow-mapping/beyond")]
    including = [text for text in pages if 'id="figure-pcss"' in text]
    for text in including:
        assert re.search(re.escape(paragraph) + r'\s*<figure class="lesson-figure" id="figure-pcss">', text)


def test_every_figure_message_is_in_both_languages_and_every_figure_is_placed():
    """The catalog's figure.* texts belong to figures that exist, and the figures to pages."""
    names = {key.split(".")[1] for key in figures_messages()}
    assert names == set(figures.FIGURES) == set(PLACES) | {"pcss"}
    for key in figures_messages():
        assert all(translate(key, lang).strip() for lang in LANGUAGES)


def figures_messages() -> list[str]:
    from server.site.i18n import load_catalog
    return [key for key in load_catalog() if key.startswith("figure.")]


def test_numbers_are_written_as_each_language_writes_them():
    assert [shown(0.0039, 4, "es"), shown(0.0039, 4, "en"), shown(0.5, 2, "es"), shown(-1.8, 2, "en"), shown(1024, 0, "es")] == [
        "0,0039", "0.0039", "0,5", "−1.8", "1024"]


# --- Acne -------------------------------------------------------------------------------------


def spot_light_by_hand(params: dict, bounds: dict) -> dict:
    """shadow-mapping.js's lightCamera for the spot light, as its text says: at the light,
    looking at the bounding sphere's centre, the field of view just holding the sphere."""
    position = np.array([params["lightX"], params["lightY"], params["lightZ"]])
    distance = np.linalg.norm(position - bounds["centre"])
    return {"position": position, "axis": (bounds["centre"] - position) / distance,
            "near": distance - bounds["radius"], "far": distance + bounds["radius"],
            "tan_half_fov": math.tan(math.asin(bounds["radius"] / distance))}


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_acne_figure_draws_the_default_map_bias_and_light_on_the_floor(page, lang):
    params, scene = light_setting()
    light = spot_light_by_hand(params, scene["bounds"])
    # Where the light's axis meets the floor (y = 0), θ between the floor's normal and the light.
    centre = light["position"] + light["axis"] * light["position"][1] / -light["axis"][1]
    cos_theta = -light["axis"][1]
    tan_theta = math.sqrt(1 - cos_theta**2) / cos_theta
    b = params["bias"] + params["slopeBias"] * tan_theta
    z = np.linalg.norm(centre - light["position"])
    texel = 2 * z * light["tan_half_fov"] / params["mapSize"]
    # The perspective depth (f / (f − n)) (1 − n / z): b further, along the axis.
    n, f = light["near"], light["far"]
    drop = 1 / (1 / z - b * (f - n) / (f * n)) - z
    figure = figure_in(page("/demos/shadow-mapping", lang), "acne")
    words = numbers_in(figure)
    for value, digits in ((params["mapSize"], 0), (params["bias"], 3), (params["slopeBias"], 3), (b, 4), (texel, 3),
                          (math.degrees(math.acos(cos_theta)), 1), (drop, 3)):
        assert shown(value, digits, lang) in words
    # To scale: each acne triangle falls tan θ per unit across, and the biased steps lie
    # drop / texel columns' widths under the steps.
    triangle = [tuple(map(float, point.split(","))) for point in next(figure.iter(f"{SVG}polygon")).get("points").split()]
    (x0, y0), (x1, _), (_, y2) = triangle
    assert (y2 - y0) / (x1 - x0) == pytest.approx(tan_theta, rel=0.02)
    biased = lines_of(figure, "fig-dashed")
    steps = [line for line in lines_of(figure, "fig-thick") if line not in biased]
    width = steps[0][2] - steps[0][0]
    assert (biased[0][1] - steps[0][1]) / width == pytest.approx(drop / texel, rel=0.01)


# --- Peter-panning ----------------------------------------------------------------------------


def test_the_too_large_bias_is_the_one_the_peter_panning_paragraph_names():
    bias = next(param for param in DEMOS_BY_SLUG["shadow-mapping"].params if param.name == "bias")
    assert bias.default < figures.TOO_LARGE_BIAS <= bias.maximum
    for lang in LANGUAGES:
        assert shown(figures.TOO_LARGE_BIAS, 3, lang) in translate("shadowmap.peter-panning", lang)


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_peter_panning_figure_detaches_the_boards_shadow_with_the_large_bias_only(page, lang):
    params, _ = light_setting()
    drawn = figures.peter_panning()
    default_case, large_case = drawn.cases
    assert [default_case.bias, large_case.bias] == [params["bias"], figures.TOO_LARGE_BIAS]
    # The default keeps the shadow at the board's foot; the large bias lights a good part of it.
    assert default_case.gap < 0.1 * drawn.shadow_length < 0.3 * drawn.shadow_length < large_case.gap < drawn.shadow_length
    # The board is the scene's: 1 high, standing on the floor, its shadow as long as the
    # light's height above its top allows (similar triangles from the light).
    light = np.array([params["lightX"], params["lightY"], params["lightZ"]])
    foot = np.array([1.5, 0.0, 0.5])  # shadow-mapping.json's board: centre (1.5, 0.5, 0.5), 1 high, upright
    run = np.hypot(*(foot - light)[[0, 2]])
    assert drawn.shadow_length == pytest.approx(1.0 * run / (light[1] - 1.0))
    words = numbers_in(figure_in(page("/demos/shadow-mapping", lang), "peter-panning"))
    for value, digits in ((default_case.gap, 2), (large_case.gap, 2), (params["bias"], 3), (figures.TOO_LARGE_BIAS, 2)):
        assert shown(value, digits, lang) in words


def test_the_boards_foot_the_test_assumes_is_the_scenes():
    _, scene = light_setting()
    board = next(item for item in scene["objects"] if item["name"] == "board")
    assert board["translate"] == [1.5, 0.5, 0.5] and board["scale"] == [1.0, 1, 1.0] and board["rotate"][0] == 90


# --- PCSS -------------------------------------------------------------------------------------


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_pcss_figure_takes_the_light_size_and_the_columns_and_floors_depths(lang):
    params, scene = light_setting()
    light = spot_light_by_hand(params, scene["bounds"])
    column = next(item for item in scene["objects"] if item["name"] == "column")
    top = np.array(column["translate"]) + [0, column["scale"][1] / 2, 0]  # unrotated: the middle of its top face
    ray = top - light["position"]
    floor_hit = light["position"] + ray * light["position"][1] / -ray[1]
    d_b, d_r = ((point - light["position"]) @ light["axis"] for point in (top, floor_hit))
    w = (d_r - d_b) * params["lightSize"] / d_b
    figure = figure_in(render_alone("pcss", lang), "pcss")
    words = numbers_in(figure)
    for value in (params["lightSize"], d_b, d_r, w):
        assert shown(value, 2, lang) in words
    # Drawn as the triangles are: the penumbra is to the light as d_r − d_b is to d_b.
    (_, light_top, _, light_bottom), = lines_of(figure, "fig-light")
    (_, penumbra_top, _, penumbra_bottom), = [line for line in lines_of(figure, "fig-block") if line[0] == line[2]][1:]
    assert (penumbra_bottom - penumbra_top) / (light_bottom - light_top) == pytest.approx((d_r - d_b) / d_b, rel=0.01)


# --- Mirrors ----------------------------------------------------------------------------------


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_mirror_figure_reflects_the_default_camera_through_the_wall_mirror(page, lang):
    params = figures.defaults("mirrors")
    assert params["mirror"] == "wall"
    module = (WEB_DIR / "js" / "lessons" / "mirrors.js").read_text()
    plane_z = float(re.search(r"wall: \{ centre: \[[^,]+, [^,]+, ([^\]]+)\]", module).group(1))
    pitch, yaw = math.radians(params["pitch"]), math.radians(params["yaw"])
    eye_z = params["distance"] * math.cos(pitch) * math.cos(yaw)  # camera.js's orbit, about (0, 0.6, 0)
    figure = figure_in(page("/demos/mirrors", lang), "mirror-camera")
    words = numbers_in(figure)
    assert shown(eye_z - plane_z, 2, lang) in words and shown(plane_z, 2, lang) in words
    for value in (params["yaw"], params["pitch"], params["distance"]):
        assert shown(value, 1, lang) in words
    drawn = figures.reflected_camera()
    plane_x = drawn.plane[0].x
    assert drawn.plane[1].x == plane_x and drawn.camera.y == drawn.reflected.y
    assert drawn.camera.x - plane_x == pytest.approx(plane_x - drawn.reflected.x, abs=0.2)


# --- SSAO -------------------------------------------------------------------------------------


@pytest.mark.parametrize("lang", LANGUAGES)
def test_the_ssao_figure_draws_the_default_kernel_and_the_references_rays(page, lang):
    params = figures.defaults("ssao")
    drawn = figures.ssao_hemisphere()
    figure = figure_in(page("/demos/ssao", lang), "ssao-hemisphere")
    dots = [circle for circle in figure.iter(f"{SVG}circle") if circle.get("r") in ("3", "2.5")]
    assert len(dots) == params["samples"] + figures.RAYS
    assert len(drawn.kernel) == params["samples"] and len(drawn.front) + len(drawn.back) == figures.RAYS
    words = numbers_in(figure)
    assert f"N = {params['samples']}" in words and f"K = {figures.RAYS}" in words
    assert shown(params["radius"], 1, lang) in words


def test_the_figures_write_no_exercises_answer():
    """The hemisphere may show t, b and n, never how to build them (web/exercises/ssao-hemisphere)."""
    for lang in LANGUAGES:
        text = html.unescape(render_alone("ssao-hemisphere", lang))
        assert not re.search(r"normalize|cross|×|Gram|vec3|TBN", text)


# --- What the Python repeats of the lessons' JavaScript, against the page ----------------------


def test_the_light_camera_is_the_pages(demo_page):
    demo_page.open("shadow-mapping")
    light = demo_page.info()["light"]
    drawn = figures.shadow_mapping_setting().light
    assert drawn.near == pytest.approx(light["near"]) and drawn.far == pytest.approx(light["far"])
    assert drawn.view.T.ravel() == pytest.approx(light["view"], abs=1e-5)
    assert drawn.projection.T.ravel() == pytest.approx(light["projection"], abs=1e-5)


def test_the_disc_kernel_is_the_pages(demo_page):
    demo_page.open("ssao")
    kernel = demo_page.info()["kernel"]
    params = figures.defaults("ssao")
    assert np.array(figures.disc_kernel(params["samples"], figures.source_constant("js/lessons/ssao.js", "KERNEL_SEED"))) == \
        pytest.approx(np.array(kernel), abs=1e-12)


def test_the_mirror_and_the_camera_are_the_pages(demo_page):
    demo_page.open("mirrors")
    info = demo_page.info()
    drawn = figures.reflected_camera()
    assert drawn.plane_offset == pytest.approx(-info["mirror"]["plane"][3])
    view = np.array(info["camera"]["view"]).reshape(4, 4).T
    eye = -view[:3, :3].T @ view[:3, 3]
    assert drawn.distance == pytest.approx(eye[2] - drawn.plane_offset, abs=1e-5)
    corners_y = sorted(corner[1] for corner in info["mirror"]["corners"])
    plot_scale = (drawn.camera.x - drawn.reflected.x) / (2 * drawn.distance)
    top, bottom = drawn.mirror_ends
    assert (bottom.y - top.y) / plot_scale == pytest.approx(corners_y[-1] - corners_y[0], abs=0.02)
