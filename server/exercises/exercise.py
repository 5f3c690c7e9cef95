"""The exercises: one folder per exercise in web/exercises/, checked at start-up.

A folder holds `exercise.toml` (title and statement in Spanish and English, the
lesson it builds on, the lesson's shader file that the student rewrites, the
uniforms that reach it, the grading configurations, the ranges of the hidden one
and the pass mark), the starter shader with its TODOs, the solution
(`solution.frag` or `solution.vert`, read by the grader only: see server/site/static.py)
and the known answers the score is calibrated on: wrong ones as students write them,
and correct rewrites, each saying what it is in a `// Wrong: …` or `// Right: …` line.
Loading makes the folder and the solution private to the server's own user (the
grader's browser runs as another: server/grading/browser.py).

A mistake in any folder stops the server with a message that names the file and
the field (ExerciseError), so a class never meets a broken exercise.
"""

from __future__ import annotations

import hashlib
import logging
import random
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from server.exercises import secrecy
from server.lessons.catalog import DEMOS_BY_SLUG, Param
from server.site.i18n import LANGUAGES
from server.site.paths import WEB_DIR
from server.site.settings import load_settings

EXERCISES_DIR = WEB_DIR / "exercises"
METADATA = "exercise.toml"
EXERCISE_ID = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")
SHADER_SUFFIXES = (".frag", ".vert")
MIN_CONFIGS = 3  # one image could be hard-coded; three cameras or lights cannot
MIN_WRONG_ANSWERS = 8
MIN_RIGHT_ANSWERS = 2
# Each known answer says, in its first comment line after #version, what it gets wrong
# (or how it differs from the solution and still is right): `check` prints it.
VERDICT_LINE = {"wrong": re.compile(r"^// Wrong: (.+)$", re.M), "right": re.compile(r"^// Right: (.+)$", re.M)}
GRADING_SIZES = range(64, 513)
DEFAULT_HIDDEN_DRAWS = 2  # a grading's hidden configurations, unless [[hidden.draw]] tables say otherwise
KINDS = ("guided", "open")  # an open exercise's answer must be nowhere the site serves (server/exercises/secrecy.py)
DEFAULT_POINTS = 10  # the Spanish university's scale: a grade out of 10
IDENTIFIER = re.compile(r"[A-Za-z_]\w*")
INFO_PATH = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*")
INCLUDE = re.compile(r'^[ \t]*// #include "([\w.-]+)"[ \t]*$', re.M)  # as web/js/core/program.js reads it
UNIFORM = re.compile(r"^\s*uniform\s+(?:(?:lowp|mediump|highp)\s+)?\w+\s+(\w+)", re.M)

log = logging.getLogger(__name__)


class ExerciseError(ValueError):
    """An exercise folder the server refuses: `file: field «name»: what is wrong`."""

    def __init__(self, path: Path, field: str | None, problem: str):
        shown = path.relative_to(WEB_DIR.parent) if path.is_relative_to(WEB_DIR.parent) else path
        where = f"{shown}" + (f": field «{field}»" if field else "")
        super().__init__(f"{where}: {problem}")


@dataclass(frozen=True)
class Hidden:
    """Ranges of lesson parameters (a number's or int's (low, high), a choice's options)
    and canvas sizes: each grading draws one configuration for each of `draws` (each draw's
    ranges: the [hidden] table's, with its [[hidden.draw]] table's in place of some), at
    one of the sizes, seeded by the submission's id, so that they are not known before the
    submission. Together the draws hold every value the listed configurations show
    (checked when the exercise is loaded), and the sizes include larger ones than the
    listed and other shapes, so that no answer fitted to what the page shows meets only
    what it fitted. A draw of its own aims where a mistake shows (the stencil method's
    scene, for a clip tested on the wrong point), which random draws may seldom meet."""

    draws: tuple[dict[str, tuple], ...]
    params: dict[str, Param]
    sizes: tuple[tuple[int, int], ...]

    def draw(self, seed: str, index: int = 0) -> tuple[dict[str, Any], tuple[int, int]]:
        generator = random.Random(hashlib.sha256(seed.encode()).digest())
        config: dict[str, Any] = {}
        for name, bounds in sorted(self.draws[index].items()):
            param = self.params[name]
            if param.type in ("number", "int"):
                steps = round((bounds[1] - bounds[0]) / param.step)
                value = bounds[0] + generator.randint(0, steps) * param.step
                config[name] = int(round(value)) if param.type == "int" else round(value, 6)
            else:
                config[name] = generator.choice(bounds)
        return config, generator.choice(self.sizes)

    def covers(self, name: str, value: Any) -> bool:
        """Whether some draw may give `name` the value `value`."""
        for ranges in self.draws:
            bounds = ranges.get(name)
            if bounds is None:
                continue
            if self.params[name].type in ("number", "int"):
                if bounds[0] - 1e-9 <= value <= bounds[1] + 1e-9:
                    return True
            elif value in bounds:
                return True
        return False


