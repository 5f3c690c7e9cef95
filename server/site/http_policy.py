"""What every response carries: the security headers, HEAD for every GET route, relative
redirects, and at most ECHOED_CHARACTERS of what a request sent; and what every request
may send: a body of at most REALISMO_MAX_BODY_BYTES (BodyCap).

The Content-Security-Policy runs only the site's own script files: no inline script, no
inline event handler, no eval, no other origin. The one inline script element a page has,
the import map, is allowed by its hash (the JSON data blocks, `application/json`, are not
scripts at all). No other site may frame the pages.
"""

from __future__ import annotations

import base64
import hashlib
from urllib.parse import urlsplit

from jinja2.utils import htmlsafe_json_dumps
from markupsafe import Markup
from starlette.datastructures import Headers, MutableHeaders
from starlette.exceptions import HTTPException
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.site.static import IMPORT_MAP


def _script_hash(source: str) -> str:
    digest = hashlib.sha256(source.encode("utf-8")).digest()
    return f"'sha256-{base64.b64encode(digest).decode('ascii')}'"


CONTENT_SECURITY_POLICY = "; ".join([
    f"script-src 'self' {_script_hash(IMPORT_MAP)}",
    "object-src 'none'",
    "base-uri 'self'",
    "frame-ancestors 'none'",
])
SECURITY_HEADERS = {
    "Content-Security-Policy": CONTENT_SECURITY_POLICY,
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "same-origin",
}
ECHOED_CHARACTERS = 200


def json_in_html(data: object) -> Markup:
    """`data` as JSON for a page's `<script type="application/json">`: every <, >, & and '
    written as a \\u escape (Jinja's `tojson`), so that nothing in it (a student's name
    such as `<!--<script>` or `</script>`) can end the element or change how it is parsed."""
    return htmlsafe_json_dumps(data, ensure_ascii=False)


def echoed(text: str, limit: int = ECHOED_CHARACTERS) -> str:
    """What a refusal may quote of a request's own text: its first `limit` characters."""
    return text if len(text) <= limit else text[:limit - 1] + "…"


class HeadersLayer:
    """An ASGI layer that changes each HTTP response's headers as it starts (`change`)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_changed(message: Message) -> None:
            if message["type"] == "http.response.start":
                self.change(MutableHeaders(scope=message), message["status"], scope)
            await send(message)

        await self.app(scope, receive, send_changed)

    def change(self, headers: MutableHeaders, status: int, scope: Scope) -> None:
        raise NotImplementedError


class SecurityHeaders(HeadersLayer):
    """Sets SECURITY_HEADERS on every response (outermost, so on a 500 too: see create_app)."""

    def change(self, headers: MutableHeaders, status: int, scope: Scope) -> None:
        for name, value in SECURITY_HEADERS.items():
            headers[name] = value


class HeadAsGet:
    """A HEAD request is answered as its GET, without the body: the same status and headers,
    Content-Length included. FastAPI's routes take only the methods they name (a GET route
    answers HEAD with 405); this holds for every route, present and future."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] != "HEAD":
            await self.app(scope, receive, send)
            return

        async def send_headers_only(message: Message) -> None:
            if message["type"] == "http.response.body":
                message = {**message, "body": b""}
            await send(message)

        await self.app({**scope, "method": "GET"}, receive, send_headers_only)


class RelativeRedirects(HeadersLayer):
    """A redirect's Location is a path on this site, never an absolute URL built from the
    request's Host header (Starlette's trailing-slash redirect builds one): a forged Host
    sends nobody elsewhere, and the site works under any name a proxy gives it."""

    def change(self, headers: MutableHeaders, status: int, scope: Scope) -> None:
        parts = urlsplit(headers.get("location", ""))
        if 300 <= status < 400 and (parts.scheme or parts.netloc):
            path = "/" + parts.path.lstrip("/")  # "//elsewhere" would be another site again
            headers["location"] = path + (f"?{parts.query}" if parts.query else "")


class BodyTooLarge(HTTPException):
    """Raised when a body streams past its cap: a route's error handler answers it as any 413."""


class BodyCap:
    """Every request's body is at most `limit` bytes: a 413 whose detail is `detail`, sent
    before the body is read when its Content-Length says more (or is not a number), and as
    soon as the bytes that stream in pass the limit when there is none. (Starlette's own
    limit answers a declared length with a plain English text, whatever the route says.)"""

    def __init__(self, app: ASGIApp, limit: int, detail: str) -> None:
        self.app, self.limit, self.detail = app, limit, detail

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = Headers(scope=scope).get("content-length")
        if length is not None and not (length.isdigit() and int(length) <= self.limit):
            await self._refuse(scope, receive, send)
            return
        received, started = 0, False

        async def counted() -> Message:
            nonlocal received
            message = await receive()
            received += len(message.get("body", b""))
            if received > self.limit:  # the connection closes: the rest of the body is not waited for
                raise BodyTooLarge(413, detail=self.detail, headers={"Connection": "close"})
            return message

        async def watched(message: Message) -> None:
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, counted, watched)
        except BodyTooLarge:  # raised outside any route (a middleware reading the body)
            if started:
                raise
            await self._refuse(scope, receive, send)

    async def _refuse(self, scope: Scope, receive: Receive, send: Send) -> None:
        await JSONResponse({"detail": self.detail}, status_code=413, headers={"Connection": "close"})(
            scope, receive, send)
