"""The instructor's sign-in and session cookie, the dependencies the instructor's routes
declare, CSRF on the instructor's forms, and the instructor secret drawn on a first start."""

from __future__ import annotations

import re
import time

import pytest
import sqlalchemy as sa
from fastapi import Depends, Request
from fastapi.testclient import TestClient
from itsdangerous import URLSafeTimedSerializer

from server import admin
from server.app import create_app
from server.classroom import sessions
from server.classroom.sessions import (
    INSTRUCTOR_COOKIE,
    INSTRUCTOR_SALT,
    INSTRUCTOR_SESSION_SECONDS,
    STUDENT_COOKIE,
    STUDENT_SALT,
    signing_key,
)
from server.classroom.sign_in_routes import require_instructor_api, require_instructor_csrf, require_instructor_page
from server.records.tables import settings

SECRET = "the-instructor-secret"


@pytest.fixture
def database_url(tmp_path, monkeypatch) -> str:
    monkeypatch.setenv("REALISMO_DATA", str(tmp_path))
    monkeypatch.setenv("REALISMO_INSTRUCTOR_SECRET", SECRET)
    monkeypatch.delenv("REALISMO_SESSION_KEY", raising=False)
    return f"sqlite:///{tmp_path}/x.sqlite3"


@pytest.fixture
def app(database_url):
    site = create_app(database_url=database_url)

    # Routes of this test's own, as the instructor's pages will declare the dependencies.
    def page(session: dict = Depends(require_instructor_page)) -> dict:
        return {"page": True}

    def api(session: dict = Depends(require_instructor_api)) -> dict:
        return {"api": True}

    async def change(request: Request, session: dict = Depends(require_instructor_page),
                     _: None = Depends(require_instructor_csrf)) -> dict:
        return {"changed": True}

    site.add_api_route("/instructor/test-page", page)
    site.add_api_route("/api/instructor/test", api)
    site.add_api_route("/instructor/test-change", change, methods=["POST"])
    return site


@pytest.fixture
def client(app):
    return TestClient(app, raise_server_exceptions=False)


def csrf_in(html: str) -> str:
    return re.search(r'name="csrf" value="([^"]+)"', html).group(1)


def sign_in(client: TestClient, secret: str = SECRET, next_path: str = "/instructor"):
    token = csrf_in(client.get("/instructor/login").text)
    return client.post("/instructor/login", data={"secret": secret, "csrf": token, "next": next_path},
                       follow_redirects=False)


def set_cookie_header(response, name: str) -> str:
    return next(value for value in response.headers.get_list("set-cookie") if value.startswith(f"{name}="))


def session_csrf(client: TestClient, app) -> str:
    """The token in the instructor cookie's payload, as a page of the instructor would show it."""
    serializer = URLSafeTimedSerializer(signing_key(app.state.database), salt=INSTRUCTOR_SALT)
    return serializer.loads(client.cookies[INSTRUCTOR_COOKIE])["csrf"]


def test_the_login_form_is_labelled_and_keeps_only_local_next_paths(client):
    html = client.get("/instructor/login?next=/instructor/classes/3%3Fx%3D1").text
    assert '<label for="instructor-secret">' in html
    assert re.search(r'<input id="instructor-secret" name="secret" type="password" '
                     r'autocomplete="current-password"', html)
    assert 'name="next" value="/instructor/classes/3?x=1"' in html
    for elsewhere in ("https://evil.example/instructor", "//evil.example/instructor", "/exercises/",
                      "/instructor/\\evil", "/instructorx"):
        assert 'name="next" value="/instructor"' in client.get("/instructor/login", params={"next": elsewhere}).text


def test_a_wrong_secret_is_the_form_again_and_the_right_one_a_session(client):
    wrong = sign_in(client, "not-it")
    assert wrong.status_code == 401 and "Ese no es el secreto de profesor." in wrong.text
    assert INSTRUCTOR_COOKIE not in wrong.headers.get("set-cookie", "")
    assert client.get("/instructor/test-page", follow_redirects=False).status_code == 303

    right = sign_in(client, next_path="/instructor/test-page")
    assert right.status_code == 303 and right.headers["location"] == "/instructor/test-page"
    cookie = set_cookie_header(right, INSTRUCTOR_COOKIE)
    assert "HttpOnly" in cookie and "SameSite=lax" in cookie and "Max-Age=28800" in cookie and "Path=/" in cookie
    assert "Secure" not in cookie  # plain http: a Secure cookie would never come back
    assert client.get("/instructor/test-page").json() == {"page": True}
    assert client.get("/api/instructor/test").json() == {"api": True}
    # Signed in, the form sends the instructor on.
    again = client.get("/instructor/login?next=/instructor/test-page", follow_redirects=False)
    assert again.status_code == 303 and again.headers["location"] == "/instructor/test-page"


