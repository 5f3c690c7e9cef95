"""The lessons' quizzes, checked on the server: no answer or explanation in any page or API
answer before the student has answered; an answer stored once per student and question
(answering again replaces it), and counted on the dashboard; 422 for a choice the item
does not have; malformed quiz files refused by name and field."""

from __future__ import annotations

import html
import json
import re
import shutil
from datetime import datetime, timezone

import pytest

from server.exercises.secrecy import normalized
from server.quizzes.quiz import QUIZZES_DIR, QuizError, load_quizzes
from server.records import quiz_answers
from server.site.i18n import LANGUAGES
from server.site.script_messages import script_keys
from tests.classroom.test_class_submissions import a_class, as_instructor, as_student, one_student, site  # noqa: F401
from tests.records.test_database import engine, postgres_url  # noqa: F401 (fixtures: both engines)

QUIZZES = load_quizzes()


def _shown(text: str) -> str:
    """A text as a reader finds it on a page: tags gone, entities read, spaces as one."""
    return normalized(html.unescape(re.sub(r"<[^>]+>", " ", text)))


def _answers(lang: str) -> list[str]:
    """Every explanation and model answer, in `lang`, as they would be read."""
    return [_shown(text[lang]) for quiz in QUIZZES.values() for item in quiz.items
            for text in (item.explanation, item.model_answer) if text]


def test_every_lesson_has_a_quiz_with_a_choice_and_the_lectures_questions():
    assert list(QUIZZES) == ["transparency", "projective-shadows", "shadow-mapping", "mirrors", "ssao"]
    for quiz in QUIZZES.values():
        assert any(item.kind == "choice" for item in quiz.items), quiz.lesson
    lecture = [item.id for quiz in QUIZZES.values() for item in quiz.items if item.source == "lecture"]
    assert len(lecture) == 6  # the three «Cuestiones» blocks, two questions each


def test_no_answer_is_in_a_page_or_the_api_before_the_student_answers(site):
    client, _ = site
    for lang in LANGUAGES:
        answers = _answers(lang)
        for quiz in QUIZZES.values():
            for url in (f"/demos/{quiz.lesson}?lang={lang}", f"/quizzes/{quiz.lesson}?lang={lang}",
                        f"/api/quizzes/{quiz.lesson}?lang={lang}"):
                response = client.get(url)
                assert response.status_code == 200, url
                page = _shown(response.text)  # JSON too: Starlette writes it as UTF-8, unescaped
                found = [answer[:60] for answer in answers if answer in page]
                assert found == [], (url, found)
            public = client.get(f"/api/quizzes/{quiz.lesson}?lang={lang}").json()
            assert all(set(item) <= {"id", "kind", "from", "question", "options"} for item in public["items"])
            assert all(set(option) == {"id", "text"} for item in public["items"] for option in item.get("options", []))


def test_the_answer_comes_only_with_an_answer(site):
    client, _ = site
    item = next(item for item in QUIZZES["transparency"].items if item.kind == "choice")
    wrong = next(option.id for option in item.options if not option.correct)
    told = client.post(f"/api/quizzes/transparency/items/{item.id}/answer", json={"choice": wrong}).json()
    assert told == {"correct": False, "right": item.right, "explanation": item.explanation["es"], "choice": wrong,
                    "kept": False}
    right = client.post(f"/api/quizzes/transparency/items/{item.id}/answer?lang=en", json={"choice": item.right})
    assert right.json()["correct"] is True and right.json()["explanation"] == item.explanation["en"]
    open_item = next(item for item in QUIZZES["transparency"].items if item.kind == "open")
    told = client.post(f"/api/quizzes/transparency/items/{open_item.id}/answer", json={"text": "la de atrás"}).json()
    assert told == {"correct": None, "model_answer": open_item.model_answer["es"], "choice": None, "kept": False}
    # Without JavaScript: the form posts, and the page comes back with the verdict beside the question.
    page = client.post(f"/quizzes/transparency/{item.id}", data={"choice": item.right})
    assert page.status_code == 200 and _shown(item.explanation["es"]) in _shown(page.text)


