"""A lesson's manifest: the one file that declares a lesson to the rest of the site.

Each lesson has `web/js/lessons/<slug>.toml` beside its module `<slug>.js`. It holds
where the lesson sits in the lecture (`section`, `order`), its files (`module`,
`template`, `shaders`, `scene`), its parameters (`params`: the correct value is the
default), optionally its page beyond the lecture (`[beyond]`: its template and the
parameters that page explains), the code its page lists (`[listing]`: regions of the
module and whole files) and what the benchmark times (`[bench]`: the budget, the
variants, the sweeps). The server, the page (through the page data), the tests and the
benchmark all read it through server/lessons/catalog.py. Its texts are keys of the one
message catalog (server/messages.toml), checked here.

A mistake stops the server with a message that names the file and the field
(LessonError), as an exercise's does.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from server.lessons.listings import region
from server.site.i18n import load_catalog
from server.site.paths import TEMPLATES_DIR, WEB_DIR

SLUG = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")
NAME = re.compile(r"[A-Za-z]\w*")
GROUPS = ("technique", "mistakes", "view")
FIELDS = {"section", "order", "module", "template", "shaders", "scene", "params", "beyond", "listing", "bench"}
BEYOND_FIELDS = {"template", "params", "choices"}
PARAM_FIELDS = {"name", "type", "default", "range", "choices", "group"}
BENCH_FIELDS = {"budget", "variants", "sweeps", "sweep_with", "sizes"}
KIND_FIELDS = {"number": ("range",), "int": ("range",), "choice": ("choices",), "bool": ()}

ParamType = Literal["number", "int", "choice", "bool"]


@dataclass(frozen=True)
class Param:
    name: str
    type: ParamType
    default: Any
    minimum: float | None = None
    maximum: float | None = None
    step: float | None = None
    choices: tuple[str, ...] = ()
    nullable: bool = False  # None means "automatic" (used by width/height)
    group: str = "technique"  # "technique", "mistakes" or "view": panel section

    @property
    def label_key(self) -> str:
        return f"param.{self.name}"

    def choice_key(self, choice: str) -> str:
        return f"choice.{self.name}.{choice}"

    def accepts(self, value: Any) -> bool:
        """Whether `value` (as TOML or JSON gives it) is one the page would accept."""
        if self.type == "bool":
            return isinstance(value, bool)
        if self.type == "choice":
            return value in self.choices
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        if self.type == "int" and not float(value).is_integer():
            return False
        return self.minimum <= value <= self.maximum


@dataclass(frozen=True)
class Listed:
    """What the page lists: regions (`// #region NAME`) of the module, then whole files."""

    regions: tuple[str, ...]
    files: tuple[str, ...]


@dataclass(frozen=True)
class Beyond:
    """The lesson's page beyond the lecture, /demos/<slug>/beyond: the same module and
    panel with the explanation of `template`. What it explains is its own: `params`, and
    the `choices` of other parameters (`{"view": ("peel-layer", …)}`); the lesson page
    opened with any of them off its default points the student there."""

    template: str  # relative to server/templates/
    params: tuple[str, ...] = ()
    choices: dict[str, tuple[str, ...]] = field(default_factory=dict)


@dataclass(frozen=True)
class Variant:
    """Parameter values the benchmark times, and their own budget if they have one."""

    values: dict[str, Any]
    budget: float | None = None  # ms per frame over one plain pass's, at most


@dataclass(frozen=True)
class Bench:
    """What tools/bench.py times: the defaults and each variant at 512² and 1024², each
    sweep's values at 512² (with `sweep_with` set), and the defaults at each of `sizes`."""

    budget: float  # the defaults' ms per frame over one plain pass's, at most
    variants: tuple[Variant, ...] = ()
    sweeps: dict[str, tuple[Any, ...]] = field(default_factory=dict)
    sweep_with: dict[str, Any] = field(default_factory=dict)
    sizes: tuple[int, ...] = ()


