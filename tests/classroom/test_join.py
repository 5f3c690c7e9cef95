"""A student joins a class at /join: the form, its refusals (with what was typed kept), the
PIN shown once, the session it starts, the header that shows it, and leaving."""

from __future__ import annotations

import html
import re

import pytest
import sqlalchemy as sa
from fastapi.testclient import TestClient

from server.app import create_app
from server.classroom.classes import create_class, set_joining
from server.classroom.sessions import STUDENT_COOKIE
from server.records.tables import classes, students


@pytest.fixture
def app(tmp_path, monkeypatch):
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    monkeypatch.setenv("REALISMO_INSTRUCTOR_SECRET", "the-instructor-secret")
    monkeypatch.delenv("REALISMO_SESSION_KEY", raising=False)
    return create_app(database_url=f"sqlite:///{tmp_path}/x.sqlite3")


@pytest.fixture
def code(app) -> str:
    class_id = create_class(app.state.database, "Informática Gráfica", "2026-2027")
    with app.state.database.connect() as connection:
        return connection.execute(sa.select(classes.c.join_code).where(classes.c.id == class_id)).scalar_one()


def csrf_in(page: str) -> str:
    return re.search(r'name="csrf" value="([^"]+)"', page).group(1)


def send(client: TestClient, **fields):
    """The join form as a student fills it in, from the page the form comes on."""
    token = csrf_in(client.get("/join").text)
    return client.post("/join", data={"csrf": token, "university_id": "al123456", "name": "Ana García", **fields})


def main_of(page: str) -> str:
    return html.unescape(re.search(r"<main>(.*)</main>", page, re.DOTALL).group(1))


def header_of(page: str) -> str:
    return html.unescape(re.search(r"<header.*?</header>", page, re.DOTALL).group(0))


def test_the_form_labels_every_field_and_takes_the_code_from_the_link(app):
    page = TestClient(app).get("/join?code=abc234")
    assert page.status_code == 200
    for name in ("code", "university_id", "name", "email", "pin"):
        assert f'<label for="join-{name}">' in page.text and f'id="join-{name}" name="{name}"' in page.text
    assert re.search(r'name="code" [^>]*value="ABC234"', page.text)
    assert 'name="pin" type="password"' in page.text and "autofocus" not in page.text


def test_the_first_join_shows_the_pin_once_and_starts_the_session(app, code):
    client = TestClient(app)
    joined = send(client, code=code.lower(), email="ana@example.com")
    assert joined.status_code == 200 and joined.headers["cache-control"] == "no-store"
    pin = re.search(r'<strong id="join-pin">(\d+)</strong>', joined.text).group(1)
    assert len(pin) == 6
    text = main_of(joined.text)
    assert "Apúntalo: lo necesitarás para entrar desde otro ordenador" in text
    assert "Grupo: Informática Gráfica (2026-2027)." in text and 'href="/exercises/?lang=es"' in text
    cookie = next(value for value in joined.headers.get_list("set-cookie") if value.startswith(f"{STUDENT_COOKIE}="))
    assert "HttpOnly" in cookie and "SameSite=lax" in cookie and "Path=/" in cookie
    assert "Has entrado como Ana García" in header_of(joined.text)  # on the very page that started it
    assert "Has entrado como Ana García" in header_of(client.get("/").text)
    with app.state.database.connect() as connection:
        record = connection.execute(sa.select(students)).one()
    assert (record.university_id, record.name, record.email) == ("al123456", "Ana García", "ana@example.com")


def test_joining_again_asks_for_the_pin_and_only_the_right_one_lets_in(app, code):
    pin = re.search(r'<strong id="join-pin">(\d+)</strong>', send(TestClient(app), code=code).text).group(1)
    other = TestClient(app)  # another computer

    asked = send(other, code=code)
    assert asked.status_code == 401 and STUDENT_COOKIE not in asked.headers.get("set-cookie", "")
    text = main_of(asked.text)
    assert "Ese identificador ya está en el grupo" in text
    assert text.index('name="pin"') < text.index('name="code"')  # the PIN first, and focused
    assert re.search(r'name="pin" [^>]*required autofocus aria-invalid="true"', text)
    assert re.search(r'name="university_id" [^>]*value="al123456"', text)
    assert re.search(r'name="name" [^>]*value="Ana García"', text)

    wrong = f"{(int(pin) + 1) % 10**6:06d}"
    refused = send(other, code=code, pin=wrong)
    assert refused.status_code == 401 and "El PIN no es correcto" in main_of(refused.text)
    assert wrong not in refused.text  # what was typed is kept, but never the PIN

    back = send(other, code=code, pin=pin)
    assert back.status_code == 200 and "Has vuelto a entrar con tu PIN." in main_of(back.text)
    assert 'id="join-pin"' not in back.text  # shown once, on the first join
    assert "Has entrado como Ana García" in header_of(other.get("/exercises/").text)


def test_an_unknown_code_and_a_closed_class_are_refused(app, code):
    client = TestClient(app)
    unknown = send(client, code="ZZZZZZ" if code != "ZZZZZZ" else "YYYYYY")
    assert unknown.status_code == 400 and "Ningún grupo tiene ese código" in main_of(unknown.text)
    assert re.search(r'name="code" [^>]*aria-invalid="true"', unknown.text)
    set_joining(app.state.database, 1, False)
    closed = send(client, code=code)
    assert closed.status_code == 400 and "Este grupo ya no admite alumnos nuevos." in main_of(closed.text)


