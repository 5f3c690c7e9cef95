"""HTML pages: the index, one page per lesson (and one beyond the lecture, for a lesson that
has it) and the Spanish 404."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse
from fastapi.templating import Jinja2Templates
from jinja2 import pass_context
from markupsafe import Markup

from server.catalog import DEMOS, DEMOS_BY_SLUG, SECTIONS, Demo, demo_schema
from server.clock import utc
from server.exercise_settings import COURSE_TIME_ZONE
from server.figures import figure, shown
from server.http_policy import ECHOED_CHARACTERS, echoed, json_in_html
from server.i18n import choose_language, translate
from server.listings import Listing, region, shader_constant, whole_file
from server.quiz_view import quiz_context
from server.script_messages import script_messages

templates = Jinja2Templates(directory=str(Path(__file__).with_name("templates")))
router = APIRouter()


def course_time(moment: datetime, pattern: str = "%d/%m/%Y %H:%M %Z") -> str:
    """A UTC time (a naive one, as SQLite gives it back, is UTC too) on the class's clock:
    Europe/Madrid, by default with its offset's name (CET or CEST)."""
    return utc(moment).astimezone(COURSE_TIME_ZONE).strftime(pattern)


def utc_iso(moment: datetime) -> str:
    """A UTC time for a page's JavaScript: ISO 8601 with its offset, which Date.parse reads as such."""
    return utc(moment).isoformat()


templates.env.filters.update(course_time=course_time, utc_iso=utc_iso)
templates.env.globals.update(shader_constant=shader_constant)


@pass_context
def number(context, value: float, digits: int = 2) -> str:
    """A lesson figure's number as the page's language writes it: 0,003 or 0.003."""
    return shown(value, digits, context["lang"])


templates.env.filters.update(number=number)
templates.env.globals.update(figure=figure)  # a lesson figure's numbers, from the code (server/figures.py)


def lesson_listings(demo: Demo) -> list[Listing]:
    """The code the lesson's manifest lists, read at request time: never stale."""
    return [region(demo.module, name) for name in demo.listing.regions] + [
        whole_file(name) for name in demo.listing.files
    ]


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


@router.get("/", response_class=HTMLResponse)
def index(request: Request) -> HTMLResponse:
    sections = [(section, [demo for demo in DEMOS if demo.section == section]) for section in SECTIONS]
    return templates.TemplateResponse(request, "index.html", page_context(request, sections=sections))


@router.get("/demos/{slug}", response_class=HTMLResponse)
def lesson(request: Request, slug: str) -> HTMLResponse:
    demo = DEMOS_BY_SLUG.get(slug)
    if demo is None or not demo.built:
        return missing_lesson(request, demo, slug)
    context = demo_context(request, demo, beyond_page=False)
    quiz = request.app.state.quizzes.get(slug)
    if quiz is not None:
        context.update(quiz_context(request, quiz, context["lang"]))
    return templates.TemplateResponse(request, demo.template, context,
                                      headers={"Cache-Control": "no-store"} if quiz is not None else None)


@router.get("/demos/{slug}/beyond", response_class=HTMLResponse)
def beyond_the_lecture(request: Request, slug: str) -> HTMLResponse:
    """The lesson's page beyond the lecture (its manifest's [beyond]): the same module, canvas,
    panel, listings and diagram, and the same URL parameters, with the explanation of what the
    lecture leaves out. No quiz: its answers are kept per lesson, on the lesson's page."""
    demo = DEMOS_BY_SLUG.get(slug)
    if demo is None or not demo.built:
        return missing_lesson(request, demo, slug)
    if demo.beyond is None:
        return not_found(request, "notfound.beyond", title=translate(demo.title_key, choose_language(request)[0]))
    return templates.TemplateResponse(request, demo.beyond.template, demo_context(request, demo, beyond_page=True))


def missing_lesson(request: Request, demo: Demo | None, slug: str) -> HTMLResponse:
    """The 404 when there is no such lesson, or it is not built yet."""
    if demo is None:
        return not_found(request, "notfound.demo", slug=slug)
    return not_found(request, "notbuilt.body", title=translate(demo.title_key, choose_language(request)[0]))


def demo_context(request: Request, demo: Demo, *, beyond_page: bool) -> dict:
    """What server/templates/demo.html needs, for the lesson page and its page beyond the lecture alike."""
    title_key = demo.beyond_title_key if beyond_page else demo.title_key
    context = page_context(request, demo=demo, listings=lesson_listings(demo), beyond_page=beyond_page,
                           title_key=title_key)
    context["page_data"] = page_data(demo, context["lang"])
    return context


def page_data(demo: Demo, lang: str, server_messages: tuple[str, ...] = (), **extra) -> Markup:
    """What the lesson's JavaScript needs: its schema and the messages its scripts ask for,
    in the page language (server/script_messages.py), with the families of messages the
    server's answers name (`server_messages`: an exercise page shows the queue's refusals),
    and what else the page carries, such as an exercise's starter."""
    data = {"slug": demo.slug, "module": f"/static/{demo.module}", "lang": lang, "demo": demo_schema(demo),
            "messages": script_messages(demo.module, lang, server_messages), **extra}
    return json_in_html(data)


def not_found(request: Request, message_key: str, **values) -> HTMLResponse:
    """The 404 page, quoting at most the start of what was asked for."""
    context = page_context(request, message_key=message_key,
                           values={name: echoed(str(value)) for name, value in values.items()})
    return templates.TemplateResponse(request, "not_found.html", context, status_code=404)