@dataclass(frozen=True)
class Demo:
    slug: str
    section: str  # key of the lecture section it belongs to
    built: bool = True
    params: tuple[Param, ...] = ()
    order: float = 0  # its place in the lecture
    module: str = ""  # relative to web/
    template: str = ""  # relative to server/templates/
    shaders: tuple[str, ...] = ()  # relative to web/: every file its programs are built from
    scene: str | None = None  # relative to web/: a scene file the page and the server both read
    listing: Listed = Listed((), ())
    bench: Bench = Bench(budget=0)
    beyond: Beyond | None = None  # the lesson's page beyond the lecture, if it has one

    @property
    def title_key(self) -> str:
        return f"demo.{self.slug}.title"

    @property
    def summary_key(self) -> str:
        return f"demo.{self.slug}.summary"

    @property
    def canvas_key(self) -> str:
        """What the canvas shows, for the text alternative of a built lesson."""
        return f"demo.{self.slug}.canvas"

    @property
    def url(self) -> str:
        return f"/demos/{self.slug}"

    @property
    def beyond_url(self) -> str:
        return f"/demos/{self.slug}/beyond"

    @property
    def pages(self) -> tuple[str, ...]:
        """The URLs of the lesson's pages: its own and, with a [beyond], its page beyond the lecture."""
        return (self.url, self.beyond_url) if self.beyond else (self.url,)

    @property
    def beyond_title_key(self) -> str:
        return f"demo.{self.slug}.beyond.title"

    @property
    def beyond_summary_key(self) -> str:
        return f"demo.{self.slug}.beyond.summary"


class LessonError(ValueError):
    """A manifest the server refuses: `file: field «name»: what is wrong`."""

    def __init__(self, path: Path, field: str | None, problem: str):
        shown = path.relative_to(WEB_DIR.parent) if path.is_relative_to(WEB_DIR.parent) else path
        super().__init__(f"{shown}" + (f": field «{field}»" if field else "") + f": {problem}")


def load_lessons(folder: Path, common: tuple[Param, ...], sections: tuple[str, ...]) -> tuple[Demo, ...]:
    """Every `*.toml` in `folder`, in the lecture's order: by section, then `order`."""
    lessons = [load_lesson(path, common, sections) for path in sorted(folder.glob("*.toml"))]
    return tuple(sorted(lessons, key=lambda demo: (sections.index(demo.section), demo.order)))


def load_lesson(path: Path, common: tuple[Param, ...], sections: tuple[str, ...]) -> Demo:
    slug = path.stem
    if not SLUG.fullmatch(slug):
        raise LessonError(path, None, "a lesson's file name is lower-case words joined by «-»")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as error:
        raise LessonError(path, None, f"is not valid TOML: {error}") from None
    _known_fields(path, "", data, FIELDS)
    section = data.get("section")
    if section not in sections[1:]:
        raise LessonError(path, "section", f"must be one of {', '.join(sections[1:])}, not {section!r}")
    order = data.get("order")
    if isinstance(order, bool) or not isinstance(order, int | float):
        raise LessonError(path, "order", "must be a number: the lesson's place in the lecture")
    module = _file(path, "module", data.get("module"), WEB_DIR, ".js")
    template = _file(path, "template", data.get("template"), TEMPLATES_DIR, ".html")
    shaders = data.get("shaders")
    if not isinstance(shaders, list) or not shaders:
        raise LessonError(path, "shaders", "must list the shader files the lesson's programs are built from")
    shaders = tuple(_file(path, f"shaders[{i}]", name, WEB_DIR) for i, name in enumerate(shaders, start=1))
    scene = _file(path, "scene", data["scene"], WEB_DIR, ".json") if "scene" in data else None
    params = _params(path, data.get("params"), {param.name for param in common})
    all_params = params + common
    demo = Demo(
        slug=slug,
        section=section,
        order=order,
        module=module,
        template=template,
        shaders=shaders,
        scene=scene,
        params=all_params,
        listing=_listing(path, data.get("listing"), module),
        bench=_bench(path, data.get("bench"), {param.name: param for param in all_params}),
        beyond=_beyond(path, data["beyond"], params) if "beyond" in data else None,
    )
    _messages(path, demo, params)
    return demo


def _known_fields(path: Path, prefix: str, table: dict, known: set[str]) -> None:
    unknown = sorted(set(table) - known)
    if unknown:
        raise LessonError(path, prefix + unknown[0], f"is not a field (the fields: {', '.join(sorted(known))})")