@dataclass(frozen=True)
class Exercise:
    id: str
    kind: str  # "guided": its answer is in the lesson's listing; "open": nowhere on the site
    folder: Path
    lesson: str  # a built lesson's slug
    shader: str  # the lesson's file the student rewrites, e.g. "shaders/phong.frag"
    title: dict[str, str]
    statement: dict[str, str]
    starter: Path
    solution: Path
    wrong: tuple[Path, ...]  # plausible wrong answers, as students write them: each must fail
    right: tuple[Path, ...]  # correct rewrites, other than the solution: each must pass
    configs: tuple[dict[str, Any], ...]  # lesson parameters, one image each
    pass_mark: int  # 1..99, out of 100
    points: float  # the exercise's scale in the LMS: a score of 100 is this many points
    size: tuple[int, int]  # the grading canvas
    # What reaches the student's shader: the lesson's uniforms of these names (a struct's
    # name stands for its fields), and the exercise's own, name → path in the lesson's info().
    lesson_uniforms: tuple[str, ...]
    given_uniforms: dict[str, str]
    hidden: Hidden  # the configuration drawn at random for every submission

    def starter_source(self) -> str:
        return self.starter.read_text(encoding="utf-8")

    def solution_source(self) -> str:
        return self.solution.read_text(encoding="utf-8")

    def uniforms(self) -> dict[str, Any]:
        """As the demo contract's useShader({ uniforms }) takes them (web/js/exerciseBinding.js)."""
        return {"lesson": list(self.lesson_uniforms), "given": dict(self.given_uniforms)}

    def hidden_draw(self, seed: str, index: int = 0) -> tuple[dict[str, Any], tuple[int, int]]:
        """The hidden draw `index`'s configuration and canvas size for `seed`."""
        return self.hidden.draw(seed, index)


def _languages(path: Path, data: dict, field: str) -> dict[str, str]:
    value = data.get(field)
    if not isinstance(value, dict):
        raise ExerciseError(path, field, f"must be a table with {' and '.join(LANGUAGES)} texts")
    for lang in LANGUAGES:
        if not isinstance(value.get(lang), str) or not value[lang].strip():
            raise ExerciseError(path, f"{field}.{lang}", "is missing or empty")
    return {lang: value[lang].strip() for lang in LANGUAGES}


def _file(path: Path, folder: Path, field: str, name: Any) -> Path:
    if not isinstance(name, str) or "/" in name or name.startswith("."):
        raise ExerciseError(path, field, f"must be the name of a file in {folder.name}/, not {name!r}")
    file = folder / name
    if not file.is_file():
        raise ExerciseError(path, field, f"names {name}, which is not in {folder.name}/")
    return file


def _answers(path: Path, folder: Path, data: dict, field: str, least: int, suffix: str) -> tuple[Path, ...]:
    names = data.get(field, [])
    if not isinstance(names, list) or len(names) < least:
        raise ExerciseError(path, field, f"needs at least {least} {field} answers (file names)")
    files = tuple(_file(path, folder, f"{field}[{i}]", name) for i, name in enumerate(names, start=1))
    for file in files:
        if file.suffix != suffix or not VERDICT_LINE[field].search(file.read_text(encoding="utf-8")):
            raise ExerciseError(path, field, f"{file.name} must be a {suffix} file with a line "
                                             f"«// {field.capitalize()}: …» saying what it is")
    return files