def test_a_sign_in_leads_to_no_other_site(app):
    response = sign_in(TestClient(app), next_path="https://evil.example/")
    assert response.status_code == 303 and response.headers["location"] == "/instructor"


def test_over_https_the_cookies_are_secure(app):
    client = TestClient(app, base_url="https://testserver")
    response = sign_in(client)
    assert response.status_code == 303 and "Secure" in set_cookie_header(response, INSTRUCTOR_COOKIE)


def test_without_a_session_a_page_redirects_to_the_sign_in_and_the_api_answers_401(client):
    response = client.get("/instructor/test-page?lang=en", follow_redirects=False)
    assert response.status_code == 303
    assert response.headers["location"] == "/instructor/login?next=%2Finstructor%2Ftest-page%3Flang%3Den&lang=en"
    api = client.get("/api/instructor/test")
    assert api.status_code == 401 and "Instructor sign-in needed" in api.json()["detail"]
    # Followed, the redirect ends on the form, which sends the instructor back after signing in.
    form = client.get("/instructor/test-page")
    assert form.status_code == 200 and 'name="next" value="/instructor/test-page"' in form.text


def refused(client: TestClient, cookie: str) -> bool:
    client.cookies.delete(INSTRUCTOR_COOKIE)  # the one the sign-in set, whose domain a new one would not replace
    client.cookies.set(INSTRUCTOR_COOKIE, cookie)
    page = client.get("/instructor/test-page", follow_redirects=False)
    api = client.get("/api/instructor/test")
    return (page.status_code == 303 and page.headers["location"].startswith("/instructor/login")
            and api.status_code == 401)


def test_altered_foreign_expired_and_student_cookies_are_refused(app, client):
    sign_in(client)
    good = client.cookies[INSTRUCTOR_COOKIE]
    payload, _, signature = good.rpartition(".")
    altered = payload + "." + ("A" if signature[0] != "A" else "B") + signature[1:]
    assert refused(client, altered)
    assert refused(client, URLSafeTimedSerializer(b"another key", salt=INSTRUCTOR_SALT).dumps({"csrf": "x"}))
    key = signing_key(app.state.database)
    version = sessions.instructor_version(app.state.database)

    def signed_ago(seconds: int) -> str:
        with pytest.MonkeyPatch.context() as patch:  # itsdangerous stamps the time.time() of signing
            patch.setattr(time, "time", lambda now=time.time(): now - seconds)
            return URLSafeTimedSerializer(key, salt=INSTRUCTOR_SALT).dumps({"csrf": "x", "version": version})

    assert not refused(client, signed_ago(INSTRUCTOR_SESSION_SECONDS - 60))
    assert refused(client, signed_ago(INSTRUCTOR_SESSION_SECONDS + 60))  # whatever the browser still sends
    student = URLSafeTimedSerializer(key, salt=STUDENT_SALT).dumps({"student": 1, "class": 1, "csrf": "x"})
    assert refused(client, student)
    client.cookies.delete(INSTRUCTOR_COOKIE)
    client.cookies.set(STUDENT_COOKIE, student)  # under its own name, a student's session is no instructor's either
    assert client.get("/instructor/test-page", follow_redirects=False).status_code == 303
    client.cookies.delete(STUDENT_COOKIE)
    client.cookies.set(INSTRUCTOR_COOKIE, good)
    assert client.get("/instructor/test-page").json() == {"page": True}


def test_the_login_and_logout_forms_need_their_csrf_token(app, client):
    token = csrf_in(client.get("/instructor/login").text)
    for data in ({"secret": SECRET}, {"secret": SECRET, "csrf": "wrong"}, {"secret": SECRET, "csrf": ""}):
        response = client.post("/instructor/login", data=data, follow_redirects=False)
        assert response.status_code == 403 and "The form has expired" in response.json()["detail"]
    stranger = TestClient(app)  # the field without the cookie it comes from
    assert stranger.post("/instructor/login", data={"secret": SECRET, "csrf": token}).status_code == 403
    assert sign_in(client).status_code == 303

    for data in ({}, {"csrf": "wrong"}, {"csrf": token}):  # the form's token is not the session's
        assert client.post("/instructor/logout", data=data, follow_redirects=False).status_code == 403
    assert client.get("/instructor/test-page").status_code == 200
    out = client.post("/instructor/logout", data={"csrf": session_csrf(client, app)}, follow_redirects=False)
    assert out.status_code == 303 and out.headers["location"] == "/"
    assert 'Max-Age=0' in set_cookie_header(out, INSTRUCTOR_COOKIE)
    assert INSTRUCTOR_COOKIE not in client.cookies
    assert client.get("/instructor/test-page", follow_redirects=False).status_code == 303