def _file(path: Path, field: str, name: Any, folder: Path, suffix: str = "") -> str:
    if not isinstance(name, str) or not name.endswith(suffix) or ".." in Path(name).parts:
        kind = f"a {suffix} file" if suffix else "a file"
        raise LessonError(path, field, f"must name {kind} under {folder.name}/, not {name!r}")
    if not (folder / name).is_file():
        raise LessonError(path, field, f"{folder.name}/{name} does not exist")
    return name


def _params(path: Path, entries: Any, common: set[str]) -> tuple[Param, ...]:
    if not isinstance(entries, list) or not entries:
        raise LessonError(path, "params", "must list the lesson's parameters, each an inline table")
    params: list[Param] = []
    for index, entry in enumerate(entries, start=1):
        where = f"params[{index}]"
        if not isinstance(entry, dict):
            raise LessonError(path, where, "must be a table: { name = …, type = …, default = … }")
        _known_fields(path, where + ".", entry, PARAM_FIELDS)
        name = entry.get("name")
        if not isinstance(name, str) or not NAME.fullmatch(name):
            raise LessonError(path, f"{where}.name", f"must be an identifier, not {name!r}")
        if name in common or any(param.name == name for param in params):
            raise LessonError(path, f"{where}.name", f"«{name}» is already a parameter")
        params.append(_param(path, f"{where} ({name})", entry))
    return tuple(params)


def _param(path: Path, where: str, entry: dict) -> Param:
    kind, group = entry.get("type"), entry.get("group", "technique")
    if group not in GROUPS:
        raise LessonError(path, f"{where}.group", f"must be one of {', '.join(GROUPS)}, not {group!r}")
    extra: dict[str, Any] = {}
    if kind in ("number", "int"):
        bounds = entry.get("range")
        numeric = isinstance(bounds, list) and all(isinstance(b, int | float) and not isinstance(b, bool) for b in bounds)
        if not numeric or len(bounds) != 3 or not bounds[0] < bounds[1] or bounds[2] <= 0:
            raise LessonError(path, f"{where}.range", "must be [minimum, maximum, step], minimum < maximum, step > 0")
        extra = {"minimum": bounds[0], "maximum": bounds[1], "step": bounds[2]}
    elif kind == "choice":
        choices = entry.get("choices")
        if not isinstance(choices, list) or len(choices) < 2 or not all(isinstance(c, str) and c for c in choices):
            raise LessonError(path, f"{where}.choices", "must list at least two values (strings)")
        if len(set(choices)) < len(choices):
            raise LessonError(path, f"{where}.choices", "lists a value twice")
        extra = {"choices": tuple(choices)}
    elif kind != "bool":
        raise LessonError(path, f"{where}.type", f"must be number, int, choice or bool, not {kind!r}")
    misplaced = {"range", "choices"} & set(entry) - set(KIND_FIELDS[kind])
    if misplaced:
        raise LessonError(path, f"{where}.{misplaced.pop()}", f"does not apply to a {kind} parameter")
    param = Param(entry["name"], kind, entry.get("default"), group=group, **extra)
    if not param.accepts(param.default):
        raise LessonError(path, f"{where}.default", f"{param.default!r} is not a valid value (the correct one)")
    return param


def _listing(path: Path, table: Any, module: str) -> Listed:
    if not isinstance(table, dict):
        raise LessonError(path, "listing", "needs a [listing] table: `regions` of the module and whole `files`")
    _known_fields(path, "listing.", table, {"regions", "files"})
    regions, files = table.get("regions", []), table.get("files", [])
    if not isinstance(regions, list) or not isinstance(files, list) or not regions + files:
        raise LessonError(path, "listing", "must list at least one region or file")
    for index, name in enumerate(regions, start=1):
        try:
            region(module, name)
        except (LookupError, TypeError):
            raise LessonError(path, f"listing.regions[{index}]", f"{module} has no «// #region {name}»") from None
    return Listed(tuple(regions), tuple(_file(path, f"listing.files[{i}]", name, WEB_DIR) for i, name in enumerate(files, 1)))