def verdict(answer: Path) -> str:
    """What a known answer gets wrong, or why it is right: its «// Wrong: …» or «// Right: …» line."""
    text = answer.read_text(encoding="utf-8")
    found = VERDICT_LINE["wrong"].search(text) or VERDICT_LINE["right"].search(text)
    return found.group(1) if found else ""


def _configs(path: Path, data: dict, lesson: str) -> tuple[dict[str, Any], ...]:
    configs = data.get("configs")
    if not isinstance(configs, list) or len(configs) < MIN_CONFIGS:
        raise ExerciseError(path, "configs", f"needs at least {MIN_CONFIGS} [[configs]] tables")
    params = {param.name: param for param in DEMOS_BY_SLUG[lesson].params}
    checked = []
    for index, config in enumerate(configs, start=1):
        if not isinstance(config, dict):
            raise ExerciseError(path, f"configs[{index}]", "must be a table of lesson parameters")
        for name, value in config.items():
            if name in ("width", "height"):
                raise ExerciseError(path, f"configs[{index}].{name}", "is set by the grader (field «size»)")
            if name not in params:
                raise ExerciseError(path, f"configs[{index}].{name}", f"is not a parameter of the lesson «{lesson}»")
            if not params[name].accepts(value):
                raise ExerciseError(path, f"configs[{index}].{name}", f"{value!r} is not a valid value")
        checked.append(dict(config))
    if len({tuple(sorted(config.items())) for config in checked}) < len(checked):
        raise ExerciseError(path, "configs", "two configurations are the same")
    return tuple(checked)


def declared_uniforms(source: str, shader_folder: Path) -> set[str]:
    """The names of the uniforms a shader declares, its included files' too."""
    names = set(UNIFORM.findall(source))
    for included in INCLUDE.findall(source):
        file = shader_folder / included
        if file.is_file():
            names |= set(UNIFORM.findall(file.read_text(encoding="utf-8")))
    return names


def _uniforms(path: Path, data: dict, starter: Path, shader: str) -> tuple[tuple[str, ...], dict[str, str]]:
    lesson = data.get("lesson_uniforms")
    if not isinstance(lesson, list) or not lesson or not all(isinstance(n, str) and IDENTIFIER.fullmatch(n) for n in lesson):
        raise ExerciseError(path, "lesson_uniforms", "must list the names of the lesson's uniforms the shader receives")
    given = data.get("uniforms", {})
    if not isinstance(given, dict) or not all(isinstance(v, str) and INFO_PATH.fullmatch(v) for v in given.values()):
        raise ExerciseError(path, "uniforms", "must be a table of uniform name = \"path.in.the.lesson's.info\"")
    declared = declared_uniforms(starter.read_text(encoding="utf-8"), (WEB_DIR / shader).parent)
    for field, names in (("lesson_uniforms", lesson), ("uniforms", list(given))):
        for name in names:
            if name not in declared:
                raise ExerciseError(path, f"{field}.{name}", f"is not a uniform that {starter.name} declares")
    missing = declared - set(lesson) - set(given)
    if missing:
        raise ExerciseError(path, "lesson_uniforms", f"{starter.name} declares {', '.join(sorted(missing))}, "
                                                     "which neither the lesson nor the exercise gives")
    if set(lesson) & set(given):
        raise ExerciseError(path, "uniforms", f"{', '.join(sorted(set(lesson) & set(given)))} given twice")
    return tuple(lesson), dict(given)


