"""The lessons' pages: the index, one page per lesson (and one beyond the lecture, for a
lesson that has it), and the catalog as JSON.

A lesson's page does not know what other packages add to it (the lesson's quiz, for one):
app.py puts their parts in `app.state.lesson_page_parts`."""

from __future__ import annotations

from collections.abc import Callable

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse
from markupsafe import Markup

from server.lessons.catalog import DEMOS, DEMOS_BY_SLUG, SECTIONS, Demo, demo_schema
from server.lessons.listings import Listing, region, shader_constant, whole_file
from server.site.http_policy import json_in_html
from server.site.i18n import choose_language, translate
from server.site.pages import not_found, page_context, templates
from server.site.script_messages import script_messages

# A part of a lesson's page that another package adds: given the request, the lesson and the
# page's language, what it adds to the template's context, or None when it adds nothing to
# that lesson. What a part adds is the visitor's own (a quiz's earlier answers), so a page
# with one is never stored by the browser.
LessonPagePart = Callable[[Request, Demo, str], dict | None]

router = APIRouter()
templates.env.globals.update(shader_constant=shader_constant)


def lesson_listings(demo: Demo) -> list[Listing]:
    """The code the lesson's manifest lists, read at request time: never stale."""
    return [region(demo.module, name) for name in demo.listing.regions] + [
        whole_file(name) for name in demo.listing.files
    ]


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
    parts = [part(request, demo, context["lang"]) for part in request.app.state.lesson_page_parts]
    for added in filter(None, parts):
        context.update(added)
    personal = any(added is not None for added in parts)
    return templates.TemplateResponse(request, demo.template, context,
                                      headers={"Cache-Control": "no-store"} if personal else None)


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
    in the page language (server/site/script_messages.py), with the families of messages the
    server's answers name (`server_messages`: an exercise page shows the queue's refusals),
    and what else the page carries, such as an exercise's starter."""
    data = {"slug": demo.slug, "module": f"/static/{demo.module}", "lang": lang, "demo": demo_schema(demo),
            "messages": script_messages(demo.module, lang, server_messages), **extra}
    return json_in_html(data)


@router.get("/api/demos")
def demos() -> dict:
    return {"demos": [demo_schema(demo) for demo in DEMOS]}
