"""The exercises: one folder per exercise in web/exercises/, checked at start-up.

A folder holds `exercise.toml` (title and statement in Spanish and English, the
lesson it builds on, the lesson's shader file that the student rewrites, the
grading configurations and the pass mark), the starter shader with its TODOs, the
solution (`solution.frag` or `solution.vert`, read by the grader only: see
server/static.py) and the plausible wrong answers the score is calibrated on.
Loading makes the folder and the solution private to the server's own user (the
grader's browser runs as another: tools/browser.py).

A mistake in any folder stops the server with a message that names the file and
the field (ExerciseError), so a class never meets a broken exercise.
"""

from __future__ import annotations

import logging
import os
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from server.catalog import DEMOS_BY_SLUG, Param
from server.i18n import LANGUAGES
from server.static import WEB_DIR

EXERCISES_DIR = WEB_DIR / "exercises"
METADATA = "exercise.toml"
EXERCISE_ID = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")
SHADER_SUFFIXES = (".frag", ".vert")
MIN_CONFIGS = 3  # one image could be hard-coded; three cameras or lights cannot
MIN_WRONG_ANSWERS = 2
GRADING_SIZES = range(64, 513)

log = logging.getLogger(__name__)


class ExerciseError(ValueError):
    """An exercise folder the server refuses: `file: field «name»: what is wrong`."""

    def __init__(self, path: Path, field: str | None, problem: str):
        shown = path.relative_to(WEB_DIR.parent) if path.is_relative_to(WEB_DIR.parent) else path
        where = f"{shown}" + (f": field «{field}»" if field else "")
        super().__init__(f"{where}: {problem}")


@dataclass(frozen=True)
class Exercise:
    id: str
    folder: Path
    lesson: str  # a built lesson's slug
    shader: str  # the lesson's file the student rewrites, e.g. "shaders/phong.frag"
    title: dict[str, str]
    statement: dict[str, str]
    starter: Path
    solution: Path
    wrong: tuple[Path, ...]
    configs: tuple[dict[str, Any], ...]  # lesson parameters, one image each
    pass_mark: int  # 1..99, out of 100
    size: tuple[int, int]  # the grading canvas

    def starter_source(self) -> str:
        return self.starter.read_text(encoding="utf-8")

    def solution_source(self) -> str:
        return self.solution.read_text(encoding="utf-8")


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


def _param_value(param: Param, value: Any) -> Any:
    """The value if it is valid for the lesson parameter (as the page would accept it), else None."""
    if param.type == "bool":
        return value if isinstance(value, bool) else None
    if param.type == "choice":
        return value if value in param.choices else None
    if param.type in ("number", "int") and isinstance(value, int | float) and not isinstance(value, bool):
        if param.type == "int" and not float(value).is_integer():
            return None
        return value if param.minimum <= value <= param.maximum else None
    return None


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
            if _param_value(params[name], value) is None:
                raise ExerciseError(path, f"configs[{index}].{name}", f"{value!r} is not a valid value")
        checked.append(dict(config))
    if len({tuple(sorted(config.items())) for config in checked}) < len(checked):
        raise ExerciseError(path, "configs", "two configurations are the same")
    return tuple(checked)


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
    suffix = Path(shader).suffix
    starter = _file(path, folder, "starter", data.get("starter"))
    solution = _file(path, folder, "solution", data.get("solution"))
    if solution.name != f"solution{suffix}" or starter.suffix != suffix:
        raise ExerciseError(path, "solution", f"the starter and solution{suffix} must be {suffix} files like {shader}")
    wrong = data.get("wrong")
    if not isinstance(wrong, list) or len(wrong) < MIN_WRONG_ANSWERS:
        raise ExerciseError(path, "wrong", f"needs at least {MIN_WRONG_ANSWERS} plausible wrong answers (file names)")
    pass_mark = data.get("pass_mark")
    if not isinstance(pass_mark, int) or isinstance(pass_mark, bool) or not 1 <= pass_mark <= 99:
        raise ExerciseError(path, "pass_mark", f"must be an integer from 1 to 99, not {pass_mark!r}")
    size = data.get("size", [256, 256])
    if not (isinstance(size, list) and len(size) == 2 and all(isinstance(s, int) and s in GRADING_SIZES for s in size)):
        raise ExerciseError(path, "size", f"must be [width, height] in pixels, each from 64 to 512, not {size!r}")
    return Exercise(
        id=folder.name,
        folder=folder,
        lesson=lesson,
        shader=shader,
        title=_languages(path, data, "title"),
        statement=_languages(path, data, "statement"),
        starter=starter,
        solution=solution,
        wrong=tuple(_file(path, folder, f"wrong[{i}]", name) for i, name in enumerate(wrong, start=1)),
        configs=_configs(path, data, lesson),
        pass_mark=pass_mark,
        size=(size[0], size[1]),
    )


def load_exercises(directory: Path | None = None) -> dict[str, Exercise]:
    """Every exercise, by id, in folder order; raises ExerciseError on the first bad one.
    REALISMO_EXERCISES names another folder (to try out exercises before adding them)."""
    directory = directory or Path(os.environ.get("REALISMO_EXERCISES", EXERCISES_DIR))
    if not directory.is_dir():
        return {}
    folders = sorted(path for path in directory.iterdir() if path.is_dir() and not path.name.startswith("."))
    exercises = {folder.name: load_exercise(folder) for folder in folders}
    for exercise in exercises.values():
        _make_private(exercise)
    return exercises


def _make_private(exercise: Exercise) -> None:
    """The folder 0700 (its wrong answers are near-solutions) and the solution 0600, where a
    checkout gives 0755 and 0644: the grader reads the solution and hands the page only
    its source, so the browser's user (tools/browser.py) needs to open none of these."""
    for path, mode in ((exercise.folder, 0o700), (exercise.solution, 0o600)):
        if path.stat().st_mode & 0o077:
            try:
                path.chmod(mode)
            except OSError as error:  # not our file, or a read-only checkout: the server still works
                log.warning("%s stays readable by other users: %s", path, error)