def test_a_change_needs_the_sessions_token_in_the_form_or_the_header(app, client):
    assert client.post("/instructor/test-change", data={"csrf": "x"}, follow_redirects=False).status_code == 303
    sign_in(client)
    token = session_csrf(client, app)
    assert client.post("/instructor/test-change").status_code == 403
    assert client.post("/instructor/test-change", data={"csrf": "wrong"}).status_code == 403
    assert client.post("/instructor/test-change", headers={"X-CSRF-Token": "wrong"}).status_code == 403
    assert client.post("/instructor/test-change", data={"csrf": token}).json() == {"changed": True}
    assert client.post("/instructor/test-change", headers={"X-CSRF-Token": token}).json() == {"changed": True}


def test_wrong_secrets_are_answered_ever_later_and_the_right_one_at_once(app, client):
    """A lab's student cannot lock the instructor out: after any number of wrong secrets
    from the lab's address, the right one signs in, and is held back for no time at all."""
    held_back: list[float] = []

    async def sleep(seconds: float) -> None:
        held_back.append(seconds)

    app.state.sleep = sleep
    for _ in range(12):
        assert sign_in(client, "a guess of a student").status_code == 401
    assert held_back[:3] == [0, 0, 0] and held_back[3:7] == [1, 2, 4, 8] and held_back[7:] == [10] * 5
    assert sign_in(client).status_code == 303
    assert len(held_back) == 12


def test_a_secret_is_drawn_on_the_first_start_and_only_its_hash_kept(database_url, monkeypatch):
    monkeypatch.delenv("REALISMO_INSTRUCTOR_SECRET")
    first = create_app(database_url=database_url)
    secret = first.state.new_instructor_secret
    assert isinstance(secret, str) and len(secret) >= 24
    with first.state.database.connect() as connection:
        stored = dict(connection.execute(sa.select(settings.c.name, settings.c.value)).all())
    assert stored["instructor-secret-hash"].startswith("scrypt$") and secret not in stored["instructor-secret-hash"]
    assert sessions.instructor_secret_matches(first.state.database, first.state.settings, secret)
    assert not sessions.instructor_secret_matches(first.state.database, first.state.settings, secret + "x")

    second = create_app(database_url=database_url)  # another start, or another server on the same database
    assert second.state.new_instructor_secret is None
    client = TestClient(second)
    assert sign_in(client, secret).status_code == 303
    # The two servers sign with the one key stored in the database: each accepts the other's cookie.
    with first.state.database.connect() as connection:
        key = connection.execute(sa.select(settings.c.value).where(settings.c.name == "session-key")).scalar_one()
    assert signing_key(first.state.database) == signing_key(second.state.database) == key.encode()
    other = TestClient(first)
    other.cookies.set(INSTRUCTOR_COOKIE, client.cookies[INSTRUCTOR_COOKIE])
    assert other.get("/instructor/login", follow_redirects=False).status_code == 303


def test_the_variables_win_over_the_database(database_url, monkeypatch):
    monkeypatch.setenv("REALISMO_SESSION_KEY", "a key from the environment")
    app = create_app(database_url=database_url)
    assert app.state.new_instructor_secret is None  # the variable is the secret
    assert signing_key(app.state.database) == b"a key from the environment"
    assert sessions.instructor_secret_matches(app.state.database, app.state.settings, SECRET)
    assert not sessions.instructor_secret_matches(app.state.database, app.state.settings, SECRET[:-1])


def test_a_lost_secret_is_replaced_from_the_command_line(database_url, monkeypatch, tmp_path, capsys):
    monkeypatch.delenv("REALISMO_INSTRUCTOR_SECRET")
    monkeypatch.setenv("REALISMO_DATABASE", database_url)
    app = create_app(database_url=database_url)
    old = app.state.new_instructor_secret
    assert admin.main(["new-instructor-secret"]) == 0
    new = re.search(r"Secreto de profesor: (\S+) \(guárdalo", capsys.readouterr().out).group(1)
    assert new != old
    assert sessions.instructor_secret_matches(app.state.database, app.state.settings, new)
    assert not sessions.instructor_secret_matches(app.state.database, app.state.settings, old)  # the lost one stops working