@pytest.mark.parametrize("body", [{"choice": "z"}, {"choice": ""}, {}, {"text": "a"}, {"choice": 3},
                                  {"choice": "a" * 50}])
def test_a_choice_the_item_does_not_have_is_422(site, body):
    client, _ = site
    item = next(item for item in QUIZZES["mirrors"].items if item.kind == "choice")
    answer = client.post(f"/api/quizzes/mirrors/items/{item.id}/answer", json=body)
    assert answer.status_code == 422, body


def test_unknown_quizzes_and_items_are_404(site):
    client, _ = site
    assert client.post("/api/quizzes/mirrors/items/nope/answer", json={"choice": "a"}).status_code == 404
    assert client.post("/api/quizzes/raytracing/items/x/answer", json={"choice": "a"}).status_code == 404
    assert client.get("/api/quizzes/raytracing").status_code == 404
    assert client.get("/quizzes/raytracing").status_code == 404


def test_a_students_answer_is_stored_once_and_counted_on_the_dashboard(site):
    client, _ = site
    class_id, students = a_class(client, "al1", "al2", "al3")
    item = next(item for item in QUIZZES["shadow-mapping"].items if item.kind == "choice")
    wrong = next(option.id for option in item.options if not option.correct)
    url = f"/api/quizzes/shadow-mapping/items/{item.id}/answer"
    first, second, third = (as_student(client, student, class_id) for student in students)
    assert client.post(url, json={"choice": wrong}, headers=first).json()["kept"] is True
    assert client.post(url, json={"choice": item.right}, headers=first).json()["correct"] is True  # replaces it
    client.post(url, json={"choice": wrong}, headers=second)
    client.post(url, json={"choice": wrong}, headers=third)
    counts = quiz_answers.class_counts(client.app.state.database, class_id, "shadow-mapping")
    assert counts == {item.id: {item.right: 1, wrong: 2}}
    stored = quiz_answers.answers_of(client.app.state.database, students[0], "shadow-mapping")
    assert list(stored) == [item.id] and stored[item.id].choice == item.right
    # A student sees their answer again, with its verdict; the page is theirs alone.
    again = client.get("/api/quizzes/shadow-mapping", headers=first).json()
    assert again["answered"][item.id]["choice"] == item.right and again["answered"][item.id]["correct"] is True
    page = client.get(f"/instructor?class={class_id}", headers=as_instructor(client)).text
    row = re.search(r"<tr><th scope=\"row\">[^<]*</th>\s*<td><ul class=\"quiz-counts\">(.*?)</ul>", page, re.S)
    assert row is not None
    table = page[page.index('id="quiz-counts-shadow-mapping"'):]
    listed = re.search(r"<ul class=\"quiz-counts\">(.*?)</ul>", table, re.S).group(1)
    assert f"{item.right} (la correcta): 1" in listed and f"{wrong}: 2" in listed


def test_a_students_answer_needs_their_token(site):
    client, _ = site
    class_id, (ana,) = a_class(client, "al1")
    item = next(item for item in QUIZZES["ssao"].items if item.kind == "choice")
    headers = as_student(client, ana, class_id)
    refused = client.post(f"/api/quizzes/ssao/items/{item.id}/answer", json={"choice": item.right},
                          headers={"cookie": headers["cookie"]})
    assert refused.status_code == 403
    assert quiz_answers.answers_of(client.app.state.database, ana, "ssao") == {}


BROKEN = {
    "two right options": ('id = "a"\n', 'id = "a"\ncorrect = true\n', "exactly one option"),
    "no English": ('en = ', 'fr = ', "must give the text in es and en"),
    "an unknown kind": ('kind = "choice"', 'kind = "poll"', "must be one of choice, open"),
    "a bad id": ('id = "fragment-alpha"', 'id = "Fragment Alpha"', "lowercase words"),
}