def _hidden(path: Path, data: dict, lesson: str, size: tuple[int, int], configs: tuple[dict, ...]) -> Hidden:
    table = data.get("hidden")
    if not isinstance(table, dict):
        raise ExerciseError(path, "hidden", "needs a [hidden] table: the random configurations' ranges and sizes")
    table = dict(table)
    sizes = table.pop("sizes", None)
    if not isinstance(sizes, list) or len(sizes) < 2:
        raise ExerciseError(path, "hidden.sizes", f"must list two canvas sizes or more, not {sizes!r}")
    sizes = tuple(_size(path, f"hidden.sizes[{index}]", value) for index, value in enumerate(sizes, start=1))
    if not any(width > size[0] and height > size[1] for width, height in sizes):
        raise ExerciseError(path, "hidden.sizes", f"needs a size larger than «size» ({size[0]}×{size[1]}) both ways")
    if not any(width * size[1] != height * size[0] for width, height in sizes):
        raise ExerciseError(path, "hidden.sizes", f"needs a size of another shape than «size» ({size[0]}×{size[1]})")
    params = {param.name: param for param in DEMOS_BY_SLUG[lesson].params}
    own = table.pop("draw", [{}] * DEFAULT_HIDDEN_DRAWS)
    if not isinstance(own, list) or len(own) < 2 or not all(isinstance(draw, dict) for draw in own):
        raise ExerciseError(path, "hidden.draw", "must be two [[hidden.draw]] tables or more (or none: two draws)")
    ranges = _ranges(path, "hidden", table, params, lesson)
    if not ranges:
        raise ExerciseError(path, "hidden", "must give the range of at least one parameter")
    draws = tuple({**ranges, **_ranges(path, f"hidden.draw[{index}]", draw, params, lesson)}
                  for index, draw in enumerate(own, start=1))
    hidden = Hidden(draws=draws, params=params, sizes=sizes)
    # Every value the listed configurations show: those they set, and the default of a
    # parameter that others set.
    varied = {name for config in configs for name in config}
    for index, config in enumerate(configs, start=1):
        for name in sorted(varied):
            value = config.get(name, params[name].default)
            if not hidden.covers(name, value):
                raise ExerciseError(path, f"hidden.{name}", f"must hold configs[{index}]'s {name} = {value!r}: the "
                                                           "hidden draws cover every value the listed ones show")
    return hidden


def _ranges(path: Path, where: str, table: dict, params: dict[str, Param], lesson: str) -> dict[str, tuple]:
    ranges: dict[str, tuple] = {}
    for name, bounds in table.items():
        field = f"{where}.{name}"
        param = params.get(name)
        if param is None or name in ("width", "height"):
            raise ExerciseError(path, field, f"is not a parameter of the lesson «{lesson}» the grader may set")
        if not isinstance(bounds, list) or not bounds or not all(param.accepts(value) for value in bounds):
            raise ExerciseError(path, field, f"must list valid values of {name}, not {bounds!r}")
        if param.type in ("number", "int"):
            steps = (bounds[-1] - bounds[0]) / param.step if len(bounds) == 2 else -1
            if steps < 0 or abs(steps - round(steps)) > 1e-6:
                raise ExerciseError(path, field, f"must be [low, high] (low = high pins it), a whole number of "
                                                 f"steps ({param.step}) apart")
        ranges[name] = tuple(bounds)
    return ranges


def _size(path: Path, field: str, size: Any) -> tuple[int, int]:
    if not (isinstance(size, list) and len(size) == 2 and all(isinstance(s, int) and s in GRADING_SIZES for s in size)):
        raise ExerciseError(path, field, f"must be [width, height] in pixels, each from 64 to 512, not {size!r}")
    return size[0], size[1]


