"""The lessons' quizzes: the lecture's «Cuestiones» and each lesson's own questions, one
file per lesson in web/quizzes/<lesson>.toml, checked at start-up.

An item is a `choice` (options, exactly one right, and an explanation) or `open` (a
model answer). The page gets the questions without their answers (`public`); the answer
and its explanation are sent only once the student has answered (`verdict`), and a
class's student's answer is stored, once per question (server/records/quiz_answers.py).
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from server.lessons.catalog import DEMOS_BY_SLUG
from server.site.i18n import LANGUAGES
from server.site.paths import WEB_DIR

QUIZZES_DIR = WEB_DIR / "quizzes"
ITEM_ID = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")
KINDS = ("choice", "open")
SOURCES = ("lecture", "lesson")
MAX_OPEN_ANSWER = 2000  # characters: a paragraph or two


class QuizError(ValueError):
    """A quiz file the server refuses: `file: field «name»: what is wrong`."""

    def __init__(self, path: Path, field: str, problem: str):
        shown = path.relative_to(WEB_DIR.parent) if path.is_relative_to(WEB_DIR.parent) else path
        super().__init__(f"{shown}: field «{field}»: {problem}")


@dataclass(frozen=True)
class Option:
    id: str
    text: dict[str, str]
    correct: bool


@dataclass(frozen=True)
class Item:
    id: str
    kind: str
    source: str  # "lecture" or "lesson"
    question: dict[str, str]
    options: tuple[Option, ...]  # a choice's; none for an open item
    explanation: dict[str, str] | None  # a choice's
    model_answer: dict[str, str] | None  # an open item's

    @property
    def right(self) -> str | None:
        return next((option.id for option in self.options if option.correct), None)

    def public(self, lang: str) -> dict:
        """What the page may hold before the student answers: no answer, no explanation."""
        shown = {"id": self.id, "kind": self.kind, "from": self.source, "question": self.question[lang]}
        if self.kind == "choice":
            shown["options"] = [{"id": option.id, "text": option.text[lang]} for option in self.options]
        return shown

    def verdict(self, lang: str, choice: str | None) -> dict:
        """What the student is told once they have answered."""
        if self.kind == "choice":
            return {"correct": choice == self.right, "right": self.right, "explanation": self.explanation[lang]}
        return {"correct": None, "model_answer": self.model_answer[lang]}


@dataclass(frozen=True)
class Quiz:
    lesson: str
    items: tuple[Item, ...]

    def item(self, item_id: str) -> Item | None:
        return next((item for item in self.items if item.id == item_id), None)


def _texts(path: Path, field: str, value) -> dict[str, str]:
    if not isinstance(value, dict) or not all(isinstance(value.get(lang), str) and value[lang].strip()
                                              for lang in LANGUAGES):
        raise QuizError(path, field, f"must give the text in {' and '.join(LANGUAGES)}")
    return {lang: value[lang] for lang in LANGUAGES}


def _item(path: Path, index: int, data) -> Item:
    field = f"items[{index + 1}]"
    if not isinstance(data, dict):
        raise QuizError(path, field, "must be a table")
    item_id, kind, source = data.get("id"), data.get("kind"), data.get("from")
    if not isinstance(item_id, str) or not ITEM_ID.fullmatch(item_id):
        raise QuizError(path, f"{field}.id", f"must be lowercase words joined by hyphens, not {item_id!r}")
    if kind not in KINDS:
        raise QuizError(path, f"{field}.kind", f"must be one of {', '.join(KINDS)}, not {kind!r}")
    if source not in SOURCES:
        raise QuizError(path, f"{field}.from", f"must be one of {', '.join(SOURCES)}, not {source!r}")
    question = _texts(path, f"{field}.question", data.get("question"))
    if kind == "open":
        if "options" in data or "explanation" in data:
            raise QuizError(path, field, "an open item has a model_answer, not options or an explanation")
        return Item(item_id, kind, source, question, (), None, _texts(path, f"{field}.model_answer",
                                                                         data.get("model_answer")))
    raw = data.get("options")
    if not isinstance(raw, list) or len(raw) < 2:
        raise QuizError(path, f"{field}.options", "a choice needs at least two options")
    options = []
    for number, option in enumerate(raw, 1):
        where = f"{field}.options[{number}]"
        option_id = option.get("id") if isinstance(option, dict) else None
        if not isinstance(option_id, str) or not ITEM_ID.fullmatch(option_id):
            raise QuizError(path, f"{where}.id", f"must be a short lowercase id, not {option_id!r}")
        correct = option.get("correct", False)
        if not isinstance(correct, bool):
            raise QuizError(path, f"{where}.correct", "must be true (or left out)")
        options.append(Option(option_id, _texts(path, f"{where}.text", option.get("text")), correct))
    if len({option.id for option in options}) != len(options):
        raise QuizError(path, f"{field}.options", "two options have the same id")
    if sum(option.correct for option in options) != 1:
        raise QuizError(path, f"{field}.options", "exactly one option must be correct = true")
    explanation = _texts(path, f"{field}.explanation", data.get("explanation"))
    return Item(item_id, kind, source, question, tuple(options), explanation, None)


def load_quiz(path: Path) -> Quiz:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as error:
        raise QuizError(path, "(file)", f"is not valid TOML: {error}") from None
    lesson = data.get("lesson")
    if lesson != path.stem or lesson not in DEMOS_BY_SLUG:
        raise QuizError(path, "lesson", f"must be the lesson whose slug names the file ({path.stem}), not {lesson!r}")
    items = data.get("items")
    if not isinstance(items, list) or not items:
        raise QuizError(path, "items", "a quiz needs at least one [[items]]")
    loaded = tuple(_item(path, index, item) for index, item in enumerate(items))
    if len({item.id for item in loaded}) != len(loaded):
        raise QuizError(path, "items", "two items have the same id")
    return Quiz(lesson, loaded)


def load_quizzes(directory: Path = QUIZZES_DIR) -> dict[str, Quiz]:
    """Every lesson's quiz, by lesson, in the lessons' order; raises QuizError on the first bad one."""
    found = {path.stem: load_quiz(path) for path in sorted(directory.glob("*.toml"))} if directory.is_dir() else {}
    return {slug: found[slug] for slug in DEMOS_BY_SLUG if slug in found}