@pytest.mark.parametrize("case", BROKEN)
def test_a_malformed_quiz_is_refused_naming_file_and_field(tmp_path, case):
    old, new, problem = BROKEN[case]
    shutil.copy(QUIZZES_DIR / "transparency.toml", tmp_path / "transparency.toml")
    path = tmp_path / "transparency.toml"
    text = path.read_text()
    assert old in text
    text = text.replace(old, new, 1)
    path.write_text(text)
    with pytest.raises(QuizError) as refused:
        load_quizzes(tmp_path)
    assert "transparency.toml: field «" in str(refused.value) and problem in str(refused.value), str(refused.value)


def test_a_page_carries_only_the_messages_its_scripts_name(site):
    """The exercise page (and the lesson's) holds the messages its JavaScript translates,
    not the catalog: no explanation the server renders, no other lesson's texts."""
    client, _ = site
    for url, module in (("/exercises/mirror-clip", "js/lessons/mirrors.js"), ("/demos/ssao", "js/lessons/ssao.js")):
        page = client.get(url).text
        data = json.loads(html.unescape(re.search(r'<script type="application/json" id="page-data">(.*?)</script>',
                                                  page, re.S).group(1)))
        beyond_scripts = set(data["messages"]) - set(script_keys(module))
        assert set(script_keys(module)) <= set(data["messages"]), url
        assert all(key.startswith(("grading.", "submission.")) for key in beyond_scripts), url  # the refusals
        assert bool(beyond_scripts) == url.startswith("/exercises/"), url
        assert not any(key.startswith(("quiz.", "instructor.", "transparency.")) for key in data["messages"]), url


def test_answering_again_replaces_the_answer_on_both_engines(engine):
    class_id, ana = one_student(engine)
    now = datetime(2027, 3, 1, 10, tzinfo=timezone.utc)
    quiz_answers.record(engine, ana, "ssao", "first-pass-data", "a", None, False, now)
    quiz_answers.record(engine, ana, "ssao", "first-pass-data", "b", None, True, now)
    quiz_answers.record(engine, ana, "ssao", "flat-floor", None, "porque…", None, now)
    stored = quiz_answers.answers_of(engine, ana, "ssao")
    assert {item: (row.choice, row.correct) for item, row in stored.items()} == {
        "first-pass-data": ("b", True), "flat-floor": (None, None)}
    assert quiz_answers.class_counts(engine, class_id, "ssao") == {"first-pass-data": {"b": 1}, "flat-floor": {None: 1}}


def test_answering_on_the_page_shows_the_verdict_in_place(browser_context, server_url):
    """In Chromium: the choice is posted by the page's script (no reload), the verdict and its
    explanation appear beside the question, and the page logs no error."""
    item = next(item for item in QUIZZES["transparency"].items if item.kind == "choice")
    wrong = next(option for option in item.options if not option.correct)
    page = browser_context.new_page()
    problems: list[str] = []
    page.on("console", lambda message: message.type == "error" and problems.append(message.text))
    page.on("pageerror", lambda error: problems.append(str(error)))
    try:
        page.goto(f"{server_url}/demos/transparency?width=160&height=120")
        form = page.locator(f"#quiz-{item.id}")
        form.get_by_label(re.sub(r"<[^>]+>", "", wrong.text["es"])).check()
        with page.expect_response(lambda response: "/api/quizzes/transparency/items/" in response.url) as answered:
            form.get_by_role("button", name="Responder").click()
        assert answered.value.status == 200
        verdict = form.locator(".quiz-verdict")
        verdict.locator(".quiz-wrong").wait_for()
        assert f"la correcta es la {item.right}" in verdict.inner_text()
        assert _shown(item.explanation["es"]) in _shown(verdict.inner_html())
        assert "no se guarda" in verdict.inner_text()
        assert page.url.startswith(f"{server_url}/demos/transparency")  # answered in place
        assert problems == []
    finally:
        page.close()
