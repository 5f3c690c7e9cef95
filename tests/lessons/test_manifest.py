"""The lessons' manifests (web/js/lessons/<slug>.toml): what they declare is what runs,
and a broken one stops the server with a message that names the file and the field."""

from __future__ import annotations

import re
import tomllib

import pytest

from server.lessons.catalog import COMMON_PARAMS, DEMOS, LESSONS_DIR, SECTIONS
from server.lessons.manifest import LessonError, load_lesson

# What the core itself loads on every page (the depth and stencil views), not the lesson.
CORE_SHADERS = {"shaders/fullscreen.vert", "shaders/depth-view.frag", "shaders/flat-colour.frag"}
VALID = (LESSONS_DIR / "transparency.toml").read_text(encoding="utf-8")


def test_every_lesson_has_a_manifest_in_the_lectures_order():
    assert [demo.slug for demo in DEMOS] == ["transparency", "projective-shadows", "shadow-mapping", "mirrors", "ssao"]
    assert sorted(path.stem for path in LESSONS_DIR.glob("*.toml")) == sorted(demo.slug for demo in DEMOS)
    assert {path.stem for path in LESSONS_DIR.glob("*.js")} >= {demo.slug for demo in DEMOS}


@pytest.mark.parametrize("slug", [demo.slug for demo in DEMOS])
def test_a_lesson_page_fetches_exactly_the_shaders_its_manifest_lists(demo_page, slug):
    fetched: set[str] = set()
    demo_page.page.on("request", lambda request: fetched.add(re.sub(r"^.*?/static/", "", request.url.split("?")[0])))
    demo_page.open(slug, fresh=True, width=64, height=48)
    demo = next(demo for demo in DEMOS if demo.slug == slug)
    shaders = {name for name in fetched if name.startswith("shaders/")}
    assert shaders - CORE_SHADERS == set(demo.shaders) - CORE_SHADERS
    assert f"{demo.module}" in fetched
    if demo.scene:
        assert demo.scene in fetched


BROKEN = [
    (lambda text: text.replace('section = "transparency"', 'section = "intro"'), "field «section»: must be one of"),
    (lambda text: text.replace("order = 1", 'order = "first"'), "field «order»"),
    (lambda text: text.replace('module = "js/lessons/transparency.js"', 'module = "js/lessons/nowhere.js"'),
     "field «module»: web/js/lessons/nowhere.js does not exist"),
    (lambda text: text.replace('template = "lessons/transparency.html"', 'template = "../base.html"'),
     "field «template»: must name a .html file under templates/"),
    (lambda text: text.replace('shaders = ["shaders/phong.vert"', 'shaders = ["shaders/phong.vertex"'),
     "field «shaders[1]»: web/shaders/phong.vertex does not exist"),
    (lambda text: text.replace('default = 0.5, range = [0.0, 1.0, 0.01]', 'default = 1.5, range = [0.0, 1.0, 0.01]'),
     "field «params[2] (alpha).default»: 1.5 is not a valid value"),
    (lambda text: text.replace('range = [0.0, 1.0, 0.01]', 'range = [1.0, 0.0, 0.01]'), "field «params[2] (alpha).range»"),
    (lambda text: text.replace('type = "number"', 'type = "float"'), "field «params[2] (alpha).type»"),
    (lambda text: text.replace('name = "alpha"', 'name = "yaw"'), "field «params[2].name»: «yaw» is already a parameter"),
    (lambda text: text.replace('name = "alpha"', 'name = "selected"'), "«selected» is already a parameter"),
    (lambda text: text.replace('choices = ["off", "on"], group = "mistakes" },\n  { name = "order"',
                               'choices = ["off", "on"], group = "errors" },\n  { name = "order"'),
     "field «params[6] (depthWrite).group»"),
    (lambda text: text.replace('choices = ["over", "swapped"]', 'choices = ["over"]'), "params[8] (blend).choices"),
    (lambda text: text.replace('{ name = "alpha", type = "number"', '{ name = "alpha", kind = "number", type = "number"'),
     "field «params[2].kind»: is not a field"),
    (lambda text: text.replace('regions = ["drawTransparent"', 'regions = ["drawTransparently"'),
     "field «listing.regions[1]»: js/lessons/transparency.js has no «// #region drawTransparently»"),
    (lambda text: text.replace("budget = 1.5", "budget = 0.5"), "field «bench.budget»"),
    (lambda text: text.replace('{ faces = "none" }', '{ faces = "some" }'), "field «bench.variants[1].faces»"),
    (lambda text: text.replace('{ faces = "none" }', '{ facets = "none" }'), "field «bench.variants[1].facets»"),
    (lambda text: text.replace('{ faces = "none" }', '{ faces = "none", budget = 0.5 }'),
     "field «bench.variants[1].budget»: must be a number ≥ 1"),
    (lambda text: text.replace('{ faces = "none" }', '{ budget = 2 }'), "field «bench.variants[1]»: must be a table"),
    (lambda text: "colour = 1\n" + text, "field «colour»: is not a field"),
    (lambda text: text + "colour = 1\n", "field «bench.colour»: is not a field"),
    (lambda text: text.replace("[listing]", "[listing"), "is not valid TOML"),
    (lambda text: text.replace('name = "selected"', 'name = "chosen"'), "server/messages.toml has no [param.chosen]"),
    (lambda text: text.replace('template = "lessons/transparency-beyond.html"', 'template = "lessons/nowhere.html"'),
     "field «beyond.template»: templates/lessons/nowhere.html does not exist"),
    (lambda text: text.replace('params = ["oit", "peels", "layer"]', 'params = ["oit", "yaw"]'),
     "field «beyond.params[2]»: 'yaw' is not one of the lesson's parameters"),
    (lambda text: text.replace('params = ["oit", "peels", "layer"]\nchoices = { view = ["peel-layer", "compare-oit", "oit-error"] }',
                               'params = []'), "field «beyond»: must name the `params` its page explains"),
    (lambda text: text.replace('choices = { view = ["peel-layer"', 'choices = { view = ["single", "peel-layer"'),
     "field «beyond.choices.view»: 'single' is the default: the lecture's"),
    (lambda text: text.replace('choices = { view = ["peel-layer"', 'choices = { view = ["peeled-layer"'),
     "field «beyond.choices.view»: must list some of single, compare-faces"),
    (lambda text: text.replace('choices = { view = ["peel-layer"', 'choices = { oit = ["depth-peeling"], view = ["peel-layer"'),
     "field «beyond.choices.oit»: must be a choice parameter of the lesson not in beyond.params"),
    (lambda text: text.replace("[beyond]\n", "[beyond]\ncolour = 1\n"), "field «beyond.colour»: is not a field"),
]


