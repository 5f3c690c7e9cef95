"""No quiz item answers another on the same page: an open item that asks a choice item's
question again, with a model answer holding the choice's right option, gives it away to
whoever reads the page in order (and an answer seen after one item would answer the next).

Two items are compared by their key terms: the words of four letters or more, without
accents, cut to their first six letters (so that «sombra» and «sombras» count as one),
minus the commonest words of both languages."""

from __future__ import annotations

import html
import itertools
import re
import unicodedata

import pytest

from server.quizzes.quiz import Item, load_quizzes
from server.site.i18n import LANGUAGES

QUIZZES = load_quizzes()
STEM = 6
COMMON = set("""
para como pero porque cuando donde desde hasta sobre entre tiene tienen este esta estos estas
cada todo toda todos todas otro otra otros otras mismo misma solo tambien nada algo muy menos
siempre nunca ahora unos unas hace hacer hacen puede pueden ademas esta estan
with that this from into than then they them their there these those what which when where
while would could should have does each every other only also just more most less much such
same both over under about after before because between through
""".split())
SAME_QUESTION = 0.5  # of the shorter question's key terms
GIVEN_AWAY = 0.5     # of the right option's key terms...
AT_LEAST = 3         # ...and at least this many: an option of two words is no giveaway


def key_terms(text: str) -> set[str]:
    text = html.unescape(re.sub(r"<[^>]+>", " ", text)).lower()
    text = "".join(c for c in unicodedata.normalize("NFD", text) if unicodedata.category(c) != "Mn")
    return {word[:STEM] for word in re.findall(r"[a-z0-9_]+", text) if len(word) >= 4 and word not in COMMON}


def answer(item: Item, lang: str) -> str:
    """What the student is told is right: a choice's right option, an open item's model answer."""
    if item.kind == "choice":
        return next(option.text[lang] for option in item.options if option.correct)
    return item.model_answer[lang]


def gives_away(reader: Item, choice: Item, lang: str) -> bool:
    """`reader` asks `choice`'s question again and holds its right option."""
    asked, asked_again = key_terms(choice.question[lang]), key_terms(reader.question[lang])
    right = key_terms(answer(choice, lang))
    held = right & key_terms(reader.question[lang] + " " + answer(reader, lang))
    return (len(asked & asked_again) >= SAME_QUESTION * min(len(asked), len(asked_again))
            and len(held) >= max(AT_LEAST, GIVEN_AWAY * len(right)))


def giveaways(items: tuple[Item, ...], lang: str) -> list[tuple[str, str]]:
    return [(reader.id, choice.id) for reader, choice in itertools.permutations(items, 2)
            if choice.kind == "choice" and gives_away(reader, choice, lang)]


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("lesson", list(QUIZZES))
def test_no_item_answers_another_on_its_page(lesson, lang):
    assert giveaways(QUIZZES[lesson].items, lang) == []


def test_the_check_finds_an_open_item_that_repeats_a_choice():
    """The transparency quiz once asked the lecture's first «Cuestión» twice: as a choice,
    and as an open item whose model answer was the right option word for word."""
    choice = QUIZZES["transparency"].item("over-two-colours")
    right = answer(choice, "es")
    repeated = Item(id="over-colours-check", kind="open", source="lesson", question=choice.question,
                    options=(), explanation=None,
                    model_answer={"es": f"{right} Compruébalo: haz clic en un píxel del cubo verde.",
                                  "en": f"{answer(choice, 'en')} Check it: click a pixel of the green cube."})
    assert giveaways((choice, repeated), "es") == [("over-colours-check", "over-two-colours")]
    # The same question, answered with other words, is not a giveaway; nor another question.
    reworded = Item(**{**repeated.__dict__, "model_answer": {"es": "Mira el operador over.", "en": "See over."}})
    assert giveaways((choice, reworded), "es") == []


def test_the_check_finds_an_open_item_that_lists_the_options_and_names_the_right_one():
    """«(a) …; (b) …» in the question and «(b)» in the answer: the options' words are held."""
    choice = QUIZZES["transparency"].item("fragment-alpha")
    listed = " ".join(f"({option.id}) {option.text['es']}" for option in choice.options)
    repeated = Item(id="stage", kind="open", source="lesson",
                    question={"es": f"{choice.question['es']} {listed}", "en": "-"},
                    options=(), explanation=None, model_answer={"es": f"({choice.right}).", "en": "-"})
    assert giveaways((choice, repeated), "es") == [("stage", "fragment-alpha")]


def test_key_terms_fold_accents_plurals_and_markup():
    assert key_terms("<code>Sombras</code> proyectadas, la sombra proyectada") == {"sombra", "proyec"}
    assert key_terms("Profundidad") == key_terms("profundidades")
