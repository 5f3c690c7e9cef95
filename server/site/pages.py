"""What every page shares: the templates (server/templates/, each page extends base.html),
its language and its language link, its filters for times and numbers, and the 404."""

from __future__ import annotations

from datetime import datetime

from fastapi import Request
from fastapi.responses import HTMLResponse
from fastapi.templating import Jinja2Templates
from jinja2 import pass_context
from markupsafe import Markup

from server.site.clock import COURSE_TIME_ZONE, utc
from server.site.http_policy import ECHOED_CHARACTERS, echoed
from server.site.i18n import choose_language, shown, translate
from server.site.paths import TEMPLATES_DIR

templates = Jinja2Templates(directory=str(TEMPLATES_DIR))


def course_time(moment: datetime, pattern: str = "%d/%m/%Y %H:%M %Z") -> str:
    """A UTC time (a naive one, as SQLite gives it back, is UTC too) on the class's clock:
    Europe/Madrid, by default with its offset's name (CET or CEST)."""
    return utc(moment).astimezone(COURSE_TIME_ZONE).strftime(pattern)


def utc_iso(moment: datetime) -> str:
    """A UTC time for a page's JavaScript: ISO 8601 with its offset, which Date.parse reads as such."""
    return utc(moment).isoformat()


templates.env.filters.update(course_time=course_time, utc_iso=utc_iso)


@pass_context
def number(context, value: float, digits: int = 2) -> str:
    """A lesson figure's number as the page's language writes it: 0,003 or 0.003."""
    return shown(value, digits, context["lang"])


templates.env.filters.update(number=number)


def page_context(request: Request, **extra) -> dict:
    lang, rejected_lang = choose_language(request)

    def t(key: str, **values) -> Markup:
        text = translate(key, lang)
        return Markup(text.format(**{name: Markup.escape(value) for name, value in values.items()}))

    warnings = [t("lang.invalid", value=echoed(rejected_lang))] if rejected_lang else []
    other_lang = "en" if lang == "es" else "es"
    # The language link keeps the rest of a page's query, so that a shared state survives the
    # switch; not that of a form's answer, nor a query longer than a refusal may quote.
    keeps_query = request.method == "GET" and len(request.url.query) <= ECHOED_CHARACTERS
    lang_href = "?" + (request.url.include_query_params(lang=other_lang).query if keeps_query else f"lang={other_lang}")
    return {"request": request, "lang": lang, "other_lang": other_lang, "lang_href": lang_href, "t": t,
            "warnings": warnings, **extra}


def not_found(request: Request, message_key: str, **values) -> HTMLResponse:
    """The 404 page, quoting at most the start of what was asked for."""
    context = page_context(request, message_key=message_key,
                           values={name: echoed(str(value)) for name, value in values.items()})
    return templates.TemplateResponse(request, "not_found.html", context, status_code=404)