@pytest.mark.parametrize("mutate, message", BROKEN, ids=[message for _, message in BROKEN])
def test_a_broken_manifest_names_its_file_and_field(tmp_path, mutate, message):
    broken = mutate(VALID)
    assert broken != VALID, "the case no longer changes the manifest"
    path = tmp_path / "transparency.toml"
    path.write_text(broken, encoding="utf-8")
    with pytest.raises(LessonError, match=re.escape(message)) as raised:
        load_lesson(path, COMMON_PARAMS, SECTIONS)
    assert str(raised.value).startswith(str(path))


def test_a_variant_may_have_a_budget_of_its_own(tmp_path):
    path = tmp_path / "transparency.toml"
    path.write_text(VALID.replace('{ faces = "none" }', '{ faces = "none", budget = 3 }'), encoding="utf-8")
    first, *others = load_lesson(path, COMMON_PARAMS, SECTIONS).bench.variants
    assert (first.values, first.budget) == ({"faces": "none"}, 3)
    assert others and others == list(DEMOS[0].bench.variants[1:]), "the other variants keep their own budgets"


def test_a_page_beyond_the_lecture_needs_its_title_and_summary(tmp_path):
    """The index and the page show them: a [beyond] without its messages stops the server."""
    path = tmp_path / "mirrors.toml"
    beyond = '[beyond]\ntemplate = "lessons/mirrors.html"\nparams = ["method"]\n\n[listing]'
    path.write_text((LESSONS_DIR / "mirrors.toml").read_text(encoding="utf-8").replace("[listing]", beyond), encoding="utf-8")
    with pytest.raises(LessonError, match=re.escape("server/messages.toml has no [demo.mirrors.beyond.title] (nor 1 more)")):
        load_lesson(path, COMMON_PARAMS, SECTIONS)


def test_a_manifest_file_name_is_the_lessons_slug(tmp_path):
    path = tmp_path / "Transparency_2.toml"
    path.write_text(VALID, encoding="utf-8")
    with pytest.raises(LessonError, match="lower-case words"):
        load_lesson(path, COMMON_PARAMS, SECTIONS)


def test_the_valid_manifest_is_what_the_catalog_holds(tmp_path):
    path = tmp_path / "transparency.toml"
    path.write_text(VALID, encoding="utf-8")
    assert load_lesson(path, COMMON_PARAMS, SECTIONS) == DEMOS[0]
    assert tomllib.loads(VALID)["bench"]["budget"] == DEMOS[0].bench.budget