def load_exercise(folder: Path) -> Exercise:
    path = folder / METADATA
    if not EXERCISE_ID.fullmatch(folder.name):
        raise ExerciseError(folder, None, "an exercise folder's name is lower-case words joined by «-»")
    if not path.is_file():
        raise ExerciseError(folder, None, f"has no {METADATA}")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise ExerciseError(path, None, f"is not valid TOML: {error}") from None
    lesson = data.get("lesson")
    if lesson not in DEMOS_BY_SLUG or not DEMOS_BY_SLUG[lesson].built:
        built = ", ".join(slug for slug, demo in DEMOS_BY_SLUG.items() if demo.built)
        raise ExerciseError(path, "lesson", f"must be one of the built lessons ({built}), not {lesson!r}")
    shader = data.get("shader")
    if not isinstance(shader, str) or not shader.startswith("shaders/") or not shader.endswith(SHADER_SUFFIXES):
        raise ExerciseError(path, "shader", f"must name a lesson shader such as «shaders/phong.frag», not {shader!r}")
    if not (WEB_DIR / shader).is_file() or ".." in shader:
        raise ExerciseError(path, "shader", f"names {shader}, which is not in web/shaders/")
    if shader not in DEMOS_BY_SLUG[lesson].shaders:
        raise ExerciseError(path, "shader", f"names {shader}, which the lesson «{lesson}» does not use "
                                            "(its manifest's «shaders»)")
    suffix = Path(shader).suffix
    starter = _file(path, folder, "starter", data.get("starter"))
    solution = _file(path, folder, "solution", data.get("solution"))
    if solution.name != f"solution{suffix}" or starter.suffix != suffix:
        raise ExerciseError(path, "solution", f"the starter and solution{suffix} must be {suffix} files like {shader}")
    pass_mark = data.get("pass_mark")
    if not isinstance(pass_mark, int) or isinstance(pass_mark, bool) or not 1 <= pass_mark <= 99:
        raise ExerciseError(path, "pass_mark", f"must be an integer from 1 to 99, not {pass_mark!r}")
    points = data.get("points", DEFAULT_POINTS)
    if not isinstance(points, (int, float)) or isinstance(points, bool) or not 0 < points <= 100:
        raise ExerciseError(path, "points", f"must be a number of points above 0 and at most 100, not {points!r}")
    size = _size(path, "size", data.get("size", [256, 256]))
    configs = _configs(path, data, lesson)
    hidden = _hidden(path, data, lesson, size, configs)
    lesson_uniforms, given_uniforms = _uniforms(path, data, starter, shader)
    kind = data.get("kind")
    if kind not in KINDS:
        raise ExerciseError(path, "kind", f"must be one of {', '.join(KINDS)}, not {kind!r}")
    return Exercise(
        id=folder.name,
        kind=kind,
        folder=folder,
        lesson=lesson,
        shader=shader,
        title=_languages(path, data, "title"),
        statement=_languages(path, data, "statement"),
        starter=starter,
        solution=solution,
        wrong=_answers(path, folder, data, "wrong", MIN_WRONG_ANSWERS, suffix),
        right=_answers(path, folder, data, "right", MIN_RIGHT_ANSWERS, suffix),
        configs=configs,
        pass_mark=pass_mark,
        points=float(points),
        size=size,
        lesson_uniforms=lesson_uniforms,
        given_uniforms=given_uniforms,
        hidden=hidden,
    )


def load_exercises(directory: Path | None = None) -> dict[str, Exercise]:
    """Every exercise, by id, in folder order; raises ExerciseError on the first bad one.
    REALISMO_EXERCISES names another folder (to try out exercises before adding them)."""
    directory = directory or load_settings().exercises or EXERCISES_DIR
    if not directory.is_dir():
        return {}
    folders = sorted(path for path in directory.iterdir() if path.is_dir() and not path.name.startswith("."))
    exercises = {folder.name: load_exercise(folder) for folder in folders}
    _refuse_leaked_answers(exercises, directory)
    for exercise in exercises.values():
        _make_private(exercise)
    return exercises


def _refuse_leaked_answers(exercises: dict[str, Exercise], directory: Path) -> None:
    """An open exercise whose answer (a line of its solution not in its starter) the site
    serves somewhere: in a lesson's file, a page, a message, or an exercise page."""
    opened = [exercise for exercise in exercises.values() if exercise.kind == "open"]
    if not opened:
        return
    pages = [(f"/exercises/{other.id} ({part})", text) for other in exercises.values()
             for part, text in (("starter", other.starter_source()), *((f"statement.{lang}", statement)
                                                                      for lang, statement in other.statement.items()))]
    texts = secrecy.served_texts(directory, pages)
    for exercise in opened:
        found = secrecy.leaks(exercise.solution_source(), exercise.starter_source(), texts)
        if found:
            where = "; ".join(f"«{leak.line}» in {leak.where}" for leak in found[:5])
            raise ExerciseError(exercise.folder / METADATA, "solution", f"an open exercise's answer is on the site: "
                                                                        f"{where}")


def _make_private(exercise: Exercise) -> None:
    """The folder 0700 (its wrong answers are near-solutions) and the solution 0600, where a
    checkout gives 0755 and 0644: the grader reads the solution and hands the page only
    its source, so the browser's user (server/grading/browser.py) needs to open none of these."""
    for path, mode in ((exercise.folder, 0o700), (exercise.solution, 0o600)):
        if path.stat().st_mode & 0o077:
            try:
                path.chmod(mode)
            except OSError as error:  # not our file, or a read-only checkout: the server still works
                log.warning("%s stays readable by other users: %s", path, error)