@pytest.mark.parametrize("fields, field, message", [
    ({"university_id": "  "}, "university_id", "Escribe tu identificador de la universidad"),
    ({"university_id": "x" * 65}, "university_id", "Escribe tu identificador de la universidad"),
    ({"name": ""}, "name", "Escribe tu nombre"),
    ({"name": "n" * 201}, "name", "Escribe tu nombre"),
    ({"email": "ana.example.com"}, "email", "El correo no parece válido"),
    ({"email": "a@" + "e" * 253}, "email", "El correo no parece válido"),
])
def test_what_does_not_fit_is_said_beside_its_field(app, code, fields, field, message):
    response = send(TestClient(app), code=code, **fields)
    assert response.status_code == 400
    text = main_of(response.text)
    assert message in text and re.search(rf'name="{field}" [^>]*aria-invalid="true"', text)
    with app.state.database.connect() as connection:
        assert connection.execute(sa.select(sa.func.count()).select_from(students)).scalar() == 0


def test_the_longest_values_that_fit_are_taken(app, code):
    response = send(TestClient(app), code=code, university_id="u" * 64, name="n" * 200, email="a@" + "e" * 252)
    assert response.status_code == 200 and 'id="join-pin"' in response.text


def test_the_join_form_needs_its_csrf_token(app, code):
    client = TestClient(app)
    client.get("/join")  # the cookie, but not the field that goes with it
    fields = {"code": code, "university_id": "al1", "name": "Ana"}
    for token in (None, "", "wrong"):
        response = client.post("/join", data=fields | ({"csrf": token} if token is not None else {}))
        assert response.status_code == 403 and "The form has expired" in response.json()["detail"]
    stranger = TestClient(app)  # the field without its cookie
    assert stranger.post("/join", data=fields | {"csrf": csrf_in(client.get("/join").text)}).status_code == 403
    with app.state.database.connect() as connection:
        assert connection.execute(sa.select(sa.func.count()).select_from(students)).scalar() == 0


def test_leaving_ends_the_session_with_the_sessions_token_only(app, code):
    client = TestClient(app)
    send(client, code=code)
    home = client.get("/")
    token = csrf_in(header_of(home.text))
    assert client.post("/join/leave", data={"csrf": "wrong"}).status_code == 403
    assert client.post("/join/leave", data={"csrf": csrf_in(main_of(client.get("/join").text))}).status_code == 403
    assert "Has entrado como" in header_of(client.get("/").text)
    left = client.post("/join/leave", data={"csrf": token}, follow_redirects=False)
    assert left.status_code == 303 and left.headers["location"] == "/"
    assert STUDENT_COOKIE not in client.cookies
    header = header_of(client.get("/?lang=en").text)
    assert "Signed in as" not in header and '<a href="/join?lang=en">Join a class</a>' in header


def test_a_student_whose_record_is_gone_is_not_shown_as_signed_in(app, code):
    client = TestClient(app)
    send(client, code=code)
    with app.state.database.begin() as connection:
        connection.execute(students.delete())
    assert "Unirse a un grupo" in header_of(client.get("/").text)


@pytest.mark.parametrize("size, javascript", [((1280, 720), True), ((390, 844), True), ((1280, 720), False)])
def test_the_forms_pass_axe_fit_a_phone_and_work_without_javascript(browser, server_url, size, javascript):
    """In Chromium: the join form and the sign-in form as shown, and each as it comes back with
    a refusal (an unknown code, a wrong secret); axe where JavaScript runs, and the same steps
    with it off."""
    from tests.site.test_accessibility import assert_no_blocking, axe_violations

    context = browser.new_context(viewport={"width": size[0], "height": size[1]}, java_script_enabled=javascript,
                                  locale="es-ES")
    page = context.new_page()
    problems: list[str] = []  # a refusal's own status is logged as a failed load: nothing else may be
    page.on("console", lambda message: message.type == "error" and "the server responded with a status of 40"
            not in message.text and problems.append(message.text))

    def check() -> None:
        if javascript:
            assert_no_blocking(axe_violations(page))
            assert page.evaluate("() => document.documentElement.scrollWidth") == size[0]
        assert problems == []

    def submit(button: str, status: int) -> None:
        with page.expect_navigation() as navigation:
            page.get_by_role("button", name=button).click()
        assert navigation.value.status == status
        check()

    try:
        assert page.goto(server_url + "/join?code=abc234").status == 200
        check()
        assert page.get_by_label("Código del grupo").input_value() == "ABC234"
        page.get_by_label("Identificador de la universidad").fill("al000000")
        page.get_by_label("Nombre y apellidos").fill("Nadie")
        submit("Unirme", 400)  # no class has the code
        assert "Ningún grupo tiene ese código" in page.inner_text("main")
        assert page.get_by_label("Nombre y apellidos").input_value() == "Nadie"

        assert page.goto(server_url + "/instructor/login").status == 200
        check()
        page.get_by_label("Secreto de profesor").fill("surely not the secret")
        submit("Entrar", 401)
        assert "Ese no es el secreto de profesor." in page.inner_text("main")
    finally:
        context.close()