def _beyond(path: Path, table: Any, params: tuple[Param, ...]) -> Beyond:
    """The page beyond the lecture explains some of the lesson's own parameters (never the
    camera's or the canvas's) and some values of others, never their defaults: the
    defaults are the lecture's."""
    if not isinstance(table, dict):
        raise LessonError(path, "beyond", "must be a table: template, params, choices")
    _known_fields(path, "beyond.", table, BEYOND_FIELDS)
    template = _file(path, "beyond.template", table.get("template"), TEMPLATES_DIR, ".html")
    by_name = {param.name: param for param in params}
    names, choices = table.get("params", []), table.get("choices", {})
    if not isinstance(names, list) or not isinstance(choices, dict) or not names + list(choices):
        raise LessonError(path, "beyond", "must name the `params` its page explains, or some `choices` of others")
    for index, name in enumerate(names, start=1):
        if name not in by_name:
            raise LessonError(path, f"beyond.params[{index}]", f"{name!r} is not one of the lesson's parameters")
    for name, values in choices.items():
        where = f"beyond.choices.{name}"
        param = by_name.get(name)
        if param is None or param.type != "choice" or name in names:
            raise LessonError(path, where, "must be a choice parameter of the lesson not in beyond.params")
        if not isinstance(values, list) or not values or not all(value in param.choices for value in values):
            raise LessonError(path, where, f"must list some of {', '.join(param.choices)}")
        if param.default in values:
            raise LessonError(path, where, f"{param.default!r} is the default: the lecture's")
    return Beyond(template, tuple(names), {name: tuple(values) for name, values in choices.items()})


def _bench(path: Path, table: Any, params: dict[str, Param]) -> Bench:
    if not isinstance(table, dict):
        raise LessonError(path, "bench", "needs a [bench] table with the lesson's `budget`")
    _known_fields(path, "bench.", table, BENCH_FIELDS)
    budget = _budget(path, "bench.budget", table.get("budget"))

    def values(where: str, given: Any) -> dict[str, Any]:
        if not isinstance(given, dict) or not given:
            raise LessonError(path, where, "must be a table of parameter = value")
        for name, value in given.items():
            if name not in params or not params[name].accepts(value):
                raise LessonError(path, f"{where}.{name}", f"{value!r} is not a value of a parameter of the lesson")
        return dict(given)

    def variant(where: str, given: Any) -> Variant:
        if not isinstance(given, dict) or "budget" not in given:
            return Variant(values(where, given))
        rest = {name: value for name, value in given.items() if name != "budget"}
        return Variant(values(where, rest), _budget(path, f"{where}.budget", given["budget"]))

    variants = table.get("variants", [])
    if not isinstance(variants, list):
        raise LessonError(path, "bench.variants", "must be a list of { parameter = value } tables, each with "
                          "an optional budget")
    sweeps = table.get("sweeps", {})
    if not isinstance(sweeps, dict) or not all(isinstance(v, list) and v for v in sweeps.values()):
        raise LessonError(path, "bench.sweeps", "must be a table of parameter = [values]")
    for name, swept in sweeps.items():
        for value in swept:
            values(f"bench.sweeps.{name}", {name: value})
    sizes = table.get("sizes", [])
    if not isinstance(sizes, list) or not all(isinstance(s, int) and 16 <= s <= 4096 for s in sizes):
        raise LessonError(path, "bench.sizes", "must list canvas sides in pixels, 16 to 4096")
    return Bench(
        budget=budget,
        variants=tuple(variant(f"bench.variants[{i}]", v) for i, v in enumerate(variants, start=1)),
        sweeps={name: tuple(swept) for name, swept in sweeps.items()},
        sweep_with=values("bench.sweep_with", table["sweep_with"]) if "sweep_with" in table else {},
        sizes=tuple(sizes),
    )


def _budget(path: Path, where: str, budget: Any) -> float:
    if isinstance(budget, bool) or not isinstance(budget, int | float) or budget < 1:
        raise LessonError(path, where, "must be a number ≥ 1: the time per frame over one plain pass's")
    return budget


def _messages(path: Path, demo: Demo, params: tuple[Param, ...]) -> None:
    """Every text the lesson's page shows is in the catalog, so no page fails on a key."""
    needed = [demo.title_key, demo.summary_key, demo.canvas_key]
    if demo.beyond is not None:
        needed += [demo.beyond_title_key, demo.beyond_summary_key]
    for param in params:
        needed += [param.label_key, *(param.choice_key(choice) for choice in param.choices)]
    catalog = load_catalog()
    missing = [key for key in needed if key not in catalog]
    if missing:
        raise LessonError(path, None, f"server/messages.toml has no [{missing[0]}]"
                                      + (f" (nor {len(missing) - 1} more)" if len(missing) > 1 else ""))
