"""Cross-site request forgery: every form that changes something carries a token that
another site cannot read, in a hidden `csrf` field (or, from JavaScript, the
`X-CSRF-Token` header).

Signed in, the token is the one in the session's signed payload (server/classroom/sessions.py).
The anonymous forms (/join, /instructor/login) use a double submit: a random cookie set
when the form is shown, and in the form its HMAC under the site's key. Another site can
make the browser send the cookie, but cannot read it, nor the page, to forge the field.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets

from fastapi import HTTPException, Request, Response
from fastapi.responses import HTMLResponse

from server.classroom.sessions import signing_key
from server.site.i18n import both_languages
from server.site.pages import page_context, templates

CSRF_COOKIE = "realismo_csrf"
CSRF_FIELD = "csrf"
CSRF_HEADER = "X-CSRF-Token"
COOKIE_BYTES = 32


def csrf_field_token(request: Request, response: Response) -> str:
    """The token an anonymous form carries; sets the cookie on `response` when the
    browser has none yet. (A signed-in form carries its session's `csrf` instead.)"""
    cookie = request.cookies.get(CSRF_COOKIE)
    if not cookie:
        cookie = secrets.token_urlsafe(COOKIE_BYTES)
        response.set_cookie(CSRF_COOKIE, cookie, path="/", httponly=True, samesite="lax",
                            secure=request.url.scheme == "https")
    return _cookie_token(request, cookie)


def anonymous_form_page(request: Request, template: str, status_code: int = 200, **values) -> HTMLResponse:
    """A page with an anonymous form, whose token is `csrf` in the template."""
    cookies = Response()
    return page_setting_cookies(request, template, cookies, status_code, csrf=csrf_field_token(request, cookies),
                                **values)


def page_setting_cookies(request: Request, template: str, cookies: Response, status_code: int = 200,
                         **values) -> HTMLResponse:
    """The page, with the cookies set on `cookies`: a token or session that the page itself
    shows must exist before the page is rendered, and the page's response only after."""
    page = templates.TemplateResponse(request, template, page_context(request, **values), status_code=status_code)
    page.raw_headers.extend(header for header in cookies.raw_headers if header[0] == b"set-cookie")
    return page


def _cookie_token(request: Request, cookie: str) -> str:
    return hmac.new(signing_key(request.app.state.database), cookie.encode(), hashlib.sha256).hexdigest()


def check_csrf(request: Request, token: str | None, session_token: str | None) -> None:
    """Raises a 403 unless `token` (what the form or header sent) is the session's token,
    or, with no session, the double-submit cookie's."""
    if session_token is not None:
        expected = session_token
    else:
        cookie = request.cookies.get(CSRF_COOKIE)
        expected = _cookie_token(request, cookie) if cookie else None
    if not token or expected is None or not hmac.compare_digest(token.encode(), expected.encode()):
        raise csrf_refused()


def csrf_refused() -> HTTPException:
    message = both_languages("csrf.invalid")
    return HTTPException(403, detail=f"{message['es']} / {message['en']}")
